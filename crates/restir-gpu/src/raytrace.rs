//! Ray queries in bulk, for the ray-throughput benchmarks (`restir bench-rays`, `cargo bench
//! --bench traversal`): a list of rays laid out as an image goes up once, and
//! `shaders/tools/trace_rays.wgsl` answers every ray with the scene's traversal, the same
//! `trace_closest`/`trace_occluded` the render passes call.

use std::{collections::BTreeMap, sync::Arc, time::Instant};

use bytemuck::{Pod, Zeroable};
use restir_bvh::BuildQuality;
use restir_scene::{lights::LightTable, Scene};

use crate::{
    constants::{BvhLayout, Specialization},
    context::{GpuContext, GpuError},
    kernel::KernelHost,
    layout::FrameUniforms,
    pipeline::Pipeline,
    scene_buffers::SceneBuffers,
    schedule::dynamic_uniform,
};

const SOURCE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shaders/tools/trace_rays.wgsl"
));

/// The kernel's source for a workgroup shape.
fn source(workgroup: [u32; 2]) -> String {
    format!(
        "const TRACE_WORKGROUP_X: u32 = {}u;\nconst TRACE_WORKGROUP_Y: u32 = {}u;\n{SOURCE}",
        workgroup[0], workgroup[1]
    )
}

/// One ray of a list: `origin.w` = tmin, `direction.w` = tmax; a negative tmax marks a pixel
/// without a ray.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TraceRay {
    pub origin: [f32; 4],
    pub direction: [f32; 4],
}

impl TraceRay {
    /// A pixel without a ray.
    pub const NONE: TraceRay = TraceRay {
        origin: [0.0; 4],
        direction: [0.0, 0.0, 1.0, -1.0],
    };

    pub fn is_some(&self) -> bool {
        self.direction[3] >= 0.0
    }
}

/// The query each ray asks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Query {
    /// The nearest triangle (GPU triangle index, or `NO_HIT`).
    Closest,
    /// Whether anything blocks the ray (1) or not (0).
    Occluded,
}

impl Query {
    fn entry(self) -> &'static str {
        match self {
            Query::Closest => "closest",
            Query::Occluded => "occluded",
        }
    }
}

/// A ray list on the GPU, laid out `width` rays to a row.
pub struct RayList {
    buffer: wgpu::Buffer,
    output: wgpu::Buffer,
    pub width: u32,
    pub height: u32,
    /// Rays that are not [`TraceRay::NONE`].
    pub active: usize,
}

/// The scene on the GPU with the kernels that trace ray lists through it.
pub struct RayTracer {
    host: KernelHost,
    pipelines: BTreeMap<(Query, [u32; 2]), Pipeline>,
}

impl RayTracer {
    pub fn new(
        ctx: Arc<GpuContext>,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
    ) -> Result<Self, GpuError> {
        Self::with_quality(ctx, scene, lights, layout, BuildQuality::default())
    }

    /// A tracer whose BVH is built with obvhs' preset `quality`.
    pub fn with_quality(
        ctx: Arc<GpuContext>,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
        quality: BuildQuality,
    ) -> Result<Self, GpuError> {
        Ok(Self {
            host: KernelHost::new(ctx, scene, lights, layout, quality)?,
            pipelines: BTreeMap::new(),
        })
    }

    /// The scene's buffers (and its BVH, for CPU reference traversal).
    pub fn scene(&self) -> &SceneBuffers {
        &self.host.scene
    }

    /// Uploads `rays`, `width` to a row.
    pub fn upload(&self, rays: &[TraceRay], width: u32) -> Result<RayList, GpuError> {
        self.host
            .ctx
            .check_storage_size("trace rays", std::mem::size_of_val(rays) as u64)?;
        Ok(RayList {
            buffer: self.host.storage("trace_input", rays),
            output: self.host.output("trace_output", rays.len() as u64 * 4),
            width,
            height: (rays.len() as u32).div_ceil(width.max(1)),
            active: rays.iter().filter(|r| r.is_some()).count(),
        })
    }

    /// Compiles the kernel of `query` for `workgroup` unless it already is.
    fn prepare(&mut self, query: Query, workgroup: [u32; 2]) -> Result<(), GpuError> {
        if !self.pipelines.contains_key(&(query, workgroup)) {
            let pipeline = Pipeline::new(
                &self.host.ctx,
                "trace_rays",
                &source(workgroup),
                query.entry(),
                &Specialization {
                    bvh: self.host.scene.bvh.layout,
                    scene: self.host.scene.features,
                    ..Default::default()
                },
                &dynamic_uniform,
            )?;
            self.host.ctx.save_pipeline_cache();
            self.pipelines.insert((query, workgroup), pipeline);
        }
        Ok(())
    }

    /// Answers every ray of `list` `repeats` times in one submission, after one untimed run
    /// (shader compilation, caches): the answers and the wall seconds of one run.
    pub fn trace(
        &mut self,
        list: &RayList,
        query: Query,
        workgroup: [u32; 2],
        repeats: u32,
    ) -> Result<(Vec<u32>, f64), GpuError> {
        let h = &self.host;
        h.write_uniforms(&FrameUniforms {
            width: list.width,
            height: list.height,
            scene_scale: h.scene.scene_scale,
            ..Default::default()
        });
        self.prepare(query, workgroup)?;
        let (h, pipeline) = (&self.host, &self.pipelines[&(query, workgroup)]);
        let groups = h.bind(
            pipeline,
            &[
                ("trace_input", &list.buffer, size_of::<TraceRay>() as u32),
                ("trace_output", &list.output, 4),
            ],
        )?;
        let workgroups = [
            list.width.div_ceil(workgroup[0]),
            list.height.div_ceil(workgroup[1]),
        ];
        let run = |times: u32| -> Result<f64, GpuError> {
            let start = Instant::now();
            h.dispatch(pipeline, &groups, workgroups, times);
            h.ctx.wait()?;
            Ok(start.elapsed().as_secs_f64())
        };
        run(1)?;
        h.reset_status();
        let seconds = run(repeats.max(1))? / repeats.max(1) as f64;
        h.check_status()?;
        Ok((h.ctx.read_buffer(&list.output)?, seconds))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders;

    #[test]
    fn the_kernel_validates_for_every_layout_and_shape() {
        for bvh in BvhLayout::ALL {
            for shape in [[8, 8], [64, 1], [32, 1]] {
                let spec = Specialization {
                    bvh,
                    ..Default::default()
                };
                let wgsl =
                    shaders::compose_specialized("trace_rays", &source(shape), &spec).unwrap();
                let (module, _) = shaders::validate("trace_rays", &wgsl).unwrap();
                let entry = module
                    .entry_points
                    .iter()
                    .find(|e| e.name == "closest")
                    .unwrap();
                assert_eq!(entry.workgroup_size, [shape[0], shape[1], 1]);
            }
        }
    }
}
