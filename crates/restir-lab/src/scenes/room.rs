//! [`TestSceneKind::Room`](super::TestSceneKind::Room): one slab-walled room.

use std::f32::consts::PI;

use glam::{Mat4, Quat, Vec2, Vec3};
use restir_scene::generate::hue;

use super::limits::{FEATURES, SLAB};
use super::state::{trs, Gen, Slot, Surface};

/// Heights of the wall slots: gadgets stay above furniture (1 m) and below the ceiling.
fn wall_slot(surface: Surface, centre: f32, width: f32, ceiling: f32) -> Slot {
    Slot {
        surface,
        centre,
        width,
        low: 1.05,
        high: ceiling - 0.3,
    }
}

/// [`TestSceneKind::Room`](super::TestSceneKind::Room).
pub(super) fn room(g: &mut Gen) {
    let v = Vec3::new;
    let w = g.rng.uniform(4.0, 7.5);
    let d = g.rng.uniform(4.0, 7.5);
    let h = g.rng.uniform(2.5, 3.4);
    g.place_world(0.5 * v(w, h, d).length() + 3.0);
    let hw = 0.5 * w;
    let forced = g.seed % FEATURES;
    let mut on: Vec<bool> = (0..FEATURES).map(|k| g.feature(k, 0.45)).collect();
    if !(on[0] || on[7] || on[8]) {
        on[0] = true;
    }
    let front_wall = on[8];
    let window = on[7];

    // Reflectors.
    let y = g.rng.uniform(0.45, 0.75);
    let wall = g.albedo(y, 0.3);
    let wall_m = g.diffuse("wall", wall);
    let side_m = if g.rng.chance(0.5) {
        let c = g.albedo(0.4, 0.8);
        g.diffuse("side_wall", c)
    } else {
        wall_m
    };
    let y = g.rng.uniform(0.25, 0.5);
    let floor_c = g.albedo(y, 0.4);
    let floor_m = g.diffuse("floor", floor_c);
    let y = g.rng.uniform(0.6, 0.8);
    let ceiling_m = g.diffuse("ceiling", Vec3::splat(y));
    let zf = if front_wall { SLAB } else { 0.0 };
    let t = SLAB;
    g.slab("floor", v(-hw - t, -t, -d - t), v(hw + t, 0.0, zf), floor_m);
    g.slab(
        "ceiling",
        v(-hw - t, h, -d - t),
        v(hw + t, h + t, zf),
        ceiling_m,
    );
    g.slab("back_wall", v(-hw, 0.0, -d - t), v(hw, h, -d), wall_m);
    g.slab("right_wall", v(hw, 0.0, -d - t), v(hw + t, h, zf), side_m);
    // The left wall, maybe with a window (four slabs around the opening).
    let (win_z, win_w, sill, win_h) = (
        -d * g.rng.uniform(0.3, 0.6),
        g.rng.uniform(0.8, 1.5),
        g.rng.uniform(0.8, 1.1),
        g.rng.uniform(0.8, 1.2).min(h - 1.5),
    );
    if window {
        let (z0, z1) = (win_z - 0.5 * win_w, win_z + 0.5 * win_w);
        let (x0, x1) = (-hw - t, -hw);
        g.slab("left_wall", v(x0, 0.0, -d - t), v(x1, sill, zf), side_m);
        g.slab(
            "left_wall",
            v(x0, sill + win_h, -d - t),
            v(x1, h, zf),
            side_m,
        );
        g.slab(
            "left_wall",
            v(x0, sill, -d - t),
            v(x1, sill + win_h, z0),
            side_m,
        );
        g.slab(
            "left_wall",
            v(x0, sill, z1),
            v(x1, sill + win_h, zf),
            side_m,
        );
    } else {
        g.slab("left_wall", v(-hw - t, 0.0, -d - t), v(-hw, h, zf), side_m);
    }
    if front_wall {
        // A door behind the camera.
        let door_x = g.rng.uniform(-0.3, 0.3) * w;
        let (x0, x1, top) = (door_x - 0.5, door_x + 0.5, 2.1f32.min(h - 0.2));
        g.slab("front_wall", v(-hw, 0.0, 0.0), v(x0, h, t), wall_m);
        g.slab("front_wall", v(x1, 0.0, 0.0), v(hw, h, t), wall_m);
        g.slab("front_wall", v(x0, top, 0.0), v(x1, h, t), wall_m);
    }

    // Furniture in the middle of the floor, 1.3 m clear of the back and side walls (where
    // the floor gadgets go): one piece per cell of a 2 x 2 grid, each within `r` of its
    // cell's centre.
    let furniture_m = {
        let c = g.albedo(0.45, 0.6);
        g.diffuse("furniture", c)
    };
    let (cx, cz) = (0.25 * (w - 2.6), 0.25 * (d - 1.8));
    let r = 0.9 * cx.min(cz);
    for k in 0..4 {
        let centre = v(
            if k % 2 == 0 { -cx } else { cx },
            0.0,
            -0.5 - cz * if k < 2 { 1.0 } else { 3.0 },
        );
        match (k, g.rng.index(4)) {
            (0, _) | (_, 0) => table(g, centre, r, furniture_m),
            (_, 1) => {
                let size = v(
                    2.0 * r * g.rng.uniform(0.4, 0.7),
                    g.rng.uniform(0.3, 0.9),
                    2.0 * r * g.rng.uniform(0.4, 0.7),
                );
                let yaw = Quat::from_rotation_y(g.rng.uniform(0.0, PI));
                g.cube(
                    "box",
                    centre + Vec3::Y * (0.5 * size.y),
                    yaw,
                    size,
                    furniture_m,
                );
            }
            (_, 2) => {
                // A free-standing double-sided partition (its bottom edge on the floor).
                let size = Vec2::new(2.0 * r * g.rng.uniform(0.6, 1.0), g.rng.uniform(0.6, 1.0));
                let yaw = g.rng.uniform(0.0, PI);
                let textured = g.rng.chance(0.5);
                let c = g.albedo(0.5, 0.5);
                let m = g.reflector("partition", c, true, textured);
                let normal = v(yaw.cos(), 0.0, yaw.sin());
                let normals = g.rng.chance(0.5);
                let centre = centre + Vec3::Y * (0.5 * size.y);
                g.rect(
                    "partition",
                    centre,
                    normal,
                    Vec3::Y,
                    size,
                    m,
                    normals,
                    textured,
                );
            }
            _ => {}
        }
    }
    // A rug (base-colour textured, one-sided) most of the time.
    if g.rng.chance(0.6) {
        let c = g.albedo(0.5, 0.5);
        let m = g.reflector("rug", c, false, true);
        let size = Vec2::new(0.4 * w, 0.3 * d);
        let centre = v(0.0, 0.003, -0.5 * d);
        g.rect("rug", centre, Vec3::Y, Vec3::NEG_Z, size, m, true, true);
    }
    let poster = g.rng.chance(0.6);

    // Wall slots, shuffled: three on the back wall, two on each side wall (none on the left
    // one when it has the window, the front right one only now and then with a front wall).
    let back = Surface {
        point: v(0.0, 0.0, -d),
        normal: Vec3::Z,
        along: Vec3::X,
    };
    let left = Surface {
        point: v(-hw, 0.0, -0.5 * d),
        normal: Vec3::X,
        along: Vec3::NEG_Z,
    };
    let right = Surface {
        point: v(hw, 0.0, -0.5 * d),
        normal: Vec3::NEG_X,
        along: Vec3::Z,
    };
    let ceiling = Surface {
        point: v(0.0, h, -0.5 * d),
        normal: Vec3::NEG_Y,
        along: Vec3::X,
    };
    let mut slots = vec![
        wall_slot(back, -w / 3.0, w / 3.0, h),
        wall_slot(back, 0.0, w / 3.0, h),
        wall_slot(back, w / 3.0, w / 3.0, h),
        wall_slot(right, -0.25 * d, 0.5 * d, h),
    ];
    if !window {
        slots.push(wall_slot(left, 0.25 * d, 0.5 * d, h));
        slots.push(wall_slot(left, -0.25 * d, 0.5 * d, h));
    }
    if !front_wall || g.rng.chance(0.5) {
        slots.push(wall_slot(right, 0.25 * d, 0.5 * d, h));
    }
    for k in (1..slots.len()).rev() {
        let j = g.rng.index(k + 1);
        slots.swap(k, j);
    }

    // The light budget: total luminance power ~ E x the room's inner area, shared by the
    // ceiling lights and punctual lights (weight 3 each) and the gadgets (weight 1).
    let area = 2.0 * (w * d + w * h + d * h);
    let total = g.rng.uniform(0.5, 1.0) * area;
    // The forced gadget first, so that running out of slots never drops it.
    let mut gadgets: Vec<u64> = (1..7).filter(|&k| on[k as usize]).collect();
    if let Some(i) = gadgets.iter().position(|&k| k == forced) {
        gadgets.swap(0, i);
    }
    gadgets.truncate(slots.len() - poster as usize);
    let weight =
        3.0 * (on[0] as usize + on[7] as usize + on[8] as usize) as f32 + gadgets.len() as f32;
    let share = total / weight;

    let mut keep_out = None;
    if on[0] {
        let size = v(
            g.rng.uniform(0.6, (0.45 * w).min(2.5)),
            g.rng.uniform(0.6, (0.45 * d).min(2.0)),
            g.rng.uniform(0.03, 0.1),
        );
        let (a, b) = (
            g.rng.uniform(-0.15, 0.15) * w,
            g.rng.uniform(-0.15, 0.15) * d,
        );
        // On the ceiling: along +x, up = (-y) x (+x) = +z.
        g.thin_box(ceiling, a, b, size, 3.0 * share);
        keep_out = Some((
            Vec2::new(a, b - 0.5 * d),
            0.5 * Vec2::new(size.x, size.y) + 0.15,
        ));
    }
    if on[8] {
        let centre = v(0.0, h, -0.5 * d);
        let half = Vec2::new(0.35 * w, 0.35 * d);
        g.downlights(centre, half, keep_out, 3.0 * share);
    }
    for &k in &gadgets {
        let slot = slots.pop().expect("one slot per gadget");
        g.gadget(k, slot, share);
    }
    if let Some(slot) = slots.pop().filter(|_| poster) {
        let c = g.albedo(0.5, 0.8);
        let m = g.reflector("poster", c, false, true);
        let size = Vec2::new(0.5 * slot.width, 0.7);
        let centre = slot.surface.at(slot.centre, 1.7, 0.005);
        let s = slot.surface;
        g.rect("poster", centre, s.normal, s.up(), size, m, false, true);
    }
    if on[7] {
        // A point light and a spot under the ceiling (below any ceiling light), the sun
        // through the window.
        let c = g.light_colour(0.4);
        let p = v(
            g.rng.uniform(-0.3, 0.3) * w,
            h - 0.4,
            -g.rng.uniform(0.3, 0.7) * d,
        );
        g.point_light(p, c, 1.5 * share / (4.0 * PI));
        let c = g.light_colour(0.6);
        let p = v(g.rng.uniform(-0.3, 0.3) * w, h - 0.4, -0.5 * d);
        let target = v(
            g.rng.uniform(-0.2, 0.2) * w,
            0.0,
            -g.rng.uniform(0.3, 0.7) * d,
        );
        g.spot_light(p, (target - p).normalize(), c, 1.5 * share / PI);
        let dir = v(1.0, -g.rng.uniform(0.5, 1.0), g.rng.uniform(-0.4, 0.4)).normalize();
        let c = hue(g.rng.uniform(0.08, 0.14), 0.3);
        let e = g.rng.uniform(1.5, 4.0);
        g.directional_light(dir, c, e);
    }

    // The camera at the front, at eye height, looking at the back wall.
    let eye = if front_wall {
        v(g.rng.uniform(-0.2, 0.2) * w, g.rng.uniform(1.2, 1.7), -0.3)
    } else {
        v(
            g.rng.uniform(-0.2, 0.2) * w,
            g.rng.uniform(1.1, 1.8),
            g.rng.uniform(0.3, 1.5),
        )
    };
    // Half-way between the back wall and a gadget (the forced one when it is there).
    let wall_point = v(g.rng.uniform(-0.2, 0.2) * w, g.rng.uniform(0.8, 1.4), -d);
    let target = match g.focus.len() {
        0 => wall_point,
        n => {
            // The ceiling box (feature 0) comes first, then the gadgets, the forced one first.
            let k = match forced {
                0 if on[0] => 0,
                1..=6 if gadgets.first() == Some(&forced) => on[0] as usize,
                _ => g.rng.index(n),
            };
            wall_point.lerp(g.focus[k], 0.6)
        }
    };
    let yfov = g.rng.uniform(50.0, 70.0).to_radians();
    g.camera(eye, target, yfov);
}

