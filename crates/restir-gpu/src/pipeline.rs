//! Compute pipelines whose bind-group layouts are built from naga's reflection of their WGSL
//! (only the bindings the entry point uses, group by group), and bind groups whose buffers are
//! found by binding *name*, checked against the reflected type: a buffer of the wrong kind or
//! element size is an error naming the pass and the binding, never a silent misbinding.

use crate::{
    constants::Specialization,
    context::{GpuContext, GpuError},
    reflect::{self, Binding, BindingKind, EntryPoint},
    shaders,
};

/// A buffer offered for a binding, with what it holds.
#[derive(Clone, Copy, Debug)]
pub struct Resource<'a> {
    /// The buffer's name, for errors.
    pub label: &'a str,
    pub buffer: &'a wgpu::Buffer,
    /// For [`ResourceKind::AccelerationStructure`]: the TLAS, bound instead of `buffer` (which
    /// is then the BLAS's vertex buffer, never bound).
    pub tlas: Option<&'a wgpu::Tlas>,
    pub kind: ResourceKind,
    /// Bytes per element (storage arrays) or of the whole binding (uniforms, single structs).
    pub element_size: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResourceKind {
    /// A uniform bound `element_size` bytes at a time; `dynamic`: at a per-dispatch offset.
    Uniform {
        dynamic: bool,
    },
    Storage,
    /// The scene's TLAS (hardware ray queries).
    AccelerationStructure,
}

impl<'a> Resource<'a> {
    fn binding_size(&self) -> Option<wgpu::BufferSize> {
        match self.kind {
            ResourceKind::Uniform { .. } => wgpu::BufferSize::new(self.element_size as u64),
            ResourceKind::Storage | ResourceKind::AccelerationStructure => None,
        }
    }

    fn binding_resource(&self) -> wgpu::BindingResource<'a> {
        match self.tlas {
            Some(tlas) => tlas.as_binding(),
            None => wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: self.buffer,
                offset: 0,
                size: self.binding_size(),
            }),
        }
    }
}

/// Whether a buffer `label` of `kind` with `element_size`-byte elements can serve `binding`;
/// the error says why not.
pub fn check_binding(
    binding: &Binding,
    label: &str,
    kind: ResourceKind,
    element_size: u32,
) -> Result<(), String> {
    let kinds_match = matches!(
        (binding.kind, kind),
        (BindingKind::Uniform, ResourceKind::Uniform { .. })
            | (BindingKind::Storage { .. }, ResourceKind::Storage)
            | (
                BindingKind::AccelerationStructure,
                ResourceKind::AccelerationStructure
            )
    );
    if !kinds_match {
        return Err(format!(
            "the WGSL declares a {:?} binding, the buffer `{label}` is a {kind:?} resource",
            binding.kind,
        ));
    }
    if binding.element_size != element_size {
        return Err(format!(
            "the WGSL's {} is {} bytes per element, the buffer `{label}` holds \
             {element_size}-byte elements",
            binding.type_name.as_deref().unwrap_or("type"),
            binding.element_size,
        ));
    }
    Ok(())
}

/// A compiled entry point with its reflected interface and layouts.
pub struct Pipeline {
    pub label: String,
    pub entry: EntryPoint,
    pub pipeline: wgpu::ComputePipeline,
    /// Group g's layout; None where the entry point uses nothing of group g.
    layouts: Vec<Option<wgpu::BindGroupLayout>>,
    /// Group g has a dynamic-offset binding (it then takes the dispatch's uniform offset).
    dynamic: Vec<bool>,
}

/// The bind groups of one dispatch of a [`Pipeline`].
pub struct BindGroups {
    groups: Vec<Option<(wgpu::BindGroup, bool)>>,
}

impl BindGroups {
    /// Sets every group on `pass`; dynamic ones at `uniform_offset`.
    pub fn set(&self, pass: &mut wgpu::ComputePass, uniform_offset: u32) {
        for (g, group) in self.groups.iter().enumerate() {
            if let Some((group, dynamic)) = group {
                let offsets: &[u32] = if *dynamic { &[uniform_offset] } else { &[] };
                pass.set_bind_group(g as u32, group, offsets);
            }
        }
    }
}

