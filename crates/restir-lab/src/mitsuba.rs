//! Mitsuba 3 through `scripts/mitsuba_reference.py` (the glTF converter and renderer of the
//! correctness tests): the one runner of the equal-time bench and of tests/generated.rs, with
//! one on-disk cache.
//!
//! [`Mitsuba::render`] runs the script (uncached: the bench's timed render);
//! [`Mitsuba::cached`] gives the image of a cache folder when a complete earlier run of the
//! same request is there, else renders it into it. A cached run is named by
//! [`Mitsuba::cache_key`]: readable settings, then the first 16 hex digits of a SHA-256 over
//! the script's bytes, its Mitsuba variant (the one [`Mitsuba::variant`] selects, else the
//! script's `VARIANT` line), the scene file's bytes and every render argument (integrator,
//! max depth, size, spp, passes, seed), so that a changed scene, script, variant or setting is
//! never answered from the cache.

use std::{
    ffi::OsString,
    path::{Path, PathBuf},
    process::Command,
};

use anyhow::{Context, Result};
use serde::Serialize;

use crate::compare::metrics::{read_rgba_exr, reference_noise_floor};
use crate::compare::BlockImage;
use crate::files::{file_sha256, sha256_hex, stem};

/// How to run the converter.
#[derive(Clone, Debug)]
pub struct Mitsuba {
    pub python: String,
    pub script: PathBuf,
    /// The Mitsuba variant (the script's `--variant`, e.g. `llvm_ad_rgb`); None: the script's
    /// default, its `VARIANT` line (`scalar_rgb`).
    pub variant: Option<String>,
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
    /// The variant that rendered it (the script's `variant`).
    pub variant: String,
}

/// Mitsuba's integrator: `direct` (one emitter and one BSDF sample, MIS; depth 1) or `path`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    #[default]
    Direct,
    Path,
}

impl Integrator {
    /// The script's `--integrator` value.
    pub const fn name(self) -> &'static str {
        match self {
            Integrator::Direct => "direct",
            Integrator::Path => "path",
        }
    }
}

/// What a rendering asks for. The integrator and depth are not in the bench's JSON (which
/// has always rendered `direct` at the script's default depth).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MitsubaSettings {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub passes: u32,
    pub seed: u32,
    #[serde(skip)]
    pub integrator: Integrator,
    /// The script's `--max-depth` (the project's depth: 1 is direct light only); None leaves
    /// it to the script (1).
    #[serde(skip)]
    pub max_depth: Option<u32>,
}

impl MitsubaSettings {
    /// `direct` at the script's default depth.
    pub const fn direct(width: u32, height: u32, spp: u32, passes: u32, seed: u32) -> Self {
        Self {
            width,
            height,
            spp,
            passes,
            seed,
            integrator: Integrator::Direct,
            max_depth: None,
        }
    }

    /// The render arguments of the script, in order (without the scene and the files).
    pub fn args(&self) -> Vec<String> {
        let mut args: Vec<String> = [
            ("--integrator", self.integrator.name().to_string()),
            ("--width", self.width.to_string()),
            ("--height", self.height.to_string()),
            ("--spp", self.spp.to_string()),
            ("--passes", self.passes.to_string()),
            ("--seed", self.seed.to_string()),
        ]
        .into_iter()
        .flat_map(|(k, v)| [k.to_string(), v])
        .collect();
        if let Some(d) = self.max_depth {
            args.extend(["--max-depth".to_string(), d.to_string()]);
        }
        args
    }

    /// Whether the run writes (and reads back) the standard errors: 2 passes or more.
    pub const fn with_stderr(&self) -> bool {
        self.passes >= 2
    }
}

impl Mitsuba {
    /// The script run by `python`, in its default variant.
    pub fn new(python: impl Into<String>, script: impl Into<PathBuf>) -> Self {
        Self {
            python: python.into(),
            script: script.into(),
            variant: None,
        }
    }

    /// This runner in `variant`.
    pub fn with_variant(&self, variant: &str) -> Self {
        Self {
            variant: Some(variant.to_string()),
            ..self.clone()
        }
    }

    /// The variant it renders in: [`Self::variant`], else the script's `VARIANT` line.
    pub fn variant_name(&self) -> Result<String> {
        if let Some(v) = &self.variant {
            return Ok(v.clone());
        }
        let script = std::fs::read(&self.script)
            .with_context(|| format!("reading {}", self.script.display()))?;
        Ok(script_variant(&String::from_utf8_lossy(&script)).unwrap_or_default())
    }

