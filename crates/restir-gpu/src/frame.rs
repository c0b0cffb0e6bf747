//! The buffers whose size follows the image: the frame uniforms (one slot per iteration of a
//! submission, at dynamic offsets), the two G-buffers that swap roles every iteration
//! (`surfaces_even`/`surfaces_odd`), radiance, accumulators, the status counters, and the
//! reservoirs: `reservoirs_a` and `reservoirs_b` ping-pong through the reuse passes,
//! `reservoirs_history` keeps the previous iteration's (or frame's) final reservoirs, and
//! `temporal_out` temporal_reuse's motion vectors.

use restir_scene::Camera;
use wgpu::util::DeviceExt;

use crate::{
    constants::MAX_PATH_DEPTH,
    context::{GpuContext, GpuError},
    layout::{
        Accumulator, FrameUniforms, LightTileSample, PackedSurface, PassUniforms, PathState,
        Reservoir, ShadowRay, Status,
    },
    ping_pong::{Parity, PingPong},
    pipeline::{Resource, ResourceKind},
    scene_buffers::SceneBuffers,
    schedule::Res,
    settings::RenderSettings,
    temporal::{camera_vectors, frame_seed},
    tiles::Region,
};

/// Most iterations recorded into one submission.
pub const MAX_BATCH: u32 = 16;

/// The cameras of a frame: this frame's, and the previous frame's where the render reuses
/// that frame's history (temporal_reuse back-projects into it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameCameras {
    pub current: Camera,
    pub previous: Option<Camera>,
}

/// What the frame uniforms take from the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneConstants {
    pub light_count: u32,
    /// Largest absolute coordinate of the geometry.
    pub scene_scale: f32,
    /// The light-table index of the environment light, `NO_LIGHT` for none.
    pub environment_light: u32,
}

impl SceneConstants {
    pub fn of(scene: &SceneBuffers) -> Self {
        Self {
            light_count: scene.light_count,
            scene_scale: scene.scene_scale,
            environment_light: scene.environment_light,
        }
    }
}

impl FrameUniforms {
    /// The uniforms of iteration `iteration` of a render with settings `s` through
    /// `cameras` of a scene with `scene`'s constants, in the tile whose buffers hold `outer`.
    /// Without a previous camera, the previous camera's vectors are this frame's and
    /// `temporal` is 0.
    pub fn for_iteration(
        s: &RenderSettings,
        cameras: &FrameCameras,
        scene: &SceneConstants,
        outer: Region,
        iteration: u32,
    ) -> Self {
        let aspect = s.width as f32 / s.height as f32;
        let [camera_position, camera_right, camera_up, camera_forward] =
            camera_vectors(&cameras.current, aspect);
        let previous = cameras.previous.unwrap_or(cameras.current);
        let [previous_camera_position, previous_camera_right, previous_camera_up, previous_camera_forward] =
            camera_vectors(&previous, aspect);
        let restir = s.method.restir_settings().copied().unwrap_or_default();
        FrameUniforms {
            camera_position,
            camera_right,
            camera_up,
            camera_forward,
            previous_camera_position,
            previous_camera_right,
            previous_camera_up,
            previous_camera_forward,
            temporal: cameras.previous.is_some() as u32,
            width: outer.width(),
            height: outer.height(),
            iteration,
            seed: frame_seed(s.seed, s.frame),
            light_count: scene.light_count,
            candidates: s.method.candidates().unwrap_or(restir.candidates),
            neighbors: restir.neighbors,
            bsdf_candidates: s.method.restir_settings().map_or(0, |r| r.bsdf_candidates),
            radius: restir.radius,
            m_cap: restir.m_cap,
            scene_scale: scene.scene_scale,
            image: [outer.x0, outer.y0, s.width, s.height],
            max_depth: s.max_depth,
            rr_start: s.rr_start,
            environment_light: scene.environment_light,
            ..Default::default()
        }
    }
}

struct Named {
    label: &'static str,
    buffer: wgpu::Buffer,
    element_size: u32,
}

impl Named {
    fn storage(&self) -> Resource<'_> {
        Resource {
            label: self.label,
            buffer: &self.buffer,
            tlas: None,
            kind: ResourceKind::Storage,
            element_size: self.element_size,
        }
    }
}

pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub spatial_passes: u32,
    pub max_depth: u32,
    pub uniforms: wgpu::Buffer,
    pub uniform_stride: u32,
    /// The G-buffers: an iteration's surfaces and the previous iteration's.
    surfaces: PingPong<Named>,
    radiance: Named,
    accumulators: Named,
    status: Named,
    reservoirs: [Named; 3],
    temporal_out: Named,
    light_tiles: Named,
    paths: [Named; 2],
    shadow_rays: Named,
    path_counts: Named,
    path_dispatch: Named,
    pass_uniforms: Vec<wgpu::Buffer>,
}

