//! [`TestSceneKind::City`](super::TestSceneKind::City): city blocks at night; also the
//! facades, windows and city lights that the gallery of
//! [`TestSceneKind::Mixed`](super::TestSceneKind::Mixed) shares.

use glam::{Mat4, Quat, Vec2, Vec3};

use super::density::{self, Density, PLANNED_LIT};
use super::facade::Facade;
use super::state::{yaw_to, Gen};
use super::{CITY_EMISSIVE_BUDGET, FEATURES};
use crate::generate::hue;

/// The city's windows stop at its emissive budget ([`CITY_EMISSIVE_BUDGET`], or a density
/// city's guard) less [`WINDOW_RESERVE`] triangles, its shop fronts, uplights, signs and
/// downlights at the budget less [`LAMP_RESERVE`] (the street lamps come last).
const WINDOW_RESERVE: usize = 3000;
const LAMP_RESERVE: usize = 800;

/// How a facade's windows are laid out.
#[derive(Clone, Copy, Debug)]
pub(super) struct WindowStyle {
    pub(super) floor_height: f32,
    pub(super) spacing: f32,
    pub(super) size: Vec2,
    pub(super) lit: f32,
    /// Where the windows start (above the shop floor).
    pub(super) first: f32,
}

/// Lit windows on `f`, one-sided quads facing out 1-5% of their size in front of it, each a
/// random material of `palette`, until the scene reaches `budget` emissive triangles.
pub(super) fn windows(
    g: &mut Gen,
    f: &Facade,
    style: &WindowStyle,
    palette: &[(u32, bool)],
    budget: usize,
) {
    let n = density::window_columns(f.width, style.spacing);
    if n == 0 {
        return;
    }
    let t0 = 0.5 * (f.width - (n as f32 - 1.0) * style.spacing);
    let mut y = style.first + 0.5 * style.floor_height;
    while y + 0.5 * style.size.y < f.height - 0.5 {
        for i in 0..n {
            if !g.rng.chance(style.lit) || g.emissive_triangles + 2 > budget {
                continue;
            }
            let (m, textured) = palette[g.rng.index(palette.len())];
            let gap = g.gap(style.size.max_element());
            let centre = f.at(t0 + i as f32 * style.spacing, y, gap);
            g.emitter_rect("window", centre, f.normal, Vec3::Y, style.size, m, textured);
        }
        y += style.floor_height;
    }
}

/// The emitter materials of a city or gallery: windows (some emissive-textured when
/// `textured`), shop fronts, street lamps, uplights, signs, downlights.
pub(super) struct CityLights {
    pub(super) windows: Vec<(u32, bool)>,
    pub(super) shops: Vec<u32>,
    pub(super) lamp: u32,
    pub(super) uplight: u32,
    pub(super) sign: u32,
    pub(super) downlight: u32,
}

impl CityLights {
    /// The windows' luminances are within a factor 2 of `window_luminance` (more for
    /// textured ones, which the checker darkens), the street lamps' `lamp_luminance`.
    pub(super) fn new(
        g: &mut Gen,
        textured: bool,
        window_luminance: f32,
        lamp_luminance: f32,
    ) -> Self {
        let windows = (0..g.rng.index(6) + 3)
            .map(|k| {
                let colour = hue(g.rng.uniform(0.04, 0.16), g.rng.uniform(0.1, 0.6));
                let tex = textured && k % 2 == 0;
                let lum =
                    window_luminance * g.rng.log_uniform(0.5, 2.0) * if tex { 1.8 } else { 1.0 };
                (g.emitter("window", colour, lum, tex), tex)
            })
            .collect();
        let shops = (0..3)
            .map(|_| {
                let colour = g.light_colour(0.5);
                let lum = g.rng.log_uniform(4.0, 12.0);
                g.emitter("shop", colour, lum, false)
            })
            .collect();
        let c = hue(g.rng.uniform(0.06, 0.14), g.rng.uniform(0.1, 0.5));
        let lamp = g.emitter("street_lamp", c, lamp_luminance, false);
        let c = g.light_colour(0.8);
        let lum = g.rng.log_uniform(40.0, 150.0);
        let uplight = g.emitter("uplight", c, lum, false);
        let c = g.light_colour(0.9);
        let lum = g.rng.log_uniform(5.0, 20.0);
        let sign = g.emitter("sign", c, lum, false);
        let c = g.light_colour(0.3);
        let lum = g.rng.log_uniform(20.0, 60.0);
        let downlight = g.emitter("downlight", c, lum, false);
        Self {
            windows,
            shops,
            lamp,
            uplight,
            sign,
            downlight,
        }
    }
}

