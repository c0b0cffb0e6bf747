//! The Mitsuba 3 references the tests compare with, committed under `tests/data/references/`
//! instead of rendered in CI: each is an entry of the [`crate::mitsuba`] cache (the key names
//! the scene's bytes, the converter script's bytes, its variant and every render argument),
//! and `manifest.json` beside them says how each was made.
//!
//! A test asks for its reference by name with [`Committed::image`]: if the scene, the
//! converter or a setting changed since the reference was made, the key it computes names no
//! file there, and the error says which of the three changed (against the manifest) and gives
//! the command that makes them again, `scripts/regenerate-references.sh`. That command runs
//! the tests with `RESTIR_REGENERATE_REFERENCES=1`, under which [`Committed::image`] renders
//! what is missing into the folder and records it in the manifest.
//!
//! The references of `tests/data/scenes/` (the two third-party scenes of the block-wise test)
//! were made by another converter; the manifest records their scene files' SHA-256, so that
//! [`Manifest::stale_scene_files`] catches an edited scene there too.

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use crate::files::{file_sha256, sha256_hex, write_text};
use crate::mitsuba::{Mitsuba, MitsubaImage, MitsubaSettings};

/// The environment variable under which missing references are rendered and recorded.
pub const REGENERATE_VAR: &str = "RESTIR_REGENERATE_REFERENCES";

/// The command that renders the committed references again.
pub const REGENERATE_COMMAND: &str = "scripts/regenerate-references.sh";

/// How one committed reference was made.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    /// What made the scene: a generator call, or a file of the repository.
    pub scene: String,
    /// The SHA-256 of the scene file's bytes.
    pub scene_sha256: String,
    /// The converter script (relative to the repository) and its SHA-256; none for a
    /// reference made by another converter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub script_sha256: Option<String>,
    /// The script's arguments (integrator, size, spp, passes, seed, depth).
    #[serde(default)]
    pub args: Vec<String>,
    /// The files' stem in the folder: the cache key.
    pub key: String,
}

/// `manifest.json`: the entries by name.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Manifest {
    pub references: BTreeMap<String, Entry>,
}

impl Manifest {
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("manifest.json");
        let text =
            std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        write_text(&dir.join("manifest.json"), &(text + "\n"))
    }

    /// Why the entry `name` does not answer a request for `key` (scene, script and arguments
    /// as now), one reason a line; empty if it does.
    pub fn stale_reasons(&self, name: &str, now: &Entry) -> Vec<String> {
        let Some(old) = self.references.get(name) else {
            return vec![format!("the manifest has no reference named {name}")];
        };
        let mut why = Vec::new();
        if old.scene_sha256 != now.scene_sha256 {
            why.push(format!(
                "the scene changed ({}: SHA-256 {} then, {} now)",
                now.scene,
                short(&old.scene_sha256),
                short(&now.scene_sha256)
            ));
        }
        if old.script_sha256 != now.script_sha256 {
            why.push("the converter scripts/mitsuba_reference.py changed".to_string());
        }
        if old.args != now.args {
            why.push(format!(
                "the settings changed ({} then, {} now)",
                old.args.join(" "),
                now.args.join(" ")
            ));
        }
        if why.is_empty() && old.key != now.key {
            why.push(format!("the key changed ({} then, {} now)", old.key, now.key));
        }
        why
    }

    /// The entries made from a file of the repository (relative to `root`) whose bytes are no
    /// longer those the reference was made from, with the reason.
    pub fn stale_scene_files(&self, root: &Path) -> Vec<String> {
        let mut stale = Vec::new();
        for (name, e) in &self.references {
            let Some(file) = e.scene.strip_prefix("file ") else {
                continue;
            };
            match file_sha256(&root.join(file)) {
                Ok(sha) if sha == e.scene_sha256 => {}
                Ok(sha) => stale.push(format!(
                    "{name}: {file} changed (SHA-256 {} then, {} now)",
                    short(&e.scene_sha256),
                    short(&sha)
                )),
                Err(err) => stale.push(format!("{name}: {err:#}")),
            }
        }
        stale
    }
}

fn short(sha: &str) -> &str {
    &sha[..sha.len().min(12)]
}

/// The committed references' folder and the converter that made them.
pub struct Committed {
    pub dir: PathBuf,
    pub mitsuba: Mitsuba,
}

impl Committed {
    /// The folder `tests/data/references` of the repository at `root`, with its converter.
    pub fn in_repository(root: &Path) -> Self {
        Self {
            dir: root.join("tests/data/references"),
            mitsuba: Mitsuba {
                python: "python3".into(),
                script: root.join("scripts/mitsuba_reference.py"),
            },
        }
    }

    /// What the manifest entry of `scene` (made by `made_by`) at `s` would say now.
    pub fn entry_now(&self, made_by: &str, scene: &Path, s: MitsubaSettings) -> Result<Entry> {
        let script = std::fs::read(&self.mitsuba.script)
            .with_context(|| format!("reading {}", self.mitsuba.script.display()))?;
        Ok(Entry {
            scene: made_by.to_string(),
            scene_sha256: file_sha256(scene)?,
            script_sha256: Some(sha256_hex(&script)),
            args: s.args(),
            key: self.mitsuba.cache_key(scene, s)?,
        })
    }

    /// The committed reference `name` of `scene` at `s`. A missing or stale one is an error
    /// that says what changed and how to make it again; under [`REGENERATE_VAR`] it is
    /// rendered into the folder and recorded in the manifest instead.
    pub fn image(
        &self,
        name: &str,
        made_by: &str,
        scene: &Path,
        s: MitsubaSettings,
    ) -> Result<MitsubaImage> {
        let now = self.entry_now(made_by, scene, s)?;
        let manifest = Manifest::read(&self.dir).unwrap_or_default();
        let exists = self.dir.join(format!("{}.json", now.key)).exists();
        if exists && manifest.references.get(name) == Some(&now) {
            return crate::mitsuba::read(&self.dir.join(&now.key), s.with_stderr());
        }
        if std::env::var_os(REGENERATE_VAR).is_some_and(|v| v == "1") {
            let (image, _, _) = self.mitsuba.cached(scene, s, &self.dir)?;
            // Several tests may record at once: read the manifest again just before writing.
            let _lock = MANIFEST_LOCK.lock().unwrap_or_else(|e| e.into_inner());
            let mut manifest = Manifest::read(&self.dir).unwrap_or_default();
            manifest.references.insert(name.to_string(), now);
            manifest.write(&self.dir)?;
            return Ok(image);
        }
        let mut why = manifest.stale_reasons(name, &now);
        if why.is_empty() {
            why.push(format!("its files ({}.*) are missing", now.key));
        }
        anyhow::bail!(
            "the committed Mitsuba reference {name} in {} is stale: {}; render it again with \
             `{REGENERATE_COMMAND}` and commit tests/data/references",
            self.dir.display(),
            why.join("; ")
        )
    }
}

static MANIFEST_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