/// The bytes per pixel of the per-pixel buffers, the largest first.
fn pixel_element_sizes() -> [u64; 4] {
    [
        std::mem::size_of::<PackedSurface>() as u64,
        std::mem::size_of::<Accumulator>() as u64,
        std::mem::size_of::<Reservoir>() as u64,
        16,
    ]
}

impl Frame {
    /// The most pixels a frame may hold on `ctx`'s device: each per-pixel buffer must fit one
    /// storage binding.
    pub fn max_pixels(ctx: &GpuContext) -> u64 {
        let largest = pixel_element_sizes().into_iter().max().unwrap_or(1);
        ctx.storage_limit() / largest
    }

    /// The buffers of a `width` x `height` tile (with its apron), for `spatial_passes` reuse
    /// passes and paths of `max_depth` vertices (the path queues are allocated only for
    /// `max_depth` > 1).
    pub fn new(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        spatial_passes: u32,
        max_depth: u32,
    ) -> Result<Self, GpuError> {
        let pixels = width as u64 * height as u64;
        let device = &ctx.device;
        let sized =
            |label: &'static str, element_size: usize, count: u64| -> Result<Named, GpuError> {
                let bytes = count * element_size as u64;
                ctx.check_storage_size(label, bytes)?;
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes,
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                Ok(Named {
                    label,
                    buffer,
                    element_size: element_size as u32,
                })
            };
        let storage = |label: &'static str, element_size: usize| sized(label, element_size, pixels);
        let uniform_size = std::mem::size_of::<FrameUniforms>() as u32;
        let align = ctx.limits.min_uniform_buffer_offset_alignment;
        let uniform_stride = uniform_size.div_ceil(align) * align;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame_uniforms"),
            size: (uniform_stride * MAX_BATCH) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let surface = std::mem::size_of::<PackedSurface>();
        let reservoir = std::mem::size_of::<Reservoir>();
        let surfaces = PingPong::new(
            storage("surfaces_even", surface)?,
            storage("surfaces_odd", surface)?,
        );
        let radiance = storage("radiance", 16)?;
        let accumulators = storage("accumulators", std::mem::size_of::<Accumulator>())?;
        let reservoirs = [
            storage("reservoirs_a", reservoir)?,
            storage("reservoirs_b", reservoir)?,
            storage("reservoirs_history", reservoir)?,
        ];
        let temporal_out = storage("temporal_out", 16)?;
        // The iteration's shared tiles (power pmf) or the block tiles (light BVH), whichever
        // is larger: one binding serves both.
        let shared_tiles =
            (crate::constants::LIGHT_TILE_COUNT * crate::constants::LIGHT_TILE_SIZE) as u64;
        let records = shared_tiles.max(crate::block_tiles::records(width, height));
        let tile_bytes = records * std::mem::size_of::<LightTileSample>() as u64;
        ctx.check_storage_size("light_tiles", tile_bytes)?;
        let light_tiles = Named {
            label: "light_tiles",
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("light_tiles"),
                size: tile_bytes,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }),
            element_size: std::mem::size_of::<LightTileSample>() as u32,
        };
        let path_slots = if max_depth > 1 { pixels } else { 1 };
        let path = std::mem::size_of::<PathState>();
        let paths = [
            sized("paths_a", path, path_slots)?,
            sized("paths_b", path, path_slots)?,
        ];
        let shadow_rays = sized("shadow_rays", std::mem::size_of::<ShadowRay>(), path_slots)?;
        // Per bounce b: [2b] the paths queued for it, [2b + 1] its shadow rays.
        let path_counts = sized("path_counts", 4, 2 * (MAX_PATH_DEPTH as u64 + 1))?;
        // Per bounce: (x, 1, 1) for its paths, then (x, 1, 1) for its shadow rays.
        let dispatch_bytes = 4 * 6 * (MAX_PATH_DEPTH as u64 + 1);
        let path_dispatch = Named {
            label: "path_dispatch",
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("path_dispatch"),
                size: dispatch_bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
            element_size: 4,
        };
        let status = Named {
            label: "status",
            buffer: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("status"),
                contents: bytemuck::bytes_of(&Status::default()),
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
            }),
            element_size: std::mem::size_of::<Status>() as u32,
        };
        let pass_uniforms = (0..spatial_passes.max(max_depth).max(1))
            .map(|k| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("pass_uniforms"),
                    contents: bytemuck::bytes_of(&PassUniforms {
                        pass_index: k,
                        ..Default::default()
                    }),
                    usage: wgpu::BufferUsages::UNIFORM,
                })
            })
            .collect();
        Ok(Self {
            width,
            height,
            spatial_passes,
            max_depth,
            uniforms,
            uniform_stride,
            surfaces,
            radiance,
            accumulators,
            status,
            reservoirs,
            temporal_out,
            light_tiles,
            paths,
            shadow_rays,
            path_counts,
            path_dispatch,
            pass_uniforms,
        })
    }

    /// The frame's buffer for `res` in an iteration of G-buffer parity `parity` (None for
    /// the scene's buffers).
    pub fn resource(&self, res: Res, parity: Parity) -> Option<Resource<'_>> {
        Some(match res {
            Res::FrameUniforms => Resource {
                label: "frame_uniforms",
                buffer: &self.uniforms,
                tlas: None,
                kind: ResourceKind::Uniform { dynamic: true },
                element_size: std::mem::size_of::<FrameUniforms>() as u32,
            },
            Res::Surfaces => self.surfaces.current(parity).storage(),
            Res::PreviousSurfaces => self.surfaces.previous(parity).storage(),
            Res::Radiance => self.radiance.storage(),
            Res::Accumulators => self.accumulators.storage(),
            Res::Status => self.status.storage(),
            Res::ReservoirsA => self.reservoirs[0].storage(),
            Res::ReservoirsB => self.reservoirs[1].storage(),
            Res::ReservoirsHistory => self.reservoirs[2].storage(),
            Res::TemporalOut => self.temporal_out.storage(),
            Res::LightTiles => self.light_tiles.storage(),
            Res::PathsA => self.paths[0].storage(),
            Res::PathsB => self.paths[1].storage(),
            Res::ShadowRays => self.shadow_rays.storage(),
            Res::PathCounts => self.path_counts.storage(),
            Res::PathDispatch => self.path_dispatch.storage(),
            Res::PassUniforms(k) => Resource {
                label: "pass_uniforms",
                buffer: self.pass_uniforms.get(k as usize)?,
                tlas: None,
                kind: ResourceKind::Uniform { dynamic: false },
                element_size: std::mem::size_of::<PassUniforms>() as u32,
            },
            _ => return None,
        })
    }

    pub fn buffer(&self, res: Res, parity: Parity) -> Option<&wgpu::Buffer> {
        self.resource(res, parity).map(|r| r.buffer)
    }

    pub fn status(&self) -> &wgpu::Buffer {
        &self.status.buffer
    }

    pub fn accumulators(&self) -> &wgpu::Buffer {
        &self.accumulators.buffer
    }

    pub fn temporal_out(&self) -> &wgpu::Buffer {
        &self.temporal_out.buffer
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::Method;

    fn camera(x: f32) -> Camera {
        Camera {
            world_from_camera: glam::Mat4::from_translation(glam::Vec3::new(x, 1.0, 2.0)),
            yfov: 0.8,
        }
    }

    #[test]
    fn the_uniforms_hold_the_tile_the_cameras_and_the_settings() {
        let s = RenderSettings {
            width: 64,
            height: 32,
            seed: 5,
            frame: 3,
            ..Default::default()
        };
        let scene = SceneConstants {
            light_count: 7,
            scene_scale: 9.0,
            environment_light: 2,
        };
        let outer = Region {
            x0: 8,
            y0: 4,
            x1: 24,
            y1: 12,
        };
        let still = FrameCameras {
            current: camera(0.0),
            previous: None,
        };
        let u = FrameUniforms::for_iteration(&s, &still, &scene, outer, 6);
        assert_eq!([u.width, u.height, u.iteration], [16, 8, 6]);
        assert_eq!(u.image, [8, 4, 64, 32]);
        assert_eq!(u.seed, frame_seed(5, 3));
        assert_eq!([u.light_count, u.environment_light], [7, 2]);
        assert_eq!(u.scene_scale, 9.0);
        assert_eq!(u.camera_right[3], 2.0, "the aspect ratio");
        // No history: temporal off, the previous camera is this one.
        assert_eq!(u.temporal, 0);
        assert_eq!(u.previous_camera_position, u.camera_position);
        let moving = FrameCameras {
            previous: Some(camera(1.0)),
            ..still
        };
        let t = FrameUniforms::for_iteration(&s, &moving, &scene, outer, 6);
        assert_eq!(t.temporal, 1);
        assert_eq!(t.camera_position, u.camera_position);
        assert_eq!(t.previous_camera_position, [1.0, 1.0, 2.0, (0.4f32).tan()]);
        // restir's parameters; ris's candidates and no BSDF candidate.
        let r = s.method.restir_settings().copied().unwrap();
        assert_eq!(
            [u.candidates, u.neighbors, u.bsdf_candidates],
            [r.candidates, r.neighbors, r.bsdf_candidates]
        );
        let ris = RenderSettings {
            method: Method::Ris { candidates: 3 },
            ..s
        };
        let u = FrameUniforms::for_iteration(&ris, &still, &scene, outer, 0);
        assert_eq!([u.candidates, u.bsdf_candidates], [3, 0]);
    }
}
