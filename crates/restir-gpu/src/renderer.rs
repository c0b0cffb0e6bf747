//! The frame loop: owns every buffer, records the passes of the chosen method in order, one
//! submission per iteration, and reads the accumulated image back.
//!
//! Per iteration:
//! - `nee`:    primary_rays -> nee -> accumulate
//! - `ris`:    primary_rays -> initial_ris -> visibility -> shade -> accumulate
//! - `restir`: primary_rays -> initial_ris -> visibility -> [iteration_reuse] ->
//!   spatial_reuse x N -> shade -> accumulate, then the final reservoirs become the history.

use std::{
    collections::BTreeMap,
    sync::Arc,
    time::{Duration, Instant},
};

use restir_math::gris::BiasMode;
use restir_scene::{lights::LightTable, Camera, Scene};
use wgpu::util::DeviceExt;

use crate::{
    bindings::Layouts,
    context::{GpuContext, GpuError},
    layout::{self, Accumulator, FrameUniforms, Status, Surface},
    passes::Kernels,
    reservoirs::{ReservoirBuffers, Slot},
    scene_buffers::SceneBuffers,
    timing::GpuTimer,
};

/// The estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// One power-sampled light sample per pixel per iteration.
    Nee,
    /// Initial RIS + visibility reuse, no spatial or temporal reuse.
    Ris,
    /// RIS + spatial reuse (+ reuse across iterations).
    #[default]
    Restir,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Nee => "nee",
            Method::Ris => "ris",
            Method::Restir => "restir",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "nee" => Ok(Method::Nee),
            "ris" => Ok(Method::Ris),
            "restir" => Ok(Method::Restir),
            _ => Err(format!("unknown method `{s}`: expected nee, ris or restir")),
        }
    }
}

/// How `restir` turns its final reservoir into a pixel estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// The last reuse pass's estimate averaged over its selection: sum_i m_i(X_i) W_i
    /// f(X_i) V(X_i) over the pass's inputs, the expected value of `Selected` given the inputs
    /// (Rao-Blackwellised). It costs no shadow ray (the unbiased modes' resampling target
    /// already traced V for every input); its luminance equals `Selected`'s exactly (the target
    /// is the luminance), and it removes the colour noise of picking one light. The biased mode
    /// `none`, whose target has no visibility, always shades `Selected`.
    #[default]
    Inputs,
    /// f(Y) V(Y) W of the one selected sample Y, with a shadow ray (Bitterli et al. 2020).
    Selected,
}

impl Shading {
    pub fn name(self) -> &'static str {
        match self {
            Shading::Inputs => "inputs",
            Shading::Selected => "selected",
        }
    }
}

impl std::str::FromStr for Shading {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "inputs" => Ok(Shading::Inputs),
            "selected" => Ok(Shading::Selected),
            _ => Err(format!(
                "unknown shading `{s}`: expected inputs or selected"
            )),
        }
    }
}

/// Test-only switches that plant a known bias, so that the unbiasedness tests can show they
/// would catch one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlantedBias {
    /// MIS weights replaced by M_i / sum M (whatever the bias mode).
    pub uniform_weights: bool,
    /// p_hat_j in the MIS weights evaluated without visibility.
    pub no_weight_visibility: bool,
}

/// Most iterations recorded into one submission.
const MAX_BATCH: u32 = 16;

/// Most spatial reuse passes per iteration.
pub const MAX_SPATIAL_PASSES: u32 = 32;

/// Largest number of neighbours a reuse pass takes (MAX_NEIGHBORS in resampling.wgsl).
pub const MAX_NEIGHBORS: u32 = 16;

#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Iterations (samples per pixel); the maximum when `time_budget` is set.
    pub spp: u32,
    pub seed: u32,
    pub method: Method,
    /// RIS candidates per pixel (M).
    pub candidates: u32,
    pub spatial_passes: u32,
    pub neighbors: u32,
    /// Neighbourhood radius in pixels.
    pub radius: f32,
    pub bias: BiasMode,
    pub reuse_iterations: bool,
    /// Cap of the previous iteration's confidence (the M of the reused history reservoirs
    /// together), in multiples of `candidates`.
    pub m_cap: f32,
    /// How `restir` shades its final reservoirs.
    pub shading: Shading,
    /// Render iterations until this much wall time is spent.
    pub time_budget: Option<Duration>,
    pub planted: PlantedBias,
    /// Camera rays through the pixel centres instead of uniformly over the pixel (a point-
    /// sampled image without the box filter's noise at edges: for measuring light transport).
    pub pixel_centers: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            spp: 64,
            seed: 0,
            method: Method::Restir,
            candidates: 32,
            spatial_passes: 2,
            neighbors: 5,
            radius: 30.0,
            bias: BiasMode::Mis,
            reuse_iterations: true,
            m_cap: 20.0,
            shading: Shading::Inputs,
            time_budget: None,
            planted: PlantedBias::default(),
            pixel_centers: false,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    #[error("the image must be at least 1 x 1 pixels (got {0} x {1})")]
    EmptyImage(u32, u32),
    #[error("--spp must be at least 1")]
    NoSamples,
    #[error("--candidates must be at least 1")]
    NoCandidates,
    #[error("--spatial-passes must be at most {MAX_SPATIAL_PASSES} (got {0})")]
    TooManyPasses(u32),
    #[error("--neighbors must be at most {MAX_NEIGHBORS} (got {0})")]
    TooManyNeighbors(u32),
    #[error("--radius must be at least 1 pixel (got {0})")]
    BadRadius(f32),
    #[error("--m-cap must be positive (got {0})")]
    BadMCap(f32),
}