impl Pipeline {
    /// Composes `source` for `spec`, validates and reflects it, then builds its layouts and
    /// pipeline. `dynamic(name)` says which uniform bindings take a per-dispatch offset.
    /// Bounds checks stay on (a BVH bug must not become a lost device).
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        source: &str,
        entry: &str,
        spec: &Specialization,
        dynamic: &dyn Fn(&str) -> bool,
    ) -> Result<Self, GpuError> {
        let wgsl = shaders::compose_specialized(label, source, spec)?;
        Self::from_wgsl(ctx, label, wgsl, entry, dynamic)
    }

    /// A pipeline of already composed WGSL, created through the context's pipeline cache
    /// (which the caller saves, [`GpuContext::save_pipeline_cache`]).
    pub fn from_wgsl(
        ctx: &GpuContext,
        label: &str,
        wgsl: String,
        entry: &str,
        dynamic: &dyn Fn(&str) -> bool,
    ) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let (module, info) = shaders::validate(label, &wgsl)?;
        let reflected = reflect::reflect(label, &module, &info, entry)?;
        let groups = reflected.group_count();
        let mut layouts = Vec::new();
        let mut dynamic_groups = Vec::new();
        for g in 0..groups {
            let entries: Vec<wgpu::BindGroupLayoutEntry> = reflected
                .bindings
                .iter()
                .filter(|b| b.group == g)
                .map(|b| layout_entry(b, dynamic(&b.name)))
                .collect();
            dynamic_groups.push(
                reflected
                    .bindings
                    .iter()
                    .any(|b| b.group == g && b.kind == BindingKind::Uniform && dynamic(&b.name)),
            );
            layouts.push((!entries.is_empty()).then(|| {
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(&format!("{label}: group {g}")),
                    entries: &entries,
                })
            }));
        }
        let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> =
            layouts.iter().map(|l| l.as_ref()).collect();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &layout_refs,
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: ctx.pipeline_cache(),
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation {
                context: format!("pipeline {label}"),
                message: e.to_string(),
            });
        }
        Ok(Self {
            label: label.to_string(),
            entry: reflected,
            pipeline,
            layouts,
            dynamic: dynamic_groups,
        })
    }

    /// Bind groups for one dispatch: each reflected binding gets `resource(name)`, checked
    /// against the binding's kind and element size.
    pub fn bind_groups<'a>(
        &self,
        device: &wgpu::Device,
        resource: &dyn Fn(&str) -> Option<Resource<'a>>,
    ) -> Result<BindGroups, GpuError> {
        let mut groups = Vec::new();
        for (g, layout) in self.layouts.iter().enumerate() {
            let Some(layout) = layout else {
                groups.push(None);
                continue;
            };
            let mut resources = Vec::new();
            for b in self.entry.bindings.iter().filter(|b| b.group == g as u32) {
                let r = resource(&b.name).ok_or_else(|| GpuError::Binding {
                    pipeline: self.label.clone(),
                    binding: b.name.clone(),
                    message: "no buffer is given for it".to_string(),
                })?;
                check_binding(b, r.label, r.kind, r.element_size).map_err(|message| {
                    GpuError::Binding {
                        pipeline: self.label.clone(),
                        binding: b.name.clone(),
                        message,
                    }
                })?;
                resources.push((b.binding, r));
            }
            let entries: Vec<wgpu::BindGroupEntry> = resources
                .iter()
                .map(|(binding, r)| wgpu::BindGroupEntry {
                    binding: *binding,
                    resource: r.binding_resource(),
                })
                .collect();
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&format!("{}: group {g}", self.label)),
                layout,
                entries: &entries,
            });
            groups.push(Some((group, self.dynamic[g])));
        }
        Ok(BindGroups { groups })
    }
}

fn layout_entry(b: &Binding, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    let ty = match b.kind {
        BindingKind::Uniform => wgpu::BufferBindingType::Uniform,
        BindingKind::Storage { read_only } => wgpu::BufferBindingType::Storage { read_only },
        BindingKind::AccelerationStructure => {
            return wgpu::BindGroupLayoutEntry {
                binding: b.binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::AccelerationStructure {
                    vertex_return: false,
                },
                count: None,
            }
        }
    };
    wgpu::BindGroupLayoutEntry {
        binding: b.binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic && b.kind == BindingKind::Uniform,
            min_binding_size: wgpu::BufferSize::new(b.element_size as u64),
        },
        count: None,
    }
}
