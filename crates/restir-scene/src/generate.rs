//! The scenes bundled in `assets/`, built with [`GltfBuilder`], so the assets are
//! reproducible from code (`restir generate-assets` calls [`write_bundled_assets`]; a test
//! checks that the committed files equal what this module produces), and the helpers the
//! other generators share ([`facing_rect`], [`look_at`], [`hue`], [`radiance`], [`Draw`]):
//! the seeded, randomised test scenes are the lab's (`restir_lab::scenes`).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec2, Vec3};
use restir_math::Pcg32;

pub use crate::gltf_writer::{
    GltfBuilder, MaterialDesc, PrimitiveDesc, PrimitiveMode, QUAD_INDICES,
};
use crate::lights::luminance;

mod city;
mod dense;
mod spheres;

pub use city::{city, CITY_SEED};
pub use dense::{dense_stage, SPHERE_TRIANGLES};
pub use spheres::{
    sphere_grid, SPHERE_GRID_DIELECTRIC, SPHERE_GRID_GOLD, SPHERE_GRID_ROUGHNESS,
    SPHERE_GRID_SPHERE_TRIANGLES,
};

/// Which emitter set [`cornell_box`] hangs under the ceiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornellLights {
    /// The classic 13 x 10.5 cm light.
    One,
    /// A 2 x 2 grid of coloured 8 cm quads.
    Four,
    /// 13 coloured 6 cm quads on the even cells of a 5 x 5 checkerboard (8 cm cells).
    Thirteen,
}

/// Cornell box side (the classic 555-unit box, in metres: 0.555 m).
pub const CORNELL_SIZE: f32 = 0.555;
/// Luminance of the classic single light's radiance; the 4- and 13-light boxes emit the same
/// total luminance power (their lights are dimmer per unit area), so all three are exposed
/// alike. With it the walls' direct radiance is about 0.2-0.8 (tested).
pub const CORNELL_LIGHT_LUMINANCE: f32 = 48.0;

/// Classic Cornell reflectances (as in the widely used Mitsuba/Bitterli versions of the box).
const CORNELL_WHITE: Vec3 = Vec3::new(0.725, 0.71, 0.68);
const CORNELL_RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
const CORNELL_GREEN: Vec3 = Vec3::new(0.14, 0.45, 0.091);
/// The classic light's warm white (normalised to maximum 1).
const CORNELL_LIGHT_COLOR: Vec3 = Vec3::new(1.0, 0.8, 0.55);

