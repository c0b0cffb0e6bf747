//! One compute kernel over the scene, outside the frame loop: what the ray-throughput tool
//! ([`crate::raytrace`]) and the GPU-vs-CPU tests ([`crate::testing`], feature `testing`)
//! share. The host holds the scene's buffers and a 1 x 1 frame (its uniforms and status
//! counters); a kernel binds its own buffers by name and everything else of the scene and the
//! frame as the passes do.

use std::sync::Arc;

use restir_scene::{lights::LightTable, Scene};
use wgpu::util::DeviceExt;

use crate::{
    constants::BvhLayout,
    context::{GpuContext, GpuError},
    frame::Frame,
    layout::{FrameUniforms, Status},
    ping_pong::Parity,
    pipeline::{BindGroups, Pipeline, Resource, ResourceKind},
    scene_buffers::SceneBuffers,
    schedule::default_resource,
};
use restir_bvh::BuildQuality;

pub struct KernelHost {
    pub ctx: Arc<GpuContext>,
    pub scene: SceneBuffers,
    frame: Frame,
}

impl KernelHost {
    pub fn new(
        ctx: Arc<GpuContext>,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
        quality: BuildQuality,
    ) -> Result<Self, GpuError> {
        let scene = SceneBuffers::with_quality(&ctx, scene, lights, layout, quality)?;
        let frame = Frame::new(&ctx, 1, 1, 0, 1)?;
        let host = Self { ctx, scene, frame };
        host.write_uniforms(&FrameUniforms::default());
        Ok(host)
    }

    pub fn write_uniforms(&self, uniforms: &FrameUniforms) {
        self.ctx
            .queue
            .write_buffer(&self.frame.uniforms, 0, bytemuck::bytes_of(uniforms));
    }

    /// A storage buffer holding `data` (at least 16 bytes).
    pub fn storage<T: bytemuck::Pod>(&self, label: &'static str, data: &[T]) -> wgpu::Buffer {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let padded;
        let contents = if bytes.len() < 16 {
            padded = [bytes, &[0u8; 16][bytes.len()..]].concat();
            &padded[..]
        } else {
            bytes
        };
        self.ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            })
    }

    /// A zeroed storage buffer of `bytes` bytes (at least 16), readable back.
    pub fn output(&self, label: &'static str, bytes: u64) -> wgpu::Buffer {
        self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    }

    /// Bind groups of `pipeline`: each of `own` (name, buffer, element size) by name, the
    /// rest from the scene and the frame.
    pub fn bind(
        &self,
        pipeline: &Pipeline,
        own: &[(&'static str, &wgpu::Buffer, u32)],
    ) -> Result<BindGroups, GpuError> {
        pipeline.bind_groups(&self.ctx.device, &|name| {
            if let Some(&(label, buffer, element_size)) = own.iter().find(|o| o.0 == name) {
                return Some(Resource {
                    label,
                    buffer,
                    tlas: None,
                    kind: ResourceKind::Storage,
                    element_size,
                });
            }
            let res = default_resource(name)?;
            self.scene
                .resource(res)
                .or_else(|| self.frame.resource(res, Parity::EVEN))
        })
    }

    /// Zeroes the status counters.
    pub fn reset_status(&self) {
        self.ctx.queue.write_buffer(
            self.frame.status(),
            0,
            bytemuck::bytes_of(&Status::default()),
        );
    }

    /// The status counters since the last reset; any traversal stack overflow is an error.
    pub fn check_status(&self) -> Result<Status, GpuError> {
        let status: Vec<Status> = self.ctx.read_buffer(self.frame.status())?;
        if status[0].stack_overflows > 0 {
            return Err(GpuError::StackOverflow(status[0].stack_overflows));
        }
        Ok(status[0])
    }

    /// Records `times` dispatches of `pipeline` over `groups` and submits them.
    pub fn dispatch(
        &self,
        pipeline: &Pipeline,
        groups: &BindGroups,
        workgroups: [u32; 2],
        times: u32,
    ) {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        for _ in 0..times {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&pipeline.label),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline.pipeline);
            groups.set(&mut pass, 0);
            pass.dispatch_workgroups(workgroups[0], workgroups[1], 1);
        }
        self.ctx.queue.submit([enc.finish()]);
    }
}
