//! The bench's results: the markdown tables and the JSON.

use std::{collections::BTreeMap, fmt::Write};

use serde::Serialize;

use crate::mitsuba::MitsubaSettings;

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub width: u32,
    pub height: u32,
    pub mitsuba_spp: u32,
    pub adapter: String,
    pub scenes: Vec<SceneResult>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SceneResult {
    pub name: String,
    pub path: String,
    /// T: Mitsuba's render seconds (`mi.render` only) in the fastest variant that rendered
    /// (`mitsuba_variant`), every method's budget.
    pub mitsuba_seconds: f64,
    /// The variant whose time is T and whose image is the Mitsuba row.
    pub mitsuba_variant: String,
    /// Every variant timed, in the order they rendered: its time, or why it failed.
    pub mitsuba_variants: Vec<VariantTiming>,
    /// Mitsuba's glTF conversion and scene build (in T's variant), not in T.
    pub mitsuba_convert_seconds: f64,
    pub reference: ReferenceInfo,
    /// Mitsuba's row first, then the methods in order.
    pub methods: Vec<MethodResult>,
}

/// One Mitsuba variant's timed render of a scene.
#[derive(Clone, Debug, Serialize)]
pub struct VariantTiming {
    pub variant: String,
    /// Its `mi.render` seconds; None where it failed.
    pub render_s: Option<f64>,
    /// Its glTF conversion and scene build.
    pub convert_s: Option<f64>,
    /// Its image's relMSE against the reference.
    pub rel_mse: Option<f64>,
    /// Why it failed (one line); None where it rendered.
    pub error: Option<String>,
    /// Whether its time is T.
    pub used: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct ReferenceInfo {
    pub settings: MitsubaSettings,
    pub path: String,
    pub cached: bool,
    /// The relMSE the reference's own noise adds to every relMSE against it (expected).
    pub noise_floor: f64,
    pub render_s: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct MethodResult {
    pub name: String,
    /// The `restir render` arguments (or what Mitsuba ran).
    pub args: String,
    /// Iterations (samples per pixel) rendered.
    pub iterations: u32,
    pub wall_s: f64,
    pub rel_mse: f64,
    /// `rel_mse` less the reference's noise floor.
    pub rel_mse_corrected: f64,
    /// Mean luminance over the reference's.
    pub luminance_ratio: f64,
    /// GPU milliseconds per iteration, all passes (timestamp queries, as `restir render
    /// --stats-json`'s `gpu_ms_per_pass`); None for Mitsuba's row and without timestamps.
    pub gpu_ms_per_iteration: Option<f64>,
    /// GPU milliseconds per iteration of each pass.
    pub gpu_ms_per_pass_per_iteration: BTreeMap<String, f64>,
    /// GPU milliseconds of each pass, summed over the iterations.
    pub gpu_ms_per_pass_total: BTreeMap<String, f64>,
}

impl MethodResult {
    /// The per-pass fields of a render's per-pass totals (`RenderOutput::gpu_ms`) over its
    /// `iterations`.
    pub fn with_gpu_ms(mut self, gpu_ms: &BTreeMap<String, f64>, iterations: u32) -> Self {
        use crate::compare::run::{gpu_ms_per_iteration, passes_by_time};
        self.gpu_ms_per_iteration =
            (!gpu_ms.is_empty()).then(|| gpu_ms_per_iteration(gpu_ms, iterations));
        self.gpu_ms_per_pass_per_iteration = passes_by_time(gpu_ms, iterations)
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        self.gpu_ms_per_pass_total = gpu_ms.clone();
        self
    }
}

impl Report {
    /// The method names, in row order (those of the first scene; every scene has the same).
    pub fn method_names(&self) -> Vec<&str> {
        self.scenes.first().map_or(Vec::new(), |s| {
            s.methods.iter().map(|m| m.name.as_str()).collect()
        })
    }

    /// A table of one row per method, one column per scene, and `cell` in the cells.
    fn table(&self, out: &mut String, cell: impl Fn(&MethodResult) -> String) {
        let _ = write!(out, "| method |");
        for s in &self.scenes {
            let _ = write!(out, " {} |", s.name);
        }
        out.push('\n');
        out.push_str(&"|---".repeat(self.scenes.len() + 1));
        out.push_str("|\n");
        for (i, name) in self.method_names().into_iter().enumerate() {
            let _ = write!(out, "| {name} |");
            for s in &self.scenes {
                let _ = write!(out, " {} |", s.methods.get(i).map_or("-".into(), &cell));
            }
            out.push('\n');
        }
    }

    /// A row of `value` per scene, after a table.
    fn row(&self, out: &mut String, label: &str, value: impl Fn(&SceneResult) -> String) {
        let _ = write!(out, "| {label} |");
        for s in &self.scenes {
            let _ = write!(out, " {} |", value(s));
        }
        out.push('\n');
    }

    /// The variants timed, in order (those of the first scene; every scene has the same).
    fn variant_names(&self) -> Vec<&str> {
        self.scenes.first().map_or(Vec::new(), |s| {
            s.mitsuba_variants
                .iter()
                .map(|v| v.variant.as_str())
                .collect()
        })
    }

    /// The tables: relMSE (with the time, its variant, every variant's time and the
    /// reference's floor; a note per failed variant), iterations, GPU ms per iteration with
    /// each method's passes, and nee's seconds per iteration against Mitsuba's per sample.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "relMSE at equal time, {} x {}, on {}: every method renders within T, the time of \
             Mitsuba 3 `direct` at {} spp (mi.render only, scene load and build excluded) in \
             the fastest of its variants that rendered (T's variant, whose image is the \
             Mitsuba row)\n",
            self.width, self.height, self.adapter, self.mitsuba_spp
        );
        self.table(&mut out, |m| format!("{:.3e}", m.rel_mse));
        self.row(&mut out, "time T (s)", |s| {
            format!("{:.3}", s.mitsuba_seconds)
        });
        self.row(&mut out, "T's variant", |s| s.mitsuba_variant.clone());
        for v in self.variant_names() {
            self.row(&mut out, &format!("{v} mi.render (s)"), |s| {
                match s.mitsuba_variants.iter().find(|t| t.variant == v) {
                    Some(VariantTiming {
                        render_s: Some(t), ..
                    }) => format!("{t:.3}"),
                    Some(_) => "failed".into(),
                    None => "-".into(),
                }
            });
        }
        self.row(&mut out, "reference noise floor", |s| {
            format!("{:.1e}", s.reference.noise_floor)
        });
        self.failures(&mut out);
        let _ = writeln!(
            out,
            "\nThe reference: Mitsuba `direct` at {} spp ({} passes); its noise floor (the \
             relMSE its own noise adds to every cell) is subtracted in the JSON's \
             rel_mse_corrected.\n",
            self.scenes.first().map_or(0, |s| s.reference.settings.spp),
            self.scenes
                .first()
                .map_or(0, |s| s.reference.settings.passes),
        );
        let _ = writeln!(out, "Iterations (spp) in T:\n");
        self.table(&mut out, |m| m.iterations.to_string());
        self.gpu_ms(&mut out);
        self.nee_against_mitsuba(&mut out);
        out
    }

    /// A note per variant that failed on a scene, with its error.
    fn failures(&self, out: &mut String) {
        for s in &self.scenes {
            for v in &s.mitsuba_variants {
                if let Some(e) = &v.error {
                    let _ = writeln!(
                        out,
                        "\n**Mitsuba's {} failed on {}: T is {}'s time.** {e}",
                        v.variant, s.name, s.mitsuba_variant
                    );
                }
            }
        }
    }

    /// GPU ms per iteration: a table (all passes), then each method's passes.
    fn gpu_ms(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "\nGPU ms per iteration in T (ms/iter, all passes; timestamp queries):\n"
        );
        self.table(out, |m| {
            m.gpu_ms_per_iteration
                .map_or("-".into(), |ms| format!("{ms:.2}"))
        });
        let _ = writeln!(out, "\nPer pass (GPU ms per iteration, biggest first):\n");
        for s in &self.scenes {
            for m in s
                .methods
                .iter()
                .filter(|m| m.gpu_ms_per_iteration.is_some())
            {
                let mut passes: Vec<(&String, &f64)> =
                    m.gpu_ms_per_pass_per_iteration.iter().collect();
                passes.sort_by(|a, b| b.1.total_cmp(a.1));
                let passes: Vec<String> =
                    passes.iter().map(|(k, v)| format!("{k} {v:.2}")).collect();
                let _ = writeln!(out, "- {} / {}: {}", s.name, m.name, passes.join(", "));
            }
        }
    }

