//! The comparison's reports: the aligned text table and the JSON.

use std::{collections::BTreeMap, fmt::Write as _};

use restir_gpu::{BiasMode, RenderSettings, Shading, Visibility};
use serde::Serialize;

use super::{
    blocks::Block,
    metrics::Reference,
    plan::Configuration,
    run::{Comparison, Row},
};

/// The table's columns.
const HEADER: [&str; 15] = [
    "method",
    "bias",
    "reuse it.",
    "shading",
    "visib.",
    "spp",
    "wall s",
    "gpu ms/it",
    "biggest passes (gpu ms/it)",
    "relMSE",
    "vs nee",
    "lum ratio",
    "worst block",
    "worst |z|",
    "off blocks",
];

/// Whether column `i` holds text (left-aligned) rather than numbers (right-aligned).
fn is_text(i: usize) -> bool {
    i < 5 || i == 8
}

/// `1.234e-3`: relMSE spans decades.
fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "-".into()
    }
}

/// `name`, or `-` where the method has no such parameter.
fn or_dash(name: Option<&'static str>) -> &'static str {
    name.unwrap_or("-")
}

/// A row's cells, in [`HEADER`]'s order.
fn cells(r: &Row) -> [String; 15] {
    let c = &r.config;
    let passes = r
        .passes_by_time()
        .iter()
        .take(3)
        .map(|(n, ms)| format!("{n} {ms:.1}"))
        .collect::<Vec<_>>()
        .join(", ");
    [
        match c {
            Configuration::Nee(_) => c.label(),
            _ => c.method_name().to_string(),
        },
        or_dash(c.bias().map(BiasMode::name)).to_string(),
        or_dash(c.reuse_iterations().map(|on| if on { "on" } else { "off" })).to_string(),
        or_dash(c.shading().map(Shading::name)).to_string(),
        or_dash(c.visibility().map(Visibility::name)).to_string(),
        r.spp.to_string(),
        format!("{:.2}", r.wall_s),
        format!("{:.1}", r.gpu_ms_per_iteration()),
        passes,
        sci(r.rel_mse),
        format!("{:.4}", r.rel_mse_vs_nee),
        format!("{:.4}", r.luminance_ratio),
        r.blocks
            .worst_ratio()
            .map_or("-".into(), |b| format!("{:.4}", b.ratio())),
        r.blocks
            .worst_z()
            .map_or("-".into(), |b| format!("{:.1}", b.z().abs())),
        format!(
            "{}/{}",
            r.blocks.disagreeing(3.0, 0.01).len(),
            r.blocks.blocks.len() + r.blocks.dark_blocks.len()
        ),
    ]
}

/// One titled section of the table: the header and the rows, each column as wide as its
/// widest cell.
fn section(s: &mut String, title: &str, rows: &[Row]) {
    let cells: Vec<[String; 15]> = rows.iter().map(cells).collect();
    let widths: Vec<usize> = (0..HEADER.len())
        .map(|i| {
            cells
                .iter()
                .map(|c| c[i].len())
                .chain([HEADER[i].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |s: &mut String, cols: &[&str]| {
        let mut l = String::new();
        for (i, c) in cols.iter().enumerate() {
            let w = widths[i];
            let _ = if is_text(i) {
                write!(l, "{c:<w$}  ")
            } else {
                write!(l, "{c:>w$}  ")
            };
        }
        let _ = writeln!(s, "{}", l.trim_end());
    };
    let _ = writeln!(s, "\n{title}");
    line(s, &HEADER);
    for c in &cells {
        line(s, &c.each_ref().map(|x| x.as_str()));
    }
}

impl Comparison {
    /// The rows as an aligned text table, one section per budget, with the reference's
    /// provenance and noise floor above.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} x {}, reference: {}{}",
            self.width,
            self.height,
            self.reference.source,
            match self.reference.noise_floor {
                Some(f) => format!(" (its own noise adds ~{} to every relMSE)", sci(f)),
                None => String::new(),
            }
        );
        let block = self.equal_spp.first().map_or(32, |r| r.blocks.block);
        let _ = writeln!(
            s,
            "worst block: the {block} x {block} block whose mean luminance over the reference's \
             is furthest from 1; worst |z|: the largest |difference| / standard error of a \
             block (restir's pixels are correlated by its reuse: its |z| reads high); off \
             blocks: those outside 3 SE + 1% of the reference{}",
            if self.reference.standard_error.is_none() {
                " (the reference's own error is unknown: give --reference-stderr)"
            } else {
                ""
            }
        );
        section(&mut s, "equal spp", &self.equal_spp);
        if let Some(t) = self.time_budget {
            let t = t.as_secs_f64();
            section(&mut s, &format!("equal time ({t:.2} s)"), &self.equal_time);
            // A render always completes its first iteration: where one iteration outlasts the
            // budget, the equal-time row is not at equal time, and the reader must know.
            for r in self.equal_time.iter().filter(|r| r.wall_s > 1.5 * t) {
                let _ = writeln!(
                    s,
                    "note: {} ran {:.2} s, over the {t:.2} s budget: one iteration takes \
                     longer than the budget (give a larger --time-budget)",
                    r.config.label(),
                    r.wall_s,
                );
            }
        }
        s
    }

    /// The JSON report of the comparison of `scene` on `adapter`.
    pub fn report<'a>(&'a self, scene: &'a str, adapter: &'a str) -> Report<'a> {
        Report {
            scene,
            adapter,
            width: self.width,
            height: self.height,
            reference: &self.reference,
            time_budget_s: self.time_budget.map(|t| t.as_secs_f64()),
            rows: self
                .equal_spp
                .iter()
                .chain(&self.equal_time)
                .map(RowReport::new)
                .collect(),
        }
    }
}

/// What `compare --json` writes.
#[derive(Serialize)]
pub struct Report<'a> {
    pub scene: &'a str,
    pub adapter: &'a str,
    pub width: u32,
    pub height: u32,
    pub reference: &'a Reference,
    /// The equal-time budget (null where the equal-time renders were skipped).
    pub time_budget_s: Option<f64>,
    /// The equal-spp rows, then the equal-time ones.
    pub rows: Vec<RowReport<'a>>,
}

