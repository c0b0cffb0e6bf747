//! Test seams (feature `testing`): running the test kernels of `shaders/tests/` over a scene,
//! the GPU side of the GPU-vs-CPU tests (BVH traversal, rng, alias table, reservoirs, MIS
//! weights). A kernel binds `test_input` (read-only) and `test_output`, plus whatever of the
//! scene and the frame it uses, by name, as the passes do.

use std::sync::Arc;

use restir_scene::{lights::LightTable, Scene};
use wgpu::util::DeviceExt;

use crate::{
    constants::{BvhLayout, Specialization},
    context::{GpuContext, GpuError},
    frame::Frame,
    layout::{FrameUniforms, Status},
    pipeline::{Pipeline, Resource, ResourceKind},
    renderer::dynamic_uniform,
    scene_buffers::SceneBuffers,
    schedule::default_resource,
    shaders,
};

pub struct KernelRunner {
    pub ctx: Arc<GpuContext>,
    pub scene: SceneBuffers,
    /// A 1 x 1 frame: the uniforms (zeroed) and the status counters.
    frame: Frame,
}

impl KernelRunner {
    pub fn new(ctx: Arc<GpuContext>, scene: &Scene, lights: &LightTable) -> Result<Self, GpuError> {
        Self::with_bvh(ctx, scene, lights, BvhLayout::default())
    }

    /// A runner whose scene is traced through a BVH of `layout`.
    pub fn with_bvh(
        ctx: Arc<GpuContext>,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
    ) -> Result<Self, GpuError> {
        let scene_buffers = SceneBuffers::new(&ctx, scene, lights, layout)?;
        let frame = Frame::new(&ctx, 1, 1, 0)?;
        ctx.queue.write_buffer(
            &frame.uniforms,
            0,
            bytemuck::bytes_of(&FrameUniforms::default()),
        );
        Ok(Self {
            ctx,
            scene: scene_buffers,
            frame,
        })
    }

    /// Runs `entry` of test kernel file `shader` with `workgroups` x-groups over `input`,
    /// returning `output_len` elements of output. Errors if any traversal overflowed its stack.
    pub fn run<I: bytemuck::Pod, O: bytemuck::Pod>(
        &self,
        shader: &str,
        entry: &str,
        input: &[I],
        output_len: usize,
        workgroups: u32,
    ) -> Result<Vec<O>, GpuError> {
        self.run_with_stack(shader, entry, input, output_len, workgroups, None)
    }

    /// [`run`](Self::run) with the traversal stacks cut to `stack_size` entries (tests of
    /// the overflow detection on trees that fit the real stack).
    pub fn run_with_stack<I: bytemuck::Pod, O: bytemuck::Pod>(
        &self,
        shader: &str,
        entry: &str,
        input: &[I],
        output_len: usize,
        workgroups: u32,
        stack_size: Option<u32>,
    ) -> Result<Vec<O>, GpuError> {
        let device = &self.ctx.device;
        let source = shaders::TEST_KERNELS
            .iter()
            .find(|(n, _)| *n == shader)
            .map(|(_, s)| *s)
            .ok_or_else(|| shaders::ShaderError::Unknown(shader.to_string()))?;
        let spec = Specialization {
            bvh: self.scene.bvh.layout,
            ..Default::default()
        };
        let mut wgsl = shaders::compose_specialized(shader, source, &spec)?;
        if let Some(n) = stack_size {
            for (name, size) in [
                ("BVH_STACK_SIZE", crate::constants::BVH_STACK_SIZE),
                ("CWBVH_STACK_SIZE", crate::constants::CWBVH_STACK_SIZE),
            ] {
                wgsl = wgsl.replace(
                    &format!("const {name}: u32 = {size}u;"),
                    &format!("const {name}: u32 = {n}u;"),
                );
            }
        }
        let pipeline = Pipeline::from_wgsl(device, entry, wgsl, entry, &dynamic_uniform)?;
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
        let io = |label, buffer, element_size: usize| Resource {
            label,
            buffer,
            kind: ResourceKind::Storage,
            element_size: element_size as u32,
        };
        let groups = pipeline.bind_groups(device, &|name| match name {
            "test_input" => Some(io("test_input", &input, std::mem::size_of::<I>())),
            "test_output" => Some(io("test_output", &output, std::mem::size_of::<O>())),
            _ => {
                let res = default_resource(name)?;
                self.scene
                    .resource(res)
                    .or_else(|| self.frame.resource(res, 0))
            }
        })?;
        self.ctx.queue.write_buffer(
            self.frame.status(),
            0,
            bytemuck::bytes_of(&Status::default()),
        );
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(entry),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline.pipeline);
            groups.set(&mut pass, 0);
            pass.dispatch_workgroups(workgroups, 1, 1);
        }
        self.ctx.queue.submit([enc.finish()]);
        let status: Vec<Status> = self.ctx.read_buffer(self.frame.status())?;
        if status[0].stack_overflows > 0 {
            return Err(GpuError::StackOverflow(status[0].stack_overflows));
        }
        let mut out: Vec<O> = self.ctx.read_buffer(&output)?;
        out.truncate(output_len);
        Ok(out)
    }
}