    /// nee's seconds per iteration against Mitsuba's per sample (T's variant).
    fn nee_against_mitsuba(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "\nnee's seconds per iteration vs Mitsuba's seconds per sample (T / {}):\n",
            self.mitsuba_spp
        );
        let _ = writeln!(
            out,
            "| scene | nee s/iteration | mitsuba s/spp | ratio |\n|---|---|---|---|"
        );
        for s in &self.scenes {
            let Some(nee) = s.methods.iter().find(|m| m.name == "nee") else {
                continue;
            };
            let per_iteration = nee.wall_s / nee.iterations.max(1) as f64;
            let per_sample = s.mitsuba_seconds / self.mitsuba_spp as f64;
            let _ = writeln!(
                out,
                "| {} | {per_iteration:.3e} | {per_sample:.3e} | {:.2} |",
                s.name,
                per_iteration / per_sample
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn method(name: &str, gpu_ms: &[(&str, f64)], iterations: u32) -> MethodResult {
        let totals: BTreeMap<String, f64> =
            gpu_ms.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        MethodResult {
            name: name.into(),
            args: String::new(),
            iterations,
            wall_s: 1.0,
            rel_mse: 0.5,
            rel_mse_corrected: 0.4,
            luminance_ratio: 1.0,
            gpu_ms_per_iteration: None,
            gpu_ms_per_pass_per_iteration: BTreeMap::new(),
            gpu_ms_per_pass_total: BTreeMap::new(),
        }
        .with_gpu_ms(&totals, iterations)
    }

    fn timing(variant: &str, render_s: Option<f64>, used: bool) -> VariantTiming {
        VariantTiming {
            variant: variant.into(),
            render_s,
            convert_s: render_s.map(|_| 0.1),
            rel_mse: render_s.map(|_| 0.5),
            error: render_s
                .is_none()
                .then(|| "the LLVM backend is inactive".to_string()),
            used,
        }
    }

    /// A planted report: on "a" llvm_ad_rgb failed (T from scalar_rgb), on "b" both rendered.
    #[test]
    fn the_tables_give_every_variant_a_failure_note_and_the_gpu_ms() {
        let reference = ReferenceInfo {
            settings: MitsubaSettings::direct(8, 8, 64, 4, 1001),
            path: String::new(),
            cached: true,
            noise_floor: 1e-4,
            render_s: 1.0,
        };
        let scene = |name: &str, t: f64, variant: &str, timings| SceneResult {
            name: name.into(),
            path: String::new(),
            mitsuba_seconds: t,
            mitsuba_variant: variant.into(),
            mitsuba_variants: timings,
            mitsuba_convert_seconds: 0.1,
            reference: reference.clone(),
            methods: vec![
                method("mitsuba-direct-16spp", &[], 16),
                method("nee", &[("primary_rays", 4.0), ("shade", 12.0)], 8),
            ],
        };
        let report = Report {
            width: 8,
            height: 8,
            mitsuba_spp: 16,
            adapter: "test".into(),
            scenes: vec![
                scene(
                    "a",
                    9.0,
                    "scalar_rgb",
                    vec![
                        timing("llvm_ad_rgb", None, false),
                        timing("scalar_rgb", Some(9.0), true),
                    ],
                ),
                scene(
                    "b",
                    1.5,
                    "llvm_ad_rgb",
                    vec![
                        timing("llvm_ad_rgb", Some(1.5), true),
                        timing("scalar_rgb", Some(9.0), false),
                    ],
                ),
            ],
        };
        let md = report.markdown();
        for row in [
            "| time T (s) | 9.000 | 1.500 |",
            "| T's variant | scalar_rgb | llvm_ad_rgb |",
            "| llvm_ad_rgb mi.render (s) | failed | 1.500 |",
            "| scalar_rgb mi.render (s) | 9.000 | 9.000 |",
            "**Mitsuba's llvm_ad_rgb failed on a: T is scalar_rgb's time.** the LLVM backend",
            "| mitsuba-direct-16spp | - | - |",
            "| nee | 2.00 | 2.00 |",
            "- a / nee: shade 1.50, primary_rays 0.50",
        ] {
            assert!(md.contains(row), "{row:?} not in\n{md}");
        }
        assert_eq!(md.matches("failed on").count(), 1, "{md}");
        let json = serde_json::to_value(&report).unwrap();
        let nee = &json["scenes"][0]["methods"][1];
        assert_eq!(nee["gpu_ms_per_iteration"], 2.0);
        assert_eq!(nee["gpu_ms_per_pass_per_iteration"]["shade"], 1.5);
        assert_eq!(nee["gpu_ms_per_pass_total"]["primary_rays"], 4.0);
        assert!(json["scenes"][0]["methods"][0]["gpu_ms_per_iteration"].is_null());
        let v = &json["scenes"][0]["mitsuba_variants"];
        assert_eq!(v[0]["error"], "the LLVM backend is inactive");
        assert!(v[0]["render_s"].is_null() && v[1]["used"] == true);
    }
}
