//! Mitsuba 3 through `scripts/mitsuba_reference.py` (the converter of the correctness tests):
//! the timed render at Mitsuba's spp and the cached converged reference.

use std::{
    path::{Path, PathBuf},
    process::Command,
};

use anyhow::{Context, Result};
use serde::Serialize;

use crate::compare::metrics::{read_rgba_exr, reference_noise_floor};

/// How to run the converter.
#[derive(Clone, Debug)]
pub struct Mitsuba {
    pub python: String,
    pub script: PathBuf,
}

/// One run of the converter: its mean image and, with several passes, the per-pixel
/// standard error of that mean.
#[derive(Clone, Debug)]
pub struct MitsubaImage {
    pub width: u32,
    pub height: u32,
    pub mean: Vec<[f32; 4]>,
    pub stderr: Option<Vec<[f32; 3]>>,
    /// The script's `seconds.render`: the `mi.render` calls only (no Python start, glTF
    /// conversion, `mi.load_dict` scene build or EXR write).
    pub render_s: f64,
    /// The script's `seconds.convert`: reading the glTF and building the Mitsuba scene.
    pub convert_s: f64,
}

/// What a rendering asks for.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MitsubaSettings {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub passes: u32,
    pub seed: u32,
}

impl Mitsuba {
    /// Renders `scene` with Mitsuba's `direct` integrator, writing `stem.exr`,
    /// `stem.stderr.exr` (with 2 passes or more) and `stem.json` (last), and reads them back.
    pub fn render(&self, scene: &Path, s: MitsubaSettings, stem: &Path) -> Result<MitsubaImage> {
        if let Some(dir) = stem.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let (exr, err, json) = files(stem);
        let mut cmd = Command::new(&self.python);
        cmd.arg(&self.script)
            .arg(scene)
            .arg("-o")
            .arg(&exr)
            .args(["--integrator", "direct"])
            .args(["--width", &s.width.to_string()])
            .args(["--height", &s.height.to_string()])
            .args(["--spp", &s.spp.to_string()])
            .args(["--passes", &s.passes.to_string()])
            .args(["--seed", &s.seed.to_string()])
            .arg("--json")
            .arg(&json);
        if s.passes >= 2 {
            cmd.arg("--stderr").arg(&err);
        }
        // An earlier, interrupted run must not pass for this one.
        let _ = std::fs::remove_file(&json);
        let out = cmd.output().with_context(|| {
            format!(
                "running {} {} (Mitsuba 3: scripts/ensure-mitsuba.sh installs it)",
                self.python,
                self.script.display()
            )
        })?;
        anyhow::ensure!(
            out.status.success(),
            "Mitsuba could not render {} ({}):\n{}",
            scene.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim_end()
        );
        read(stem, s.passes >= 2)
    }

    /// The converged reference of `scene` at `s`, from `cache` when a complete earlier one
    /// (same scene file contents, size, spp, passes and seed) is there; else rendered into
    /// it. Returns it and whether it came from the cache.
    pub fn reference(
        &self,
        scene: &Path,
        s: MitsubaSettings,
        cache: &Path,
    ) -> Result<(MitsubaImage, PathBuf, bool)> {
        anyhow::ensure!(s.passes >= 2, "the reference needs 2 passes or more");
        let stem = cache.join("references").join(reference_key(scene, s)?);
        let (_, _, json) = files(&stem);
        if json.exists() {
            if let Ok(image) = read(&stem, true) {
                return Ok((image, stem, true));
            }
        }
        let image = self.render(scene, s, &stem)?;
        Ok((image, stem, false))
    }
}

/// The files of a run: mean, standard error, statistics.
fn files(stem: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let with = |ext: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(ext);
        PathBuf::from(name)
    };
    (with(".exr"), with(".stderr.exr"), with(".json"))
}

/// Reads the images and seconds of a finished run.
fn read(stem: &Path, with_stderr: bool) -> Result<MitsubaImage> {
    let (exr, err, json) = files(stem);
    let (width, height, mean) = read_rgba_exr(&exr)
        .with_context(|| format!("reading Mitsuba's image {}", exr.display()))?;
    let stderr = if with_stderr {
        let (w, h, e) = read_rgba_exr(&err)
            .with_context(|| format!("reading Mitsuba's standard errors {}", err.display()))?;
        anyhow::ensure!(
            (w, h) == (width, height),
            "{} has another size",
            err.display()
        );
        Some(e.iter().map(|p| [p[0], p[1], p[2]]).collect())
    } else {
        None
    };
    let text =
        std::fs::read_to_string(&json).with_context(|| format!("reading {}", json.display()))?;
    let stats: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", json.display()))?;
    let seconds = |k: &str| {
        stats["seconds"][k]
            .as_f64()
            .with_context(|| format!("{} has no seconds.{k}", json.display()))
    };
    Ok(MitsubaImage {
        width,
        height,
        mean,
        stderr,
        render_s: seconds("render")?,
        convert_s: seconds("convert")?,
    })
}

impl MitsubaImage {
    /// The expected relMSE a reference's own noise adds to every relMSE measured against it
    /// ([`reference_noise_floor`] with the variance of its mean, stderr^2, as one iteration).
    pub fn noise_floor(&self) -> Option<f64> {
        let se = self.stderr.as_ref()?;
        let var: Vec<[f32; 3]> = se.iter().map(|e| e.map(|c| c * c)).collect();
        Some(reference_noise_floor(&self.mean, &var, 1))
    }
}

/// The cache file name of a reference: the scene's file stem, a hash of its contents, and
/// the settings.
fn reference_key(scene: &Path, s: MitsubaSettings) -> Result<String> {
    Ok(format!(
        "{}-{}x{}-{}spp-{}passes-seed{}",
        scene_key(scene)?,
        s.width,
        s.height,
        s.spp,
        s.passes,
        s.seed
    ))
}

/// A scene file's name in a cache: its file stem and a hash (FNV-1a, 64 bits) of its contents.
pub(crate) fn scene_key(scene: &Path) -> Result<String> {
    let bytes = std::fs::read(scene).with_context(|| format!("reading {}", scene.display()))?;
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    let stem = scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    Ok(format!("{stem}-{hash:016x}"))
}
