//! The scene on the GPU, uploaded once; passes find its buffers by binding name.
//!
//! Triangles go up in BVH order (leaves index them directly); light records refer to the GPU
//! triangle index. Only the nodes of the scene's BVH layout go up: the pipelines of that
//! layout bind only those (hw: no nodes, the device's BLAS and TLAS, [`crate::accel`]).
//! Empty lists get one zeroed element, since a storage binding cannot be empty; the counts in
//! [`FrameUniforms`](crate::layout::FrameUniforms) keep them unread.

use glam::Vec3;
use restir_bvh::{BuildQuality, BvhLayout, GpuBvh};
use restir_scene::{
    lights::LightSource, lights::LightTable, AlphaMode, PunctualKind, Scene, TextureRef,
};
use wgpu::util::DeviceExt;

use crate::{
    constants,
    context::{GpuContext, GpuError},
    layout,
    pipeline::{Resource, ResourceKind},
    schedule::Res,
};

struct Upload {
    label: &'static str,
    buffer: wgpu::Buffer,
    element_size: u32,
}

/// The scene's buffers.
pub struct SceneBuffers {
    buffers: Vec<(Res, Upload)>,
    pub triangle_count: u32,
    pub light_count: u32,
    /// Largest absolute coordinate of the geometry.
    pub scene_scale: f32,
    pub bvh: GpuBvh,
    /// Triangles in GPU (BVH) order, positions only: for CPU reference traversal.
    pub gpu_triangles: Vec<[Vec3; 3]>,
    /// The scene's feature bits (SCENE_*): what its pipelines are compiled with.
    pub features: u32,
    /// The light-table index of the environment light, `NO_LIGHT` for none.
    pub environment_light: u32,
    /// The light records, kept for building the light BVH when a render first needs it.
    lights: Vec<layout::Light>,
    /// Whether the light BVH's buffers hold the tree (else one zero entry each).
    has_light_bvh: bool,
    /// The hardware ray queries' BLAS and TLAS (BvhLayout::Hw only).
    pub accel: Option<crate::accel::SceneAccel>,
}

/// Host-side arrays, ready to upload. Separate from the upload so it can be tested on the CPU.
pub struct SceneArrays {
    pub triangles: Vec<layout::Triangle>,
    pub attributes: Vec<layout::TriangleAttributes>,
    pub materials: Vec<layout::Material>,
    pub lights: Vec<layout::Light>,
    pub alias: Vec<layout::AliasEntry>,
    /// The environment map: per texel RGB radiance and its probability; the marginal CDF
    /// then the rows' conditional CDFs.
    pub environment_texels: Vec<[f32; 4]>,
    pub environment_cdf: Vec<f32>,
    /// The environment's index in the light table, `NO_LIGHT` for none.
    pub environment_light: u32,
    pub texels: Vec<u32>,
    pub texture_infos: Vec<layout::TextureInfo>,
    /// Three per triangle when some material has a normal texture, else empty.
    pub tangents: Vec<[f32; 4]>,
    /// Two per triangle when some texture reads TEXCOORD_1, else empty.
    pub uv1: Vec<[f32; 4]>,
    pub scene_scale: f32,
    pub bvh: GpuBvh,
    pub features: u32,
}

/// The GPU slot of a material's texture reference.
fn texture_slot(t: Option<&TextureRef>) -> layout::TextureSlot {
    match t {
        None => layout::TextureSlot {
            row0: [1.0, 0.0, 0.0, f32::from_bits(constants::NO_TEXTURE)],
            row1: [0.0, 1.0, 0.0, f32::from_bits(0)],
        },
        Some(t) => {
            let [r0, r1] = t.transform.matrix();
            layout::TextureSlot {
                row0: v4(r0, f32::from_bits(t.texture)),
                row1: v4(r1, f32::from_bits(t.tex_coord.min(1))),
            }
        }
    }
}

fn texture_refs(m: &restir_scene::Material) -> [Option<TextureRef>; 4] {
    [
        m.base_color_texture,
        m.emissive_texture,
        m.metallic_roughness_texture,
        m.normal_texture,
    ]
}

