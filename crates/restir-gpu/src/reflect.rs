//! What a composed shader's entry point binds, reflected by naga: the single source of truth
//! for bind-group layouts (vello's build step does the same). Only the bindings the entry point
//! actually uses are listed, so each pass's layout holds only what it touches.

use naga::{AddressSpace, ArraySize, StorageAccess, TypeInner};

/// One resource binding of an entry point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binding {
    pub group: u32,
    pub binding: u32,
    /// The WGSL variable's name: the role the host binds a buffer to.
    pub name: String,
    pub kind: BindingKind,
    /// The WGSL type's name (`Surface`, `FrameUniforms`; `vec4<f32>` and the like unnamed).
    pub type_name: Option<String>,
    /// Bytes per element of a runtime-sized array, else of the whole binding.
    pub element_size: u32,
    /// A runtime-sized `array<T>`.
    pub runtime_array: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    Uniform,
    Storage {
        read_only: bool,
    },
    /// A ray-query `acceleration_structure` (a TLAS; element size 0).
    AccelerationStructure,
}

/// An entry point's interface.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EntryPoint {
    pub name: String,
    pub workgroup_size: [u32; 3],
    /// Sorted by (group, binding).
    pub bindings: Vec<Binding>,
}

impl EntryPoint {
    /// The largest group index used, plus one.
    pub fn group_count(&self) -> u32 {
        self.bindings.iter().map(|b| b.group + 1).max().unwrap_or(0)
    }

    pub fn binding(&self, name: &str) -> Option<&Binding> {
        self.bindings.iter().find(|b| b.name == name)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReflectError {
    #[error("shader `{shader}` has no entry point `{entry}`")]
    NoEntryPoint { shader: String, entry: String },
    #[error("shader `{shader}`: binding `{name}` is not a uniform or storage buffer or an acceleration structure")]
    Unsupported { shader: String, name: String },
}

/// The interface of entry point `entry` of a validated module.
pub fn reflect(
    shader: &str,
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    entry: &str,
) -> Result<EntryPoint, ReflectError> {
    let (index, ep) = module
        .entry_points
        .iter()
        .enumerate()
        .find(|(_, e)| e.name == entry)
        .ok_or_else(|| ReflectError::NoEntryPoint {
            shader: shader.to_string(),
            entry: entry.to_string(),
        })?;
    let usage = info.get_entry_point(index);
    let mut bindings = Vec::new();
    for (handle, var) in module.global_variables.iter() {
        let Some(rb) = &var.binding else { continue };
        if usage[handle].is_empty() {
            continue;
        }
        let name = var.name.clone().unwrap_or_default();
        let ty = &module.types[var.ty];
        if let TypeInner::AccelerationStructure { .. } = ty.inner {
            bindings.push(Binding {
                group: rb.group,
                binding: rb.binding,
                name,
                kind: BindingKind::AccelerationStructure,
                type_name: None,
                element_size: 0,
                runtime_array: false,
            });
            continue;
        }
        let kind = match var.space {
            AddressSpace::Uniform => BindingKind::Uniform,
            AddressSpace::Storage { access } => BindingKind::Storage {
                read_only: !access.contains(StorageAccess::STORE),
            },
            _ => {
                return Err(ReflectError::Unsupported {
                    shader: shader.to_string(),
                    name,
                })
            }
        };
        let (element, runtime_array) = match ty.inner {
            TypeInner::Array {
                base,
                size: ArraySize::Dynamic,
                stride,
            } => (Some((base, stride)), true),
            _ => (None, false),
        };
        let (type_name, element_size) = match element {
            Some((base, stride)) => (module.types[base].name.clone(), stride),
            None => (ty.name.clone(), ty.inner.size(module.to_ctx())),
        };
        bindings.push(Binding {
            group: rb.group,
            binding: rb.binding,
            name,
            kind,
            type_name,
            element_size,
            runtime_array,
        });
    }
    bindings.sort_by_key(|b| (b.group, b.binding));
    Ok(EntryPoint {
        name: entry.to_string(),
        workgroup_size: ep.workgroup_size,
        bindings,
    })
}
