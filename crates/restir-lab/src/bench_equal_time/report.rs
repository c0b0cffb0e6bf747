//! The bench's results: the markdown tables and the JSON.

use std::fmt::Write;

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
    /// T: Mitsuba's render seconds (`mi.render` only), every method's budget.
    pub mitsuba_seconds: f64,
    /// Mitsuba's glTF conversion and scene build, not in T.
    pub mitsuba_convert_seconds: f64,
    pub reference: ReferenceInfo,
    /// Mitsuba's row first, then the methods in order.
    pub methods: Vec<MethodResult>,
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

    /// The tables: relMSE (with the time and the reference's floor), iterations, and nee's
    /// seconds per iteration against Mitsuba's per sample.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "relMSE at equal time, {} x {}, on {}: every method renders within T, the time of \
             Mitsuba 3 `direct` at {} spp (mi.render only, scene load and build excluded)\n",
            self.width, self.height, self.adapter, self.mitsuba_spp
        );
        self.table(&mut out, |m| format!("{:.3e}", m.rel_mse));
        self.row(&mut out, "time T (s)", |s| {
            format!("{:.3}", s.mitsuba_seconds)
        });
        self.row(&mut out, "reference noise floor", |s| {
            format!("{:.1e}", s.reference.noise_floor)
        });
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
        out
    }
}
