//! The flat, world-space scene every later stage consumes.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// One world-space triangle. Front face = counter-clockwise `positions` seen from the side
/// the geometric normal `(p1 - p0) x (p2 - p0)` points to (the loader has already swapped
/// vertices for mirrored nodes, so this always holds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub positions: [Vec3; 3],
    /// Per-vertex shading normals (world space, normalised). The geometric normal when the
    /// primitive has no NORMAL attribute.
    pub normals: [Vec3; 3],
    /// TEXCOORD_0, zero when absent.
    pub uvs: [Vec2; 3],
    /// TEXCOORD_1, zero when absent.
    pub uvs1: [Vec2; 3],
    /// Per-vertex tangent frames for the material's normal texture: xyz the world-space unit
    /// tangent (orthogonal to the shading normal, pointing along +u of the normal texture's
    /// UV set), w the bitangent sign (+1 or -1): bitangent = w * cross(normal, tangent.xyz),
    /// glTF's convention. All zero when the material has no normal texture, or when no frame
    /// could be made (missing or degenerate UVs): the normal map is then not applied.
    pub tangents: [Vec4; 3],
    /// Index into [`Scene::materials`].
    pub material: u32,
}

impl Default for Triangle {
    /// All zero (positions, normals, uvs, tangents), material 0.
    fn default() -> Self {
        Self {
            positions: [Vec3::ZERO; 3],
            normals: [Vec3::ZERO; 3],
            uvs: [Vec2::ZERO; 3],
            uvs1: [Vec2::ZERO; 3],
            tangents: [Vec4::ZERO; 3],
            material: 0,
        }
    }
}

impl Triangle {
    /// Unnormalised geometric normal; its length is twice the area.
    pub fn cross(&self) -> Vec3 {
        (self.positions[1] - self.positions[0]).cross(self.positions[2] - self.positions[0])
    }
    pub fn area(&self) -> f32 {
        0.5 * self.cross().length()
    }
    pub fn geometric_normal(&self) -> Vec3 {
        self.cross().normalize_or_zero()
    }

    /// The UV set `texture` samples (`uvs` or `uvs1`, by its `tex_coord`) with its
    /// [`TextureTransform`] applied: the coordinates at which the texture is looked up at the
    /// three vertices (exact under barycentric interpolation, the transform being affine).
    pub fn texture_uvs(&self, texture: &TextureRef) -> [Vec2; 3] {
        let set = if texture.tex_coord == 1 {
            self.uvs1
        } else {
            self.uvs
        };
        set.map(|uv| texture.transform.apply(uv))
    }
}

/// KHR_texture_transform (identity when absent): `uv' = T(offset) * R(rotation) * S(scale) *
/// uv`, as the extension specifies: with `c = cos(rotation)`, `s = sin(rotation)`,
/// `u' = c sx u + s sy v + ox`, `v' = -s sx u + c sy v + oy` (a positive rotation turns the
/// UVs counter-clockwise, i.e. the image clockwise, in glTF's v-down UV space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    pub offset: Vec2,
    /// Radians.
    pub rotation: f32,
    pub scale: Vec2,
}

impl Default for TextureTransform {
    /// The identity: offset 0, rotation 0, scale 1.
    fn default() -> Self {
        Self {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl TextureTransform {
    /// The identity transform ([`TextureTransform::default`]).
    pub const IDENTITY: TextureTransform = TextureTransform {
        offset: Vec2::ZERO,
        rotation: 0.0,
        scale: Vec2::ONE,
    };

    /// The two rows of the 2x3 affine matrix `T * R * S`: `u' = row0.dot((u, v, 1))`,
    /// `v' = row1.dot((u, v, 1))`.
    pub fn matrix(&self) -> [Vec3; 2] {
        let (s, c) = self.rotation.sin_cos();
        [
            Vec3::new(c * self.scale.x, s * self.scale.y, self.offset.x),
            Vec3::new(-s * self.scale.x, c * self.scale.y, self.offset.y),
        ]
    }

    /// The transformed coordinates of `uv`.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [row0, row1] = self.matrix();
        let p = uv.extend(1.0);
        Vec2::new(row0.dot(p), row1.dot(p))
    }

    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }
}

/// A material's reference to a texture: which texture, which UV set, which transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`Scene::textures`].
    pub texture: u32,
    /// The UV set: 0 = [`Triangle::uvs`], 1 = [`Triangle::uvs1`] (the textureInfo's
    /// texCoord, or KHR_texture_transform's texCoord override when it has one).
    pub tex_coord: u32,
    /// KHR_texture_transform, identity when absent.
    pub transform: TextureTransform,
}

