//! Histograms of the 1-D experiments: for each experiment of an
//! [`ExperimentsReport`](restir_math::experiments::ExperimentsReport), the samples that its
//! RIS estimator selected, as a density histogram, under the normalised target
//! p_hat / integral they should follow (figures 2-4 of the founding document).
//!
//! Text is drawn with DejaVu Sans from the `dejavu` crate, registered with plotters' ab_glyph
//! backend from the embedded bytes, so the plots never depend on the machine's fonts. Each PNG
//! is rendered into memory, encoded, written to a temporary file in the destination folder and
//! renamed over the final name, so a reader never sees a half-written file.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{anyhow, Context, Result};
use image::ImageEncoder;
use plotters::prelude::*;
use plotters::style::FontStyle;
use restir_math::experiments::{Experiment, ExperimentsReport};

/// Width and height of each plot in pixels.
const SIZE: (u32, u32) = (900, 560);
/// Equal-width histogram bins over the target's domain.
const BINS: usize = 60;
/// The font family name the embedded font is registered under.
const FONT: &str = "sans-serif";

/// Registers DejaVu Sans with plotters once per process.
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "the embedded DejaVu Sans font did not parse".to_owned())
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

/// Writes `experiment<id>_histogram.png` for every experiment of `report` into `dir`
/// (created if missing) and returns the paths written, in the report's order.
pub fn write_histograms(report: &ExperimentsReport, dir: &Path) -> Result<Vec<PathBuf>> {
    register_font()?;
    fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    report
        .experiments
        .iter()
        .map(|experiment| {
            let path = dir.join(format!("experiment{}_histogram.png", experiment.id));
            let png = render_png(experiment, report.candidates)
                .with_context(|| format!("cannot draw experiment {}", experiment.id))?;
            write_atomically(&path, &png)?;
            Ok(path)
        })
        .collect()
}

/// Renders one experiment's histogram and target curve, encoded as PNG.
fn render_png(experiment: &Experiment, candidates: usize) -> Result<Vec<u8>> {
    let (width, height) = SIZE;
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    draw(experiment, candidates, &mut rgb).map_err(|e| anyhow!("plotters: {e}"))?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, width, height, image::ExtendedColorType::Rgb8)
        .context("cannot encode the PNG")?;
    Ok(png)
}

/// Draws into an RGB8 buffer of [`SIZE`].
fn draw(
    experiment: &Experiment,
    candidates: usize,
    rgb: &mut [u8],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(rgb, SIZE).into_drawing_area();
    root.fill(&WHITE)?;

    let (lo, hi) = experiment.histogram_target.domain;
    let counts = experiment.histogram(BINS);
    let n = experiment.selected_samples.len().max(1) as f64;
    let bin_width = (hi - lo) / BINS as f64;
    let densities: Vec<f64> = counts.iter().map(|&c| c as f64 / (n * bin_width)).collect();
    let y_max = densities
        .iter()
        .copied()
        .chain(experiment.target_curve.iter().map(|&(_, p)| p))
        .fold(0.0f64, f64::max)
        * 1.15;

    let caption = format!(
        "Experiment {}: {} (M = {candidates}, {} samples)",
        experiment.id,
        experiment.title,
        experiment.selected_samples.len()
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (FONT, 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(lo..hi, 0.0..y_max.max(1e-9))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc("x")
        .y_desc("density")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()?;

    let bar = RGBColor(90, 140, 210);
    chart
        .draw_series(densities.iter().enumerate().map(|(b, &d)| {
            let x0 = lo + b as f64 * bin_width;
            Rectangle::new([(x0, 0.0), (x0 + bin_width, d)], bar.mix(0.55).filled())
        }))?
        .label(format!("selected samples: {}", experiment.selected_by))
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], bar.filled()));
    chart
        // One path element: the `line_series` feature of plotters is not enabled.
        .draw_series(std::iter::once(PathElement::new(
            experiment.target_curve.clone(),
            RED.stroke_width(2),
        )))?
        .label("p_hat / integral")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_one_decodable_png_per_experiment() {
        let report = restir_math::experiments::run_all(2_000, 1);
        let dir = std::env::temp_dir().join(format!("restir-plots-test-{}", std::process::id()));
        let paths = write_histograms(&report, &dir).unwrap();
        assert_eq!(paths.len(), report.experiments.len());
        // Twice: the second write replaces the files in place.
        assert_eq!(write_histograms(&report, &dir).unwrap(), paths);
        for path in &paths {
            let img = image::open(path).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), SIZE, "{}", path.display());
            let is_red = |p: &image::Rgb<u8>| p[0] > 200 && p[1] < 60 && p[2] < 60;
            let is_bar = |p: &image::Rgb<u8>| p[2] > 180 && p[0] < 190 && p[2] > p[0] + 30;
            assert!(
                img.pixels().filter(|p| is_red(p)).count() > 500,
                "no target curve"
            );
            assert!(
                img.pixels().filter(|p| is_bar(p)).count() > 20_000,
                "no histogram"
            );
        }
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|name| name.to_string_lossy().starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