/// What a city building's street facades get besides windows.
#[derive(Clone, Copy, Debug)]
struct Storefront {
    /// The shop fronts' bottom edge (the ground or the sidewalk slab's top).
    base: f32,
    uplights: bool,
    signs: bool,
    canopies: bool,
    /// The city's emissive budget (triangles).
    budget: usize,
}

/// Shop fronts (standing on `base`), and as asked uplights, a sign and canopies with
/// downlights, along the ground floor of `f`.
fn storefront(g: &mut Gen, f: &Facade, lights: &CityLights, front: Storefront, stone: u32) {
    let bays = (f.width / 5.0).floor().max(1.0) as usize;
    let bay = f.width / bays as f32;
    let budget = front.budget - LAMP_RESERVE;
    for k in 0..bays {
        if g.emissive_triangles + 6 > budget {
            return;
        }
        let t = (k as f32 + 0.5) * bay;
        if g.rng.chance(0.7) {
            let m = lights.shops[g.rng.index(lights.shops.len())];
            let size = Vec2::new(bay * g.rng.uniform(0.5, 0.8), g.rng.uniform(1.8, 2.8));
            let gap = g.gap(size.max_element());
            let centre = f.at(t, front.base + 0.5 * size.y, gap);
            g.emitter_rect("shop", centre, f.normal, Vec3::Y, size, m, false);
            if front.canopies && g.rng.chance(0.6) {
                // A slab over the shop front, a downlight under it facing the sidewalk.
                let depth = g.rng.uniform(0.8, 1.5);
                let y = front.base + size.y + 0.3;
                let a = f.at(t - 0.5 * size.x, y, 0.0);
                let b = f.at(t + 0.5 * size.x, y + 0.12, depth);
                g.slab("canopy", a.min(b), a.max(b), stone);
                let side = Vec2::new(0.6 * size.x, 0.3 * depth);
                let gap = g.gap(side.max_element());
                let centre = f.at(t, y - gap, 0.5 * depth);
                g.emitter_rect(
                    "downlight",
                    centre,
                    Vec3::NEG_Y,
                    f.normal,
                    side,
                    lights.downlight,
                    false,
                );
            }
        }
        if front.uplights && g.rng.chance(0.6) {
            let side = g.rng.uniform(0.15, 0.3);
            let gap = g.gap(side);
            let centre = f.at(
                k as f32 * bay + 0.2,
                front.base + gap,
                g.rng.uniform(0.3, 0.6),
            );
            g.emitter_rect(
                "uplight",
                centre,
                Vec3::Y,
                f.normal,
                Vec2::splat(side),
                lights.uplight,
                false,
            );
        }
    }
    if front.signs && f.width > 4.0 && g.rng.chance(0.6) && g.emissive_triangles + 2 <= budget {
        // A sign light facing the wall: its halo on the facade.
        let size = Vec2::new(
            g.rng.uniform(1.5, 3.0).min(0.6 * f.width),
            g.rng.uniform(0.3, 0.7),
        );
        let gap = g.gap(size.max_element());
        let centre = f.at(0.5 * f.width, front.base + 3.3 + 0.5 * size.y, gap);
        g.emitter_rect("sign", centre, -f.normal, Vec3::Y, size, lights.sign, false);
    }
}

/// A building lot: the building's box and its street-facing facades.
struct Lot {
    lo: Vec3,
    hi: Vec3,
    material: u32,
    facades: Vec<Facade>,
}

