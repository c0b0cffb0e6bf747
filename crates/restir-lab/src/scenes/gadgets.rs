//! Emitter gadgets mounted on a surface (washers, panels, fins, thin boxes, floor
//! emitters, downlight grids, lamp fixtures): the [`Gen`] methods the rooms, bays and
//! streets place their emitters with.

use std::f32::consts::PI;

use glam::{Mat4, Quat, Vec2, Vec3};

use super::state::{frame, trs, Gen, Slot, Surface};

impl Gen {
    // Gadgets: emitters mounted on a surface (see [`Slot`]). `power` is the luminance power
    // (pi x area x luminance) the gadget emits.

    /// A quad facing the surface, a gap of 1-5% of its size in front of it.
    fn washer(&mut self, slot: Slot, power: f32) {
        let s = slot.surface;
        let w = (slot.width * self.rng.uniform(0.4, 0.8)).min(1.6);
        let size = Vec2::new(w, self.rng.uniform(0.25, 0.8).min(slot.high - slot.low));
        let b = self
            .rng
            .uniform(slot.low + 0.5 * size.y, slot.high - 0.5 * size.y);
        let gap = self.gap(size.max_element());
        let colour = self.light_colour(0.6);
        let m = self.emitter("washer", colour, power / (PI * size.x * size.y), false);
        let centre = s.at(slot.centre, b, gap);
        self.focus.push(centre);
        self.emitter_rect("washer", centre, -s.normal, s.up(), size, m, false);
    }

    /// A quad facing away from the surface (into the room), 1-5% of its size in front of
    /// it, maybe emissive-textured (with UVs).
    fn panel(&mut self, slot: Slot, power: f32, textured: bool) {
        let s = slot.surface;
        let w = (slot.width * self.rng.uniform(0.3, 0.7)).min(1.4);
        let size = Vec2::new(w, self.rng.uniform(0.3, 0.9).min(slot.high - slot.low));
        let b = self
            .rng
            .uniform(slot.low + 0.5 * size.y, slot.high - 0.5 * size.y);
        let gap = self.gap(size.max_element());
        let colour = self.light_colour(0.5);
        // A checker's mean decoded value is about 0.55: compensate.
        let lum = power / (PI * size.x * size.y) * if textured { 1.8 } else { 1.0 };
        let m = self.emitter("panel", colour, lum, textured);
        let centre = s.at(slot.centre, b, gap);
        self.focus.push(centre);
        self.emitter_rect("panel", centre, s.normal, s.up(), size, m, textured);
    }

    /// A fin: a quad sticking out of the surface (its near edge a gap away), its front
    /// facing along the surface and tilted 0-25 degrees towards it (grazing on both sides).
    fn fin(&mut self, slot: Slot, power: f32) {
        let s = slot.surface;
        let size = Vec2::new(
            self.rng.uniform(0.3, 0.9).min(slot.high - slot.low),
            self.rng.uniform(0.1, 0.35),
        );
        let tilt = self.rng.uniform(0.0, 25f32.to_radians());
        let facing = s.along * tilt.cos() - s.normal * tilt.sin();
        let out = s.normal * tilt.cos() + s.along * tilt.sin();
        let gap = self.gap(size.max_element());
        let b = self
            .rng
            .uniform(slot.low + 0.5 * size.x, slot.high - 0.5 * size.x);
        let a = slot.centre - 0.3 * slot.width;
        let centre = s.at(a, b, gap) + out * (0.5 * size.y);
        self.focus.push(centre);
        let colour = self.light_colour(0.8);
        let m = self.emitter("fin", colour, power / (PI * size.x * size.y), false);
        self.emitter_rect(
            "fin",
            centre,
            facing,
            out,
            Vec2::new(size.x, size.y),
            m,
            false,
        );
    }