/// The Cornell box, in metres: x in [-0.2775, 0.2775] (red wall at -x, on the left; green at
/// +x), y in [0, 0.555] (floor to ceiling), z in [-0.2775, 0.2775] (back wall at -z, open at
/// +z). The classic data's blocks (165 mm short cube, 165 x 330 x 165 mm tall block, turned
/// -16.6 and +17 degrees about +y) at their classic places, mapped by x' = (278 - x) / 1000,
/// z' = (279.6 - z) / 1000 (a half turn about y, so the handedness is kept). Walls and blocks
/// are one-sided pure-Lambert reflectors facing the inside; the emitters are one-sided quads
/// 1 mm under the ceiling facing down. Camera: the classic one, 0.8 m in front of the opening
/// at mid-height, looking along -z, yfov 39.3 degrees.
pub fn cornell_box(lights: CornellLights) -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let h = 0.5 * CORNELL_SIZE;
    let top = CORNELL_SIZE;
    let white = b.material(&MaterialDesc::diffuse("white", CORNELL_WHITE));
    let red = b.material(&MaterialDesc::diffuse("red", CORNELL_RED));
    let green = b.material(&MaterialDesc::diffuse("green", CORNELL_GREEN));
    let v = Vec3::new;
    // Each quad counter-clockwise as seen from inside the box.
    b.quad(
        "floor",
        [v(-h, 0.0, h), v(h, 0.0, h), v(h, 0.0, -h), v(-h, 0.0, -h)],
        white,
    );
    b.quad(
        "ceiling",
        [v(-h, top, -h), v(h, top, -h), v(h, top, h), v(-h, top, h)],
        white,
    );
    b.quad(
        "back_wall",
        [v(-h, 0.0, -h), v(h, 0.0, -h), v(h, top, -h), v(-h, top, -h)],
        white,
    );
    b.quad(
        "left_wall_red",
        [v(-h, 0.0, h), v(-h, 0.0, -h), v(-h, top, -h), v(-h, top, h)],
        red,
    );
    b.quad(
        "right_wall_green",
        [v(h, 0.0, -h), v(h, 0.0, h), v(h, top, h), v(h, top, -h)],
        green,
    );
    let block = |size: Vec3, centre: Vec3, degrees: f32| {
        Mat4::from_scale_rotation_translation(
            size,
            Quat::from_rotation_y(degrees.to_radians()),
            centre,
        )
    };
    b.cuboid(
        "short_block",
        block(v(0.165, 0.165, 0.165), v(0.0925, 0.0825, 0.1106), -16.6),
        white,
    );
    b.cuboid(
        "tall_block",
        block(v(0.165, 0.33, 0.165), v(-0.0905, 0.165, -0.0717), 17.0),
        white,
    );

    // Emitters: (centre x, centre z, side x, side z, colour).
    let y = top - 0.001;
    let mut emitters: Vec<(f32, f32, f32, f32, Vec3)> = Vec::new();
    match lights {
        CornellLights::One => emitters.push((0.0, 0.0, 0.13, 0.105, CORNELL_LIGHT_COLOR)),
        CornellLights::Four => {
            let colours = [
                v(1.0, 0.75, 0.45),
                v(0.5, 0.7, 1.0),
                v(1.0, 0.5, 0.75),
                v(0.6, 1.0, 0.6),
            ];
            for (k, colour) in colours.into_iter().enumerate() {
                let (i, j) = ((k % 2) as f32, (k / 2) as f32);
                emitters.push((-0.1 + 0.2 * i, -0.1 + 0.2 * j, 0.08, 0.08, colour));
            }
        }
        CornellLights::Thirteen => {
            let mut k = 0;
            for j in 0..5 {
                for i in 0..5 {
                    if (i + j) % 2 != 0 {
                        continue;
                    }
                    let colour = hue(k as f32 / 13.0, 0.6);
                    let (x, z) = (-0.16 + 0.08 * i as f32, -0.16 + 0.08 * j as f32);
                    emitters.push((x, z, 0.06, 0.06, colour));
                    k += 1;
                }
            }
        }
    }
    // Same total luminance power as the classic light: sum A_i Y(L_i) = A_0 * 48.
    let classic_power = 0.13 * 0.105 * CORNELL_LIGHT_LUMINANCE;
    let total_area: f32 = emitters.iter().map(|e| e.2 * e.3).sum();
    let per_area = classic_power / total_area;
    let lights_n = emitters.len();
    for (k, (x, z, sx, sz, colour)) in emitters.into_iter().enumerate() {
        let name = if lights_n == 1 {
            "light".to_string()
        } else {
            format!("light_{k}")
        };
        let m = b.material(&MaterialDesc::emitter(
            &name,
            radiance(colour, per_area),
            v(0.78, 0.78, 0.78),
        ));
        let corners = facing_rect(v(x, y, z), Vec3::NEG_Y, Vec3::Z, Vec2::new(sx, sz) * 0.5);
        b.quad(&name, corners, m);
    }
    b.camera(
        39.3f32.to_radians(),
        Mat4::from_translation(v(0.0, 0.2775, h + 0.8)),
    );
    b
}

/// The corners, counter-clockwise seen from the front, of the rectangle centred at `centre`
/// facing `normal` (unit) with half sides `half`: `half.y` along `along` (unit, orthogonal to
/// `normal`), `half.x` along `along x normal`. So the front of a quad facing down (-y) with
/// `along` = +z spans x first; a wall quad (`along` = +y) spans the wall's horizontal first.
pub fn facing_rect(centre: Vec3, normal: Vec3, along: Vec3, half: Vec2) -> [Vec3; 4] {
    let u = along.cross(normal) * half.x;
    let v = along * half.y;
    [
        centre - u - v,
        centre + u - v,
        centre + u + v,
        centre - u + v,
    ]
}

/// `colour` scaled to luminance `y` (the emitters' radiance: colour and power set apart).
pub fn radiance(colour: Vec3, y: f32) -> Vec3 {
    colour * (y / luminance(colour))
}

/// Uniform draws from a fixed-seed [`Pcg32`] (the generated scenes are deterministic).
pub struct Draw(pub Pcg32);