/// Draws lot (`a`, `c`) of the `lots` grid of the block at (`bx`, `bz`), `size` its lots'
/// sides: setbacks from the streets, height and facade material.
#[allow(clippy::too_many_arguments)]
fn draw_lot(
    g: &mut Gen,
    (bx, bz): (f32, f32),
    (a, c): (usize, usize),
    (lots_x, lots_z): (usize, usize),
    size: Vec2,
    heights: (f32, f32),
    facade_ms: &[u32],
) -> Lot {
    let v = Vec3::new;
    let (lw, ld) = (size.x, size.y);
    let setback = g.rng.uniform(1.5, 3.0);
    let inner = 0.6;
    // Street sides keep the setback (the sidewalk), inner sides a narrow gap.
    let xa = bx + a as f32 * lw + if a == 0 { setback } else { inner };
    let xb = bx + (a + 1) as f32 * lw - if a + 1 == lots_x { setback } else { inner };
    let za = bz + c as f32 * ld + if c == 0 { setback } else { inner };
    let zb = bz + (c + 1) as f32 * ld - if c + 1 == lots_z { setback } else { inner };
    let height = g.rng.log_uniform(heights.0, heights.1);
    let material = facade_ms[g.rng.index(facade_ms.len())];
    // The street-facing facades (origin at the left end seen from outside).
    let mut sides = Vec::new();
    if a == 0 {
        sides.push((v(xa, 0.0, za), Vec3::Z, Vec3::NEG_X, zb - za));
    }
    if a + 1 == lots_x {
        sides.push((v(xb, 0.0, zb), Vec3::NEG_Z, Vec3::X, zb - za));
    }
    if c == 0 {
        sides.push((v(xb, 0.0, za), Vec3::NEG_X, Vec3::NEG_Z, xb - xa));
    }
    if c + 1 == lots_z {
        sides.push((v(xa, 0.0, zb), Vec3::X, Vec3::Z, xb - xa));
    }
    let facades = sides
        .into_iter()
        .map(|(origin, along, normal, width)| Facade {
            origin,
            along,
            normal,
            width,
            height,
        })
        .collect();
    Lot {
        lo: v(xa, 0.0, za),
        hi: v(xb, height, zb),
        material,
        facades,
    }
}

/// The building of `lot`, its windows and its shop fronts.
fn build_lot(
    g: &mut Gen,
    lot: &Lot,
    style: &WindowStyle,
    lights: &CityLights,
    front: Storefront,
    stone: u32,
) {
    g.slab("building", lot.lo, lot.hi, lot.material);
    for f in &lot.facades {
        windows(g, f, style, &lights.windows, front.budget - WINDOW_RESERVE);
        storefront(g, f, lights, front, stone);
    }
}

