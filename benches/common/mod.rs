//! What the benches share: the GPU context (a loud failure without one), the image size from
//! `RESTIR_BENCH_SIZE`, the bundled assets' paths.

use std::{
    path::{Path, PathBuf},
    sync::Arc,
};

use restir_gpu::GpuContext;

/// The Vulkan adapter, or a panic that says how to get one: never a skip.
pub fn gpu() -> Arc<GpuContext> {
    Arc::new(GpuContext::new().unwrap_or_else(|e| {
        panic!(
            "the benches need a Vulkan adapter (install mesa-vulkan-drivers for lavapipe, \
             the software one): {e}"
        )
    }))
}

/// `RESTIR_BENCH_SIZE=WxH`, else `default`.
pub fn bench_size(default: (u32, u32)) -> (u32, u32) {
    let Ok(value) = std::env::var("RESTIR_BENCH_SIZE") else {
        return default;
    };
    let parsed = value.split_once(['x', 'X']).and_then(|(w, h)| {
        let (w, h) = (w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?);
        (w > 0 && h > 0).then_some((w, h))
    });
    parsed.unwrap_or_else(|| {
        panic!(
            "RESTIR_BENCH_SIZE must be WIDTHxHEIGHT, both at least 1, e.g. 1920x1080 \
             (got `{value}`)"
        )
    })
}

/// A file of the repository.
pub fn asset(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(file)
}
