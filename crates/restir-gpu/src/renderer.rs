//! The frame loop: compiles every pass once, builds the iteration's steps from the settings
//! ([`crate::schedule`], each pipeline specialized by [`crate::specialization`]) with their bind
//! groups for both G-buffer parities ([`crate::ping_pong`]), cuts the region into tiles and
//! spends a time budget on them, records one or more iterations per submission (each with
//! [`FrameUniforms::for_iteration`]) and reads the accumulated image back.

use std::{
    ops::ControlFlow,
    sync::Arc,
    time::{Duration, Instant},
};

use restir_scene::{lights::LightTable, Camera, Scene};

pub use crate::output::{RayCounts, RenderOutput};

use crate::{
    constants::{BvhLayout, Specialization},
    context::{GpuContext, GpuError},
    frame::{Frame, FrameCameras, SceneConstants, MAX_BATCH},
    layout::{Accumulator, FrameUniforms, Status},
    passes::Dispatch,
    ping_pong::{Parity, PingPong},
    pipeline::BindGroups,
    pipelines::Pipelines,
    scene_buffers::SceneBuffers,
    schedule::{self, Res, Step},
    settings::{next_iteration_fits, LightSampler, RenderSettings},
    specialization::{self, SpecializedStep},
    temporal::History,
    tiles::{Tile, TilePlan},
    timing::GpuTimer,
};

/// How far a render has got, for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The tile being rendered (from 0) and the tiles in all.
    pub tile: usize,
    pub tiles: usize,
    /// Iterations of this tile done, and to do (known once the first tile has spent its
    /// share of a time budget).
    pub iterations: u32,
    pub iterations_per_tile: u32,
}

/// How [`Renderer::render_with`] runs a render, beyond its settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderControl {
    /// The first iteration to render: 0 starts a new image; N > 0 goes on with the
    /// accumulation of the last render of the same settings, which rendered iterations 0 to
    /// N - 1 (one tile, no reuse across frames, the buffers unchanged): iterations N to
    /// `spp` - 1 then follow, and the image is what a render of `spp` iterations gives.
    pub first_iteration: u32,
    /// The most iterations recorded into one submission (at least 1): 1 lets the progress
    /// callback stop the render after any iteration.
    pub max_batch: u32,
}

impl Default for RenderControl {
    fn default() -> Self {
        Self {
            first_iteration: 0,
            max_batch: MAX_BATCH,
        }
    }
}

/// A step ready to record: its pipeline and bind groups for both G-buffer parities.
enum Recorded {
    Dispatch {
        key: (&'static str, Specialization),
        groups: PingPong<BindGroups>,
        dispatch: Dispatch,
        indirect: Option<u64>,
    },
    Copy {
        from: Res,
        to: Res,
    },
    Clear(Res),
}

/// The recorded steps of a render's iterations: the first iteration's and every later one's
/// (whose schedules differ: iteration_reuse needs a previous iteration, temporal_reuse runs
/// only in the first), prepared once before the clock of a time budget starts.
struct IterationSteps {
    first: Vec<Recorded>,
    later: Vec<Recorded>,
}

impl IterationSteps {
    /// The steps of iteration `iteration`.
    fn of(&self, iteration: u32) -> &[Recorded] {
        if iteration == 0 {
            &self.first
        } else {
            &self.later
        }
    }
}

/// One tile's share of a render: what [`Renderer::render_tile`] renders.
struct TileJob<'a> {
    settings: &'a RenderSettings,
    tile: &'a Tile,
    /// The cameras of every iteration's frame uniforms.
    cameras: FrameCameras,
    /// The G-buffer parity of the tile's first iteration.
    parity: Parity,
    /// Iterations to render (fewer if `budget` is spent first, at least one).
    iterations: u32,
    budget: Option<Duration>,
    steps: &'a IterationSteps,
    control: RenderControl,
}

/// The renderer of one scene.
pub struct Renderer {
    pub ctx: Arc<GpuContext>,
    pub scene: SceneBuffers,
    pipelines: Pipelines,
    camera: Camera,
    frame: Option<Frame>,
    /// What the last render kept for reuse across frames.
    history: History,
}

impl Renderer {
    /// The renderer of `scene` with the default BVH layout.
    pub fn new(ctx: Arc<GpuContext>, scene: &Scene, lights: &LightTable) -> Result<Self, GpuError> {
        Self::with_bvh(ctx, scene, lights, BvhLayout::default())
    }

    /// The renderer of `scene`, traced through a BVH of `layout`.
    pub fn with_bvh(
        ctx: Arc<GpuContext>,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
    ) -> Result<Self, GpuError> {
        let scene_buffers = SceneBuffers::new(&ctx, scene, lights, layout)?;
        Ok(Self {
            ctx,
            scene: scene_buffers,
            pipelines: Pipelines::default(),
            camera: scene.camera,
            frame: None,
            history: History::default(),
        })
    }