impl Draw {
    pub fn new(seed: u32) -> Self {
        Self(Pcg32::new(seed))
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.0.next_f32()
    }

    /// Log-uniform in [lo, hi) (lo > 0).
    pub fn log_uniform(&mut self, lo: f32, hi: f32) -> f32 {
        lo * (hi / lo).powf(self.0.next_f32())
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f32) -> bool {
        self.0.next_f32() < p
    }

    /// Uniform in 0..n (n > 0).
    pub fn index(&mut self, n: usize) -> usize {
        ((self.0.next_f32() * n as f32) as usize).min(n - 1)
    }
}

/// One mesh and node `name` holding every emitter quad (corners, material): one primitive per
/// material, in order of first appearance, its quads in the order given.
fn emitter_mesh(b: &mut GltfBuilder, name: &str, quads: &[([Vec3; 4], u32)]) -> u32 {
    let mut groups: Vec<(u32, Vec<Vec3>, Vec<u32>)> = Vec::new();
    for (corners, m) in quads {
        let k = match groups.iter().position(|g| g.0 == *m) {
            Some(k) => k,
            None => {
                groups.push((*m, Vec::new(), Vec::new()));
                groups.len() - 1
            }
        };
        let (_, positions, indices) = &mut groups[k];
        let base = positions.len() as u32;
        positions.extend_from_slice(corners);
        indices.extend(QUAD_INDICES.iter().map(|i| base + i));
    }
    let primitives: Vec<PrimitiveDesc> = groups
        .iter()
        .map(|(m, positions, indices)| PrimitiveDesc::triangles(positions, indices, *m))
        .collect();
    let mesh = b.mesh_with(Some(name), &primitives);
    b.node(Some(name), Some(mesh), Mat4::IDENTITY)
}

/// A saturated-ish colour of hue `t` in [0, 1) (HSV with value 1, saturation `s`).
pub fn hue(t: f32, s: f32) -> Vec3 {
    let h = (t.fract() * 6.0).max(0.0);
    let c = s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    Vec3::new(r, g, b) + Vec3::splat(1.0 - s)
}

/// Number of emissive quads of [`many_lights_stage`].
pub const STAGE_LIGHTS: usize = 400;

