//! The generator's state ([`Gen`]): the builder, the random stream, the world placement,
//! and the building blocks every kind uses (nodes, boxes, rectangles, materials, textures,
//! punctual lights, the camera), with the small geometric helpers they share.

use std::collections::HashMap;
use std::f32::consts::TAU;

use glam::{Mat3, Mat4, Quat, Vec2, Vec3};
use restir_math::{pcg_hash, Pcg32};

use restir_scene::generate::{
    facing_rect, hue, look_at, radiance, Draw, GltfBuilder, MaterialDesc, PrimitiveDesc,
};
use restir_scene::gltf_writer::QUAD_INDICES;
use restir_scene::lights::luminance;

use super::kind::TestSceneKind;
use super::limits::{FEATURES, GAP_FLOOR, GAP_PRECISION};

/// glTF UVs of a unit quad's corners (counter-clockwise from the bottom left): the image
/// upright on the front.
const QUAD_UVS: [Vec2; 4] = [
    Vec2::new(0.0, 1.0),
    Vec2::new(1.0, 1.0),
    Vec2::new(1.0, 0.0),
    Vec2::new(0.0, 0.0),
];

/// The rotation taking +x, +y, +z to `along x normal`, `along`, `normal` (both unit and
/// orthogonal): the frame of [`facing_rect`], so the unit quad (facing +z, spanning x then
/// y) turned by it faces `normal`.
pub(super) fn frame(normal: Vec3, along: Vec3) -> Quat {
    Quat::from_mat3(&Mat3::from_cols(along.cross(normal), along, normal))
}

/// The turn about +y taking +x to the horizontal unit vector `dir` (unlike
/// `Quat::from_rotation_arc`, never a half turn about another axis when `dir` is -x).
pub(super) fn yaw_to(dir: Vec3) -> Quat {
    Quat::from_rotation_y((-dir.z).atan2(dir.x))
}

pub(super) fn trs(centre: Vec3, rotation: Quat, size: Vec3) -> Mat4 {
    Mat4::from_scale_rotation_translation(size, rotation, centre)
}

