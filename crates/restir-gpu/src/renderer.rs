//! The frame loop: compiles every pass once, builds the iteration's steps from the settings
//! ([`crate::schedule`]) with their bind groups, records one or more iterations per submission
//! and reads the accumulated image back.

use std::{sync::Arc, time::Instant};

use restir_scene::{lights::LightTable, Camera, Scene};

pub use crate::output::{RayCounts, RenderOutput};

use crate::{
    constants::{self, bias_code, BvhLayout, Specialization},
    context::{GpuContext, GpuError},
    frame::{Frame, MAX_BATCH},
    layout::{Accumulator, FrameUniforms, Status},
    passes::{self, Dispatch, Pass},
    pipeline::BindGroups,
    pipelines::Pipelines,
    scene_buffers::SceneBuffers,
    schedule::{self, Res, Step},
    settings::{
        next_iteration_fits, LightSampler, Method, NeeStrategy, RenderSettings, Shading, Visibility,
    },
    temporal::{self, History},
    tiles::{Region, Tile, TilePlan},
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

/// A step ready to record: its pipeline and bind groups for both G-buffer parities.
enum Recorded {
    Dispatch {
        key: (&'static str, Specialization),
        groups: [BindGroups; 2],
        dispatch: Dispatch,
        indirect: Option<u64>,
    },
    Copy {
        from: Res,
        to: Res,
    },
    Clear(Res),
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
    /// The previous frame's camera where the render under way reuses its history (its frame
    /// uniforms' `temporal`).
    reusing: Option<Camera>,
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
            reusing: None,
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

    /// Whether iteration `iteration`'s reuse passes write the selection-averaged estimate
    /// that `shade` then uses ([`Shading::Inputs`]): only when a reuse pass runs and the
    /// resampling target includes visibility.
    fn shades_inputs(s: &RenderSettings, iteration: u32) -> bool {
        let Method::Restir(r) = &s.method else {
            return false;
        };
        let reuses = r.spatial_passes > 0
            || (s.reuses_iterations() && iteration > 0)
            || (s.temporal && iteration == 0);
        reuses && r.shading == Shading::Inputs && r.shades_inputs()
    }

    /// What iteration `iteration`'s pipelines are compiled for (only whether it is the first
    /// matters).
    pub fn specialization(s: &RenderSettings, iteration: u32) -> Specialization {
        let mut flags = 0;
        let restir = s.method.restir_settings().copied().unwrap_or_default();
        #[cfg(feature = "testing")]
        {
            if restir.planted.uniform_weights {
                flags |= constants::FLAG_PLANT_UNIFORM_WEIGHTS;
            }
            if restir.planted.no_weight_visibility {
                flags |= constants::FLAG_PLANT_NO_WEIGHT_VISIBILITY;
            }
            if restir.planted.canonical_visible {
                flags |= constants::FLAG_PLANT_CANONICAL_VISIBLE;
            }
            if restir.planted.no_temporal_rejection {
                flags |= constants::FLAG_PLANT_NO_TEMPORAL_REJECTION;
            }
            if restir.planted.static_reprojection {
                flags |= constants::FLAG_PLANT_STATIC_REPROJECTION;
            }
            if restir.planted.temporal_current_surfaces {
                flags |= constants::FLAG_PLANT_TEMPORAL_CURRENT_SURFACES;
            }
        }
        if s.pixel_centers {
            flags |= constants::FLAG_PIXEL_CENTERS;
        }
        #[cfg(feature = "testing")]
        if s.planted_rr_bias {
            flags |= constants::FLAG_PLANT_RR_BIAS;
        }
        #[cfg(feature = "testing")]
        if s.planted_short_shadow_rays {
            flags |= constants::FLAG_PLANT_SHORT_SHADOW_RAYS;
        }
        flags |= match s.nee_strategy {
            NeeStrategy::Mis => 0,
            NeeStrategy::Light => constants::FLAG_NEE_LIGHT_ONLY,
            NeeStrategy::Bsdf => constants::FLAG_NEE_BSDF_ONLY,
        };
        if Self::shades_inputs(s, iteration) {
            flags |= constants::FLAG_SHADE_INPUTS;
        }
        if let Some(r) = s.method.restir_settings() {
            if r.visibility == Visibility::Shade {
                flags |= constants::FLAG_UNSHADOWED;
            }
            if r.bsdf_candidates > 0 {
                flags |= constants::FLAG_BSDF_CANDIDATES;
            }
        }
        if s.uses_light_tiles() {
            flags |= constants::FLAG_LIGHT_TILES;
        }
        if s.light_sampler == LightSampler::Bvh {
            flags |= constants::FLAG_LIGHT_BVH;
        }
        Specialization {
            bias_mode: bias_code(restir.bias),
            flags,
            bvh: BvhLayout::default(),
            scene: 0,
        }
    }

    /// The uniforms of iteration `iteration` of the tile whose buffers hold `outer`.
    fn frame_uniforms(&self, s: &RenderSettings, outer: Region, iteration: u32) -> FrameUniforms {
        let aspect = s.width as f32 / s.height as f32;
        let [camera_position, camera_right, camera_up, camera_forward] =
            temporal::camera_vectors(&self.camera, aspect);
        let previous = self.reusing.unwrap_or(self.camera);
        let [previous_camera_position, previous_camera_right, previous_camera_up, previous_camera_forward] =
            temporal::camera_vectors(&previous, aspect);
        let restir = s.method.restir_settings().copied().unwrap_or_default();
        FrameUniforms {
            camera_position,
            camera_right,
            camera_up,
            camera_forward,
            previous_camera_position,
            previous_camera_right,
            previous_camera_up,
            previous_camera_forward,
            temporal: self.reusing.is_some() as u32,
            width: outer.width(),
            height: outer.height(),
            iteration,
            seed: temporal::frame_seed(s.seed, s.frame),
            light_count: self.scene.light_count,
            candidates: s.method.candidates().unwrap_or(restir.candidates),
            neighbors: restir.neighbors,
            bsdf_candidates: s.method.restir_settings().map_or(0, |r| r.bsdf_candidates),
            radius: restir.radius,
            m_cap: restir.m_cap,
            scene_scale: self.scene.scene_scale,
            image: [outer.x0, outer.y0, s.width, s.height],
            max_depth: s.max_depth,
            rr_start: s.rr_start,
            environment_light: self.scene.environment_light,
            ..Default::default()
        }
    }

    /// The steps of iteration `iteration`, each dispatch with its pipeline's specialization.
    fn specialized_steps(
        &self,
        s: &RenderSettings,
        iteration: u32,
    ) -> Vec<(Step, Option<(&'static Pass, Specialization)>)> {
        let spec = Specialization {
            bvh: self.scene.bvh.layout,
            scene: self.scene.features,
            ..Self::specialization(s, iteration)
        };
        let steps = schedule::schedule(s, iteration);
        // Only the last reuse pass writes the estimate that Shading::Inputs shades.
        let is_reuse = |st: &Step| {
            st.pass().is_some_and(|p| {
                p == &passes::SPATIAL_REUSE
                    || p == &passes::ITERATION_REUSE
                    || p == &passes::TEMPORAL_REUSE
            })
        };
        let last_reuse = steps.iter().rposition(is_reuse);
        steps
            .into_iter()
            .enumerate()
            .map(|(i, step)| {
                let key = match &step {
                    Step::Dispatch { pass, .. } => {
                        let mut spec = spec;
                        if is_reuse(&step) && Some(i) != last_reuse {
                            spec.flags &= !constants::FLAG_SHADE_INPUTS;
                        }
                        Some((*pass, spec))
                    }
                    _ => None,
                };
                (step, key)
            })
            .collect()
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
                    let groups = |parity: usize| {
                        pipeline.bind_groups(device, &|name| {
                            let res = step.resource(name)?;
                            scene.resource(res).or_else(|| frame.resource(res, parity))
                        })
                    };
                    Ok(Recorded::Dispatch {
                        key: (pass.name, *spec),
                        groups: [groups(0)?, groups(1)?],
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
    fn compile_in_driver(&self, steps: &[&[Recorded]]) -> Result<(), GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("compile"),
            });
        for step in steps.iter().flat_map(|s| s.iter()) {
            if let Recorded::Dispatch { key, groups, .. } = step {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(key.0),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipelines.get(key).pipeline);
                groups[0].set(&mut pass, 0);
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
        [width, height]: [u32; 2],
        parity: usize,
        uniform_offset: u32,
    ) {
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
                    groups[parity].set(&mut pass, uniform_offset);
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
        // The previous render's history is this one's where both reuse across frames and
        // the buffers are the same.
        self.reusing = self.history.camera.filter(|_| s.temporal && !rebuild);
        let parity = if self.reusing.is_some() {
            self.history.parity
        } else {
            0
        };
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
        let first = self.prepare(s, 0)?;
        let later = self.prepare(s, 1)?;
        if self.pipelines.len() > compiled {
            self.compile_in_driver(&[&first, &later])?;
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
            let done = self.render_tile(
                s,
                tile,
                parity,
                iterations,
                budget,
                &first,
                &later,
                &mut timer,
                &mut out,
                &mut |n| {
                    progress(Progress {
                        tile: index,
                        tiles: plan.count,
                        iterations: n,
                        iterations_per_tile: if budget.is_some() { s.spp } else { iterations },
                    })
                },
            )?;
            iterations = done;
            out.pixel_iterations += tile.outer.pixels() * done as u64;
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

    /// Renders `iterations` iterations of `tile` (fewer if `budget` is spent first, at least
    /// one), the first at G-buffer parity `parity`, stores its pixels in `out` and returns
    /// the iterations done.
    #[allow(clippy::too_many_arguments)]
    fn render_tile(
        &self,
        s: &RenderSettings,
        tile: &Tile,
        parity: usize,
        iterations: u32,
        budget: Option<std::time::Duration>,
        first: &[Recorded],
        later: &[Recorded],
        timer: &mut GpuTimer,
        out: &mut RenderOutput,
        progress: &mut dyn FnMut(u32),
    ) -> Result<u32, GpuError> {
        let frame = self.frame.as_ref().expect("frame built first");
        let ctx = &self.ctx;
        let outer = tile.outer;
        ctx.queue
            .write_buffer(frame.status(), 0, bytemuck::bytes_of(&Status::default()));
        let start = Instant::now();
        let mut done = 0;
        while done < iterations {
            // Stop before an iteration that, at the pace so far, would end past the budget: a
            // method then spends at most its budget (the first iteration apart), however long
            // its iterations, and methods compare at equal time.
            if budget.is_some_and(|b| !next_iteration_fits(start.elapsed(), done, b)) {
                break;
            }
            // Several iterations per submission (each with its uniforms at its own dynamic
            // offset) keep the host-GPU round trips off the critical path; a time budget is
            // checked after every iteration, so it renders one per submission.
            let batch = if budget.is_some() {
                1
            } else {
                (iterations - done)
                    .min(MAX_BATCH)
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
                    bytemuck::bytes_of(&self.frame_uniforms(s, outer, it)),
                );
                let steps = if it == 0 { first } else { later };
                let size = [outer.width(), outer.height()];
                let parity = (parity + it as usize) % 2;
                self.record_iteration(&mut enc, timer, steps, size, parity, offset);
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
            progress(done);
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
