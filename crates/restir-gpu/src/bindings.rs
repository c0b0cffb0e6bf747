//! The explicit bind-group layouts, grouped by role and built once (shared by every pipeline):
//! group 0 the scene, group 1 per-frame state, group 2 the reservoir I/O of the ReSTIR
//! passes, group 3 the I/O of test kernels.

pub fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

pub fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A bind group whose entry i binds `resources[i]` at binding i (the layouts number their
/// bindings 0, 1, 2, ... in the order the WGSL declares them).
pub fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .enumerate()
        .map(|(i, r)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: r.clone(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// Every layout of the renderer, and the one pipeline layout of the passes.
pub struct Layouts {
    pub scene: wgpu::BindGroupLayout,
    pub frame: wgpu::BindGroupLayout,
    pub reservoirs: wgpu::BindGroupLayout,
    pub test_io: wgpu::BindGroupLayout,
    /// Groups 0-2: every pass.
    pub passes: wgpu::PipelineLayout,
    /// Groups 0, 1 and 3: test kernels.
    pub tests: wgpu::PipelineLayout,
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let scene = crate::scene_buffers::bind_group_layout(device);
        // bindings_frame.wgsl: frame, surfaces, previous_surfaces, radiance, accumulators, status
        // The frame uniforms take a dynamic offset: one slot per iteration of a submission.
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<
                            crate::layout::FrameUniforms,
                        >() as u64),
                    },
                    count: None,
                },
                storage_entry(1, false),
                storage_entry(2, true),
                storage_entry(3, false),
                storage_entry(4, false),
                storage_entry(5, false),
            ],
        });
        // bindings_reservoirs.wgsl: out, canonical, neighbours, pass uniforms
        let reservoirs = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("reservoirs"),
            entries: &[
                storage_entry(0, false),
                storage_entry(1, true),
                storage_entry(2, true),
                uniform_entry(3),
            ],
        });
        let test_io = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("test_io"),
            entries: &[storage_entry(0, true), storage_entry(1, false)],
        });
        let passes = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("passes"),
            bind_group_layouts: &[Some(&scene), Some(&frame), Some(&reservoirs)],
            immediate_size: 0,
        });
        let tests = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("test_kernels"),
            bind_group_layouts: &[Some(&scene), Some(&frame), None, Some(&test_io)],
            immediate_size: 0,
        });
        Self {
            scene,
            frame,
            reservoirs,
            test_io,
            passes,
            tests,
        }
    }
}

/// Creates the compute pipeline of a composed shader, labelled `label`, with bounds checks on
/// (a BVH bug must not become a lost device). Validation errors come back as errors.
pub fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    shader: &str,
    entry_point: &str,
    label: &str,
) -> Result<wgpu::ComputePipeline, crate::GpuError> {
    let wgsl = crate::shaders::compose(shader)?;
    crate::shaders::validate(shader, &wgsl)?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(wgsl.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        module: &module,
        entry_point: Some(entry_point),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(crate::GpuError::Validation {
            context: format!("pipeline {label}"),
            message: e.to_string(),
        });
    }
    Ok(pipeline)
}