/// [`TestSceneKind::City`](super::TestSceneKind::City); with `emitters`, a city of about
/// that many emissive quads ([`density`]).
pub(super) fn city(g: &mut Gen, emitters: Option<usize>) {
    let v = Vec3::new;
    let nx = 1 + g.rng.index(3);
    let nz = 1 + g.rng.index(3);
    let block = g.rng.uniform(18.0, 34.0);
    let street = g.rng.uniform(8.0, 14.0);
    let density = emitters.map(|n| Density::plan(g, n, block, street));
    let (nx, nz) = density.map_or((nx, nz), |d| (d.nx, d.nz));
    let heights = density.map_or((6.0, 45.0), |d| (d.min_height, d.max_height));
    let budget = density.map_or(CITY_EMISSIVE_BUDGET, |d| d.budget());
    let pitch = block + street;
    let (ex, ez) = (nx as f32 * pitch - street, nz as f32 * pitch - street);
    let max_height = heights.1;
    g.place_world(0.5 * v(ex + 2.0 * street, 0.0, ez + 2.0 * street).length() + max_height);
    // The moon (1) more often than the others: it lights what the lamps leave dark.
    let on: Vec<bool> = (0..FEATURES)
        .map(|k| g.feature(k, if k == 1 { 0.6 } else { 0.4 }))
        .collect();
    // Seed 6 (mod 9) is sparse even when dense was drawn too.
    let sparse = on[6] && (!on[5] || g.seed % FEATURES == 6);
    let dense = on[5] && !sparse;
    let style_spacing = if dense {
        g.rng.uniform(1.2, 1.8)
    } else if sparse {
        g.rng.uniform(2.8, 4.0)
    } else {
        g.rng.uniform(1.6, 3.0)
    };
    let lit = if dense {
        g.rng.uniform(0.6, 0.9)
    } else if sparse {
        g.rng.uniform(0.15, 0.35)
    } else {
        g.rng.uniform(0.3, 0.7)
    };
    let floor_height = g.rng.uniform(2.8, 3.8);
    // A density city has its own window style; its lit share is set once its lots are drawn.
    let (style_spacing, lit, floor_height) = match density {
        Some(d) => (d.spacing, PLANNED_LIT, d.floor_height),
        None => (style_spacing, lit, floor_height),
    };
    let kerb = if on[2] { g.rng.uniform(0.1, 0.2) } else { 0.0 };
    // Street lamps: ground irradiance ~ L A / h^2 under them, A ~ 0.1 m^2, h ~ 6 m.
    let window_size = Vec2::new(
        style_spacing * g.rng.uniform(0.4, 0.7),
        floor_height * g.rng.uniform(0.35, 0.6),
    );
    // The windows' luminance makes a facade's mean radiance 0.15-0.4 whatever the density.
    let fill = window_size.x * window_size.y / (style_spacing * floor_height) * lit;
    let window_lum = g.rng.uniform(0.15, 0.4) / fill;
    let lamp_lum = g.rng.log_uniform(500.0, 1500.0);
    let lights = CityLights::new(g, on[0], window_lum, lamp_lum);
    let y = g.rng.uniform(0.2, 0.35);
    let ground_c = g.albedo(y, 0.1);
    let ground_m = g.reflector("ground", ground_c, false, on[8]);
    let walk_c = g.albedo(0.45, 0.1);
    let walk_m = g.diffuse("sidewalk", walk_c);
    let stone_c = g.albedo(0.5, 0.2);
    let stone_m = g.diffuse("stone", stone_c);
    let metal_m = g.diffuse("lamp_post", v(0.25, 0.26, 0.28));
    let facade_ms: Vec<u32> = (0..4)
        .map(|_| {
            let y = g.rng.uniform(0.3, 0.6);
            let c = g.albedo(y, 0.5);
            g.diffuse("facade", c)
        })
        .collect();

    let x0 = -0.5 * ex;
    let z0 = -0.5 * ez;
    let margin = street + 20.0;
    let normals = g.rng.chance(0.5);
    let ground_size = Vec2::new(ex + 2.0 * margin, ez + 2.0 * margin);
    let ground_centre = Vec3::ZERO;
    g.rect(
        "ground",
        ground_centre,
        Vec3::Y,
        Vec3::NEG_Z,
        ground_size,
        ground_m,
        normals,
        on[8],
    );
    let front = Storefront {
        base: kerb,
        uplights: on[3],
        signs: on[4],
        canopies: on[7],
        budget,
    };
    let mut style = WindowStyle {
        floor_height,
        spacing: style_spacing,
        size: window_size,
        lit,
        first: kerb + 4.0,
    };
    // A density city draws every lot before building any (the lit share needs them all).
    let mut drawn = Vec::new();
    for i in 0..nx {
        for k in 0..nz {
            let bx = x0 + i as f32 * pitch;
            let bz = z0 + k as f32 * pitch;
            if kerb > 0.0 {
                g.slab(
                    "sidewalk",
                    v(bx, 0.0, bz),
                    v(bx + block, kerb, bz + block),
                    walk_m,
                );
            }
            let lots = (1 + g.rng.index(2), 1 + g.rng.index(2));
            let size = Vec2::new(block / lots.0 as f32, block / lots.1 as f32);
            for a in 0..lots.0 {
                for c in 0..lots.1 {
                    let lot = draw_lot(g, (bx, bz), (a, c), lots, size, heights, &facade_ms);
                    match density {
                        Some(_) => drawn.push(lot),
                        None => build_lot(g, &lot, &style, &lights, front, stone_m),
                    }
                }
            }
        }
    }
    if let Some(d) = density {
        let facades: Vec<Facade> = drawn.iter().flat_map(|l| l.facades.clone()).collect();
        let others = facades
            .iter()
            .map(|f| {
                density::storefront_quads(f.width, front.uplights, front.signs, front.canopies)
            })
            .sum::<f32>()
            + density::expected_lamps(nx, nz, ex, ez);
        style.lit = d.lit(&facades, style.first, style.size.y, others);
        for lot in &drawn {
            build_lot(g, lot, &style, &lights, front, stone_m);
        }
    }
    // Street lamps along the streets between and around the blocks (x-running streets at
    // z = z0 - street/2 + k pitch, z-running ones likewise), every 12-20 m on each side,
    // the sides staggered; one side's heads mirrored.
    let lamp_spacing = g.rng.uniform(12.0, 20.0);
    let post_h = g.rng.uniform(5.0, 7.0);
    let reach = g.rng.uniform(0.8, 1.6);
    for dir in 0..2 {
        let (count, length) = if dir == 0 { (nz + 1, ex) } else { (nx + 1, ez) };
        for k in 0..count {
            let across = if dir == 0 { z0 } else { x0 } - 0.5 * street + k as f32 * pitch;
            let n = (length / lamp_spacing).floor().max(1.0) as usize;
            for j in 0..n {
                for side in [1.0, -1.0] {
                    let t = j as f32 + if side > 0.0 { 0.25 } else { 0.75 };
                    let along = if dir == 0 { x0 } else { z0 } + t * length / n as f32;
                    let offset = side * (0.5 * street - 0.6);
                    let (p, arm) = if dir == 0 {
                        (v(along, 0.0, across + offset), v(0.0, 0.0, -side))
                    } else {
                        (v(across + offset, 0.0, along), v(-side, 0.0, 0.0))
                    };
                    lamp_post(g, p, arm, post_h, reach, side < 0.0, &lights, metal_m);
                }
            }
        }
    }
    if on[1] {
        let dir = v(g.rng.uniform(-0.5, 0.5), -1.0, g.rng.uniform(-0.5, 0.5)).normalize();
        let c = hue(0.6, 0.2);
        let e = g.rng.uniform(0.3, 0.8);
        g.directional_light(dir, c, e);
        for _ in 0..3 {
            let c = g.light_colour(0.5);
            let p = v(
                g.rng.uniform(-0.5, 0.5) * ex,
                g.rng.uniform(2.5, 4.0),
                z0 - 0.5 * street,
            );
            let i = g.rng.uniform(5.0, 15.0);
            g.point_light(p, c, i);
        }
    }
    // The camera: in a street running along x (an inner one, between two rows of blocks,
    // most of the time when there is one), 5-20 m beyond the city's end, looking down the
    // street at a point up to a quarter of the city past its middle: at eye height, or from
    // 15-35 degrees above that point (at most 40 m up).
    let k = if nz > 1 && g.rng.chance(0.7) {
        1 + g.rng.index(nz - 1)
    } else {
        g.rng.index(nz + 1)
    };
    let street_z = z0 - 0.5 * street + k as f32 * pitch;
    let end = if g.rng.chance(0.5) { -1.0 } else { 1.0 };
    let x_target = -end * g.rng.uniform(0.0, 0.25) * ex;
    let x_eye = end * (0.5 * ex + g.rng.uniform(5.0, 20.0));
    let side = g.rng.uniform(-0.25, 0.25) * street;
    let (eye_y, target_y) = if g.rng.chance(0.4) {
        (g.rng.uniform(1.6, 3.0), g.rng.uniform(1.0, 4.0))
    } else {
        let up = g.rng.uniform(15f32, 35.0).to_radians().tan();
        ((up * (x_eye - x_target).abs()).min(40.0), 0.0)
    };
    let eye = v(x_eye, eye_y, street_z + side);
    let target = v(x_target, target_y, street_z - 0.5 * side);
    let yfov = g.rng.uniform(45.0, 65.0).to_radians();
    g.camera(eye, target, yfov);
}

/// A street lamp at the ground point `at`: a post (a scaled cube) and a lamp head
/// ([`Gen::fixture`]) at its top whose arm runs along `arm` (horizontal, unit).
#[allow(clippy::too_many_arguments)]
fn lamp_post(
    g: &mut Gen,
    at: Vec3,
    arm: Vec3,
    height: f32,
    reach: f32,
    mirrored: bool,
    lights: &CityLights,
    metal: u32,
) {
    g.cube(
        "post",
        at + Vec3::Y * (0.5 * height),
        Quat::IDENTITY,
        Vec3::new(0.14, height, 0.14),
        metal,
    );
    // The fixture's +x runs along `arm`; a mirrored fixture runs along its -x, so turn it
    // the other way.
    let x = if mirrored { -arm } else { arm };
    let rotation = yaw_to(x);
    let anchor = Mat4::from_rotation_translation(rotation, at + Vec3::Y * (height - 0.05));
    g.fixture(anchor, mirrored, reach, lights.lamp, metal);
}
