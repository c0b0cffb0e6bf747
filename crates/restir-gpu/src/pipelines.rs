//! The renderer's pipelines, one per pass and specialization, created at first use or all at
//! once on threads before a render (so that none is compiled inside its time budget).

use std::collections::BTreeMap;

use crate::{
    constants::Specialization,
    context::{GpuContext, GpuError},
    passes::{self, Pass},
    pipeline::Pipeline,
    schedule::dynamic_uniform,
};

/// The pipelines compiled so far, one per pass and specialization, each compiled at its first
/// use.
#[derive(Default)]
pub struct Pipelines(BTreeMap<(&'static str, Specialization), Pipeline>);

impl Pipelines {
    pub fn get_or_create(
        &mut self,
        ctx: &GpuContext,
        pass: &'static Pass,
        spec: Specialization,
    ) -> Result<&Pipeline, GpuError> {
        use std::collections::btree_map::Entry;
        Ok(match self.0.entry((pass.name, spec)) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(compile(ctx, pass, &spec)?),
        })
    }

    pub(crate) fn get(&self, key: &(&'static str, Specialization)) -> &Pipeline {
        &self.0[key]
    }

    /// Creates the pipelines of `keys` that do not exist yet, on as many threads as there are
    /// cores (a driver's compile of one pipeline is single-threaded).
    pub fn create_all(
        &mut self,
        ctx: &GpuContext,
        keys: &[(&'static Pass, Specialization)],
    ) -> Result<(), GpuError> {
        let mut missing: Vec<(&'static Pass, Specialization)> = Vec::new();
        for &(pass, spec) in keys {
            if !self.0.contains_key(&(pass.name, spec)) && !missing.contains(&(pass, spec)) {
                missing.push((pass, spec));
            }
        }
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(missing.len());
        let next = std::sync::atomic::AtomicUsize::new(0);
        let created = std::thread::scope(|scope| {
            let workers: Vec<_> = (0..threads)
                .map(|_| {
                    scope.spawn(|| {
                        let mut done = Vec::new();
                        loop {
                            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            let Some(&(pass, spec)) = missing.get(i) else {
                                return done;
                            };
                            let pipeline = compile(ctx, pass, &spec);
                            done.push(((pass.name, spec), pipeline));
                        }
                    })
                })
                .collect();
            workers
                .into_iter()
                .flat_map(|w| w.join().expect("a pipeline thread panicked"))
                .collect::<Vec<_>>()
        });
        for (key, pipeline) in created {
            self.0.insert(key, pipeline?);
        }
        Ok(())
    }

    /// How many have been compiled.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// Pass `pass`'s pipeline under `spec`.
fn compile(ctx: &GpuContext, pass: &Pass, spec: &Specialization) -> Result<Pipeline, GpuError> {
    Pipeline::new(
        ctx,
        pass.name,
        pass.source,
        passes::ENTRY_POINT,
        spec,
        &dynamic_uniform,
    )
}