/// One row of [`Report`]: the configuration (null where the method has no such parameter),
/// the times and the scores, and every setting of the render.
#[derive(Serialize)]
pub struct RowReport<'a> {
    /// `equal_spp` or `equal_time`.
    pub budget: &'static str,
    pub label: String,
    pub method: &'static str,
    pub bias: Option<BiasMode>,
    pub reuse_iterations: Option<bool>,
    pub shading: Option<Shading>,
    pub visibility: Option<Visibility>,
    pub spp: u32,
    pub wall_s: f64,
    pub gpu_ms_per_iteration: f64,
    pub gpu_ms_per_pass_per_iteration: BTreeMap<&'a str, f64>,
    pub gpu_ms_per_pass_total: &'a BTreeMap<String, f64>,
    pub rel_mse: f64,
    /// Null where `nee`'s relMSE is unknown.
    pub rel_mse_vs_nee: f64,
    pub mean_luminance_ratio: f64,
    /// Block side in pixels of the two blocks below.
    pub block: u32,
    /// The block whose mean-luminance ratio is furthest from 1.
    pub worst_block_ratio: Option<&'a Block>,
    /// The block with the largest |z|.
    pub worst_block_z: Option<&'a Block>,
    /// Blocks outside 3 SE + 1% of the reference, and all blocks.
    pub blocks_outside_3se_1pct: usize,
    pub blocks: usize,
    pub settings: &'a RenderSettings,
}

