//! The acceleration structures of the hardware ray queries (`--bvh hw`,
//! [`BvhLayout::Hw`](crate::constants::BvhLayout::Hw)): one BLAS over the scene's triangles in
//! world space, in GPU order (a BVH2's leaf order: lavapipe's builder is 70-200x slower to
//! trace on randomly ordered input), so that a hit's primitive index is the renderer's
//! triangle index, in a TLAS of one instance with the identity transform. `shaders/lib/hw.wgsl`
//! queries it.

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::context::{GpuContext, GpuError};

/// The scene's BLAS and TLAS with the buffers the BLAS was built from.
pub struct SceneAccel {
    pub tlas: wgpu::Tlas,
    _blas: wgpu::Blas,
    /// Three `Float32x3` positions per triangle, GPU order.
    pub vertices: wgpu::Buffer,
    _indices: wgpu::Buffer,
    /// Wall seconds of the build on the device (upload excluded).
    pub build_seconds: f64,
}

/// Builds the acceleration structures over `triangles` (GPU order). `alpha_test`: the scene has
/// alpha-masked materials, so the geometry is not flagged opaque and the shader confirms each
/// candidate with the alpha test.
pub fn build(
    ctx: &GpuContext,
    triangles: &[[Vec3; 3]],
    alpha_test: bool,
) -> Result<SceneAccel, GpuError> {
    if !ctx.ray_queries {
        return Err(GpuError::NoRayQuery {
            adapter: ctx.adapter_info.name.clone(),
        });
    }
    let count = triangles.len() as u64;
    let limit = ctx.limits.max_blas_primitive_count as u64;
    if count > limit {
        return Err(GpuError::AccelerationStructureTooLarge {
            triangles: count,
            limit,
            adapter: ctx.adapter_info.name.clone(),
        });
    }
    let positions: Vec<[f32; 3]> = triangles
        .iter()
        .flat_map(|t| t.map(|p| p.to_array()))
        .collect();
    let indices: Vec<u32> = (0..positions.len() as u32).collect();
    let device = &ctx.device;
    let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("blas_vertices"),
        contents: bytemuck::cast_slice(&positions),
        usage: wgpu::BufferUsages::BLAS_INPUT,
    });
    let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("blas_indices"),
        contents: bytemuck::cast_slice(&indices),
        usage: wgpu::BufferUsages::BLAS_INPUT,
    });
    let size = wgpu::BlasTriangleGeometrySizeDescriptor {
        vertex_format: wgpu::VertexFormat::Float32x3,
        vertex_count: positions.len() as u32,
        index_format: Some(wgpu::IndexFormat::Uint32),
        index_count: Some(indices.len() as u32),
        flags: if alpha_test {
            wgpu::AccelerationStructureGeometryFlags::empty()
        } else {
            wgpu::AccelerationStructureGeometryFlags::OPAQUE
        },
    };
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let blas = device.create_blas(
        &wgpu::CreateBlasDescriptor {
            label: Some("scene_blas"),
            flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
            update_mode: wgpu::AccelerationStructureUpdateMode::Build,
        },
        wgpu::BlasGeometrySizeDescriptors::Triangles {
            descriptors: vec![size.clone()],
        },
    );
    let mut tlas = device.create_tlas(&wgpu::CreateTlasDescriptor {
        label: Some("scene_tlas"),
        max_instances: 1,
        flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE,
        update_mode: wgpu::AccelerationStructureUpdateMode::Build,
    });
    const IDENTITY: [f32; 12] = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    tlas[0] = Some(wgpu::TlasInstance::new(&blas, IDENTITY, 0, 0xff));
    let start = std::time::Instant::now();
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.build_acceleration_structures(
        std::iter::once(&wgpu::BlasBuildEntry {
            blas: &blas,
            geometry: wgpu::BlasGeometries::TriangleGeometries(vec![wgpu::BlasTriangleGeometry {
                size: &size,
                vertex_buffer: &vertices,
                first_vertex: 0,
                vertex_stride: 12,
                index_buffer: Some(&index_buffer),
                first_index: Some(0),
                transform_buffer: None,
                transform_buffer_offset: None,
            }]),
        }),
        std::iter::once(&tlas),
    );
    ctx.queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Validation {
            context: "building the scene's acceleration structures".to_string(),
            message: e.to_string(),
        });
    }
    ctx.wait()?;
    Ok(SceneAccel {
        tlas,
        _blas: blas,
        vertices,
        _indices: index_buffer,
        build_seconds: start.elapsed().as_secs_f64(),
    })
}