    /// The camera of the next renders (the scene's until set): a frame of an animation.
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// Forgets the last render's history: the next render with `temporal` starts a new
    /// sequence.
    pub fn clear_history(&mut self) {
        self.history = History::default();
    }

    /// What iteration `iteration`'s pipelines are compiled for, before the scene's part
    /// ([`specialization::specialization`]).
    pub fn specialization(s: &RenderSettings, iteration: u32) -> Specialization {
        specialization::specialization(s, iteration)
    }

    /// The steps of iteration `iteration`, each dispatch with its pipeline's specialization
    /// for this scene.
    fn specialized_steps(&self, s: &RenderSettings, iteration: u32) -> Vec<SpecializedStep> {
        let bvh = self.scene.bvh.layout;
        specialization::specialized_steps(s, iteration, bvh, self.scene.features)
    }

    /// The steps of iteration `iteration` with their pipelines and bind groups.
    fn prepare(&mut self, s: &RenderSettings, iteration: u32) -> Result<Vec<Recorded>, GpuError> {
        let steps = self.specialized_steps(s, iteration);
        let device = &self.ctx.device;
        let frame = self.frame.as_ref().expect("the frame is built first");
        let scene = &self.scene;
        steps
            .iter()
            .map(|(step, key)| match (step, key) {
                (Step::Dispatch { indirect, .. }, Some((pass, spec))) => {
                    let pipeline = self.pipelines.get_or_create(&self.ctx, pass, *spec)?;
                    let groups = PingPong::try_from_fn(|parity| {
                        pipeline.bind_groups(device, &|name| {
                            let res = step.resource(name)?;
                            scene.resource(res).or_else(|| frame.resource(res, parity))
                        })
                    })?;
                    Ok(Recorded::Dispatch {
                        key: (pass.name, *spec),
                        groups,
                        dispatch: pass.dispatch,
                        indirect: *indirect,
                    })
                }
                (Step::Copy { from, to }, _) => Ok(Recorded::Copy {
                    from: *from,
                    to: *to,
                }),
                (Step::Clear(res), _) => Ok(Recorded::Clear(*res)),
                (Step::Dispatch { .. }, None) => unreachable!("a dispatch has a pipeline"),
            })
            .collect()
    }

