//! Materials and the textures they use.

use std::borrow::Cow;
use std::collections::BTreeMap;

use glam::{Vec3, Vec4};

use super::container::{display_uri, read_uri};
use super::{sanitize, Loader};
use crate::error::SceneError;
use crate::scene::{Material, Texture};

impl Loader<'_> {
    /// Decodes glTF image `index` (once) and returns its index in `Scene::textures`.
    fn texture_for_image(&mut self, index: usize) -> Result<u32, SceneError> {
        if let Some(&texture) = self.image_textures.get(&index) {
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
        self.image_textures.insert(index, texture);
        Ok(texture)
    }

    /// A material's texture reference: decodes the image and warns when it uses a texture
    /// coordinate set other than TEXCOORD_0, which is the only one restir reads.
    fn texture_ref(
        &mut self,
        info: Option<gltf::texture::Info>,
        material: &str,
        slot: &str,
    ) -> Result<Option<u32>, SceneError> {
        let Some(info) = info else { return Ok(None) };
        if info.tex_coord() != 0 {
            self.warnings.push(format!(
                "{material}: {slot} uses TEXCOORD_{}, but restir reads TEXCOORD_0 only",
                info.tex_coord()
            ));
        }
        self.texture_for_image(info.texture().source().index())
            .map(Some)
    }

    /// Every material of the file, in file order (primitives refer to them by index). The
    /// images of used materials are decoded; an unused material keeps its factors but no
    /// textures, and an invalid unused one (already warned about) is the default material.
    pub(super) fn load_materials(&mut self) -> Result<(), SceneError> {
        let mut ignored: BTreeMap<&str, usize> = BTreeMap::new();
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
            let (base_color_texture, emissive_texture) = if used {
                (
                    self.texture_ref(pbr.base_color_texture(), &label, "baseColorTexture")?,
                    self.texture_ref(m.emissive_texture(), &label, "emissiveTexture")?,
                )
            } else {
                (None, None)
            };
            for (present, what) in [
                (m.normal_texture().is_some(), "normal textures"),
                (m.occlusion_texture().is_some(), "occlusion textures"),
                (
                    pbr.metallic_roughness_texture().is_some(),
                    "metallic-roughness textures",
                ),
                (
                    m.alpha_mode() != gltf::material::AlphaMode::Opaque,
                    "alpha modes MASK/BLEND (rendered opaque)",
                ),
            ] {
                if present {
                    *ignored.entry(what).or_default() += 1;
                }
            }
            self.materials.push(Material {
                name: m.name().map(str::to_owned),
                base_color: Vec4::from(base),
                base_color_texture,
                metallic: metallic.min(1.0),
                roughness: roughness.min(1.0),
                emission: Vec3::from(emission) * strength,
                emissive_texture,
                specular_factor: specular,
                double_sided: m.double_sided(),
            });
        }
        for (what, count) in ignored {
            self.warnings.push(format!(
                "{count} materials use {what}, which restir ignores"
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
