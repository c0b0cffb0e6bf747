//! The many-light city street of `assets/city.gltf`: [`city`].

use glam::{Mat4, Quat, Vec2, Vec3};

use super::{emitter_mesh, facing_rect, hue, look_at, radiance, Draw, GltfBuilder, MaterialDesc};

/// Seed of the city's generator (every size, place, colour and power is drawn from it).
pub const CITY_SEED: u32 = 1895;

/// The road: x in [-ROAD_HALF, ROAD_HALF], the ground plane y = 0.
const ROAD_HALF: f32 = 5.0;
/// The sidewalks (slabs KERB high) run from the road to the facades at x = +-FACADE.
const FACADE: f32 = 8.0;
const KERB: f32 = 0.15;
/// The street runs from z = STREET_NEAR (behind the camera) to the end building's facade.
const STREET_NEAR: f32 = 40.0;
const STREET_END: f32 = -170.0;
const CROSS_STREET: f32 = 12.0;
/// How far in front of the surface it is mounted on an emitter sits.
const GAP: f32 = 0.01;
/// Height of the ground floor (shops); the windows start above it.
const SHOP_FLOOR: f32 = 4.2;

/// The kinds of lamp, each with its own family of emitter materials ([`FAMILIES`]).
#[derive(Clone, Copy)]
enum Lamp {
    Street,
    Window,
    Shop,
    Sconce,
    Uplight,
    Kerb,
    Strip,
}