impl RenderSettings {
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.width == 0 || self.height == 0 {
            return Err(SettingsError::EmptyImage(self.width, self.height));
        }
        if self.spp == 0 {
            return Err(SettingsError::NoSamples);
        }
        if self.candidates == 0 {
            return Err(SettingsError::NoCandidates);
        }
        if self.spatial_passes > MAX_SPATIAL_PASSES {
            return Err(SettingsError::TooManyPasses(self.spatial_passes));
        }
        if self.neighbors > MAX_NEIGHBORS {
            return Err(SettingsError::TooManyNeighbors(self.neighbors));
        }
        if self.radius.is_nan() || self.radius < 1.0 {
            return Err(SettingsError::BadRadius(self.radius));
        }
        if self.m_cap.is_nan() || self.m_cap <= 0.0 {
            return Err(SettingsError::BadMCap(self.m_cap));
        }
        Ok(())
    }
}

impl RenderSettings {
    /// Compute passes one iteration records (each is one timing span).
    pub fn passes_per_iteration(&self) -> u32 {
        match self.method {
            Method::Nee => 3,
            Method::Ris => 5,
            Method::Restir => 6 + self.spatial_passes,
        }
    }
}

pub fn bias_code(mode: BiasMode) -> u32 {
    match mode {
        BiasMode::None => 0,
        BiasMode::Naive => 1,
        BiasMode::Mis => 2,
        BiasMode::Hmis => 3,
        BiasMode::Pairwise => 4,
    }
}

/// What a render returns.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub iterations: u32,
    /// Mean radiance per pixel (RGB, A = 1), row-major from the top-left.
    pub mean: Vec<[f32; 4]>,
    /// Per-pixel sample variance of the iterations' estimates (RGB), Welford's m2 / (n - 1).
    pub variance: Vec<[f32; 3]>,
    pub albedo: Vec<[f32; 3]>,
    pub normal: Vec<[f32; 3]>,
    pub depth: Vec<f32>,
    /// GPU milliseconds per pass, summed over iterations (empty without timestamp queries).
    pub gpu_ms: BTreeMap<String, f64>,
    pub render_seconds: f64,
}

/// Buffers whose size follows the image.
struct Frame {
    width: u32,
    height: u32,
    spatial_passes: u32,
    /// One FrameUniforms per iteration of a submission, `uniform_stride` bytes apart.
    uniforms: wgpu::Buffer,
    uniform_stride: u32,
    accumulators: wgpu::Buffer,
    status: wgpu::Buffer,
    /// groups[parity]: surfaces = G-buffer[parity], previous_surfaces = G-buffer[1 - parity].
    groups: [wgpu::BindGroup; 2],
    reservoirs: ReservoirBuffers,
}