/// A uniformly distributed unit vector.
fn random_unit(r: &mut Draw) -> Vec3 {
    let z = r.uniform(-1.0, 1.0);
    let phi = r.uniform(0.0, TAU);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// PNG bytes of an 8 x 8 checker of two sRGB-encoded colours.
fn checker_png(a: [u8; 3], b: [u8; 3]) -> Vec<u8> {
    let image = image::RgbaImage::from_fn(8, 8, |x, y| {
        let [r, g, b] = if (x + y) % 2 == 0 { a } else { b };
        image::Rgba([r, g, b, 255])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .expect("encoding an 8 x 8 PNG in memory cannot fail");
    out.into_inner()
}

/// A receiving surface gadgets are mounted on: a point on it, its unit normal (towards the
/// open side) and a unit tangent `along`; `up()` completes the frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct Surface {
    pub(super) point: Vec3,
    pub(super) normal: Vec3,
    pub(super) along: Vec3,
}

impl Surface {
    /// normal x along: +y for the walls (normal horizontal, along horizontal).
    pub(super) fn up(&self) -> Vec3 {
        self.normal.cross(self.along)
    }

    /// The point `a` along, `b` up and `out` in front of the surface.
    pub(super) fn at(&self, a: f32, b: f32, out: f32) -> Vec3 {
        self.point + self.along * a + self.up() * b + self.normal * out
    }
}

/// A wall slot for one gadget: the surface, the centre (`along`) and width of the free
/// stretch, and the height range (`up`) gadgets may use.
#[derive(Clone, Copy, Debug)]
pub(super) struct Slot {
    pub(super) surface: Surface,
    pub(super) centre: f32,
    pub(super) width: f32,
    pub(super) low: f32,
    pub(super) high: f32,
}

/// The generator's state: the builder, the random stream and the world placement.
pub(super) struct Gen {
    pub(super) seed: u64,
    pub(super) b: GltfBuilder,
    pub(super) rng: Draw,
    /// Scene (metres) -> world: uniform scale, rotation, offset.
    world: Mat4,
    rotation: Quat,
    scale: f32,
    /// The smallest emitter-receiver gap, in scene metres (`gap`).
    min_gap: f32,
    /// The node holding the scene when the placement is a node; `None`: baked in.
    root: Option<u32>,
    /// Unit-quad meshes by (material, NORMAL, TEXCOORD_0), shared by every node using them.
    quads: HashMap<(u32, bool, bool), u32>,
    /// Whether each material (by index) emits.
    emissive: Vec<bool>,
    pub(super) emissive_triangles: usize,
    names: usize,
    emissive_png: Option<u32>,
    base_png: Option<u32>,
    /// Floor discs (centre in x, z; radius) taken by floor gadgets.
    pub(super) floor_used: Vec<(Vec2, f32)>,
    /// Where the gadgets are (scene metres): what the camera looks at.
    pub(super) focus: Vec<Vec3>,
}

impl Gen {
    pub(super) fn new(kind: TestSceneKind, seed: u64) -> Self {
        let kind_key = 0x7e57_5eed_u32.wrapping_add(kind as u32);
        let key = pcg_hash(seed as u32 ^ pcg_hash((seed >> 32) as u32 ^ pcg_hash(kind_key)));
        Self {
            seed,
            b: GltfBuilder::new(),
            rng: Draw(Pcg32::new(key)),
            world: Mat4::IDENTITY,
            rotation: Quat::IDENTITY,
            scale: 1.0,
            min_gap: GAP_FLOOR,
            root: None,
            quads: HashMap::new(),
            emissive: Vec::new(),
            emissive_triangles: 0,
            names: 0,
            emissive_png: None,
            base_png: None,
            floor_used: Vec::new(),
            focus: Vec::new(),
        }
    }

    /// Whether optional feature `index` (< [`FEATURES`]) is on: forced for seeds `index`
    /// mod 9, else with probability `p`.
    pub(super) fn feature(&mut self, index: u64, p: f32) -> bool {
        let drawn = self.rng.chance(p);
        drawn || self.seed % FEATURES == index
    }

    pub(super) fn name(&mut self, what: &str) -> String {
        self.names += 1;
        format!("{what}_{}", self.names)
    }

    /// Draws the world placement (module docs) for a scene reaching `radius` metres from
    /// its origin, and makes the root node when the placement is one.
    pub(super) fn place_world(&mut self, radius: f32) {
        let r = &mut self.rng;
        let (mut scale, far) = match self.seed % 4 {
            0 => (r.log_uniform(0.5, 2.0), false),
            1 => (r.log_uniform(3.0, 10.0), true),
            2 => (r.log_uniform(0.1, 0.3), true),
            _ => (r.log_uniform(30.0, 100.0), true),
        };
        let tilted = r.chance(0.3);
        let axis = random_unit(r);
        let angle = r.uniform(0.0, TAU);
        let mut rotation = if tilted {
            Quat::from_axis_angle(axis, angle)
        } else {
            Quat::from_rotation_y(angle)
        };
        let direction = random_unit(r);
        let wanted = if far {
            r.uniform(300.0, 1000.0)
        } else {
            r.uniform(0.0, 20.0)
        };
        let as_root = r.chance(0.5);
        // Keep a 2% gap of a 1 m emitter resolvable at the offset: 0.02 scale >=
        // GAP_PRECISION (1 + distance + scale radius) (see `gap`).
        let cap = 0.02 * scale / GAP_PRECISION - 1.0 - scale * radius;
        let mut distance = wanted.min(cap).max(0.0);
        let mut as_root = as_root;
        if self.seed == 0 {
            (scale, rotation, distance, as_root) = (1.0, Quat::IDENTITY, 0.0, false);
        }
        self.scale = scale;
        // The smallest gap in scene metres that the renderers resolve at this placement.
        self.min_gap = (GAP_PRECISION * (1.0 + distance + scale * radius) / scale).max(GAP_FLOOR);
        self.rotation = rotation;
        self.world = Mat4::from_scale_rotation_translation(
            Vec3::splat(scale),
            rotation,
            direction * distance,
        );
        if as_root {
            self.root = Some(self.b.node(Some("world"), None, self.world));
        }
    }

    /// A top-level node of the scene (`local` in scene metres).
    pub(super) fn top(&mut self, name: &str, mesh: Option<u32>, local: Mat4) -> u32 {
        match self.root {
            Some(root) => {
                let n = self.b.node(Some(name), mesh, local);
                self.b.add_child(root, n);
                n
            }
            None => self.b.node(Some(name), mesh, self.world * local),
        }
    }

    pub(super) fn child(&mut self, parent: u32, name: &str, mesh: Option<u32>, local: Mat4) -> u32 {
        let n = self.b.node(Some(name), mesh, local);
        self.b.add_child(parent, n);
        n
    }

    pub(super) fn count_emissive(&mut self, m: u32, triangles: usize) {
        if self.emissive[m as usize] {
            self.emissive_triangles += triangles;
        }
    }

    /// A unit-cube node (shared mesh per material) under `parent`, or at the top level.
    pub(super) fn cube_node(
        &mut self,
        parent: Option<u32>,
        what: &str,
        local: Mat4,
        m: u32,
    ) -> u32 {
        let name = self.name(what);
        self.count_emissive(m, 12);
        match (parent, self.root) {
            (Some(p), _) | (None, Some(p)) => {
                let n = self.b.cuboid(&name, local, m);
                self.b.add_child(p, n);
                n
            }
            (None, None) => self.b.cuboid(&name, self.world * local, m),
        }
    }

    /// A box centred at `centre`, turned by `rotation`, sides `size`; a quarter of them
    /// mirrored (x scale negated: the same box, through a negative determinant).
    pub(super) fn cube(
        &mut self,
        what: &str,
        centre: Vec3,
        rotation: Quat,
        size: Vec3,
        m: u32,
    ) -> u32 {
        let mirror = if self.rng.chance(0.25) { -1.0 } else { 1.0 };
        let local = trs(centre, rotation, size * Vec3::new(mirror, 1.0, 1.0));
        self.cube_node(None, what, local, m)
    }

    /// An axis-aligned box between two corners.
    pub(super) fn slab(&mut self, what: &str, a: Vec3, b: Vec3, m: u32) -> u32 {
        self.cube(what, 0.5 * (a + b), Quat::IDENTITY, (b - a).abs(), m)
    }

    /// The unit quad ([-0.5, 0.5]^2 at z = 0, facing +z) of material `m`, one mesh per
    /// (material, normals, uvs), shared by every node drawing it.
    pub(super) fn unit_quad(&mut self, m: u32, normals: bool, uvs: bool) -> u32 {
        if let Some(&mesh) = self.quads.get(&(m, normals, uvs)) {
            return mesh;
        }
        let positions = [
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(-0.5, 0.5, 0.0),
        ];
        let n = [Vec3::Z; 4];
        let primitive = PrimitiveDesc {
            normals: normals.then_some(&n[..]),
            uvs: uvs.then_some(&QUAD_UVS[..]),
            ..PrimitiveDesc::triangles(&positions, &QUAD_INDICES, m)
        };
        let name = format!("unit_quad_{}", self.quads.len());
        let mesh = self.b.mesh_with(Some(&name), &[primitive]);
        self.quads.insert((m, normals, uvs), mesh);
        mesh
    }

    /// A rectangle (see [`facing_rect`]; `size` the full sides) of material `m`, with NORMAL
    /// (flat, the front's) and TEXCOORD_0 as asked. Half are written in place (world
    /// coordinates in the vertices when the placement is baked), half are the shared unit
    /// quad scaled by its node (non-uniformly, a third of them mirrored).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn rect(
        &mut self,
        what: &str,
        centre: Vec3,
        normal: Vec3,
        along: Vec3,
        size: Vec2,
        m: u32,
        normals: bool,
        uvs: bool,
    ) -> u32 {
        let name = self.name(what);
        self.count_emissive(m, 2);
        if self.rng.chance(0.5) {
            let mut corners = facing_rect(centre, normal, along, 0.5 * size);
            if self.root.is_none() {
                corners = corners.map(|c| self.world.transform_point3(c));
            }
            let n = (corners[1] - corners[0])
                .cross(corners[2] - corners[0])
                .normalize();
            let n = [n; 4];
            let primitive = PrimitiveDesc {
                normals: normals.then_some(&n[..]),
                uvs: uvs.then_some(&QUAD_UVS[..]),
                ..PrimitiveDesc::triangles(&corners, &QUAD_INDICES, m)
            };
            let mesh = self.b.mesh_with(Some(&name), &[primitive]);
            match self.root {
                Some(_) => self.top(&name, Some(mesh), Mat4::IDENTITY),
                // The vertices are in world coordinates already.
                None => self.b.node(Some(&name), Some(mesh), Mat4::IDENTITY),
            }
        } else {
            let mesh = self.unit_quad(m, normals, uvs);
            let mirror = if self.rng.chance(0.33) { -1.0 } else { 1.0 };
            let depth = self.rng.uniform(0.5, 2.0);
            let size = Vec3::new(mirror * size.x, size.y, depth);
            self.top(&name, Some(mesh), trs(centre, frame(normal, along), size))
        }
    }

    /// An emitter rectangle: NORMAL on half of them, TEXCOORD_0 when `uvs`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn emitter_rect(
        &mut self,
        what: &str,
        centre: Vec3,
        normal: Vec3,
        along: Vec3,
        size: Vec2,
        m: u32,
        uvs: bool,
    ) -> u32 {
        let normals = self.rng.chance(0.5);
        self.rect(what, centre, normal, along, size, m, normals, uvs)
    }

    // Materials: all exactly Lambertian (metallic 0, specularFactor 0).

    fn push_material(&mut self, desc: &MaterialDesc) -> u32 {
        let m = self.b.material(desc);
        self.emissive.push(desc.emissive_factor != Vec3::ZERO);
        m
    }

    pub(super) fn diffuse(&mut self, what: &str, rgb: Vec3) -> u32 {
        let name = self.name(what);
        self.push_material(&MaterialDesc::diffuse(&name, rgb))
    }

    /// Two-sided and/or base-colour textured (8 x 8 checker) Lambertian reflector.
    pub(super) fn reflector(
        &mut self,
        what: &str,
        rgb: Vec3,
        double_sided: bool,
        textured: bool,
    ) -> u32 {
        let texture = textured.then(|| self.base_texture());
        let name = self.name(what);
        self.push_material(&MaterialDesc {
            double_sided,
            base_color_texture: texture,
            ..MaterialDesc::diffuse(&name, rgb)
        })
    }

    /// An emitter of luminance `lum` and colour `colour` (emissiveFactor normalised to a
    /// maximum of 1, the rest in the emissive strength), maybe emissive-textured.
    pub(super) fn emitter(&mut self, what: &str, colour: Vec3, lum: f32, textured: bool) -> u32 {
        let texture = textured.then(|| self.emissive_texture());
        let name = self.name(what);
        let albedo = Vec3::splat(self.rng.uniform(0.4, 0.8));
        self.push_material(&MaterialDesc {
            emissive_texture: texture,
            ..MaterialDesc::emitter(&name, radiance(colour, lum), albedo)
        })
    }

    /// A random warm-to-white light colour, or any hue at `saturation` up to `s`.
    pub(super) fn light_colour(&mut self, s: f32) -> Vec3 {
        let t = if self.rng.chance(0.6) {
            self.rng.uniform(0.02, 0.16)
        } else {
            self.rng.uniform(0.0, 1.0)
        };
        let sat = self.rng.uniform(0.0, s);
        hue(t, sat)
    }

    /// A random reflector albedo of luminance around `y`.
    pub(super) fn albedo(&mut self, y: f32, s: f32) -> Vec3 {
        let t = self.rng.uniform(0.0, 1.0);
        let sat = self.rng.uniform(0.0, s);
        let c = hue(t, sat);
        (c * (y / luminance(c))).min(Vec3::splat(0.95))
    }

    fn emissive_texture(&mut self) -> u32 {
        if let Some(t) = self.emissive_png {
            return t;
        }
        let dim = (self.rng.uniform(40.0, 150.0)) as u8;
        let png = checker_png([255, 255, 255], [dim, dim, dim.saturating_add(20)]);
        let t = self.b.texture_png(&png);
        self.emissive_png = Some(t);
        t
    }

    fn base_texture(&mut self) -> u32 {
        if let Some(t) = self.base_png {
            return t;
        }
        let a = [210, 200, 180];
        let k = self.rng.uniform(60.0, 140.0) as u8;
        let png = checker_png(a, [k, k.saturating_sub(10), k.saturating_sub(25)]);
        let t = self.b.texture_png(&png);
        self.base_png = Some(t);
        t
    }

    /// A gap 1% (40% of the time) to 5% of `size`, at least [`GAP_FLOOR`] and at least
    /// what float32 resolves at the scene's placement: [`GAP_PRECISION`] x (1 + the largest
    /// world coordinate), in world units. A renderer moves a ray's origin off a surface by an
    /// amount that grows with |p| (restir: 256 ulps, 3.1e-5 |p|; Mitsuba 3: 8.9e-5 (1 + |p|)),
    /// and a gap below it is below what any float32 renderer can draw: its rays start beyond
    /// the emitter.
    pub(super) fn gap(&mut self, size: f32) -> f32 {
        let frac = if self.rng.chance(0.4) {
            0.01
        } else {
            self.rng.log_uniform(0.01, 0.05)
        };
        (frac * size).max(self.min_gap)
    }

    // Punctual lights and the camera. Point and spot intensities are scaled by the square of
    // the world scale (irradiance I / d^2 then does not depend on it).

    /// A light node: under the root, or at the top level with a rigid world transform.
    fn light_transform(&self, position: Vec3, rotation: Quat) -> Mat4 {
        match self.root {
            Some(_) => Mat4::from_rotation_translation(rotation, position),
            None => Mat4::from_rotation_translation(
                self.rotation * rotation,
                self.world.transform_point3(position),
            ),
        }
    }

    fn adopt(&mut self, node: u32) {
        if let Some(root) = self.root {
            self.b.add_child(root, node);
        }
    }

    pub(super) fn point_light(&mut self, position: Vec3, colour: Vec3, intensity: f32) {
        let t = self.light_transform(position, Quat::IDENTITY);
        let n = self
            .b
            .point_light(colour, intensity * self.scale * self.scale, t);
        self.adopt(n);
    }

    pub(super) fn spot_light(
        &mut self,
        position: Vec3,
        direction: Vec3,
        colour: Vec3,
        intensity: f32,
    ) {
        let t = self.light_transform(position, Quat::from_rotation_arc(Vec3::NEG_Z, direction));
        let outer = self.rng.uniform(0.4, 0.9);
        let inner = outer * self.rng.uniform(0.3, 0.9);
        let intensity = intensity * self.scale * self.scale;
        let n = self.b.spot_light(colour, intensity, inner, outer, t);
        self.adopt(n);
    }

    pub(super) fn directional_light(&mut self, direction: Vec3, colour: Vec3, irradiance: f32) {
        let t = self.light_transform(Vec3::ZERO, Quat::from_rotation_arc(Vec3::NEG_Z, direction));
        let n = self.b.directional_light(colour, irradiance, t);
        self.adopt(n);
    }

    /// The camera, at the top level with the rigid part of the placement.
    pub(super) fn camera(&mut self, eye: Vec3, target: Vec3, yfov: f32) {
        let view = Quat::from_mat4(&look_at(eye, target, Vec3::Y));
        let t = Mat4::from_rotation_translation(
            (self.rotation * view).normalize(),
            self.world.transform_point3(eye),
        );
        self.b.camera(yfov, t);
    }
}