    /// Renders `scene` at `s` (uncached), writing `stem.exr`,
    /// `stem.stderr.exr` (with 2 passes or more) and `stem.json` (last), and reads them back.
    pub fn render(&self, scene: &Path, s: MitsubaSettings, stem: &Path) -> Result<MitsubaImage> {
        if let Some(dir) = stem.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let (_, _, json) = files(stem);
        let mut cmd = Command::new(&self.python);
        cmd.args(self.command_args(scene, s, stem));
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
        read(stem, s.with_stderr())
    }

    /// The script and its arguments for `scene` at `s`, writing `stem.exr`, `stem.json` and
    /// (with 2 passes or more) `stem.stderr.exr`.
    pub fn command_args(&self, scene: &Path, s: MitsubaSettings, stem: &Path) -> Vec<OsString> {
        let (exr, err, json) = files(stem);
        let mut args: Vec<OsString> = vec![
            self.script.clone().into(),
            scene.into(),
            "-o".into(),
            exr.into(),
        ];
        args.extend(s.args().into_iter().map(OsString::from));
        args.extend(["--json".into(), json.into()]);
        if let Some(v) = &self.variant {
            args.extend(["--variant".into(), v.into()]);
        }
        if s.with_stderr() {
            args.extend(["--stderr".into(), err.into()]);
        }
        args
    }

    /// The image of `scene` at `s` from the cache folder `cache` when a complete earlier run
    /// of the same request ([`Self::cache_key`]) is there; else rendered into it (into
    /// temporary files renamed into place, the statistics last, so that an interrupted or
    /// concurrent run never leaves a half-written entry). Returns the image, its files' stem
    /// and whether it came from the cache.
    pub fn cached(
        &self,
        scene: &Path,
        s: MitsubaSettings,
        cache: &Path,
    ) -> Result<(MitsubaImage, PathBuf, bool)> {
        let stem = cache.join(self.cache_key(scene, s)?);
        let (exr, err, json) = files(&stem);
        if json.exists() {
            if let Ok(image) = read(&stem, s.with_stderr()) {
                return Ok((image, stem, true));
            }
        }
        let mut tmp_name = stem.file_name().expect("a key").to_owned();
        tmp_name.push(format!(".tmp-{}", std::process::id()));
        let tmp = stem.with_file_name(tmp_name);
        let (tmp_exr, tmp_err, tmp_json) = files(&tmp);
        let image = match self.render(scene, s, &tmp) {
            Ok(image) => image,
            Err(e) => {
                for f in [&tmp_exr, &tmp_err, &tmp_json] {
                    let _ = std::fs::remove_file(f);
                }
                return Err(e);
            }
        };
        let mut moves = vec![(tmp_exr, exr)];
        if s.with_stderr() {
            moves.push((tmp_err, err));
        }
        moves.push((tmp_json, json));
        for (from, to) in moves {
            std::fs::rename(&from, &to)
                .with_context(|| format!("moving {} to {}", from.display(), to.display()))?;
        }
        Ok((image, stem, false))
    }

    /// The name of `scene` at `s` in a cache: the scene's file stem, the settings, and the
    /// first 16 hex digits of the SHA-256 of (the script's SHA-256, the Mitsuba variant it
    /// renders in ([`Self::variant_name`]), the scene file's SHA-256, the render arguments).
    pub fn cache_key(&self, scene: &Path, s: MitsubaSettings) -> Result<String> {
        let script = std::fs::read(&self.script)
            .with_context(|| format!("reading {}", self.script.display()))?;
        let variant = self.variant_name()?;
        let request = format!(
            "restir-lab mitsuba cache 1\nscript {}\nvariant {variant}\nscene {}\nargs {}\n",
            sha256_hex(&script),
            file_sha256(scene)?,
            s.args().join(" ")
        );
        let depth = s.max_depth.map_or(String::new(), |d| format!("-depth{d}"));
        Ok(format!(
            "{}-{}{depth}-{}x{}-{}spp-{}passes-seed{}-{}",
            stem(scene),
            s.integrator.name(),
            s.width,
            s.height,
            s.spp,
            s.passes,
            s.seed,
            &sha256_hex(request.as_bytes())[..16]
        ))
    }
}