/// The emitter families, in [`Lamp`] order: (name, hue range, saturation range, luminance
/// range, materials), each material of a uniform hue and saturation and a log-uniform
/// luminance in the ranges. The street lamps carry most of the power (the road's light), the
/// windows are many and dim; the small lamps by the walls and the ground are bright for
/// their size (near them, a light sampler meets fireflies).
type Family = (&'static str, [f32; 2], [f32; 2], [f32; 2], usize);
const FAMILIES: [Family; 7] = [
    ("street_lamp", [0.06, 0.14], [0.15, 0.6], [500.0, 1300.0], 4),
    ("window", [0.04, 0.16], [0.15, 0.65], [0.4, 4.0], 16),
    ("shop", [0.0, 1.0], [0.05, 0.5], [1.0, 5.0], 8),
    ("sconce", [0.0, 1.0], [0.1, 0.7], [60.0, 400.0], 8),
    ("uplight", [0.0, 1.0], [0.2, 0.8], [40.0, 300.0], 8),
    ("kerb_light", [0.5, 0.7], [0.1, 0.6], [30.0, 150.0], 4),
    ("strip", [0.0, 1.0], [0.3, 0.9], [8.0, 40.0], 8),
];

/// Window layouts: panes across, panes up.
const PANES: [(u32, u32); 5] = [(1, 1), (2, 1), (2, 2), (3, 2), (2, 3)];

/// A street-facing wall: `origin` its bottom corner, running `width` along `along` and
/// `height` up, facing `normal` (both unit and horizontal).
#[derive(Clone, Copy)]
struct Facade {
    origin: Vec3,
    along: Vec3,
    normal: Vec3,
    width: f32,
    height: f32,
}

impl Facade {
    /// The point `t` along the wall, `y` up and `out` in front of it.
    fn at(&self, t: f32, y: f32, out: f32) -> Vec3 {
        self.origin + self.along * t + Vec3::Y * y + self.normal * out
    }
}

struct Reflectors {
    ground: u32,
    sidewalk: u32,
    metal: u32,
    stone: u32,
    facades: Vec<u32>,
    cars: Vec<u32>,
}

struct City {
    b: GltfBuilder,
    rng: Draw,
    m: Reflectors,
    palettes: Vec<Vec<u32>>,
    lamps: Vec<([Vec3; 4], u32)>,
    boxes: usize,
}

impl City {
    fn new() -> Self {
        let mut b = GltfBuilder::new();
        let mut rng = Draw::new(CITY_SEED);
        let v = Vec3::new;
        let mut diffuse = |name: &str, rgb: Vec3| b.material(&MaterialDesc::diffuse(name, rgb));
        let m = Reflectors {
            ground: diffuse("asphalt", v(0.3, 0.3, 0.3)),
            sidewalk: diffuse("sidewalk", v(0.5, 0.48, 0.45)),
            metal: diffuse("lamp_post", v(0.25, 0.27, 0.3)),
            stone: diffuse("stone", v(0.55, 0.53, 0.5)),
            facades: vec![
                diffuse("brick", v(0.45, 0.22, 0.15)),
                diffuse("sandstone", v(0.62, 0.52, 0.38)),
                diffuse("plaster", v(0.7, 0.67, 0.6)),
                diffuse("concrete", v(0.45, 0.45, 0.44)),
                diffuse("slate", v(0.28, 0.3, 0.33)),
            ],
            cars: vec![
                diffuse("car_red", v(0.5, 0.06, 0.05)),
                diffuse("car_blue", v(0.08, 0.15, 0.45)),
                diffuse("car_white", v(0.75, 0.75, 0.73)),
                diffuse("car_black", v(0.05, 0.05, 0.05)),
            ],
        };
        let palettes = FAMILIES
            .iter()
            .map(|&(family, hues, sat, lum, count)| {
                (0..count)
                    .map(|k| {
                        let colour =
                            hue(rng.uniform(hues[0], hues[1]), rng.uniform(sat[0], sat[1]));
                        let le = radiance(colour, rng.log_uniform(lum[0], lum[1]));
                        let name = format!("{family}_{k}");
                        b.material(&MaterialDesc::emitter(&name, le, Vec3::splat(0.8)))
                    })
                    .collect()
            })
            .collect();
        Self {
            b,
            rng,
            m,
            palettes,
            lamps: Vec::new(),
            boxes: 0,
        }
    }

    /// A random material of the kind's family.
    fn pick(&mut self, kind: Lamp) -> u32 {
        let palette = &self.palettes[kind as usize];
        palette[self.rng.index(palette.len())]
    }

    /// One emitter quad (see [`facing_rect`]; `size` is the full sides).
    fn lamp(&mut self, m: u32, centre: Vec3, normal: Vec3, along: Vec3, size: Vec2) {
        let corners = facing_rect(centre, normal, along, 0.5 * size);
        self.lamps.push((corners, m));
    }

    /// An axis-aligned box of material `m` centred at `centre` with sides `size`.
    fn block(&mut self, what: &str, centre: Vec3, size: Vec3, m: u32) {
        let transform = Mat4::from_scale_rotation_translation(size, Quat::IDENTITY, centre);
        self.boxes += 1;
        self.b
            .cuboid(&format!("{what}_{}", self.boxes), transform, m);
    }

    /// An axis-aligned box between two opposite corners.
    fn block_between(&mut self, what: &str, a: Vec3, b: Vec3, m: u32) {
        self.block(what, 0.5 * (a + b), (b - a).abs(), m);
    }

    /// A building block behind the facade `f`, `depth` deep, with its lights.
    fn building(&mut self, f: Facade, depth: f32) {
        let m = self.m.facades[self.rng.index(self.m.facades.len())];
        let far = f.at(f.width, f.height, -depth);
        self.block_between("building", f.origin, far, m);
        self.windows(&f);
        self.shopfront(&f);
    }

    /// Lit windows (a random share of a grid, each one material over its panes) above the
    /// ground floor, 1 cm in front of the wall.
    fn windows(&mut self, f: &Facade) {
        const MULLION: f32 = 0.06;
        let r = &mut self.rng;
        let floor_h = r.uniform(3.1, 3.8);
        let spacing = r.uniform(1.3, 2.2);
        let (cols, rows) = PANES[r.index(PANES.len())];
        let size = Vec2::new(
            spacing * r.uniform(0.5, 0.65),
            floor_h * r.uniform(0.4, 0.55),
        );
        let lit = r.uniform(0.45, 0.85);
        let n = ((f.width - 1.0) / spacing).floor().max(0.0) as usize;
        let t0 = 0.5 * (f.width - (n as f32 - 1.0) * spacing);
        let (cols_f, rows_f) = (cols as f32, rows as f32);
        let pane = Vec2::new(
            (size.x - (cols_f - 1.0) * MULLION) / cols_f,
            (size.y - (rows_f - 1.0) * MULLION) / rows_f,
        );
        let across = Vec3::Y.cross(f.normal);
        let mut y = SHOP_FLOOR + 0.55 * floor_h;
        while y + 0.5 * size.y < f.height - 0.8 {
            for i in 0..n {
                if !self.rng.chance(lit) {
                    continue;
                }
                let m = self.pick(Lamp::Window);
                let centre = f.at(t0 + i as f32 * spacing, y, GAP);
                for j in 0..rows {
                    for k in 0..cols {
                        let dx = (k as f32 - 0.5 * (cols_f - 1.0)) * (pane.x + MULLION);
                        let dy = (j as f32 - 0.5 * (rows_f - 1.0)) * (pane.y + MULLION);
                        let c = centre + across * dx + Vec3::Y * dy;
                        self.lamp(m, c, f.normal, Vec3::Y, pane);
                    }
                }
            }
            y += floor_h;
        }
    }

    /// The ground floor: shop windows in bays, sconces between them (a housing with the
    /// emitter under it, facing down), maybe an LED strip along the foot of the wall and
    /// uplights on the sidewalk in front of it.
    fn shopfront(&mut self, f: &Facade) {
        let bays = (f.width / 4.5).floor().max(1.0) as usize;
        let bay = f.width / bays as f32;
        for k in 0..bays {
            let t = (k as f32 + 0.5) * bay;
            if self.rng.chance(0.75) {
                let m = self.pick(Lamp::Shop);
                let size = Vec2::new(bay * self.rng.uniform(0.45, 0.7), 1.9);
                let centre = f.at(t, KERB + 1.4, GAP);
                self.lamp(m, centre, f.normal, Vec3::Y, size);
            }
            if k > 0 && self.rng.chance(0.7) {
                let t = k as f32 * bay;
                let size = f.along.abs() * 0.3 + Vec3::Y * 0.1 + f.normal.abs() * 0.3;
                self.block("sconce", f.at(t, 3.35, 0.15), size, self.m.metal);
                let m = self.pick(Lamp::Sconce);
                let centre = f.at(t, 3.3 - GAP, 0.15);
                self.lamp(m, centre, Vec3::NEG_Y, f.normal, Vec2::splat(0.26));
            }
        }
        if self.rng.chance(0.7) {
            let m = self.pick(Lamp::Strip);
            let n = (f.width / 0.6).floor() as usize;
            for k in 0..n {
                let centre = f.at((k as f32 + 0.5) * f.width / n as f32, KERB + 0.12, GAP);
                self.lamp(m, centre, f.normal, Vec3::Y, Vec2::new(0.5, 0.05));
            }
        }
        if self.rng.chance(0.5) {
            let n = (f.width / 2.5).floor() as usize;
            for k in 0..n {
                let m = self.pick(Lamp::Uplight);
                let centre = f.at((k as f32 + 0.5) * f.width / n as f32, KERB + 0.02, 0.35);
                self.lamp(m, centre, Vec3::Y, f.normal, Vec2::splat(0.14));
            }
        }
    }

    /// One side (`s` = -1 left, +1 right) of the block from z0 down to z1: sidewalk slab
    /// with kerb lights, street lamps, bollards, parked cars, and buildings (some with an
    /// alley between them, closed by a wall).
    fn block_side(&mut self, s: f32, z0: f32, z1: f32) {
        let v = Vec3::new;
        self.block_between(
            "sidewalk",
            v(s * ROAD_HALF, 0.0, z0),
            v(s * FACADE, KERB, z1),
            self.m.sidewalk,
        );
        // Kerb lights on the kerb's face, facing the road.
        let kerb_n = v(-s, 0.0, 0.0);
        let mut z = z0 - 0.7;
        while z > z1 + 0.5 {
            let m = self.pick(Lamp::Kerb);
            let centre = v(s * (ROAD_HALF - GAP), 0.5 * KERB, z);
            self.lamp(m, centre, kerb_n, Vec3::Y, Vec2::new(0.3, 0.05));
            z -= 1.2;
        }
        // Street lamps (staggered between the sides), bollards between them.
        let mut z = z0 - if s < 0.0 { 4.0 } else { 12.0 };
        while z > z1 + 2.0 {
            self.street_lamp(s, z);
            for k in 1..4 {
                let zb = z - 4.0 * k as f32;
                if zb > z1 + 1.0 {
                    let centre = v(s * 5.4, KERB + 0.45, zb);
                    self.block("bollard", centre, v(0.2, 0.9, 0.2), self.m.stone);
                }
            }
            z -= 16.0;
        }
        // Parked cars on the road by the kerb.
        let mut z = z0 - self.rng.uniform(1.0, 8.0);
        while z - 4.3 > z1 {
            if self.rng.chance(0.6) {
                let m = self.m.cars[self.rng.index(self.m.cars.len())];
                let x = s * 3.85;
                self.block("car", v(x, 0.55, z - 2.15), v(1.8, 0.7, 4.3), m);
                let dz = self.rng.uniform(-0.4, 0.4);
                self.block("car", v(x, 1.15, z - 2.15 + dz), v(1.6, 0.5, 2.2), m);
            }
            z -= 4.3 + self.rng.uniform(0.8, 6.0);
        }
        // Buildings.
        let mut z = z0;
        while z > z1 + 0.5 {
            let mut width = self.rng.uniform(9.0, 20.0);
            if z - width < z1 + 9.0 {
                width = z - z1;
            }
            let facade = Facade {
                origin: v(s * FACADE, 0.0, z),
                along: Vec3::NEG_Z,
                normal: kerb_n,
                width,
                height: self.rng.uniform(14.0, 55.0),
            };
            let depth = self.rng.uniform(12.0, 16.0);
            self.building(facade, depth);
            z -= width;
            if z > z1 + 12.0 && self.rng.chance(0.2) {
                let a = v(s * FACADE, 0.0, z);
                self.block_between("wall", a, v(s * (FACADE + 0.3), 3.0, z - 2.5), self.m.stone);
                z -= 2.5;
            }
        }
    }

    /// A street lamp on side `s` at `z`: post, arm, head, and the emitter under the head.
    fn street_lamp(&mut self, s: f32, z: f32) {
        let v = Vec3::new;
        let metal = self.m.metal;
        self.block(
            "post",
            v(s * 5.6, KERB + 3.25, z),
            v(0.16, 6.5, 0.16),
            metal,
        );
        self.block("arm", v(s * 4.9, 6.55, z), v(1.4, 0.1, 0.08), metal);
        self.block("head", v(s * 4.45, 6.44, z), v(0.75, 0.12, 0.4), metal);
        let m = self.pick(Lamp::Street);
        let centre = v(s * 4.45, 6.38 - GAP, z);
        self.lamp(m, centre, Vec3::NEG_Y, Vec3::Z, Vec2::new(0.62, 0.3));
    }

    /// A building closing a view (the street's end, a cross street): the block from
    /// `front` to `back`, with lights on the part `lit` of its facade, which has a sidewalk
    /// slab in front of it across `walk` (its extent along the facade).
    fn closing_building(&mut self, front: Vec3, back: Vec3, lit: Facade, walk: (f32, f32)) {
        let m = self.m.facades[self.rng.index(self.m.facades.len())];
        self.block_between("building", front, back, m);
        let (a, b) = (lit.at(walk.0, 0.0, 0.0), lit.at(walk.1, KERB, 3.0));
        self.block_between("sidewalk", a, b, self.m.sidewalk);
        self.windows(&lit);
        self.shopfront(&lit);
    }
}

/// A many-light city street at night, in metres: a 10 m road (x in [-5, 5]) between 3 m
/// sidewalks and facades at x = +-8, from z = 40 to a building closing the street at
/// z = -170, crossed by 12 m cross streets (each closed by a building 20 m further out).
/// Buildings 14-55 m high; parked cars, street lamps, bollards and alley walls cast shadows.
/// About 6400 one-sided emissive quads (12.8k triangles, in one mesh, 56 materials in seven
/// families, see [`FAMILIES`]), every one mounted 1-2 cm in front of a wall, the kerb, the
/// sidewalk or a lamp housing: street lamps (most of the power), lit windows (most of the
/// count), shop windows, sconces, uplights, kerb lights and LED strips at the foot of the
/// walls. All drawn from `Pcg32::new(CITY_SEED)`. Camera at street level (1.7 m) looking
/// down the street, yfov 50 degrees; radiances set so the road's unshadowed direct radiance
/// is about 0.2-0.45 (tested: within 0.1-0.6).
pub fn city() -> GltfBuilder {
    let mut c = City::new();
    let v = Vec3::new;
    let (near, far) = (STREET_NEAR + 10.0, STREET_END - 30.0);
    let ground = facing_rect(
        v(0.0, 0.0, 0.5 * (near + far)),
        Vec3::Y,
        Vec3::NEG_Z,
        Vec2::new(60.0, 0.5 * (near - far)),
    );
    c.b.quad("ground", ground, c.m.ground);
    // Blocks between the cross streets.
    let mut z = STREET_NEAR;
    while z > STREET_END {
        let mut z1 = z - c.rng.uniform(45.0, 70.0);
        if z1 - CROSS_STREET < STREET_END + 30.0 {
            z1 = STREET_END;
        }
        for s in [-1.0, 1.0] {
            c.block_side(s, z, z1);
        }
        z = z1 - CROSS_STREET;
        if z1 > STREET_END {
            // The cross street's view, closed on each side 20 m out.
            for s in [-1.0f32, 1.0] {
                let x = s * (FACADE + 20.0);
                let lit = Facade {
                    origin: v(x, 0.0, z1),
                    along: Vec3::NEG_Z,
                    normal: v(-s, 0.0, 0.0),
                    width: CROSS_STREET,
                    height: c.rng.uniform(14.0, 40.0),
                };
                let back = v(x + s * 15.0, lit.height, z - 8.0);
                c.closing_building(v(x, 0.0, z1 + 8.0), back, lit, (0.0, CROSS_STREET));
            }
        }
    }
    let lit = Facade {
        origin: v(-FACADE, 0.0, STREET_END),
        along: Vec3::X,
        normal: Vec3::Z,
        width: 2.0 * FACADE,
        height: 48.0,
    };
    c.closing_building(
        v(-30.0, 0.0, STREET_END),
        v(30.0, lit.height, STREET_END - 20.0),
        lit,
        (FACADE - ROAD_HALF, FACADE + ROAD_HALF),
    );
    emitter_mesh(&mut c.b, "lamps", &c.lamps);
    let eye = v(1.2, 1.7, 36.0);
    c.b.camera(
        50f32.to_radians(),
        look_at(eye, v(0.0, 4.0, -100.0), Vec3::Y),
    );
    c.b
}
