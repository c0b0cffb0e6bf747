//! What a render returns: the image of its region with its AOVs and statistics, filled tile
//! by tile.

use std::collections::BTreeMap;

use crate::{
    layout::Accumulator,
    settings::RenderSettings,
    tiles::{Region, Tile, TilePlan},
};

/// Rays traced by a render, counted on the GPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RayCounts {
    /// Closest-hit rays (camera rays).
    pub closest: u64,
    /// Any-hit shadow rays.
    pub shadow: u64,
}

/// What a render returns.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The rendered region's size (the whole image unless a region was asked for).
    pub width: u32,
    pub height: u32,
    /// The full image the region is part of, and the region's top-left pixel in it.
    pub full_width: u32,
    pub full_height: u32,
    pub origin: [u32; 2],
    pub iterations: u32,
    /// Mean radiance per pixel (RGB, A = 1), row-major from the top-left.
    pub mean: Vec<[f32; 4]>,
    /// Per-pixel sample variance of the iterations' estimates (RGB), Welford's m2 / (n - 1).
    pub variance: Vec<[f32; 3]>,
    pub albedo: Vec<[f32; 3]>,
    pub normal: Vec<[f32; 3]>,
    pub depth: Vec<f32>,
    /// Rays traced, counted on the GPU over all iterations.
    pub rays: RayCounts,
    /// GPU milliseconds per pass, summed over iterations (empty without timestamp queries).
    pub gpu_ms: BTreeMap<String, f64>,
    pub render_seconds: f64,
    /// Wall seconds of creating (and having the driver compile) the pipelines this render
    /// needs and its bind groups, before `render_seconds` and the time budget start: small
    /// where an earlier render of the renderer, or the driver's cache, had them.
    pub compile_seconds: f64,
    /// How the region was cut into tiles (None before rendering).
    pub tiles: Option<TilePlan>,
    /// Pixels traced times iterations, over all tiles with their aprons: what the ray counts
    /// are per.
    pub pixel_iterations: u64,
    /// With reuse across frames (`temporal`), per pixel: the motion vector, the previous
    /// camera's film position of the pixel's surface point minus this camera's (pixels, x
    /// right, y down; 0 without a surface or a previous frame), and the history reservoirs
    /// that temporal_reuse admitted. Empty without `temporal`.
    pub motion: Vec<[f32; 2]>,
    pub history_inputs: Vec<f32>,
}

impl RenderOutput {
    /// An empty image of `region` of the settings' image, to be filled tile by tile.
    pub(crate) fn new(s: &RenderSettings, region: Region) -> Self {
        let n = region.pixels() as usize;
        Self {
            width: region.width(),
            height: region.height(),
            full_width: s.width,
            full_height: s.height,
            origin: [region.x0, region.y0],
            iterations: 0,
            mean: vec![[0.0; 4]; n],
            variance: vec![[0.0; 3]; n],
            albedo: vec![[0.0; 3]; n],
            normal: vec![[0.0; 3]; n],
            depth: vec![0.0; n],
            rays: RayCounts::default(),
            gpu_ms: BTreeMap::new(),
            render_seconds: 0.0,
            compile_seconds: 0.0,
            tiles: None,
            pixel_iterations: 0,
            motion: Vec::new(),
            history_inputs: Vec::new(),
        }
    }

    /// Copies temporal_reuse's output of `tile` (motion, history admitted).
    pub(crate) fn store_temporal(&mut self, tile: &Tile, temporal_out: &[[f32; 4]]) {
        let n = (self.width * self.height) as usize;
        self.motion.resize(n, [0.0; 2]);
        self.history_inputs.resize(n, 0.0);
        let (inner, outer) = (tile.inner, tile.outer);
        for y in inner.y0..inner.y1 {
            for x in inner.x0..inner.x1 {
                let t = temporal_out[((y - outer.y0) * outer.width() + x - outer.x0) as usize];
                let i = ((y - self.origin[1]) * self.width + x - self.origin[0]) as usize;
                self.motion[i] = [t[0], t[1]];
                self.history_inputs[i] = t[2];
            }
        }
    }

    /// Copies the pixels of `tile` that it writes out from its accumulators (the tile with
    /// its apron, row-major), after `iterations` iterations.
    pub(crate) fn store_tile(&mut self, tile: &Tile, acc: &[Accumulator], iterations: u32) {
        let n = iterations.max(1) as f32;
        let denom = (n - 1.0).max(1.0);
        let (inner, outer) = (tile.inner, tile.outer);
        for y in inner.y0..inner.y1 {
            for x in inner.x0..inner.x1 {
                let a = &acc[((y - outer.y0) * outer.width() + x - outer.x0) as usize];
                let i = ((y - self.origin[1]) * self.width + x - self.origin[0]) as usize;
                self.mean[i] = [a.mean[0], a.mean[1], a.mean[2], 1.0];
                self.variance[i] = [a.m2[0] / denom, a.m2[1] / denom, a.m2[2] / denom];
                self.albedo[i] = [a.albedo_depth[0], a.albedo_depth[1], a.albedo_depth[2]];
                self.normal[i] = [a.normal[0], a.normal[1], a.normal[2]];
                self.depth[i] = a.albedo_depth[3];
            }
        }
    }
}