impl TextureRef {
    /// TEXCOORD_0, no transform.
    pub fn new(texture: u32) -> Self {
        Self {
            texture,
            tex_coord: 0,
            transform: TextureTransform::IDENTITY,
        }
    }
}

/// glTF `alphaMode`. Base-colour alpha is `base_color.w * baseColorTexture alpha`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AlphaMode {
    /// Alpha ignored: fully opaque.
    #[default]
    Opaque,
    /// Opaque where alpha >= [`Material::alpha_cutoff`], fully transparent elsewhere.
    Mask,
    /// Blending is not supported: rendered as [`AlphaMode::Mask`] with cutoff 0.5 (the loader
    /// warns once per file).
    Blend,
}

/// glTF metallic-roughness material, colours linear.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: Option<String>,
    /// baseColorFactor (linear RGBA).
    pub base_color: Vec4,
    /// baseColorTexture (sRGB-encoded RGB, linear alpha), multiplied with `base_color`.
    pub base_color_texture: Option<TextureRef>,
    /// metallicFactor, multiplied with the metallic-roughness texture's B channel.
    pub metallic: f32,
    /// roughnessFactor, multiplied with the metallic-roughness texture's G channel.
    pub roughness: f32,
    /// metallicRoughnessTexture: linear data, B = metalness, G = roughness.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// normalTexture: linear tangent-space normals (+X right = tangent, +Y up = bitangent,
    /// +Z out), used with [`Triangle::tangents`].
    pub normal_texture: Option<TextureRef>,
    /// normalTexture.scale (1 when absent): scales the map's X and Y.
    pub normal_scale: f32,
    /// emissiveFactor x KHR_materials_emissive_strength (linear radiance).
    pub emission: Vec3,
    /// emissiveTexture (sRGB-encoded), multiplied with `emission`.
    pub emissive_texture: Option<TextureRef>,
    /// KHR_materials_specular specularFactor (1 when absent). 0 means pure Lambert.
    pub specular_factor: f32,
    pub double_sided: bool,
    pub alpha_mode: AlphaMode,
    /// alphaCutoff for [`AlphaMode::Mask`] (0.5 when absent); 0.5 for the other modes.
    pub alpha_cutoff: f32,
}

impl Default for Material {
    fn default() -> Self {
        // The glTF default material.
        Self {
            name: None,
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emission: Vec3::ZERO,
            emissive_texture: None,
            specular_factor: 1.0,
            double_sided: false,
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: 0.5,
        }
    }
}

/// An 8-bit RGBA texture as stored in the file (sRGB-encoded colour); the shader decodes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first, `width * height` texels.
    pub texels: Vec<[u8; 4]>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    Point,
    /// Cosines of the inner and outer cone angles.
    Spot {
        cos_inner: f32,
        cos_outer: f32,
    },
    Directional,
}

/// A KHR_lights_punctual light in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PunctualLight {
    pub kind: PunctualKind,
    /// World position (unused for directional lights).
    pub position: Vec3,
    /// Unit direction the light shines towards (the node's -Z); unused for point lights.
    pub direction: Vec3,
    /// color x intensity: radiant intensity [W/sr] for point and spot lights, irradiance on a
    /// surface facing it for directional lights.
    pub intensity: Vec3,
}

