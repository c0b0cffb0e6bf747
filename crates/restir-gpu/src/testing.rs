//! Test seams (feature `testing`): running the test kernels of `shaders/tests/` over a scene,
//! the GPU side of the GPU-vs-CPU tests (BVH traversal, rng, alias table, reservoirs, MIS
//! weights). A kernel binds `test_input` (read-only) and `test_output`, plus whatever of the
//! scene and the frame it uses, by name, as the passes do.

use std::sync::Arc;

use restir_scene::{lights::LightTable, Scene};

use crate::{
    constants::{BvhLayout, Specialization},
    context::{GpuContext, GpuError},
    kernel::KernelHost,
    pipeline::Pipeline,
    scene_buffers::SceneBuffers,
    schedule::dynamic_uniform,
    shaders,
};

pub struct KernelRunner {
    host: KernelHost,
    pub ctx: Arc<GpuContext>,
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
        Ok(Self {
            host: KernelHost::new(ctx.clone(), scene, lights, layout, Default::default())?,
            ctx,
        })
    }

    /// The scene's buffers (and its BVH, for CPU reference traversal).
    pub fn scene(&self) -> &SceneBuffers {
        &self.host.scene
    }

    /// Builds and uploads the light BVH (what a `--light-sampler bvh` render does first).
    pub fn ensure_light_bvh(&mut self) -> Result<f64, GpuError> {
        self.host.scene.ensure_light_bvh(&self.ctx)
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
        let source = shaders::TEST_KERNELS
            .iter()
            .find(|(n, _)| *n == shader)
            .map(|(_, s)| *s)
            .ok_or_else(|| shaders::ShaderError::Unknown(shader.to_string()))?;
        let spec = Specialization {
            bvh: self.host.scene.bvh.layout,
            scene: self.host.scene.features | crate::constants::SCENE_KERNEL_INPUTS,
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
        let pipeline = Pipeline::from_wgsl(&self.ctx, entry, wgsl, entry, &dynamic_uniform)?;
        self.ctx.save_pipeline_cache();
        let h = &self.host;
        let input_buffer = h.storage("test_input", input);
        let output = h.output("test_output", (output_len * size_of::<O>()) as u64);
        let groups = h.bind(
            &pipeline,
            &[
                ("test_input", &input_buffer, size_of::<I>() as u32),
                ("test_output", &output, size_of::<O>() as u32),
            ],
        )?;
        h.reset_status();
        h.dispatch(&pipeline, &groups, [workgroups, 1], 1);
        h.check_status()?;
        let mut out: Vec<O> = self.ctx.read_buffer(&output)?;
        out.truncate(output_len);
        Ok(out)
    }
}