impl Frame {
    fn new(
        ctx: &GpuContext,
        layouts: &Layouts,
        width: u32,
        height: u32,
        spatial_passes: u32,
    ) -> Result<Self, GpuError> {
        let pixels = width as u64 * height as u64;
        let device = &ctx.device;
        let storage = |label: &'static str, bytes: u64| -> Result<wgpu::Buffer, GpuError> {
            ctx.check_storage_size(label, bytes)?;
            Ok(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }))
        };
        let uniform_size = std::mem::size_of::<FrameUniforms>() as u32;
        let align = ctx.limits.min_uniform_buffer_offset_alignment;
        let uniform_stride = uniform_size.div_ceil(align) * align;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame_uniforms"),
            size: (uniform_stride * MAX_BATCH) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let surfaces = [
            storage(
                "surfaces_even",
                pixels * std::mem::size_of::<Surface>() as u64,
            )?,
            storage(
                "surfaces_odd",
                pixels * std::mem::size_of::<Surface>() as u64,
            )?,
        ];
        let radiance = storage("radiance", pixels * 16)?;
        let accumulators = storage(
            "accumulators",
            pixels * std::mem::size_of::<Accumulator>() as u64,
        )?;
        ctx.check_storage_size(
            "reservoirs",
            pixels * std::mem::size_of::<layout::Reservoir>() as u64,
        )?;
        let status = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("status"),
            contents: bytemuck::bytes_of(&Status::default()),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
        });
        let uniform_binding = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &uniforms,
            offset: 0,
            size: wgpu::BufferSize::new(uniform_size as u64),
        });
        let group = |parity: usize| {
            crate::bindings::bind_group(
                device,
                if parity == 0 {
                    "frame: even"
                } else {
                    "frame: odd"
                },
                &layouts.frame,
                &[
                    uniform_binding.clone(),
                    surfaces[parity].as_entire_binding(),
                    surfaces[1 - parity].as_entire_binding(),
                    radiance.as_entire_binding(),
                    accumulators.as_entire_binding(),
                    status.as_entire_binding(),
                ],
            )
        };
        let groups = [group(0), group(1)];
        let reservoirs =
            ReservoirBuffers::new(device, &layouts.reservoirs, pixels as u32, spatial_passes);
        Ok(Self {
            width,
            height,
            spatial_passes,
            uniforms,
            uniform_stride,
            accumulators,
            status,
            groups,
            reservoirs,
        })
    }
}

/// The renderer of one scene.
pub struct Renderer {
    pub ctx: Arc<GpuContext>,
    pub layouts: Layouts,
    pub scene: SceneBuffers,
    kernels: Kernels,
    camera: Camera,
    frame: Option<Frame>,
}

impl Renderer {
    pub fn new(ctx: Arc<GpuContext>, scene: &Scene, lights: &LightTable) -> Result<Self, GpuError> {
        let layouts = Layouts::new(&ctx.device);
        let scene_buffers = SceneBuffers::new(&ctx, &layouts.scene, scene, lights)?;
        let kernels = Kernels::new(&ctx.device, &layouts)?;
        Ok(Self {
            ctx,
            layouts,
            scene: scene_buffers,
            kernels,
            camera: scene.camera,
            frame: None,
        })
    }

    /// Whether iteration `iteration`'s reuse passes write the selection-averaged estimate
    /// that `shade` then uses ([`Shading::Inputs`]): only when a reuse pass runs and the
    /// resampling target includes visibility.
    fn shades_inputs(&self, s: &RenderSettings, iteration: u32) -> bool {
        let reuses = s.spatial_passes > 0 || (s.reuse_iterations && iteration > 0);
        s.method == Method::Restir
            && reuses
            && s.shading == Shading::Inputs
            && s.bias != BiasMode::None
    }

    fn frame_uniforms(&self, s: &RenderSettings, iteration: u32) -> FrameUniforms {
        let c = &self.camera;
        let v4 = |v: glam::Vec3, w: f32| [v.x, v.y, v.z, w];
        let mut flags = 0;
        if s.planted.uniform_weights {
            flags |= layout::FLAG_PLANT_UNIFORM_WEIGHTS;
        }
        if s.planted.no_weight_visibility {
            flags |= layout::FLAG_PLANT_NO_WEIGHT_VISIBILITY;
        }
        if s.pixel_centers {
            flags |= layout::FLAG_PIXEL_CENTERS;
        }
        if self.shades_inputs(s, iteration) {
            flags |= layout::FLAG_SHADE_INPUTS;
        }
        FrameUniforms {
            camera_position: v4(c.position(), (0.5 * c.yfov).tan()),
            camera_right: v4(c.right(), s.width as f32 / s.height as f32),
            camera_up: v4(c.up(), 0.0),
            camera_forward: v4(c.forward(), 0.0),
            width: s.width,
            height: s.height,
            iteration,
            seed: s.seed,
            light_count: self.scene.light_count,
            candidates: s.candidates,
            neighbors: s.neighbors,
            bias_mode: bias_code(s.bias),
            radius: s.radius,
            m_cap: s.m_cap,
            flags,
            scene_scale: self.scene.scene_scale,
        }
    }