impl<'a> RowReport<'a> {
    fn new(r: &'a Row) -> Self {
        Self {
            budget: r.budget.key(),
            label: r.config.label(),
            method: r.config.method_name(),
            bias: r.config.bias(),
            reuse_iterations: r.config.reuse_iterations(),
            shading: r.config.shading(),
            visibility: r.config.visibility(),
            spp: r.spp,
            wall_s: r.wall_s,
            gpu_ms_per_iteration: r.gpu_ms_per_iteration(),
            gpu_ms_per_pass_per_iteration: r.passes_by_time().into_iter().collect(),
            gpu_ms_per_pass_total: &r.gpu_ms,
            rel_mse: r.rel_mse,
            rel_mse_vs_nee: r.rel_mse_vs_nee,
            mean_luminance_ratio: r.luminance_ratio,
            block: r.blocks.block,
            worst_block_ratio: r.blocks.worst_ratio(),
            worst_block_z: r.blocks.worst_z(),
            blocks_outside_3se_1pct: r.blocks.disagreeing(3.0, 0.01).len(),
            blocks: r.blocks.blocks.len() + r.blocks.dark_blocks.len(),
            settings: &r.settings,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;
    use crate::compare::blocks::{BlockComparison, BlockImage};
    use crate::compare::plan::Budget;

    fn row(config: Configuration, budget: Budget, rel_mse: f64) -> Row {
        Row {
            config,
            budget,
            settings: config.settings(&RenderSettings::default()),
            spp: 4,
            wall_s: 0.5,
            gpu_ms: [
                ("shade".to_string(), 2.0),
                ("primary_rays".to_string(), 6.0),
            ]
            .into(),
            rel_mse,
            rel_mse_vs_nee: rel_mse / 0.5,
            luminance_ratio: 1.0,
            blocks: {
                let b = BlockImage::from_pixels(8, 8, 4, &[1.0; 64], &[0.01; 64]);
                BlockComparison::new(&b, &b)
            },
        }
    }

    fn comparison() -> Comparison {
        let spp = Budget::EqualSpp(4);
        let time = Budget::EqualTime(Duration::from_millis(200));
        Comparison {
            width: 8,
            height: 8,
            reference: Reference {
                width: 8,
                height: 8,
                mean: vec![[1.0; 4]; 64],
                source: "ref.exr".into(),
                spp: None,
                seed: None,
                wall_s: None,
                noise_floor: None,
                standard_error: None,
                standard_error_source: None,
            },
            equal_spp: vec![
                row(Configuration::nee(), spp, 0.5),
                row(Configuration::restir(BiasMode::Hmis, false), spp, 0.1),
            ],
            time_budget: Some(Duration::from_millis(200)),
            equal_time: vec![row(Configuration::nee(), time, f64::NAN)],
        }
    }

    #[test]
    fn table_has_a_section_per_budget() {
        let t = comparison().table();
        assert!(t.starts_with("8 x 8, reference: ref.exr\n"), "{t}");
        assert!(t.contains("\nequal spp\nmethod  bias"), "{t}");
        assert!(t.contains("\nequal time (0.20 s)\n"), "{t}");
        let restir = t.lines().find(|l| l.starts_with("restir")).unwrap();
        let cols: Vec<&str> = restir.split_whitespace().collect();
        assert_eq!(
            cols[..6],
            ["restir", "hmis", "off", "inputs", "reuse", "4"],
            "{restir}"
        );
        assert!(restir.contains("primary_rays 1.5, shade 0.5"), "{restir}");
        assert!(restir.contains("1.000e-1"), "{restir}");
        // A 0.5 s render over a 0.2 s budget is pointed out.
        assert!(
            t.contains("note: nee ran 0.50 s, over the 0.20 s budget"),
            "{t}"
        );
    }

    #[test]
    fn json_has_every_row_and_its_settings() {
        let c = comparison();
        let v = serde_json::to_value(c.report("scene.gltf", "llvmpipe")).unwrap();
        assert_eq!(v["scene"], "scene.gltf");
        assert_eq!(v["adapter"], "llvmpipe");
        assert_eq!(v["time_budget_s"], 0.2);
        assert_eq!(
            v["reference"],
            serde_json::json!({"source": "ref.exr", "spp": null, "seed": null,
                "wall_s": null, "noise_floor_rel_mse": null, "standard_error_source": null})
        );
        let rows = v["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        let nee = &rows[0];
        assert_eq!(
            (&nee["budget"], &nee["label"]),
            (&"equal_spp".into(), &"nee".into())
        );
        assert!(nee["bias"].is_null() && nee["shading"].is_null());
        assert_eq!(
            nee["settings"]["method"],
            serde_json::json!({"name": "nee"})
        );
        assert_eq!(nee["gpu_ms_per_iteration"], 2.0);
        assert_eq!(nee["gpu_ms_per_pass_per_iteration"]["primary_rays"], 1.5);
        assert_eq!(nee["gpu_ms_per_pass_total"]["shade"], 2.0);
        let restir = &rows[1];
        assert_eq!(restir["label"], "restir-hmis-no-reuse");
        assert_eq!(restir["bias"], "hmis");
        assert_eq!(restir["reuse_iterations"], false);
        assert_eq!(restir["shading"], "inputs");
        assert_eq!(
            restir["settings"],
            serde_json::to_value(&c.equal_spp[1].settings).unwrap()
        );
        assert_eq!(restir["settings"]["method"]["bias"], "hmis");
        assert_eq!(rows[2]["budget"], "equal_time");
        assert!(rows[2]["rel_mse"].is_null(), "NaN is null");
    }
}
