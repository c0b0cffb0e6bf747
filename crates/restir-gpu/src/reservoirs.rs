//! The reservoir storage of the ReSTIR passes, as a named type instead of index juggling
//! (kajiya's PingPongTemporalResource, strolle's DoubleBuffered): buffers `reservoirs_a` and
//! `reservoirs_b` ping-pong through the spatial passes, `reservoirs_history` keeps the
//! previous iteration's final reservoirs. Every bind group the frame loop uses is built here,
//! once.

use wgpu::util::DeviceExt;

use crate::layout::{PassUniforms, Reservoir};

/// One of the two ping-pong buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    A,
    B,
}

impl Slot {
    pub fn other(self) -> Self {
        match self {
            Slot::A => Slot::B,
            Slot::B => Slot::A,
        }
    }
    fn index(self) -> usize {
        match self {
            Slot::A => 0,
            Slot::B => 1,
        }
    }
}

pub struct ReservoirBuffers {
    pub a: wgpu::Buffer,
    pub b: wgpu::Buffer,
    pub history: wgpu::Buffer,
    /// out = A (initial_ris, visibility; the read bindings are B and unused).
    fill_a: wgpu::BindGroup,
    /// out = B, canonical = A, neighbours = history (iteration_reuse).
    history_into_b: wgpu::BindGroup,
    /// steps[from][k]: spatial pass k reading `from` (canonical and neighbours), writing the
    /// other slot.
    steps: [Vec<wgpu::BindGroup>; 2],
}

impl ReservoirBuffers {
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        pixels: u32,
        spatial_passes: u32,
    ) -> Self {
        let size = pixels as u64 * std::mem::size_of::<Reservoir>() as u64;
        let make = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let a = make("reservoirs_a");
        let b = make("reservoirs_b");
        let history = make("reservoirs_history");
        let pass_uniform = |k: u32| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("pass_uniforms"),
                contents: bytemuck::bytes_of(&PassUniforms {
                    pass_index: k,
                    ..Default::default()
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        };
        let group = |label,
                     out: &wgpu::Buffer,
                     canonical: &wgpu::Buffer,
                     neighbors: &wgpu::Buffer,
                     k: u32| {
            let uniform = pass_uniform(k);
            crate::bindings::bind_group(
                device,
                label,
                layout,
                &[
                    out.as_entire_binding(),
                    canonical.as_entire_binding(),
                    neighbors.as_entire_binding(),
                    uniform.as_entire_binding(),
                ],
            )
        };
        let fill_a = group("reservoirs: fill a", &a, &b, &b, 0);
        let history_into_b = group("reservoirs: history into b", &b, &a, &history, 0);
        // At least one step per slot: `read` uses step 0 to bind the final buffer.
        let steps_needed = spatial_passes.max(1);
        let steps = [
            (0..steps_needed)
                .map(|k| group("reservoirs: a to b", &b, &a, &a, k))
                .collect(),
            (0..steps_needed)
                .map(|k| group("reservoirs: b to a", &a, &b, &b, k))
                .collect(),
        ];
        Self {
            a,
            b,
            history,
            fill_a,
            history_into_b,
            steps,
        }
    }

    pub fn fill_a(&self) -> &wgpu::BindGroup {
        &self.fill_a
    }

    pub fn history_into_b(&self) -> &wgpu::BindGroup {
        &self.history_into_b
    }

    /// Spatial pass `k` reading `from` and writing `from.other()`.
    pub fn step(&self, from: Slot, k: u32) -> &wgpu::BindGroup {
        &self.steps[from.index()][k as usize]
    }

    /// A group whose canonical binding is `slot` (for shade).
    pub fn read(&self, slot: Slot) -> &wgpu::BindGroup {
        &self.steps[slot.index()][0]
    }

    pub fn buffer(&self, slot: Slot) -> &wgpu::Buffer {
        match slot {
            Slot::A => &self.a,
            Slot::B => &self.b,
        }
    }
}