    /// Records the passes of one iteration of `s.method`.
    fn record_iteration(
        &self,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut GpuTimer,
        frame: &Frame,
        s: &RenderSettings,
        it: u32,
        uniform_offset: u32,
    ) {
        let k = &self.kernels;
        let scene = &self.scene.bind_group;
        let fg = (&frame.groups[(it % 2) as usize], uniform_offset);
        let res = &frame.reservoirs;
        let (w, h) = (s.width, s.height);
        k.primary_rays
            .record(enc, timer, scene, fg, res.fill_a(), w, h);
        match s.method {
            Method::Nee => k.nee.record(enc, timer, scene, fg, res.fill_a(), w, h),
            Method::Ris | Method::Restir => {
                k.initial_ris
                    .record(enc, timer, scene, fg, res.fill_a(), w, h);
                k.visibility
                    .record(enc, timer, scene, fg, res.fill_a(), w, h);
                let mut current = Slot::A;
                if s.method == Method::Restir {
                    if s.reuse_iterations && it > 0 {
                        k.iteration_reuse
                            .record(enc, timer, scene, fg, res.history_into_b(), w, h);
                        current = Slot::B;
                    }
                    for pass in 0..s.spatial_passes {
                        k.spatial_reuse.record(
                            enc,
                            timer,
                            scene,
                            fg,
                            res.step(current, pass),
                            w,
                            h,
                        );
                        current = current.other();
                    }
                }
                k.shade
                    .record(enc, timer, scene, fg, res.read(current), w, h);
                if s.method == Method::Restir && s.reuse_iterations {
                    let history = &res.history;
                    enc.copy_buffer_to_buffer(res.buffer(current), 0, history, 0, history.size());
                }
            }
        }
        k.accumulate
            .record(enc, timer, scene, fg, res.fill_a(), w, h);
    }

    /// Renders `settings.spp` iterations (or until the time budget is spent), calling
    /// `progress(iterations_done)` after each.
    pub fn render(
        &mut self,
        settings: &RenderSettings,
        progress: &mut dyn FnMut(u32),
    ) -> Result<RenderOutput, GpuError> {
        let s = settings;
        let rebuild = match &self.frame {
            Some(f) => {
                f.width != s.width || f.height != s.height || f.spatial_passes < s.spatial_passes
            }
            None => true,
        };
        if rebuild {
            self.frame = Some(Frame::new(
                &self.ctx,
                &self.layouts,
                s.width,
                s.height,
                s.spatial_passes,
            )?);
        }
        let frame = self.frame.as_ref().expect("frame built above");
        let ctx = &self.ctx;
        let mut timer = GpuTimer::new(ctx);
        ctx.queue
            .write_buffer(&frame.status, 0, bytemuck::bytes_of(&Status::default()));

        let start = Instant::now();
        let mut iterations = 0;
        while iterations < s.spp {
            if let Some(budget) = s.time_budget {
                if iterations > 0 && start.elapsed() >= budget {
                    break;
                }
            }
            // Several iterations per submission (each with its uniforms at its own dynamic
            // offset) keep the host-GPU round trips off the critical path; a time budget is
            // checked after every iteration, so it renders one per submission.
            let batch = if s.time_budget.is_some() {
                1
            } else {
                (s.spp - iterations)
                    .min(MAX_BATCH)
                    .min(timer.iterations_per_submission(s.passes_per_iteration()))
            };
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("iterations"),
                });
            for slot in 0..batch {
                let it = iterations + slot;
                let offset = slot * frame.uniform_stride;
                ctx.queue.write_buffer(
                    &frame.uniforms,
                    offset as u64,
                    bytemuck::bytes_of(&self.frame_uniforms(s, it)),
                );
                self.record_iteration(&mut enc, &mut timer, frame, s, it, offset);
            }
            timer.resolve(&mut enc);
            ctx.queue.submit([enc.finish()]);
            ctx.wait()?;
            timer.collect(ctx)?;
            iterations += batch;
            progress(iterations);
        }
        let render_seconds = start.elapsed().as_secs_f64();

        let status: Vec<Status> = ctx.read_buffer(&frame.status)?;
        if status[0].stack_overflows > 0 {
            return Err(GpuError::StackOverflow(status[0].stack_overflows));
        }
        let acc: Vec<Accumulator> = ctx.read_buffer(&frame.accumulators)?;
        let n = iterations.max(1) as f32;
        let denom = (n - 1.0).max(1.0);
        Ok(RenderOutput {
            width: s.width,
            height: s.height,
            iterations,
            mean: acc
                .iter()
                .map(|a| [a.mean[0], a.mean[1], a.mean[2], 1.0])
                .collect(),
            variance: acc
                .iter()
                .map(|a| [a.m2[0] / denom, a.m2[1] / denom, a.m2[2] / denom])
                .collect(),
            albedo: acc
                .iter()
                .map(|a| [a.albedo_depth[0], a.albedo_depth[1], a.albedo_depth[2]])
                .collect(),
            normal: acc
                .iter()
                .map(|a| [a.normal[0], a.normal[1], a.normal[2]])
                .collect(),
            depth: acc.iter().map(|a| a.albedo_depth[3]).collect(),
            gpu_ms: timer
                .totals_ms
                .iter()
                .map(|(k, v)| (k.to_string(), *v))
                .collect(),
            render_seconds,
        })
    }
}