/// A table within `r` of the floor point `at`: a node there (turned, maybe mirrored)
/// holding the top and four legs (the shared cube mesh of `m`, non-uniformly scaled).
fn table(g: &mut Gen, at: Vec3, r: f32, m: u32) {
    let yaw = Quat::from_rotation_y(g.rng.uniform(0.0, PI));
    let mirror = if g.rng.chance(0.4) { -1.0 } else { 1.0 };
    let local =
        Mat4::from_rotation_translation(yaw, at) * Mat4::from_scale(Vec3::new(mirror, 1.0, 1.0));
    let name = g.name("table");
    let parent = g.top(&name, None, local);
    // Half sides (lx + 0.05, lz + 0.05) with a diagonal of at most r.
    let (lx, lz, height) = (
        r * g.rng.uniform(0.6, 0.75) - 0.05,
        r * g.rng.uniform(0.4, 0.6) - 0.05,
        g.rng.uniform(0.6, 0.8),
    );
    let top = trs(
        Vec3::new(0.0, height - 0.025, 0.0),
        Quat::IDENTITY,
        Vec3::new(2.0 * lx + 0.1, 0.05, 2.0 * lz + 0.1),
    );
    g.cube_node(Some(parent), "table_top", top, m);
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let leg = trs(
            Vec3::new(sx * lx, 0.5 * (height - 0.05), sz * lz),
            Quat::IDENTITY,
            Vec3::new(0.05, height - 0.05, 0.05),
        );
        g.cube_node(Some(parent), "table_leg", leg, m);
    }
}
