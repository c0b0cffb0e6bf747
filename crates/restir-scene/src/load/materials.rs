//! Materials and the textures they use.

use std::borrow::Cow;

use glam::{Vec2, Vec3, Vec4};
use gltf::json;

use super::container::read_uri;
use super::labels::display_uri;
use super::{sanitize, Loader};
use crate::error::SceneError;
use crate::scene::{AlphaMode, Material, Texture, TextureRef, TextureTransform};

/// The KHR_texture_transform JSON object.
type TransformJson = json::extensions::texture::TextureTransform;

impl Loader<'_> {
    /// Decodes glTF image `index` (once) and returns its index in `Scene::textures`. `srgb`:
    /// the slot takes sRGB-encoded texels (base colour, emissive); a KTX2 image in the other
    /// transfer function is converted (PNG and JPEG are taken as they are, as glTF says).
    fn texture_for_image(&mut self, index: usize, srgb: bool) -> Result<u32, SceneError> {
        let key = (index, srgb && self.ktx2_images.contains(&index));
        if let Some(&texture) = self.image_textures.get(&key) {
            return Ok(texture);
        }
        let image = self.doc.as_json().images.get(index);
        let name = image
            .and_then(|i| i.name.as_deref())
            .map(|n| format!(" \"{n}\""))
            .unwrap_or_default();
        let fail = |reason: String| SceneError::Image {
            index,
            name: name.clone(),
            reason,
        };
        let image = image.ok_or_else(|| fail("no such image".into()))?;
        let bytes: Cow<[u8]> = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => {
                let view = self
                    .doc
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| fail("its bufferView does not exist".into()))?;
                Cow::Borrowed(self.view_bytes(&view).map_err(fail)?)
            }
            (None, Some(uri)) => Cow::Owned(
                read_uri(uri, self.base)
                    .map_err(|reason| fail(format!("uri \"{}\": {reason}", display_uri(uri))))?,
            ),
            (None, None) => return Err(fail("it has neither a uri nor a bufferView".into())),
        };
        if super::basisu::is_ktx2(&bytes) {
            let (width, height, texels) =
                super::basisu::decode(&bytes, srgb).map_err(|e| fail(e.to_string()))?;
            let texture = self.textures.len() as u32;
            self.textures.push(Texture {
                width,
                height,
                texels,
            });
            self.ktx2_images.insert(index);
            self.image_textures.insert((index, srgb), texture);
            return Ok(texture);
        }
        let mime = image.mime_type.as_ref().map(|m| m.0.as_str()).or_else(|| {
            image
                .uri
                .as_deref()
                .and_then(|u| u.strip_prefix("data:"))
                .and_then(|u| u.split([';', ',']).next())
        });
        let format = match mime {
            Some("image/png") => image::ImageFormat::Png,
            Some("image/jpeg") => image::ImageFormat::Jpeg,
            _ => image::guess_format(&bytes).map_err(|e| fail(e.to_string()))?,
        };
        let decoded = image::load_from_memory_with_format(&bytes, format)
            .map_err(|e| fail(e.to_string()))?
            .to_rgba8();
        let (width, height) = decoded.dimensions();
        let texels = decoded.pixels().map(|p| p.0).collect();
        let texture = self.textures.len() as u32;
        self.textures.push(Texture {
            width,
            height,
            texels,
        });
        self.image_textures.insert((index, false), texture);
        Ok(texture)
    }

    /// A material's texture reference: decodes the image (texture `texture`'s source) and
    /// reads the UV set and KHR_texture_transform. A UV set above 1 (restir reads TEXCOORD_0
    /// and TEXCOORD_1) is a warning and falls back to TEXCOORD_0; so is a non-finite
    /// transform (identity instead).
    fn texture_ref(
        &mut self,
        texture: &gltf::Texture,
        tex_coord: u32,
        transform: Option<TransformJson>,
        material: &str,
        slot: &str,
    ) -> Result<TextureRef, SceneError> {
        let mut tex_coord = transform
            .as_ref()
            .and_then(|t| t.tex_coord)
            .unwrap_or(tex_coord);
        if tex_coord > 1 {
            self.warnings.push(format!(
                "{material}: {slot} uses TEXCOORD_{tex_coord}, but restir reads TEXCOORD_0 and \
                 TEXCOORD_1 only; it is looked up with TEXCOORD_0"
            ));
            tex_coord = 0;
        }
        let transform = match transform {
            None => TextureTransform::IDENTITY,
            Some(t) => {
                let transform = TextureTransform {
                    offset: Vec2::from(t.offset.0),
                    rotation: t.rotation.0,
                    scale: Vec2::from(t.scale.0),
                };
                if transform.offset.is_finite()
                    && transform.rotation.is_finite()
                    && transform.scale.is_finite()
                {
                    transform
                } else {
                    self.warnings.push(format!(
                        "{material}: {slot} has a non-finite KHR_texture_transform; the \
                         identity is used"
                    ));
                    TextureTransform::IDENTITY
                }
            }
        };
        let srgb = matches!(slot, "baseColorTexture" | "emissiveTexture");
        Ok(TextureRef {
            texture: self.texture_of(texture, srgb, material, slot)?,
            tex_coord,
            transform,
        })
    }

    /// The decoded image of `texture`: its KHR_texture_basisu (KTX2) source when it has one
    /// that restir decodes, else its `source` (a PNG/JPEG fallback, with a warning when a
    /// KTX2 source was passed over).
    fn texture_of(
        &mut self,
        texture: &gltf::Texture,
        srgb: bool,
        material: &str,
        slot: &str,
    ) -> Result<u32, SceneError> {
        let source = texture.source().index();
        let ktx2 = self
            .doc
            .as_json()
            .textures
            .get(texture.index())
            .and_then(super::basisu::basisu_source);
        match ktx2 {
            Some(k) if k != source => match self.texture_for_image(k, srgb) {
                Ok(t) => Ok(t),
                Err(e) => {
                    self.warnings.push(format!(
                        "{material}: {slot}'s KHR_texture_basisu image is not used ({e}); its \
                         fallback image {source} is"
                    ));
                    self.texture_for_image(source, srgb)
                }
            },
            _ => self.texture_for_image(source, srgb),
        }
    }

    /// [`Loader::texture_ref`] of a textureInfo (base colour, metallic-roughness, emissive).
    fn info_ref(
        &mut self,
        info: Option<gltf::texture::Info>,
        material: &str,
        slot: &str,
    ) -> Result<Option<TextureRef>, SceneError> {
        let Some(info) = info else { return Ok(None) };
        let transform = info.texture_transform().map(|t| TransformJson {
            offset: json::extensions::texture::TextureTransformOffset(t.offset()),
            rotation: json::extensions::texture::TextureTransformRotation(t.rotation()),
            scale: json::extensions::texture::TextureTransformScale(t.scale()),
            tex_coord: t.tex_coord(),
            extras: Default::default(),
        });
        self.texture_ref(&info.texture(), info.tex_coord(), transform, material, slot)
            .map(Some)
    }

    /// [`Loader::texture_ref`] of a normalTexture, and its scale. The gltf crate does not
    /// parse KHR_texture_transform on normal textures, so it is read from the raw extension
    /// object (a malformed one is a warning and the identity).
    fn normal_ref(
        &mut self,
        normal: Option<gltf::material::NormalTexture>,
        material: &str,
    ) -> Result<(Option<TextureRef>, f32), SceneError> {
        let Some(normal) = normal else {
            return Ok((None, 1.0));
        };
        let raw = normal
            .extensions()
            .and_then(|e| e.get("KHR_texture_transform"));
        let transform = match raw {
            None => None,
            Some(value) => match serde_json::from_value::<TransformJson>(value.clone()) {
                Ok(t) => Some(t),
                Err(e) => {
                    self.warnings.push(format!(
                        "{material}: normalTexture's KHR_texture_transform is malformed \
                         ({e}); the identity is used"
                    ));
                    None
                }
            },
        };
        let mut scale = normal.scale();
        if !scale.is_finite() {
            self.warnings.push(format!(
                "{material}: normalTexture scale {scale} is not finite; 1 is used"
            ));
            scale = 1.0;
        }
        let texture = normal.texture();
        let r = self.texture_ref(
            &texture,
            normal.tex_coord(),
            transform,
            material,
            "normalTexture",
        )?;
        Ok((Some(r), scale))
    }

    /// Every material of the file, in file order (primitives refer to them by index). The
    /// images of used materials are decoded; an unused material keeps its factors but no
    /// textures, and an invalid unused one (already warned about) is the default material.
    pub(super) fn load_materials(&mut self) -> Result<(), SceneError> {
        let (mut occlusion, mut blend) = (0usize, 0usize);
        for m in self.doc.materials() {
            let index = m.index().unwrap_or(self.materials.len());
            if !self.usage.material_is_valid(index) {
                self.materials.push(Material {
                    name: m.name().map(str::to_owned),
                    ..Material::default()
                });
                continue;
            }
            let used = self.usage.material(index);
            let label = match m.name() {
                Some(name) => format!("material {index} \"{name}\""),
                None => format!("material {index}"),
            };
            let pbr = m.pbr_metallic_roughness();
            let mut base = pbr.base_color_factor();
            let mut emission = m.emissive_factor();
            let mut scalars = [
                pbr.metallic_factor(),
                pbr.roughness_factor(),
                m.emissive_strength().unwrap_or(1.0),
                m.specular().map_or(1.0, |s| s.specular_factor()),
            ];
            if sanitize(&mut base) | sanitize(&mut emission) | sanitize(&mut scalars) {
                self.warnings.push(format!(
                    "{label}: negative or non-finite factors were replaced by 0"
                ));
            }
            let [metallic, roughness, strength, specular] = scalars;
            let mut textures = [None; 3];
            let (mut normal_texture, mut normal_scale) = (None, 1.0);
            if used {
                textures = [
                    self.info_ref(pbr.base_color_texture(), &label, "baseColorTexture")?,
                    self.info_ref(
                        pbr.metallic_roughness_texture(),
                        &label,
                        "metallicRoughnessTexture",
                    )?,
                    self.info_ref(m.emissive_texture(), &label, "emissiveTexture")?,
                ];
                (normal_texture, normal_scale) = self.normal_ref(m.normal_texture(), &label)?;
            }
            let [base_color_texture, metallic_roughness_texture, emissive_texture] = textures;
            if m.occlusion_texture().is_some() {
                occlusion += 1;
            }
            let (alpha_mode, alpha_cutoff) = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => (AlphaMode::Opaque, 0.5),
                gltf::material::AlphaMode::Blend => {
                    blend += 1;
                    (AlphaMode::Blend, 0.5)
                }
                gltf::material::AlphaMode::Mask => {
                    let cutoff = m.alpha_cutoff().unwrap_or(0.5);
                    let cutoff = if cutoff.is_finite() && cutoff >= 0.0 {
                        cutoff
                    } else {
                        self.warnings.push(format!(
                            "{label}: alphaCutoff {cutoff} is negative or non-finite; 0.5 is \
                             used"
                        ));
                        0.5
                    };
                    (AlphaMode::Mask, cutoff)
                }
            };
            self.materials.push(Material {
                name: m.name().map(str::to_owned),
                base_color: Vec4::from(base),
                base_color_texture,
                metallic: metallic.min(1.0),
                roughness: roughness.min(1.0),
                metallic_roughness_texture,
                normal_texture,
                normal_scale,
                emission: Vec3::from(emission) * strength,
                emissive_texture,
                specular_factor: specular,
                double_sided: m.double_sided(),
                alpha_mode,
                alpha_cutoff,
            });
        }
        if occlusion > 0 {
            self.warnings.push(format!(
                "{occlusion} materials use occlusion textures, which restir ignores"
            ));
        }
        if blend > 0 {
            self.warnings.push(format!(
                "{blend} materials use alpha mode BLEND, rendered as MASK at 0.5"
            ));
        }
        Ok(())
    }

    pub(super) fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            self.materials.push(Material::default());
            self.materials.len() as u32 - 1
        })
    }
}