/// A pinhole camera. -Z forward, +Y up in camera space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Rigid camera-to-world transform (scale removed).
    pub world_from_camera: Mat4,
    /// Vertical field of view in radians.
    pub yfov: f32,
}

impl Camera {
    pub fn position(&self) -> Vec3 {
        self.world_from_camera.w_axis.truncate()
    }
    pub fn forward(&self) -> Vec3 {
        -self.world_from_camera.z_axis.truncate().normalize()
    }
    pub fn up(&self) -> Vec3 {
        self.world_from_camera.y_axis.truncate().normalize()
    }
    pub fn right(&self) -> Vec3 {
        self.world_from_camera.x_axis.truncate().normalize()
    }

    /// Vertical field of view of the default camera, 45 degrees (docs/DESIGN.md, "Camera").
    pub const DEFAULT_YFOV: f32 = std::f32::consts::FRAC_PI_4;

    /// The default camera for a file without one: it looks at the centre of `bounds` along
    /// -Z from the +Z side, +Y up, with a 45 degree vertical field of view.
    ///
    /// "Far enough that the box fits": the box's bounding sphere (centre, half the diagonal
    /// `r`) must lie inside the vertical view cone, which holds at the distance
    /// `d = r / sin(yfov / 2)` from the centre (the cone's side is then tangent to the
    /// sphere). Any output at least as wide as tall therefore shows the whole box; a portrait
    /// output crops it horizontally. An empty or point-like box gets `r = 1` so the camera
    /// still has a valid position.
    pub fn looking_at(bounds: Bounds) -> Camera {
        let (center, radius) = bounds.bounding_sphere();
        let radius = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            1.0
        };
        let center = if center.is_finite() {
            center
        } else {
            Vec3::ZERO
        };
        let distance = radius / (0.5 * Self::DEFAULT_YFOV).sin();
        Camera {
            world_from_camera: Mat4::from_translation(center + Vec3::Z * distance),
            yfov: Self::DEFAULT_YFOV,
        }
    }
}

/// Axis-aligned bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    /// The empty box (min = +inf, max = -inf): the identity of [`Bounds::union_point`].
    pub const EMPTY: Bounds = Bounds {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// The smallest box holding `points` ([`Bounds::EMPTY`] for none).
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Bounds {
        points
            .into_iter()
            .fold(Bounds::EMPTY, |bounds, p| bounds.union_point(p))
    }

    pub fn union_point(self, p: Vec3) -> Bounds {
        Bounds {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    pub fn is_empty(&self) -> bool {
        !(self.min.cmple(self.max).all())
    }

    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The box's bounding sphere: its centre and half its diagonal. The radius is what the
    /// light table uses for a directional light's power (pi r^2 Y(E)). Zero for an empty box.
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        if self.is_empty() {
            return (Vec3::ZERO, 0.0);
        }
        (self.center(), 0.5 * (self.max - self.min).length())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub triangles: Vec<Triangle>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub punctual_lights: Vec<PunctualLight>,
    /// The environment light (`--env`, `--env-color`), if any: what rays that escape see.
    pub environment: Option<crate::environment::Environment>,
    /// The first perspective camera of the default scene, or [`Camera::looking_at`] the
    /// scene's bounds when the file has none (`camera_is_default` then says so).
    pub camera: Camera,
    pub camera_is_default: bool,
    /// The file's first animation that moves `camera` (its node or an ancestor), if any;
    /// `camera` is the rest pose, and sampling a time where nothing moves gives it back.
    pub camera_animation: Option<crate::keyframes::CameraAnimation>,
    /// What the loader skipped or approximated, one sentence each (non-triangle primitives,
    /// unsupported extensions, ...). The CLI prints them.
    pub warnings: Vec<String>,
}

impl Scene {
    /// World-space bounds of all triangles.
    pub fn bounds(&self) -> Bounds {
        Bounds::from_points(self.triangles.iter().flat_map(|t| t.positions))
    }
}
