//! [`TestSceneKind::Mixed`](super::TestSceneKind::Mixed): a gallery of bays.

use std::f32::consts::PI;

use glam::{Mat4, Vec2, Vec3};

use super::city::{windows, CityLights, WindowStyle};
use super::facade::Facade;
use super::state::{yaw_to, Gen, Slot, Surface};
use super::{CITY_EMISSIVE_BUDGET, FEATURES, SLAB};

/// [`TestSceneKind::Mixed`](super::TestSceneKind::Mixed).
pub(super) fn mixed(g: &mut Gen) {
    let v = Vec3::new;
    let bays = 3 + g.rng.index(4);
    let bw = g.rng.uniform(2.2, 3.2);
    let bd = g.rng.uniform(1.5, 2.5);
    let bh = g.rng.uniform(2.4, 3.0);
    let width = bays as f32 * bw;
    g.place_world(0.5 * v(width + 20.0, 15.0, bd + 30.0).length());
    let hx = 0.5 * width;
    let t = SLAB;

    let y = g.rng.uniform(0.25, 0.45);
    let ground_c = g.albedo(y, 0.3);
    let textured_ground = g.rng.chance(0.5);
    let ground_m = g.reflector("ground", ground_c, false, textured_ground);
    let y = g.rng.uniform(0.45, 0.7);
    let wall_c = g.albedo(y, 0.3);
    let wall_m = g.diffuse("bay_wall", wall_c);
    let divider_c = g.albedo(0.5, 0.6);
    let divider_m = g.diffuse("divider", divider_c);
    let y = g.rng.uniform(0.6, 0.8);
    let roof_m = g.diffuse("bay_ceiling", Vec3::splat(y));
    let metal_m = g.diffuse("fixture", v(0.3, 0.3, 0.32));
    let normals = g.rng.chance(0.5);
    g.rect(
        "ground",
        v(0.0, 0.0, -0.5 * bd),
        Vec3::Y,
        Vec3::NEG_Z,
        Vec2::new(width + 24.0, bd + 36.0),
        ground_m,
        normals,
        textured_ground,
    );
    // The back wall, the dividers, the ceilings.
    g.slab(
        "back_wall",
        v(-hx - t, 0.0, -bd - t),
        v(hx + t, bh + t, -bd),
        wall_m,
    );
    for k in 0..=bays {
        let x = -hx + k as f32 * bw;
        let (xa, xb) = if k == 0 {
            (x - t, x)
        } else if k == bays {
            (x, x + t)
        } else {
            (x - 0.5 * t, x + 0.5 * t)
        };
        g.slab("divider", v(xa, 0.0, -bd), v(xb, bh, 0.0), divider_m);
    }
    // Bay 0 always has a ceiling (it holds the forced gadget, maybe a ceiling one).
    let roofed: Vec<bool> = (0..bays).map(|k| g.rng.chance(0.7) || k == 0).collect();
    for (k, &r) in roofed.iter().enumerate() {
        if r {
            let x = -hx + k as f32 * bw;
            g.slab("bay_ceiling", v(x, bh, -bd), v(x + bw, bh + t, 0.0), roof_m);
        }
    }
    // A building behind the bays, its lit windows above them.
    let style = WindowStyle {
        floor_height: g.rng.uniform(2.8, 3.5),
        spacing: g.rng.uniform(1.4, 3.0),
        size: Vec2::new(g.rng.uniform(0.6, 1.0), g.rng.uniform(0.9, 1.5)),
        lit: g.rng.uniform(0.3, 0.8),
        first: bh + 0.5,
    };
    let fill = style.size.x * style.size.y / (style.spacing * style.floor_height) * style.lit;
    let window_lum = g.rng.uniform(0.15, 0.4) / fill;
    let textured = g.rng.chance(0.5);
    // The fixtures hang 2-3 m up: dimmer than street lamps.
    let lamp_lum = g.rng.log_uniform(30.0, 100.0);
    let lights = CityLights::new(g, textured, window_lum, lamp_lum);
    let bld_h = g.rng.uniform(8.0, 15.0);
    let bld_z = -bd - t - g.rng.uniform(4.0, 8.0);
    let facade_c = g.albedo(0.45, 0.5);
    let facade_m = g.diffuse("facade", facade_c);
    let bld_w = width + g.rng.uniform(2.0, 8.0);
    g.slab(
        "building",
        v(-0.5 * bld_w, 0.0, bld_z - 10.0),
        v(0.5 * bld_w, bld_h, bld_z),
        facade_m,
    );
    let f = Facade {
        origin: v(-0.5 * bld_w, 0.0, bld_z),
        along: Vec3::X,
        normal: Vec3::Z,
        width: bld_w,
        height: bld_h,
    };
    windows(g, &f, &style, &lights.windows, CITY_EMISSIVE_BUDGET);

    // The gadgets: bay k gets gadget (forced + k step) % 9 on its back wall (step coprime
    // to 9, so the bays' gadgets differ), half of them a second one on their left divider
    // (one mounted on the wall: 1, 2, 3 or 6).
    let forced = g.seed % FEATURES;
    let step = [1, 2, 4, 5, 7, 8][g.rng.index(6)];
    let power = g.rng.uniform(2.0, 5.0) * bw * bh;
    let mut spot_done = false;
    for (k, &roof) in roofed.iter().enumerate() {
        let x0 = -hx + k as f32 * bw;
        let x = x0 + 0.5 * bw;
        let back = Surface {
            point: v(x, 0.0, -bd),
            normal: Vec3::Z,
            along: Vec3::X,
        };
        let ceiling = Surface {
            point: v(x, bh, -0.5 * bd),
            normal: Vec3::NEG_Y,
            along: Vec3::X,
        };
        let divider_face = if k == 0 { x0 } else { x0 + 0.5 * t };
        let side = Surface {
            point: v(divider_face, 0.0, -0.5 * bd),
            normal: Vec3::X,
            along: Vec3::NEG_Z,
        };
        let which = (forced + k as u64 * step) % FEATURES;
        let slot = Slot {
            surface: back,
            centre: 0.0,
            width: 0.9 * bw,
            low: 0.3,
            high: bh - 0.2,
        };
        match which {
            0 if roof => {
                let size = v(
                    g.rng.uniform(0.5, 0.7) * bw,
                    g.rng.uniform(0.3, 0.6) * bd,
                    g.rng.uniform(0.03, 0.1),
                );
                g.thin_box(ceiling, 0.0, 0.0, size, power);
            }
            7 if !spot_done => {
                let c = g.light_colour(0.6);
                let p = v(x, bh - 0.15, -0.5 * bd);
                let target = v(x + g.rng.uniform(-0.3, 0.3), 0.0, -0.6 * bd);
                g.spot_light(p, (target - p).normalize(), c, power / PI);
                let c = g.light_colour(0.5);
                g.point_light(v(x, 1.5, 0.8), c, power / (4.0 * PI));
                spot_done = true;
            }
            8 if roof => {
                let centre = v(x, bh, -0.5 * bd);
                g.downlights(centre, Vec2::new(0.35 * bw, 0.3 * bd), None, power);
            }
            0 | 8 => g.gadget(1, slot, power),
            7 => g.gadget(2, slot, power),
            w => g.gadget(w, slot, power),
        }
        if g.rng.chance(0.5) {
            // The front half of the divider, above the floor gadgets.
            let slot = Slot {
                surface: side,
                centre: -0.25 * bd,
                width: 0.45 * bd,
                low: 1.0,
                high: bh - 0.2,
            };
            let which = [1, 2, 3, 6][g.rng.index(4)];
            g.gadget(which, slot, 0.5 * power);
        }
    }
    // Wall-mounted fixtures on the dividers' fronts, arms reaching out of the bays, every
    // other one mirrored; all share one emitter mesh.
    let reach = g.rng.uniform(0.4, 0.8);
    let fixture_h = bh - g.rng.uniform(0.2, 0.6);
    for k in 0..=bays {
        // Always on the two dividers of bay 0 (in view), 60% of the time elsewhere.
        if !g.rng.chance(0.6) && k > 1 {
            continue;
        }
        let x = -hx + k as f32 * bw;
        let mirrored = k % 2 == 1;
        let arm = Vec3::Z;
        let dir = if mirrored { -arm } else { arm };
        let rotation = yaw_to(dir);
        let anchor = Mat4::from_rotation_translation(rotation, v(x, fixture_h, 0.0));
        g.fixture(anchor, mirrored, reach, lights.lamp, metal_m);
    }

    // A free-standing double-sided screen (maybe textured) beside the row, its bottom edge
    // on the ground, turned up to 30 degrees from facing the camera's side.
    let pw = g.rng.uniform(0.8, 1.8);
    let ph = g.rng.uniform(0.8, 1.6);
    let end = if g.rng.chance(0.5) { -1.0 } else { 1.0 };
    let yaw = g.rng.uniform(-0.5, 0.5);
    let centre = v(
        end * (hx + t + 0.3 + 0.5 * pw),
        0.5 * ph,
        g.rng.uniform(0.3, 1.5),
    );
    let textured = g.rng.chance(0.5);
    let c = g.albedo(0.55, 0.5);
    let m = g.reflector("screen", c, true, textured);
    let normals = g.rng.chance(0.5);
    let normal = v(yaw.sin(), 0.0, yaw.cos());
    g.rect(
        "screen",
        centre,
        normal,
        Vec3::Y,
        Vec2::new(pw, ph),
        m,
        normals,
        textured,
    );

    // The camera in front of the first one or two bays (bay 0 holds the forced gadget),
    // far enough to see them whole, a little above them or at eye height.
    let shown = (1 + g.rng.index(2)) as f32;
    let yfov = g.rng.uniform(50.0, 70.0).to_radians();
    let centre_x = -hx + 0.5 * shown * bw;
    let dist = (0.55 * shown * bw + 0.3) / (0.5 * yfov).tan() + g.rng.uniform(0.0, 1.0);
    let eye = v(
        centre_x + g.rng.uniform(-0.3, 0.3) * bw,
        g.rng.uniform(1.3, 2.5),
        dist,
    );
    let target = v(centre_x, g.rng.uniform(1.0, 1.4), -0.5 * bd);
    g.camera(eye, target, yfov);
}
