//! GPU time per pass from timestamp queries: each compute pass writes a timestamp at its
//! beginning and end; after each iteration the pairs are resolved, read back and summed per
//! pass name (the same name as the WGSL file, the module and the pipeline label).

use std::collections::BTreeMap;

use crate::context::{GpuContext, GpuError};

/// Timed passes per submission (16 iterations of up to 16 passes).
const MAX_SPANS: u32 = 256;

pub struct GpuTimer {
    query_set: Option<wgpu::QuerySet>,
    resolve: Option<wgpu::Buffer>,
    spans: Vec<&'static str>,
    period_ns: f64,
    /// Total milliseconds per pass name.
    pub totals_ms: BTreeMap<&'static str, f64>,
}

impl GpuTimer {
    pub fn new(ctx: &GpuContext) -> Self {
        let (query_set, resolve) = if ctx.timestamps {
            (
                Some(ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("pass timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2 * MAX_SPANS,
                })),
                Some(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamp resolve"),
                    size: 16 * MAX_SPANS as u64,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                })),
            )
        } else {
            (None, None)
        };
        Self {
            query_set,
            resolve,
            spans: Vec::new(),
            period_ns: ctx.queue.get_timestamp_period() as f64,
            totals_ms: BTreeMap::new(),
        }
    }

    /// How many iterations of `passes` timed passes fit one submission's queries.
    pub fn iterations_per_submission(&self, passes: u32) -> u32 {
        (MAX_SPANS / passes.max(1)).max(1)
    }

    pub fn enabled(&self) -> bool {
        self.query_set.is_some()
    }

    /// Timestamp writes for the next compute pass, named `name`.
    pub fn span(&mut self, name: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let set = self.query_set.as_ref()?;
        let i = self.spans.len() as u32;
        if i >= MAX_SPANS {
            return None;
        }
        self.spans.push(name);
        Some(wgpu::ComputePassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Resolves this iteration's queries into the resolve buffer (record before submitting).
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if let (Some(set), Some(buf)) = (&self.query_set, &self.resolve) {
            if !self.spans.is_empty() {
                encoder.resolve_query_set(set, 0..2 * self.spans.len() as u32, buf, 0);
            }
        }
    }

    /// After the submission completed: adds the spans' durations to the totals.
    pub fn collect(&mut self, ctx: &GpuContext) -> Result<(), GpuError> {
        let Some(buf) = &self.resolve else {
            return Ok(());
        };
        if self.spans.is_empty() {
            return Ok(());
        }
        let stamps: Vec<u64> = ctx.read_buffer(buf)?;
        for (i, name) in self.spans.drain(..).enumerate() {
            let (begin, end) = (stamps[2 * i], stamps[2 * i + 1]);
            let ms = end.saturating_sub(begin) as f64 * self.period_ns * 1e-6;
            *self.totals_ms.entry(name).or_insert(0.0) += ms;
        }
        Ok(())
    }
}