    /// A thin emissive box (a unit cube scaled by its node) against the surface, its back
    /// face a gap of 1-5% of its size from it; `size` = (along, up, thickness).
    pub(super) fn thin_box(&mut self, s: Surface, a: f32, b: f32, size: Vec3, power: f32) {
        let gap = self.gap(size.x.max(size.y));
        let area = 2.0 * (size.x * size.y + size.x * size.z + size.y * size.z);
        let colour = self.light_colour(0.4);
        let m = self.emitter("light_box", colour, power / (PI * area), false);
        let centre = s.at(a, b, gap + 0.5 * size.z);
        self.focus.push(centre);
        // frame(normal, up): +x -> along, +y -> up, +z -> normal.
        let rotation = frame(s.normal, s.up());
        self.cube("light_box", centre, rotation, size, m);
    }

    /// A thin box against a wall, in a slot.
    fn wall_box(&mut self, slot: Slot, power: f32) {
        let w = (slot.width * self.rng.uniform(0.4, 0.8)).min(1.8);
        let h = self.rng.uniform(0.15, 0.7).min(slot.high - slot.low);
        let t = self.rng.uniform(0.03, 0.1);
        let b = self.rng.uniform(slot.low + 0.5 * h, slot.high - 0.5 * h);
        self.thin_box(slot.surface, slot.centre, b, Vec3::new(w, h, t), power);
    }

    /// A quad `width` wide standing on the floor (its bottom edge on it, gap 0), facing
    /// `facing` (horizontal).
    fn standing(&mut self, floor: Vec3, facing: Vec3, width: f32, power: f32) {
        let size = Vec2::new(width, self.rng.uniform(0.2, 0.8));
        let colour = self.light_colour(0.8);
        let m = self.emitter("standing", colour, power / (PI * size.x * size.y), false);
        let centre = floor + Vec3::Y * (0.5 * size.y);
        self.focus.push(centre);
        self.emitter_rect("standing", centre, facing, Vec3::Y, size, m, false);
    }

    /// Claims the floor disc (`at`, `radius`) for a gadget; false when it overlaps one
    /// claimed before.
    fn claim_floor(&mut self, at: Vec3, radius: f32) -> bool {
        let p = Vec2::new(at.x, at.z);
        if self
            .floor_used
            .iter()
            .any(|&(q, r)| (p - q).length() < r + radius + 0.05)
        {
            return false;
        }
        self.floor_used.push((p, radius));
        true
    }

    /// An emissive cube of sides `size` resting on the floor (gap 0), turned about +y.
    fn floor_cube(&mut self, floor: Vec3, size: Vec3, power: f32) {
        let area = 2.0 * (size.x * size.y + size.x * size.z + size.y * size.z);
        let colour = self.light_colour(0.7);
        let m = self.emitter("glow_cube", colour, power / (PI * area), false);
        let yaw = Quat::from_rotation_y(self.rng.uniform(0.0, PI));
        let centre = floor + Vec3::Y * (0.5 * size.y);
        self.focus.push(centre);
        self.cube("glow_cube", centre, yaw, size, m);
    }

    /// A grid of small quads facing down, 1-5% of their size under the ceiling, over the
    /// rectangle `half` around `centre` (on the ceiling's underside), none over `keep_out`
    /// (centre and half sides in x, z).
    pub(super) fn downlights(
        &mut self,
        centre: Vec3,
        half: Vec2,
        keep_out: Option<(Vec2, Vec2)>,
        power: f32,
    ) {
        let nx = 2 + self.rng.index(5);
        let nz = 2 + self.rng.index(5);
        let side = self.rng.uniform(0.08, 0.22);
        let colour = self.light_colour(0.5);
        let count = (nx * nz) as f32;
        let m = self.emitter(
            "downlight",
            colour,
            power / (PI * side * side * count),
            false,
        );
        let gap = self.gap(side);
        for i in 0..nx {
            for k in 0..nz {
                let x = centre.x + half.x * (2.0 * (i as f32 + 0.5) / nx as f32 - 1.0);
                let z = centre.z + half.y * (2.0 * (k as f32 + 0.5) / nz as f32 - 1.0);
                if let Some((c, h)) = keep_out {
                    let d = (Vec2::new(x, z) - c).abs();
                    if d.x < h.x + side && d.y < h.y + side {
                        continue;
                    }
                }
                let c = Vec3::new(x, centre.y - gap, z);
                self.emitter_rect(
                    "downlight",
                    c,
                    Vec3::NEG_Y,
                    Vec3::Z,
                    Vec2::splat(side),
                    m,
                    false,
                );
            }
        }
    }

