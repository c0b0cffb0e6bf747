//! The headless wgpu device: Vulkan only, a real GPU where there is one, else Mesa's software
//! Vulkan (lavapipe). The device gets the adapter's own limits (the defaults allow only 8
//! storage buffers per stage) and timestamp queries where the adapter has them.

use thiserror::Error;

use crate::pipeline_cache::{self, PipelineCache};

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no Vulkan adapter found. Install a Vulkan driver: on Debian/Ubuntu \
         `sudo apt-get install mesa-vulkan-drivers` gives the software one (lavapipe); \
         VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json forces it ({0})"
    )]
    NoAdapter(String),
    #[error(
        "{ADAPTER_VARIABLE}={wanted:?} names none of the Vulkan adapters: {available}. Give an \
         index from that list or a part of an adapter's name, or unset {ADAPTER_VARIABLE} for \
         the first GPU"
    )]
    AdapterNotFound { wanted: String, available: String },
    #[error("the Vulkan adapter `{adapter}` refused a device: {source}")]
    Device {
        adapter: String,
        source: wgpu::RequestDeviceError,
    },
    #[error(
        "--bvh hw needs hardware ray queries (VK_KHR_ray_query and \
         VK_KHR_acceleration_structure, wgpu's EXPERIMENTAL_RAY_QUERY), which the Vulkan \
         adapter `{adapter}` lacks. Mesa >= 24.1's lavapipe has them (Mesa 25 is tested), as \
         do recent GPU drivers; or use --bvh cwbvh"
    )]
    NoRayQuery { adapter: String },
    #[error("--bvh hw: the scene's {triangles} triangles exceed the {limit} that one acceleration structure of `{adapter}` may hold; use --bvh cwbvh")]
    AccelerationStructureTooLarge {
        triangles: u64,
        limit: u64,
        adapter: String,
    },
    #[error("reuse across frames (--temporal) keeps the whole image's history in one tile, but this image needs {0} tiles on this device: render a smaller image, raise --max-tile-pixels, or use --no-temporal")]
    TemporalTiles(usize),
    #[error("GPU work failed: {0}")]
    Poll(#[from] wgpu::PollError),
    #[error("reading back a GPU buffer failed: {0}")]
    Map(String),
    #[error("{what} needs {needed} bytes in one storage buffer, but `{adapter}` allows at most {limit}: render a smaller scene or image")]
    BufferTooLarge {
        what: &'static str,
        needed: u64,
        limit: u64,
        adapter: String,
    },
    #[error("the BVH is {depth} levels deep, beyond the GPU traversal stack of {limit}: the scene's geometry is too degenerate for the BVH builder")]
    BvhTooDeep { depth: usize, limit: usize },
    #[error(transparent)]
    LightBvh(#[from] restir_scene::light_bvh::LightBvhError),
    #[error("the scene has no triangles: there is nothing to render")]
    EmptyScene,
    #[error("{0} BVH traversals overflowed the GPU stack; the image would be wrong")]
    StackOverflow(u32),
    #[error(transparent)]
    Shader(#[from] crate::shaders::ShaderError),
    #[error(transparent)]
    Reflect(#[from] crate::reflect::ReflectError),
    #[error("pipeline `{pipeline}`, binding `{binding}`: {message}")]
    Binding {
        pipeline: String,
        binding: String,
        message: String,
    },
    #[error("wgpu validation error in {context}: {message}")]
    Validation { context: String, message: String },
    #[error("the render was stopped after {iterations} iterations")]
    Stopped { iterations: u32 },
    #[error("{0}")]
    Continuation(&'static str),
}

/// The environment variable that, set to `off` (or `0`), keeps hardware ray queries off even
/// where the adapter has them: `--bvh hw` then fails as on an adapter without them (what the
/// tests of that error use).
pub const RAY_QUERY_VARIABLE: &str = "RESTIR_RAY_QUERIES";

/// Whether [`RAY_QUERY_VARIABLE`] turns ray queries off.
fn ray_queries_turned_off() -> bool {
    std::env::var(RAY_QUERY_VARIABLE).is_ok_and(|v| matches!(v.trim(), "off" | "0"))
}

/// The environment variable that picks the Vulkan adapter (on a node with several GPUs): its
/// index in the list of adapters, or a part of its name, case-insensitive. Unset, the first
/// discrete GPU is taken, else the first adapter.
pub const ADAPTER_VARIABLE: &str = "RESTIR_ADAPTER";

/// The adapter of `adapters` that `wanted` names: an index, or a part of a name.
fn pick_adapter(adapters: Vec<wgpu::Adapter>, wanted: &str) -> Result<wgpu::Adapter, GpuError> {
    let w = wanted.trim();
    let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
    let index = match w.parse::<usize>() {
        Ok(i) => (i < adapters.len()).then_some(i),
        Err(_) => {
            let w = w.to_lowercase();
            names.iter().position(|n| n.to_lowercase().contains(&w))
        }
    };
    match index {
        Some(i) => Ok(adapters.into_iter().nth(i).expect("index in range")),
        None => Err(GpuError::AdapterNotFound {
            wanted: wanted.to_string(),
            available: if names.is_empty() {
                "there are none".to_string()
            } else {
                names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| format!("{i}: {n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        }),
    }
}

/// An open device and what the renderer needs to know about it.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// Timestamp queries inside and between passes are available.
    pub timestamps: bool,
    /// The device has hardware ray queries (`Features::EXPERIMENTAL_RAY_QUERY`,
    /// VK_KHR_ray_query): the `hw` BVH layout can be used.
    pub ray_queries: bool,
    /// The persistent pipeline cache ([`crate::pipeline_cache`]); None where it is off or
    /// the adapter keeps none.
    pub pipeline_cache: Option<PipelineCache>,
}

impl GpuContext {
    /// Opens the first Vulkan adapter, preferring a discrete GPU.
    pub fn new() -> Result<Self, GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let wanted = std::env::var(ADAPTER_VARIABLE)
            .ok()
            .filter(|w| !w.trim().is_empty());
        let adapter = match wanted {
            Some(w) => pick_adapter(
                instance.enumerate_adapters(wgpu::Backends::VULKAN).await,
                &w,
            )?,
            None => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                })
                .await
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?,
        };
        let adapter_info = adapter.get_info();
        let cache_dir = pipeline_cache::cache_dir();
        let mut wanted =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        if cache_dir.is_some() {
            wanted |= wgpu::Features::PIPELINE_CACHE;
        }
        // Hardware ray queries (`--bvh hw`) where the adapter has them (VK_KHR_ray_query:
        // Mesa >= 24.1's lavapipe, recent GPU drivers). They are experimental in wgpu 30.
        let ray_queries = adapter
            .features()
            .contains(wgpu::Features::EXPERIMENTAL_RAY_QUERY)
            && !ray_queries_turned_off();
        if ray_queries {
            wanted |= wgpu::Features::EXPERIMENTAL_RAY_QUERY;
        }
        let features = adapter.features() & wanted;
        // The adapter's own limits, the acceleration-structure ones included (the defaults of
        // those are 0).
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("restir"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: if ray_queries {
                    // SAFETY: EXPERIMENTAL_RAY_QUERY is the only experimental feature asked
                    // for; its acceleration structures are built from validated buffers and
                    // the shaders that query them are naga-validated like every other.
                    unsafe { wgpu::ExperimentalFeatures::enabled() }
                } else {
                    wgpu::ExperimentalFeatures::disabled()
                },
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|source| GpuError::Device {
                adapter: adapter_info.name.clone(),
                source,
            })?;
        let pipeline_cache = cache_dir
            .filter(|_| features.contains(wgpu::Features::PIPELINE_CACHE))
            .and_then(|dir| PipelineCache::open(&device, &adapter_info, &dir));
        Ok(Self {
            pipeline_cache,
            device,
            queue,
            limits,
            timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
            ray_queries,
            adapter_info,
        })
    }

    /// The traversal `--bvh auto` picks on this device, and why: the hardware ray queries on a
    /// GPU (discrete or integrated) that has them, else the compressed wide BVH in WGSL (on
    /// lavapipe too: its ray queries are 4-17x slower than cwbvh, docs/MEASUREMENTS.md, "Ray
    /// traversal").
    pub fn auto_bvh_layout(&self) -> (restir_bvh::BvhLayout, &'static str) {
        use wgpu::DeviceType::{DiscreteGpu, IntegratedGpu};
        let gpu = matches!(self.adapter_info.device_type, DiscreteGpu | IntegratedGpu);
        match (gpu, self.ray_queries) {
            (true, true) => (restir_bvh::BvhLayout::Hw, "a GPU with hardware ray queries"),
            (true, false) => (
                restir_bvh::BvhLayout::Cwbvh,
                "a GPU without ray queries (VK_KHR_ray_query)",
            ),
            (false, _) => (
                restir_bvh::BvhLayout::Cwbvh,
                "not a GPU (a software rasteriser such as lavapipe): the WGSL traversal is faster",
            ),
        }
    }

    /// "name (backend, device type, driver)" for reports.
    pub fn adapter_description(&self) -> String {
        let i = &self.adapter_info;
        format!(
            "{} ({:?}, {:?}, {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }

    /// The pipeline cache to create pipelines with (None: none).
    pub fn pipeline_cache(&self) -> Option<&wgpu::PipelineCache> {
        self.pipeline_cache.as_ref().map(|c| c.get())
    }

    /// Saves the pipeline cache if pipelines were created since the last save (a failure is
    /// a warning, never an error).
    pub fn save_pipeline_cache(&self) {
        if let Some(c) = &self.pipeline_cache {
            c.save();
        }
    }

    /// The most bytes one storage binding may hold.
    pub fn storage_limit(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// Errors when `bytes` exceed what one storage binding may hold.
    pub fn check_storage_size(&self, what: &'static str, bytes: u64) -> Result<(), GpuError> {
        let limit = self.storage_limit();
        if bytes > limit {
            return Err(GpuError::BufferTooLarge {
                what,
                needed: bytes,
                limit,
                adapter: self.adapter_info.name.clone(),
            });
        }
        Ok(())
    }

    /// Blocks until all submitted work is done.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(())
    }

    /// Copies a buffer to the host (the buffer needs COPY_SRC).
    pub fn read_buffer<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer) -> Result<Vec<T>, GpuError> {
        self.read_bytes(buffer, buffer.size())
    }

    /// Copies the first `count` elements of a buffer to the host (the buffer needs COPY_SRC).
    pub fn read_buffer_prefix<T: bytemuck::Pod>(
        &self,
        buffer: &wgpu::Buffer,
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        let size = (count * std::mem::size_of::<T>()) as u64;
        self.read_bytes(buffer, size.min(buffer.size()))
    }

    fn read_bytes<T: bytemuck::Pod>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
    ) -> Result<Vec<T>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Map(e.to_string()))?
            .map_err(|e| GpuError::Map(e.to_string()))?;
        let data = {
            let view = staging
                .get_mapped_range(..)
                .map_err(|e| GpuError::Map(e.to_string()))?;
            bytemuck::pod_collect_to_vec(&view)
        };
        staging.unmap();
        Ok(data)
    }
}
