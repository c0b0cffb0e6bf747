//! Helpers shared by the integration tests: a temporary folder, PNG encoding, and a scene
//! that exercises every feature the loader reads. (The randomised test scenes' helpers and
//! tests are the lab crate's: crates/restir-lab/tests/scenes/.)

#![allow(dead_code)] // each test binary uses a different subset

pub mod gltfpack;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::{Mat4, Quat, Vec2, Vec3};
use restir_scene::generate::{GltfBuilder, MaterialDesc, PrimitiveDesc, PrimitiveMode};

/// A fresh folder under the system temp dir, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new() -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("restir-scene-test-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("create temp dir");
        TempDir(path)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// PNG bytes of an RGBA8 image, row-major, top row first.
pub fn png(width: u32, height: u32, texels: &[[u8; 4]]) -> Vec<u8> {
    let raw: Vec<u8> = texels.iter().flatten().copied().collect();
    let image = image::RgbaImage::from_raw(width, height, raw).expect("texel count");
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .expect("encode png");
    out.into_inner()
}

/// A scene with textures, normals, uvs, several nodes (one mirrored, one child), strips,
/// fans, a primitive without material, all three punctual light kinds and a camera.
pub fn rich_scene() -> GltfBuilder {
    let mut b = GltfBuilder::new();
    let checker = png(
        2,
        2,
        &[
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255, 255, 255, 255],
        ],
    );
    let tex = b.texture_png(&checker);
    let red = b.material(&MaterialDesc {
        base_color_texture: Some(tex),
        ..MaterialDesc::diffuse("textured", Vec3::new(0.8, 0.2, 0.2))
    });
    let lamp = b.material(&MaterialDesc {
        emissive_texture: Some(tex),
        double_sided: true,
        ..MaterialDesc::emitter("lamp", Vec3::new(4.0, 3.0, 2.0), Vec3::splat(0.5))
    });
    let positions = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let normals = [Vec3::Z, Vec3::Z, Vec3::new(0.0, 0.6, 0.8), Vec3::Z];
    let uvs = [
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 0.0),
    ];
    let quad = [0u32, 1, 2, 0, 2, 3];
    let mesh = b.mesh_with(
        Some("panel"),
        &[
            PrimitiveDesc {
                normals: Some(&normals),
                uvs: Some(&uvs),
                ..PrimitiveDesc::triangles(&positions, &quad, red)
            },
            PrimitiveDesc {
                indices: None,
                mode: PrimitiveMode::TriangleStrip,
                material: None,
                ..PrimitiveDesc::triangles(&positions, &quad, 0)
            },
            PrimitiveDesc {
                mode: PrimitiveMode::TriangleFan,
                uvs: Some(&uvs),
                ..PrimitiveDesc::triangles(&positions, &[0, 1, 2, 3], lamp)
            },
        ],
    );
    let parent = b.node(
        Some("parent"),
        Some(mesh),
        Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 1.0),
            Quat::from_rotation_y(0.3),
            Vec3::new(0.0, 1.0, -2.0),
        ),
    );
    let child = b.node(
        Some("mirrored child"),
        Some(mesh),
        Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
    );
    b.add_child(parent, child);
    b.cuboid(
        "box",
        Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)),
        red,
    );
    b.point_light(
        Vec3::new(1.0, 0.5, 0.25),
        10.0,
        Mat4::from_translation(Vec3::Y * 3.0),
    );
    b.spot_light(
        Vec3::ONE,
        5.0,
        0.2,
        0.5,
        Mat4::from_rotation_translation(Quat::from_rotation_x(-0.5), Vec3::new(1.0, 2.0, 3.0)),
    );
    b.directional_light(Vec3::new(1.0, 1.0, 0.9), 2.0, Mat4::from_rotation_x(-1.0));
    b.camera(0.7, Mat4::from_translation(Vec3::new(0.0, 0.5, 5.0)));
    b
}