    /// Dispatches every pipeline of `steps` once over no workgroups: a driver may compile a
    /// pipeline only at its first dispatch (lavapipe's LLVM does: seconds for a pass, which
    /// would otherwise be spent inside the time budget), and writes nothing here.
    fn compile_in_driver(&self, steps: &IterationSteps) -> Result<(), GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("compile"),
            });
        for step in steps.first.iter().chain(&steps.later) {
            if let Recorded::Dispatch { key, groups, .. } = step {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(key.0),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipelines.get(key).pipeline);
                groups.current(Parity::EVEN).set(&mut pass, 0);
                pass.dispatch_workgroups(0, 0, 0);
            }
        }
        self.ctx.queue.submit([enc.finish()]);
        self.ctx.wait()
    }

    /// Records the steps of one iteration.
    fn record_iteration(
        &self,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut GpuTimer,
        steps: &[Recorded],
        outer: crate::tiles::Region,
        parity: Parity,
        uniform_offset: u32,
    ) {
        let [width, height] = [outer.width(), outer.height()];
        let frame = self.frame.as_ref().expect("frame built first");
        for step in steps {
            match step {
                Recorded::Dispatch {
                    key,
                    groups,
                    dispatch,
                    indirect,
                } => {
                    let pipeline = self.pipelines.get(key);
                    let name = key.0;
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(name),
                        timestamp_writes: timer.span(name),
                    });
                    pass.set_pipeline(&pipeline.pipeline);
                    groups.current(parity).set(&mut pass, uniform_offset);
                    let [wx, wy, wz] = pipeline.entry.workgroup_size;
                    if let Some(offset) = *indirect {
                        let args = frame
                            .buffer(Res::PathDispatch, parity)
                            .expect("a frame buffer");
                        pass.dispatch_workgroups_indirect(args, offset);
                        continue;
                    }
                    match dispatch {
                        Dispatch::PerPixel => {
                            pass.dispatch_workgroups(width.div_ceil(wx), height.div_ceil(wy), 1)
                        }
                        Dispatch::Threads(n) => {
                            pass.dispatch_workgroups(n.div_ceil(wx * wy * wz), 1, 1)
                        }
                        Dispatch::PerBlock => {
                            let grid = crate::block_tiles::BlockGrid::of(outer);
                            pass.dispatch_workgroups(grid.size[0], grid.size[1], 1)
                        }
                    }
                }
                Recorded::Copy { from, to } => {
                    let from = frame.buffer(*from, parity).expect("a frame buffer");
                    let to = frame.buffer(*to, parity).expect("a frame buffer");
                    enc.copy_buffer_to_buffer(from, 0, to, 0, to.size());
                }
                Recorded::Clear(res) => {
                    let buffer = frame.buffer(*res, parity).expect("a frame buffer");
                    enc.clear_buffer(buffer, 0, None);
                }
            }
        }
    }

    /// The most pixels one tile's buffers may hold: what the largest per-pixel buffer allows
    /// in one storage binding, or the settings' limit if lower.
    pub fn max_tile_pixels(&self, s: &RenderSettings) -> u64 {
        let device = Frame::max_pixels(&self.ctx);
        s.max_tile_pixels.map_or(device, |m| m.min(device))
    }

    /// How `settings` cut their region into tiles on this device.
    pub fn tile_plan(&self, s: &RenderSettings) -> TilePlan {
        TilePlan::new(
            s.region(),
            s.width,
            s.height,
            s.apron(),
            self.max_tile_pixels(s),
        )
    }

    /// Renders `settings.spp` iterations (or as many as fit the time budget) of the region
    /// of the settings, tile after tile, calling `progress` after each submission.
    ///
    /// Every tile renders the same number of iterations: with a time budget, the first tile
    /// spends its share of it (its pixels over the region's) and the others render as many
    /// iterations as it did.
    pub fn render(
        &mut self,
        settings: &RenderSettings,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<RenderOutput, GpuError> {
        let mut go_on = |p| {
            progress(p);
            ControlFlow::Continue(())
        };
        self.render_with(settings, RenderControl::default(), &mut go_on)
    }

    /// [`Self::render`] as `control` says: from its first iteration, in submissions of at
    /// most its batch. `progress` may stop the render after any submission
    /// ([`GpuError::Stopped`]); an image that goes on from an earlier render must then start
    /// again from iteration 0.
    pub fn render_with(
        &mut self,
        settings: &RenderSettings,
        control: RenderControl,
        progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
    ) -> Result<RenderOutput, GpuError> {
        let s = settings;
        let region = s.region();
        let plan = self.tile_plan(s);
        let spatial_passes = s.method.restir_settings().map_or(0, |r| r.spatial_passes);
        let rebuild = match &self.frame {
            Some(f) => {
                f.width != plan.buffer_width
                    || f.height != plan.buffer_height
                    || f.spatial_passes < spatial_passes
                    || f.max_depth < s.max_depth
            }
            None => true,
        };
        if s.temporal && plan.count > 1 {
            return Err(GpuError::TemporalTiles(plan.count));
        }
        if control.first_iteration > 0 {
            let why = if plan.count > 1 {
                Some("an image rendered in several tiles cannot go on from an earlier render")
            } else if s.temporal {
                Some("a render with reuse across frames cannot go on from an earlier render")
            } else if rebuild {
                Some("the image to go on with has other buffers: start it again")
            } else if control.first_iteration >= s.spp {
                Some("the first iteration to go on from is past the last")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(GpuError::Continuation(why));
            }
        }
        // The previous render's history is this one's where both reuse across frames, the
        // buffers are the same and this is not a sequence's first frame (frame 0 starts
        // afresh: independent sequences on one renderer stay independent).
        let cameras = FrameCameras {
            current: self.camera,
            previous: self
                .history
                .camera
                .filter(|_| s.temporal && s.frame > 0 && !rebuild),
        };
        let parity = self.history.first_parity(cameras.previous.is_some());
        self.history = History::default();
        if rebuild {
            // Drop the old buffers before making the new ones.
            self.frame = None;
            self.frame = Some(Frame::new(
                &self.ctx,
                plan.buffer_width,
                plan.buffer_height,
                spatial_passes,
                s.max_depth,
            )?);
        }
        if s.light_sampler == LightSampler::Bvh {
            self.scene.ensure_light_bvh(&self.ctx)?;
        }
        // The first iteration's steps, and every later one's: every pipeline the render uses
        // exists, and is compiled by the driver, before the clock of the time budget starts.
        let compile_start = Instant::now();
        let compiled = self.pipelines.len();
        let keys: Vec<_> = [0, 1]
            .into_iter()
            .flat_map(|it| self.specialized_steps(s, it))
            .filter_map(|(_, key)| key)
            .collect();
        self.pipelines.create_all(&self.ctx, &keys)?;
        let steps = IterationSteps {
            first: self.prepare(s, 0)?,
            later: self.prepare(s, 1)?,
        };
        if self.pipelines.len() > compiled {
            self.compile_in_driver(&steps)?;
            self.ctx.save_pipeline_cache();
        }
        let compile_seconds = compile_start.elapsed().as_secs_f64();
        let mut timer = GpuTimer::new(&self.ctx);
        let mut out = RenderOutput::new(s, region);
        let start = Instant::now();
        let mut iterations = s.spp;
        for (index, tile) in plan.tiles.iter().enumerate() {
            let budget = s
                .time_budget
                .filter(|_| index == 0)
                .map(|b| b.mul_f64(tile.inner.pixels() as f64 / region.pixels() as f64));
            let job = TileJob {
                settings: s,
                tile,
                cameras,
                parity,
                iterations,
                budget,
                steps: &steps,
                control,
            };
            let done = self.render_tile(&job, &mut timer, &mut out, &mut |n| {
                progress(Progress {
                    tile: index,
                    tiles: plan.count,
                    iterations: n,
                    iterations_per_tile: if budget.is_some() { s.spp } else { iterations },
                })
            })?;
            iterations = done;
            // Rays are counted over this render's iterations only.
            out.pixel_iterations += tile.outer.pixels() * (done - control.first_iteration) as u64;
        }
        out.iterations = iterations;
        self.history = History::after(s.temporal, self.camera, parity, iterations);
        out.render_seconds = start.elapsed().as_secs_f64();
        out.compile_seconds = compile_seconds;
        out.gpu_ms = timer
            .totals_ms
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect();
        out.tiles = Some(plan);
        Ok(out)
    }

    /// Renders `job.iterations` iterations of `job.tile` (fewer if the budget is spent
    /// first, at least one), the first at G-buffer parity `job.parity`, stores its pixels in
    /// `out` and returns the iterations done.
    fn render_tile(
        &self,
        job: &TileJob,
        timer: &mut GpuTimer,
        out: &mut RenderOutput,
        progress: &mut dyn FnMut(u32) -> ControlFlow<()>,
    ) -> Result<u32, GpuError> {
        let &TileJob {
            settings: s,
            tile,
            iterations,
            budget,
            control,
            ..
        } = job;
        let frame = self.frame.as_ref().expect("frame built first");
        let ctx = &self.ctx;
        let outer = tile.outer;
        let scene = SceneConstants::of(&self.scene);
        ctx.queue
            .write_buffer(frame.status(), 0, bytemuck::bytes_of(&Status::default()));
        let start = Instant::now();
        let mut done = control.first_iteration;
        while done < iterations {
            // Stop before an iteration that, at the pace so far, would end past the budget: a
            // method then spends at most its budget (the first iteration apart), however long
            // its iterations, and methods compare at equal time.
            if budget.is_some_and(|b| {
                !next_iteration_fits(start.elapsed(), done - control.first_iteration, b)
            }) {
                break;
            }
            // Several iterations per submission (each with its uniforms at its own dynamic
            // offset) keep the host-GPU round trips off the critical path; a time budget is
            // checked after every iteration, so it renders one per submission.
            let batch = if budget.is_some() {
                1
            } else {
                (iterations - done)
                    .min(control.max_batch.clamp(1, MAX_BATCH))
                    .min(timer.iterations_per_submission(schedule::dispatches_per_iteration(s)))
            };
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("iterations"),
                });
            for slot in 0..batch {
                let it = done + slot;
                let offset = slot * frame.uniform_stride;
                ctx.queue.write_buffer(
                    &frame.uniforms,
                    offset as u64,
                    bytemuck::bytes_of(&FrameUniforms::for_iteration(
                        s,
                        &job.cameras,
                        &scene,
                        outer,
                        it,
                    )),
                );
                let steps = job.steps.of(it);
                let parity = job.parity.after(it);
                self.record_iteration(&mut enc, timer, steps, outer, parity, offset);
            }
            timer.resolve(&mut enc);
            ctx.queue.submit([enc.finish()]);
            ctx.wait()?;
            timer.collect(ctx)?;
            let status: Vec<Status> = ctx.read_buffer(frame.status())?;
            if status[0].stack_overflows > 0 {
                return Err(GpuError::StackOverflow(status[0].stack_overflows));
            }
            out.rays.closest += status[0].closest_rays as u64;
            out.rays.shadow += status[0].shadow_rays as u64;
            ctx.queue
                .write_buffer(frame.status(), 0, bytemuck::bytes_of(&Status::default()));
            done += batch;
            if progress(done).is_break() {
                return Err(GpuError::Stopped { iterations: done });
            }
        }
        let acc: Vec<Accumulator> =
            ctx.read_buffer_prefix(frame.accumulators(), outer.pixels() as usize)?;
        out.store_tile(tile, &acc, done);
        if s.temporal {
            let t: Vec<[f32; 4]> =
                ctx.read_buffer_prefix(frame.temporal_out(), outer.pixels() as usize)?;
            out.store_temporal(tile, &t);
        }
        Ok(done)
    }
}