/// The Mitsuba variant the script selects: its `VARIANT = "..."` line.
fn script_variant(script: &str) -> Option<String> {
    script.lines().find_map(|l| {
        let rest = l.strip_prefix("VARIANT")?.trim_start().strip_prefix('=')?;
        Some(
            rest.trim()
                .trim_matches(|c| c == '"' || c == '\'')
                .to_string(),
        )
    })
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
pub(crate) fn read(stem: &Path, with_stderr: bool) -> Result<MitsubaImage> {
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
        variant: stats["variant"].as_str().unwrap_or_default().to_string(),
    })
}

impl MitsubaImage {
    /// The image's blocks of `block` pixels, their errors from its standard errors (zero
    /// where it has none), as [`crate::compare::Reference::blocks`] makes them.
    pub fn blocks(&self, block: u32) -> BlockImage {
        BlockImage::from_rgb(self.width, self.height, block, &self.mean, |i| {
            self.stderr
                .as_ref()
                .map_or([0.0; 3], |se| se[i].map(|e| e as f64))
        })
    }

    /// The expected relMSE a reference's own noise adds to every relMSE measured against it
    /// ([`reference_noise_floor`] with the variance of its mean, stderr^2, as one iteration).
    pub fn noise_floor(&self) -> Option<f64> {
        let se = self.stderr.as_ref()?;
        let var: Vec<[f32; 3]> = se.iter().map(|e| e.map(|c| c * c)).collect();
        Some(reference_noise_floor(&self.mean, &var, 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cache_key_follows_the_scene_the_script_and_every_setting() {
        let dir =
            std::env::temp_dir().join(format!("restir-lab-mitsuba-key-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (scene, script) = (dir.join("a.gltf"), dir.join("script.py"));
        std::fs::write(&scene, "{}").unwrap();
        std::fs::write(&script, "VARIANT = \"scalar_rgb\"\n").unwrap();
        let m = Mitsuba::new("python3", script.clone());
        let s = MitsubaSettings::direct(32, 32, 64, 4, 1);
        let key = m.cache_key(&scene, s).unwrap();
        assert!(
            key.starts_with("a-direct-32x32-64spp-4passes-seed1-"),
            "{key}"
        );
        assert_eq!(key, m.cache_key(&scene, s).unwrap());
        let path = MitsubaSettings {
            integrator: Integrator::Path,
            max_depth: Some(3),
            ..s
        };
        let others = [
            MitsubaSettings { seed: 2, ..s },
            MitsubaSettings { spp: 128, ..s },
            MitsubaSettings { passes: 8, ..s },
            MitsubaSettings { width: 16, ..s },
            MitsubaSettings {
                max_depth: Some(1),
                ..s
            },
            path,
        ];
        for o in others {
            assert_ne!(m.cache_key(&scene, o).unwrap(), key, "{o:?}");
        }
        std::fs::write(&scene, "{ }").unwrap();
        let scene_changed = m.cache_key(&scene, s).unwrap();
        assert_ne!(scene_changed, key);
        // The variant selected, else the script's: naming the script's own changes nothing.
        let llvm = m.with_variant("llvm_ad_rgb");
        assert_ne!(llvm.cache_key(&scene, s).unwrap(), scene_changed);
        let scalar = m.with_variant("scalar_rgb");
        assert_eq!(scalar.cache_key(&scene, s).unwrap(), scene_changed);
        let args = |m: &Mitsuba| {
            let a = m.command_args(&scene, s, &dir.join("x"));
            a.iter()
                .map(|a| a.to_string_lossy().into_owned())
                .collect::<Vec<_>>()
        };
        assert!(!args(&m).contains(&"--variant".to_string()));
        assert!(args(&llvm).join(" ").contains("--variant llvm_ad_rgb"));
        std::fs::write(&script, "VARIANT = \"scalar_spectral\"\n").unwrap();
        assert_ne!(m.cache_key(&scene, s).unwrap(), scene_changed);
        assert_eq!(m.variant_name().unwrap(), "scalar_spectral");
        assert_eq!(llvm.variant_name().unwrap(), "llvm_ad_rgb");
        assert_eq!(
            script_variant("x = 1\nVARIANT = \"scalar_rgb\"\n").as_deref(),
            Some("scalar_rgb")
        );
        assert_eq!(
            path.args().join(" "),
            "--integrator path --width 32 --height 32 --spp 64 --passes 4 --seed 1 --max-depth 3"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
