//! Running the test kernels of `shaders/tests/` over a scene: the GPU side of the GPU-vs-CPU
//! tests (BVH traversal, rng, alias table, reservoirs). Group 3 carries one read-only input and
//! one output storage buffer; groups 0 and 1 are the renderer's own scene and frame layouts.

use std::sync::Arc;

use restir_scene::{lights::LightTable, Scene};
use wgpu::util::DeviceExt;

use crate::{
    bindings::{bind_group, compute_pipeline, Layouts},
    context::{GpuContext, GpuError},
    layout::{FrameUniforms, Status},
    scene_buffers::SceneBuffers,
};

pub struct KernelRunner {
    pub ctx: Arc<GpuContext>,
    pub layouts: Layouts,
    pub scene: SceneBuffers,
    frame_group: wgpu::BindGroup,
    status: wgpu::Buffer,
}

impl KernelRunner {
    pub fn new(ctx: Arc<GpuContext>, scene: &Scene, lights: &LightTable) -> Result<Self, GpuError> {
        let layouts = Layouts::new(&ctx.device);
        let scene_buffers = SceneBuffers::new(&ctx, &layouts.scene, scene, lights)?;
        let device = &ctx.device;
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame_uniforms"),
            contents: bytemuck::bytes_of(&FrameUniforms::default()),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let dummy = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 256,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        let (surfaces, previous, radiance, accumulators) = (
            dummy("surfaces"),
            dummy("previous"),
            dummy("radiance"),
            dummy("accumulators"),
        );
        let status = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("status"),
            contents: bytemuck::bytes_of(&Status::default()),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
        });
        let frame_group = bind_group(
            device,
            "test frame",
            &layouts.frame,
            &[
                uniforms.as_entire_binding(),
                surfaces.as_entire_binding(),
                previous.as_entire_binding(),
                radiance.as_entire_binding(),
                accumulators.as_entire_binding(),
                status.as_entire_binding(),
            ],
        );
        Ok(Self {
            ctx,
            layouts,
            scene: scene_buffers,
            frame_group,
            status,
        })
    }

    /// Runs `entry` of test kernel file `shader` with `workgroups` x-groups over `input`,
    /// returning `output_words` words of output. Errors if any traversal overflowed its stack.
    pub fn run<I: bytemuck::Pod, O: bytemuck::Pod>(
        &self,
        shader: &str,
        entry: &str,
        input: &[I],
        output_len: usize,
        workgroups: u32,
    ) -> Result<Vec<O>, GpuError> {
        let device = &self.ctx.device;
        let pipeline = compute_pipeline(device, &self.layouts.tests, shader, entry, entry)?;
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("test_input"),
            contents: bytemuck::cast_slice(input),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("test_output"),
            size: (output_len * std::mem::size_of::<O>()).max(16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let io = bind_group(
            device,
            "test_io",
            &self.layouts.test_io,
            &[input.as_entire_binding(), output.as_entire_binding()],
        );
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(entry),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &self.scene.bind_group, &[]);
            pass.set_bind_group(1, &self.frame_group, &[0]);
            pass.set_bind_group(3, &io, &[]);
            pass.dispatch_workgroups(workgroups, 1, 1);
        }
        self.ctx.queue.submit([enc.finish()]);
        let status: Vec<Status> = self.ctx.read_buffer(&self.status)?;
        if status[0].stack_overflows > 0 {
            return Err(GpuError::StackOverflow(status[0].stack_overflows));
        }
        let mut out: Vec<O> = self.ctx.read_buffer(&output)?;
        out.truncate(output_len);
        Ok(out)
    }
}