/// A many-lights test scene: a 12 x 8 m floor and an 8 m high back wall (z = -4), boxes and
/// pillars on the floor, and [`STAGE_LIGHTS`] one-sided emissive quads (10-30 cm) of varied
/// hue and a power spread over 1.5 decades: 90% hang at 6-7.5 m facing down, 10% sit 1 cm
/// in front of the back wall at 6-7.5 m facing +z, all above the camera's view. All drawn
/// deterministically from `Pcg32::new(2024)`. Camera at (0, 2.2, 9) looking at (0, 1, 0),
/// yfov 45 degrees. Radiances are set so the floor's direct radiance is about 0.2-1 (tested).
pub fn many_lights_stage() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let v = Vec3::new;
    let floor_m = b.material(&MaterialDesc::diffuse("floor", v(0.6, 0.6, 0.6)));
    let wall_m = b.material(&MaterialDesc::diffuse("wall", v(0.5, 0.55, 0.6)));
    let box_m = b.material(&MaterialDesc::diffuse("box", v(0.7, 0.45, 0.3)));
    let pillar_m = b.material(&MaterialDesc::diffuse("pillar", v(0.75, 0.75, 0.7)));
    // The emitters hang above the camera's frustum (6 to 7.5 m; the frustum's top edge stays
    // under 5.7 m over the whole stage), as in the founding document's many-lights scene: the
    // image shows what they light, not the emitters themselves, whose pixel-edge noise no light
    // sampler could reduce.
    let (hx, depth, wall_h) = (6.0, 4.0, 8.0);
    b.quad(
        "floor",
        [
            v(-hx, 0.0, depth),
            v(hx, 0.0, depth),
            v(hx, 0.0, -depth),
            v(-hx, 0.0, -depth),
        ],
        floor_m,
    );
    b.quad(
        "back_wall",
        [
            v(-hx, 0.0, -depth),
            v(hx, 0.0, -depth),
            v(hx, wall_h, -depth),
            v(-hx, wall_h, -depth),
        ],
        wall_m,
    );
    let mut rng = Draw::new(2024);
    let mut uniform = |lo: f32, hi: f32| rng.uniform(lo, hi);
    for k in 0..8 {
        let size = v(uniform(0.4, 1.2), uniform(0.3, 1.0), uniform(0.4, 1.2));
        let centre = v(uniform(-5.0, 5.0), 0.5 * size.y, uniform(-3.0, 3.0));
        let transform = Mat4::from_scale_rotation_translation(
            size,
            Quat::from_rotation_y(uniform(0.0, std::f32::consts::PI)),
            centre,
        );
        b.cuboid(&format!("box_{k}"), transform, box_m);
    }
    for k in 0..6 {
        let x = -5.0 + 2.0 * k as f32;
        let transform = Mat4::from_scale_rotation_translation(
            v(0.3, 3.0, 0.3),
            Quat::IDENTITY,
            v(x, 1.5, -3.0),
        );
        b.cuboid(&format!("pillar_{k}"), transform, pillar_m);
    }
    // All emitters in one mesh (one primitive each, sharing the quad index list).
    let mut quads: Vec<([Vec3; 4], u32)> = Vec::with_capacity(STAGE_LIGHTS);
    for k in 0..STAGE_LIGHTS {
        let size = Vec2::new(uniform(0.1, 0.3), uniform(0.1, 0.3));
        let colour = hue(uniform(0.0, 1.0), uniform(0.2, 0.9));
        // Log-uniform luminance in [1, 30] (power per area varies 30x, area 9x).
        let y_lum = 30f32.powf(uniform(0.0, 1.0));
        let m = b.material(&MaterialDesc::emitter(
            &format!("emitter_{k}"),
            radiance(colour, y_lum * STAGE_RADIANCE_SCALE),
            v(0.5, 0.5, 0.5),
        ));
        let corners = if k % 10 != 9 {
            let centre = v(uniform(-5.5, 5.5), uniform(6.0, 7.5), uniform(-3.5, 3.5));
            facing_rect(centre, Vec3::NEG_Y, Vec3::Z, 0.5 * size)
        } else {
            // On the back wall, facing the stage.
            let centre = v(uniform(-5.5, 5.5), uniform(6.0, 7.5), -depth + 0.01);
            facing_rect(centre, Vec3::Z, Vec3::Y, 0.5 * size)
        };
        quads.push((corners, m));
    }
    emitter_mesh(&mut b, "emitters", &quads);
    let eye = v(0.0, 2.2, 9.0);
    let camera = look_at(eye, v(0.0, 1.0, 0.0), Vec3::Y);
    b.camera(45f32.to_radians(), camera);
    b
}

/// The camera-to-world transform of a camera at `eye` looking at `target` (-Z forward) with
/// +Y as close to `up` as possible.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let z = (eye - target).normalize();
    let x = up.cross(z).normalize();
    let y = z.cross(x);
    Mat4::from_cols(x.extend(0.0), y.extend(0.0), z.extend(0.0), eye.extend(1.0))
}

/// Scale of the stage emitters' radiance (luminance in [1, 30] x this).
const STAGE_RADIANCE_SCALE: f32 = 2.0;

/// The bundled assets: (file name, .gltf text with the buffer embedded).
pub fn bundled_assets() -> Vec<(&'static str, String)> {
    vec![
        (
            "cornell-box.gltf",
            cornell_box(CornellLights::One).to_gltf_embedded(),
        ),
        (
            "cornell-box-4.gltf",
            cornell_box(CornellLights::Four).to_gltf_embedded(),
        ),
        (
            "cornell-box-13.gltf",
            cornell_box(CornellLights::Thirteen).to_gltf_embedded(),
        ),
        ("many-lights.gltf", many_lights_stage().to_gltf_embedded()),
        ("city.gltf", city().to_gltf_embedded()),
        ("sphere-grid.gltf", sphere_grid().to_gltf_embedded()),
    ]
}

/// Writes [`bundled_assets`] into `dir` (created if needed), each atomically (a temporary
/// file in the same folder, then a rename), and returns the paths written.
pub fn write_bundled_assets(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for (name, text) in bundled_assets() {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
        let result = (|| {
            let mut file = std::fs::File::create(&tmp)?;
            file.write_all(text.as_bytes())?;
            file.sync_all()?;
            std::fs::rename(&tmp, &path)
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
        written.push(path);
    }
    Ok(written)
}