fn is_masked(m: &restir_scene::Material) -> bool {
    m.alpha_mode != AlphaMode::Opaque
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

impl SceneArrays {
    pub fn build(
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
        quality: BuildQuality,
    ) -> Self {
        let positions: Vec<[Vec3; 3]> = scene.triangles.iter().map(|t| t.positions).collect();
        let bvh = GpuBvh::build(&positions, layout, quality);

        // original triangle index -> GPU index
        let mut gpu_index = vec![0u32; scene.triangles.len()];
        for (g, &o) in bvh.order.iter().enumerate() {
            gpu_index[o as usize] = g as u32;
        }
        // GPU triangle index -> its light's index (the BSDF-sampled rays that hit an emitter
        // need its pmf), NO_LIGHT for a triangle that is no sampled light.
        let mut light_of_triangle = vec![constants::NO_LIGHT; scene.triangles.len()];
        if lights.alias.is_some() {
            for (i, source) in lights.sources.iter().enumerate() {
                if let LightSource::Triangle { triangle } = *source {
                    light_of_triangle[gpu_index[triangle as usize] as usize] = i as u32;
                }
            }
        }
        let needs_tangents = scene.materials.iter().any(|m| m.normal_texture.is_some());
        let needs_uv1 = scene
            .materials
            .iter()
            .any(|m| texture_refs(m).iter().flatten().any(|t| t.tex_coord == 1));
        let mut tangents = Vec::new();
        let mut uv1 = Vec::new();
        let mut triangles = Vec::with_capacity(bvh.order.len());
        let mut attributes = Vec::with_capacity(bvh.order.len());
        let mut scene_scale = 0.0f32;
        for (g, &o) in bvh.order.iter().enumerate() {
            let t = &scene.triangles[o as usize];
            for p in t.positions {
                scene_scale = scene_scale.max(p.abs().max_element());
            }
            let masked = scene
                .materials
                .get(t.material as usize)
                .is_some_and(is_masked);
            triangles.push(layout::Triangle {
                p0: t.positions[0].to_array(),
                material: t.material,
                p1: v4(t.positions[1], if masked { 1.0 } else { 0.0 }),
                p2: v4(t.positions[2], 0.0),
            });
            if needs_tangents {
                tangents.extend(t.tangents.map(|v| v.to_array()));
            }
            if needs_uv1 {
                let u = t.uvs1;
                uv1.push([u[0].x, u[0].y, u[1].x, u[1].y]);
                uv1.push([u[2].x, u[2].y, 0.0, 0.0]);
            }
            attributes.push(layout::TriangleAttributes {
                n0: v4(t.normals[0], 0.0),
                n1: v4(t.normals[1], 0.0),
                n2: v4(t.normals[2], 0.0),
                uv01: [t.uvs[0].x, t.uvs[0].y, t.uvs[1].x, t.uvs[1].y],
                uv2: [
                    t.uvs[2].x,
                    t.uvs[2].y,
                    f32::from_bits(light_of_triangle[g]),
                    0.0,
                ],
            });
        }

        let materials = scene
            .materials
            .iter()
            .map(|m| layout::Material {
                base_color: m.base_color.to_array(),
                emission: v4(m.emission, m.normal_scale),
                pbr: [
                    m.metallic.clamp(0.0, 1.0),
                    m.roughness.clamp(0.0, 1.0),
                    m.specular_factor.clamp(0.0, 1.0),
                    // BLEND renders as MASK at 0.5 (the loader warns).
                    if m.alpha_mode == AlphaMode::Mask {
                        m.alpha_cutoff
                    } else {
                        0.5
                    },
                ],
                base_color_texture: texture_slot(m.base_color_texture.as_ref()),
                emissive_texture: texture_slot(m.emissive_texture.as_ref()),
                metallic_roughness_texture: texture_slot(m.metallic_roughness_texture.as_ref()),
                normal_texture: texture_slot(m.normal_texture.as_ref()),
                flags: if m.double_sided {
                    constants::MATERIAL_DOUBLE_SIDED
                } else {
                    0
                } | if is_masked(m) {
                    constants::MATERIAL_ALPHA_MASK
                } else {
                    0
                },
                ..Default::default()
            })
            .collect();

        let pmf = |i: usize| lights.alias.as_ref().map_or(0.0, |a| a.pmf[i]);
        let gpu_lights: Vec<layout::Light> = lights
            .sources
            .iter()
            .enumerate()
            .map(|(i, source)| match *source {
                LightSource::Triangle { triangle } => {
                    let t = &scene.triangles[triangle as usize];
                    let m = &scene.materials[t.material as usize];
                    let e = m.emission;
                    layout::Light {
                        kind: constants::LIGHT_TRIANGLE,
                        triangle: gpu_index[triangle as usize],
                        pmf: pmf(i),
                        emissive_texture: m
                            .emissive_texture
                            .map(|t| t.texture)
                            .unwrap_or(constants::NO_TEXTURE),
                        position: v4(t.positions[0], e.x),
                        direction: v4(t.positions[1], e.y),
                        intensity: v4(t.positions[2], e.z),
                    }
                }
                LightSource::Punctual { index } => {
                    let l = &scene.punctual_lights[index as usize];
                    let (kind, cos_inner, cos_outer) = match l.kind {
                        PunctualKind::Point => (constants::LIGHT_POINT, 1.0, -1.0),
                        PunctualKind::Spot {
                            cos_inner,
                            cos_outer,
                        } => (constants::LIGHT_SPOT, cos_inner, cos_outer),
                        PunctualKind::Directional => (constants::LIGHT_DIRECTIONAL, 1.0, -1.0),
                    };
                    layout::Light {
                        kind,
                        triangle: 0,
                        pmf: pmf(i),
                        emissive_texture: constants::NO_TEXTURE,
                        position: v4(l.position, cos_inner),
                        direction: v4(l.direction.normalize_or_zero(), cos_outer),
                        intensity: v4(l.intensity, 0.0),
                    }
                }
                LightSource::Environment => {
                    let env = scene.environment.as_ref().expect("the scene's environment");
                    let (s, c) = env.rotation.sin_cos();
                    layout::Light {
                        kind: constants::LIGHT_ENVIRONMENT,
                        triangle: 0,
                        pmf: pmf(i),
                        emissive_texture: constants::NO_TEXTURE,
                        position: [env.width as f32, env.height as f32, c, s],
                        direction: v4(Vec3::ZERO, 0.0),
                        intensity: v4(env.mean_radiance(), 0.0),
                    }
                }
            })
            .collect();
        // The environment's texels (RGB radiance, w its probability) and CDFs; one zero
        // entry each without one.
        let (environment_texels, environment_cdf) = match &scene.environment {
            Some(env) => (
                env.texels
                    .iter()
                    .zip(&env.texel_probability)
                    .map(|(t, &p)| [t.x, t.y, t.z, p])
                    .collect(),
                env.marginal_cdf
                    .iter()
                    .chain(&env.conditional_cdf)
                    .copied()
                    .collect(),
            ),
            None => (vec![[0.0f32; 4]], vec![0.0f32]),
        };
        let environment_light = lights
            .sources
            .iter()
            .position(|s| *s == LightSource::Environment)
            .filter(|_| lights.alias.is_some())
            .map_or(constants::NO_LIGHT, |i| i as u32);
        let alias = lights
            .alias
            .as_ref()
            .map(|a| {
                a.prob
                    .iter()
                    .zip(&a.alias)
                    .map(|(&prob, &alias)| layout::AliasEntry {
                        prob,
                        alias_index: alias,
                    })
                    .collect()
            })
            .unwrap_or_default();

        // Mip chains filtered in linear light for the textures that hold colour (base colour,
        // emission), in the stored values for data (metallic-roughness, normals).
        let mut srgb = vec![false; scene.textures.len()];
        for m in &scene.materials {
            for t in [m.base_color_texture, m.emissive_texture].iter().flatten() {
                if let Some(s) = srgb.get_mut(t.texture as usize) {
                    *s = true;
                }
            }
        }
        let mut texels = Vec::new();
        let mut texture_infos = Vec::new();
        for (t, &srgb) in scene.textures.iter().zip(&srgb) {
            let chain = t.mip_chain(srgb);
            texture_infos.push(layout::TextureInfo {
                offset: texels.len() as u32,
                width: t.width,
                height: t.height,
                levels: chain.len() as u32,
            });
            for level in &chain {
                texels.extend(level.texels.iter().map(|&c| u32::from_le_bytes(c)));
            }
        }

        let features = scene_features(scene, &gpu_lights);
        Self {
            triangles,
            attributes,
            materials,
            lights: gpu_lights,
            alias,
            environment_texels,
            environment_cdf,
            environment_light,
            texels,
            texture_infos,
            tangents,
            uv1,
            scene_scale,
            bvh,
            features,
        }
    }
}

/// The SCENE_* bits of what the scene uses, for the pipelines' specialization.
fn scene_features(scene: &Scene, lights: &[layout::Light]) -> u32 {
    let mut bits = 0;
    let mut set = |bit: u32, on: bool| {
        if on {
            bits |= bit;
        }
    };
    set(
        constants::SCENE_ALPHA_TEST,
        scene.materials.iter().any(is_masked),
    );
    set(
        constants::SCENE_TEXTURES,
        scene
            .materials
            .iter()
            .any(|m| texture_refs(m).iter().any(Option::is_some)),
    );
    set(
        constants::SCENE_GLOSSY,
        scene
            .materials
            .iter()
            .any(|m| m.metallic != 0.0 || m.specular_factor != 0.0),
    );
    let kind = |k: u32| lights.iter().any(|l| l.kind == k);
    set(
        constants::SCENE_PUNCTUAL,
        kind(constants::LIGHT_POINT) || kind(constants::LIGHT_SPOT),
    );
    set(
        constants::SCENE_DIRECTIONAL,
        kind(constants::LIGHT_DIRECTIONAL),
    );
    set(
        constants::SCENE_ENVIRONMENT,
        kind(constants::LIGHT_ENVIRONMENT),
    );
    bits
}

fn upload<T: bytemuck::Pod + Default>(
    ctx: &GpuContext,
    label: &'static str,
    data: &[T],
) -> Result<Upload, GpuError> {
    let fallback = [T::default()];
    let data = if data.is_empty() { &fallback[..] } else { data };
    let bytes: &[u8] = bytemuck::cast_slice(data);
    ctx.check_storage_size(label, bytes.len() as u64)?;
    let buffer = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
    Ok(Upload {
        label,
        buffer,
        element_size: std::mem::size_of::<T>() as u32,
    })
}

impl SceneBuffers {
    /// Uploads `scene` with a BVH of `layout`, built with the default preset.
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
    ) -> Result<Self, GpuError> {
        Self::with_quality(ctx, scene, lights, layout, BuildQuality::default())
    }

    /// Uploads `scene` with a BVH of `layout` built with obvhs' preset `quality`.
    pub fn with_quality(
        ctx: &GpuContext,
        scene: &Scene,
        lights: &LightTable,
        layout: BvhLayout,
        quality: BuildQuality,
    ) -> Result<Self, GpuError> {
        if scene.triangles.is_empty() {
            // A zeroed placeholder BVH node would read as an inner node: refuse instead.
            return Err(GpuError::EmptyScene);
        }
        if layout.is_hardware() && !ctx.ray_queries {
            // Before the BVH build: the error is the adapter's, whatever the scene.
            return Err(GpuError::NoRayQuery {
                adapter: ctx.adapter_info.name.clone(),
            });
        }
        let arrays = SceneArrays::build(scene, lights, layout, quality);
        if !arrays.bvh.fits_gpu_stack() {
            return Err(GpuError::BvhTooDeep {
                depth: arrays.bvh.max_depth,
                limit: arrays.bvh.stack_size(),
            });
        }
        let gpu_triangles: Vec<[Vec3; 3]> = arrays
            .bvh
            .order
            .iter()
            .map(|&o| scene.triangles[o as usize].positions)
            .collect();
        let (nodes, accel) = match layout {
            BvhLayout::Bvh2 => (
                Some((Res::BvhNodes, upload(ctx, "bvh_nodes", &arrays.bvh.nodes)?)),
                None,
            ),
            BvhLayout::Cwbvh => (
                Some((
                    Res::CwbvhNodes,
                    upload(ctx, "cwbvh_nodes", &arrays.bvh.cwbvh_nodes)?,
                )),
                None,
            ),
            BvhLayout::Hw => (
                None,
                Some(crate::accel::build(
                    ctx,
                    &gpu_triangles,
                    arrays.features & constants::SCENE_ALPHA_TEST != 0,
                )?),
            ),
        };
        let mut buffers = vec![
            (Res::Triangles, upload(ctx, "triangles", &arrays.triangles)?),
            (
                Res::TriangleAttributes,
                upload(ctx, "triangle_attributes", &arrays.attributes)?,
            ),
            (Res::Materials, upload(ctx, "materials", &arrays.materials)?),
            (Res::Lights, upload(ctx, "lights", &arrays.lights)?),
            (Res::AliasTable, upload(ctx, "alias_table", &arrays.alias)?),
            (Res::Texels, upload(ctx, "texels", &arrays.texels)?),
            (
                Res::TextureInfos,
                upload(ctx, "texture_infos", &arrays.texture_infos)?,
            ),
            (
                Res::TriangleTangents,
                upload(ctx, "triangle_tangents", &arrays.tangents)?,
            ),
            (Res::TriangleUv1, upload(ctx, "triangle_uv1", &arrays.uv1)?),
            (
                Res::EnvironmentTexels,
                upload(ctx, "environment_texels", &arrays.environment_texels)?,
            ),
            (
                Res::EnvironmentCdf,
                upload(ctx, "environment_cdf", &arrays.environment_cdf)?,
            ),
            (
                Res::LightBvhNodes,
                upload::<layout::LightBvhNode>(ctx, "light_bvh_nodes", &[])?,
            ),
            (
                Res::LightBvhLights,
                upload::<[u32; 2]>(ctx, "light_bvh_lights", &[])?,
            ),
        ];
        buffers.extend(nodes);
        Ok(Self {
            buffers,
            triangle_count: arrays.triangles.len() as u32,
            // Nothing can be sampled without an alias table (no light has positive power).
            light_count: if lights.alias.is_some() {
                arrays.lights.len() as u32
            } else {
                0
            },
            scene_scale: arrays.scene_scale,
            bvh: arrays.bvh,
            gpu_triangles,
            features: arrays.features,
            environment_light: arrays.environment_light,
            lights: arrays.lights,
            has_light_bvh: false,
            accel,
        })
    }

    /// The light records, as the GPU holds them (the light BVH is built over these).
    pub fn light_records(&self) -> &[layout::Light] {
        &self.lights
    }

    /// Builds and uploads the light BVH unless it is there (`--light-sampler bvh`); returns
    /// the seconds it took (0 when it was there).
    pub fn ensure_light_bvh(&mut self, ctx: &GpuContext) -> Result<f64, GpuError> {
        if self.has_light_bvh {
            return Ok(0.0);
        }
        let start = std::time::Instant::now();
        let gpu = crate::light_bvh::pack(&crate::light_bvh::build(&self.lights)?);
        let mut nodes = Some(upload(ctx, "light_bvh_nodes", &gpu.nodes)?);
        let mut lights = Some(upload(ctx, "light_bvh_lights", &gpu.lights)?);
        for (res, u) in self.buffers.iter_mut() {
            let new = match res {
                Res::LightBvhNodes => nodes.take(),
                Res::LightBvhLights => lights.take(),
                _ => None,
            };
            if let Some(new) = new {
                *u = new;
            }
        }
        self.has_light_bvh = true;
        Ok(start.elapsed().as_secs_f64())
    }
}

impl SceneBuffers {
    /// The scene's buffer for `res` (None for the frame's).
    pub fn resource(&self, res: Res) -> Option<Resource<'_>> {
        if res == Res::SceneTlas {
            return self.accel.as_ref().map(|a| Resource {
                label: "scene_tlas",
                buffer: &a.vertices,
                tlas: Some(&a.tlas),
                kind: ResourceKind::AccelerationStructure,
                element_size: 0,
            });
        }
        self.buffers
            .iter()
            .find(|(r, _)| *r == res)
            .map(|(_, u)| Resource {
                label: u.label,
                buffer: &u.buffer,
                tlas: None,
                kind: ResourceKind::Storage,
                element_size: u.element_size,
            })
    }
}
