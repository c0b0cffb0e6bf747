//! One module per pass, named as its WGSL file (`shaders/passes/<name>.wgsl`), its pipeline
//! label, its timing span and its bench group. Each module says what the pass does and
//! which bind groups it takes; the WGSL file's header has the equation.

pub mod accumulate;
pub mod initial_ris;
pub mod iteration_reuse;
pub mod nee;
pub mod primary_rays;
pub mod shade;
pub mod spatial_reuse;
pub mod visibility;

use crate::{bindings::Layouts, context::GpuError, timing::GpuTimer};

/// Workgroup edge of the 2-D per-pixel passes (8 x 8).
pub const TILE: u32 = 8;

/// A compiled pass: its pipeline, labelled with its name.
pub struct Kernel {
    pub name: &'static str,
    pub pipeline: wgpu::ComputePipeline,
}

impl Kernel {
    pub fn new(
        device: &wgpu::Device,
        layouts: &Layouts,
        name: &'static str,
    ) -> Result<Self, GpuError> {
        let pipeline =
            crate::bindings::compute_pipeline(device, &layouts.passes, name, "main", name)?;
        Ok(Self { name, pipeline })
    }

    /// Records one per-pixel dispatch, timed as `self.name`: group 0 the scene, group 1 the
    /// frame (with the dynamic offset of this iteration's uniforms), group 2 reservoir I/O.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut GpuTimer,
        scene: &wgpu::BindGroup,
        frame: (&wgpu::BindGroup, u32),
        reservoirs: &wgpu::BindGroup,
        width: u32,
        height: u32,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(self.name),
            timestamp_writes: timer.span(self.name),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, scene, &[]);
        pass.set_bind_group(1, frame.0, &[frame.1]);
        pass.set_bind_group(2, reservoirs, &[]);
        pass.dispatch_workgroups(width.div_ceil(TILE), height.div_ceil(TILE), 1);
    }
}

/// Every pass's kernel, compiled once.
pub struct Kernels {
    pub primary_rays: Kernel,
    pub nee: Kernel,
    pub initial_ris: Kernel,
    pub visibility: Kernel,
    pub iteration_reuse: Kernel,
    pub spatial_reuse: Kernel,
    pub shade: Kernel,
    pub accumulate: Kernel,
}

impl Kernels {
    pub fn new(device: &wgpu::Device, layouts: &Layouts) -> Result<Self, GpuError> {
        Ok(Self {
            primary_rays: Kernel::new(device, layouts, primary_rays::NAME)?,
            nee: Kernel::new(device, layouts, nee::NAME)?,
            initial_ris: Kernel::new(device, layouts, initial_ris::NAME)?,
            visibility: Kernel::new(device, layouts, visibility::NAME)?,
            iteration_reuse: Kernel::new(device, layouts, iteration_reuse::NAME)?,
            spatial_reuse: Kernel::new(device, layouts, spatial_reuse::NAME)?,
            shade: Kernel::new(device, layouts, shade::NAME)?,
            accumulate: Kernel::new(device, layouts, accumulate::NAME)?,
        })
    }
}