    /// A lamp fixture, nested: the node `anchor` (scene metres; its +x the arm's direction,
    /// +y up), maybe mirrored, holds a bracket node (turned a little about the arm), which
    /// holds the arm, the housing and the emitter (the shared unit quad of `m`, facing down
    /// 1-5% of its size under the housing). Returns the anchor node.
    pub(super) fn fixture(
        &mut self,
        anchor: Mat4,
        mirrored: bool,
        reach: f32,
        m: u32,
        housing: u32,
    ) -> u32 {
        let mirror = if mirrored {
            Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))
        } else {
            Mat4::IDENTITY
        };
        let name = self.name("fixture");
        let parent = self.top(&name, None, anchor * mirror);
        let tilt = self.rng.uniform(-0.05, 0.05);
        let name = self.name("bracket");
        let bracket = self.child(parent, &name, None, Mat4::from_rotation_x(tilt));
        let arm = Mat4::from_scale_rotation_translation(
            Vec3::new(reach, 0.05, 0.05),
            Quat::IDENTITY,
            Vec3::new(0.5 * reach, 0.0, 0.0),
        );
        self.cube_node(Some(bracket), "arm", arm, housing);
        let size = Vec2::new(self.rng.uniform(0.3, 0.6), self.rng.uniform(0.15, 0.35));
        let housing_t = Mat4::from_scale_rotation_translation(
            Vec3::new(size.x + 0.06, 0.08, size.y + 0.06),
            Quat::IDENTITY,
            Vec3::new(reach, -0.04, 0.0),
        );
        self.cube_node(Some(bracket), "housing", housing_t, housing);
        let gap = self.gap(size.max_element());
        let normals = self.rng.chance(0.5);
        let mesh = self.unit_quad(m, normals, false);
        self.count_emissive(m, 2);
        let emitter_t = trs(
            Vec3::new(reach, -0.08 - gap, 0.0),
            frame(Vec3::NEG_Y, Vec3::Z),
            Vec3::new(size.x, size.y, 1.0),
        );
        let name = self.name("lamp");
        self.child(bracket, &name, Some(mesh), emitter_t);
        parent
    }

    /// Gadget `which` (1: thin box against the wall, 2: washer, 3: fin, 4: quad standing on
    /// the floor in front of the slot, 5: cube on the floor in front of it, 6: textured
    /// panel) in a wall slot.
    pub(super) fn gadget(&mut self, which: u64, slot: Slot, power: f32) {
        let s = slot.surface;
        match which {
            2 => self.washer(slot, power),
            3 => self.fin(slot, power),
            4 => {
                let out = self.rng.uniform(0.3, 0.7);
                let floor = s.at(slot.centre, 0.0, out);
                let floor = Vec3::new(floor.x, 0.0, floor.z);
                let facing = if self.rng.chance(0.5) {
                    s.along
                } else {
                    -s.along
                };
                // Its width runs along the wall normal: keep it off the wall.
                let width = self.rng.uniform(0.3, 1.0).min(2.0 * (out - 0.05));
                if self.claim_floor(floor, 0.5 * width) {
                    self.standing(floor, facing, width, power);
                } else {
                    self.washer(slot, power);
                }
            }
            5 => {
                let out = self.rng.uniform(0.35, 0.7);
                let a = slot.centre + self.rng.uniform(-0.15, 0.15) * slot.width;
                let floor = s.at(a, 0.0, out);
                let floor = Vec3::new(floor.x, 0.0, floor.z);
                let size = Vec3::new(
                    self.rng.uniform(0.15, 0.5),
                    self.rng.uniform(0.15, 0.5),
                    self.rng.uniform(0.15, 0.5),
                );
                if self.claim_floor(floor, 0.5 * Vec2::new(size.x, size.z).length()) {
                    self.floor_cube(floor, size, power);
                } else {
                    self.washer(slot, power);
                }
            }
            6 => self.panel(slot, power, true),
            _ => self.wall_box(slot, power),
        }
    }
}
