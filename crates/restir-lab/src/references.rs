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
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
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
            why.push(format!(
                "the key changed ({} then, {} now)",
                old.key, now.key
            ));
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
            mitsuba: Mitsuba::new("python3", root.join("scripts/mitsuba_reference.py")),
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
            return crate::mitsuba::read(&self.dir.join(&now.key), s.with_stderr()).with_context(
                || format!("the committed reference {name} is damaged: `{REGENERATE_COMMAND}`"),
            );
        }
        if std::env::var_os(REGENERATE_VAR).is_some_and(|v| v == "1") {
            let (image, _, _) = self.mitsuba.cached(scene, s, &self.dir)?;
            record(&self.dir, name, now)?;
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

/// Records `entry` as `name` in the manifest of `dir` (under a lock, reading the manifest
/// again just before writing it: several tests may record at once).
pub fn record(dir: &Path, name: &str, entry: Entry) -> Result<()> {
    let _lock = MANIFEST_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut manifest = Manifest::read(dir).unwrap_or_default();
    manifest.references.insert(name.to_string(), entry);
    manifest.write(dir)
}

static MANIFEST_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder with a scene, a converter script and a committed entry for them at `s`,
    /// its files a 1 x 1 image (no Mitsuba needed).
    fn fixture(s: MitsubaSettings) -> (PathBuf, Committed, PathBuf) {
        let dir = std::env::temp_dir().join(format!(
            "restir-references-{}-{}",
            std::process::id(),
            FIXTURES.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("scene.gltf");
        std::fs::write(&scene, "{\"asset\": {\"version\": \"2.0\"}}").unwrap();
        let script = dir.join("script.py");
        std::fs::write(&script, "VARIANT = \"scalar_rgb\"\n").unwrap();
        let c = Committed {
            dir: dir.join("references"),
            mitsuba: Mitsuba::new("python3", script),
        };
        std::fs::create_dir_all(&c.dir).unwrap();
        let entry = c.entry_now("a test scene", &scene, s).unwrap();
        crate::files::write_rgba_exr(&c.dir.join(format!("{}.exr", entry.key)), 1, 1, &[[0.5; 4]])
            .unwrap();
        let stats = "{\"seconds\": {\"render\": 1.0, \"convert\": 0.1}}";
        write_text(&c.dir.join(format!("{}.json", entry.key)), stats).unwrap();
        let mut manifest = Manifest::default();
        manifest.references.insert("a".into(), entry);
        manifest.write(&c.dir).unwrap();
        (dir, c, scene)
    }

    static FIXTURES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

    const S: MitsubaSettings = MitsubaSettings::direct(1, 1, 4, 1, 1);

    fn error(c: &Committed, scene: &Path, s: MitsubaSettings) -> String {
        let e = c.image("a", "a test scene", scene, s).unwrap_err();
        format!("{e:#}")
    }

    #[test]
    fn a_current_entry_is_read() {
        let (dir, c, scene) = fixture(S);
        let image = c.image("a", "a test scene", &scene, S).unwrap();
        assert_eq!((image.width, image.height, image.mean[0][0]), (1, 1, 0.5));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn planted_stale_entries_fail_naming_what_changed_and_the_command() {
        let (dir, c, scene) = fixture(S);
        // The scene changed.
        std::fs::write(&scene, "{\"asset\": {\"version\": \"2.0\"}, \"x\": 1}").unwrap();
        let e = error(&c, &scene, S);
        assert!(e.contains("the scene changed"), "{e}");
        assert!(e.contains(REGENERATE_COMMAND), "{e}");
        // The converter changed.
        let (dir2, c, scene) = fixture(S);
        std::fs::write(&c.mitsuba.script, "VARIANT = \"scalar_rgb\"\n# edited\n").unwrap();
        let e = error(&c, &scene, S);
        assert!(e.contains("the converter"), "{e}");
        assert!(e.contains(REGENERATE_COMMAND), "{e}");
        // A setting changed.
        let (dir3, c, scene) = fixture(S);
        let e = error(&c, &scene, MitsubaSettings { spp: 8, ..S });
        assert!(e.contains("the settings changed"), "{e}");
        // The files are gone.
        let (dir4, c, scene) = fixture(S);
        let key = c.entry_now("a test scene", &scene, S).unwrap().key;
        std::fs::remove_file(c.dir.join(format!("{key}.json"))).unwrap();
        let e = error(&c, &scene, S);
        assert!(
            e.contains("missing") && e.contains(REGENERATE_COMMAND),
            "{e}"
        );
        for d in [dir, dir2, dir3, dir4] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn an_edited_scene_file_of_the_repository_is_stale() {
        let (dir, _, scene) = fixture(S);
        let sha = file_sha256(&scene).unwrap();
        let entry = |sha: &str| Entry {
            scene: "file scene.gltf".into(),
            scene_sha256: sha.into(),
            script_sha256: None,
            args: vec![],
            key: "scene.mitsuba".into(),
        };
        let mut m = Manifest::default();
        m.references.insert("ok".into(), entry(&sha));
        assert!(m.stale_scene_files(&dir).is_empty());
        m.references
            .insert("planted".into(), entry(&"0".repeat(64)));
        let stale = m.stale_scene_files(&dir);
        assert_eq!(stale.len(), 1, "{stale:?}");
        assert!(
            stale[0].starts_with("planted: scene.gltf changed"),
            "{stale:?}"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
