//! The lab's files: its caches' keys (SHA-256 of a file's bytes), atomic writes, the cached
//! reference images (RGBA f32 EXR) and the scenes it loads.

use std::{
    fs,
    io::{BufWriter, Write},
    path::{Path, PathBuf},
};

use anyhow::{Context, Result};
use restir_scene::Scene;
use sha2::{Digest, Sha256};

/// The SHA-256 of `bytes`, in lower-case hex (64 digits): a key that is the same on every
/// machine and Rust version, unlike std's hashers.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The SHA-256 of a file's bytes, in hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(sha256_hex(&bytes))
}

/// A file's stem (`scene` where it has none).
pub fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
}

/// A scene file's name in a cache: its file stem and the first 16 hex digits of the SHA-256
/// of its contents.
pub fn scene_key(scene: &Path) -> Result<String> {
    Ok(format!("{}-{}", stem(scene), &file_sha256(scene)?[..16]))
}

/// Writes `path` via a temporary sibling that is renamed into place on success and removed on
/// failure, so that an interrupted write leaves no partial file.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> Result<()> {
        let file =
            fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        fs::rename(&tmp, path).with_context(|| format!("cannot move {} into place", path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// `text` written to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomically(path, |w| w.write_all(text.as_bytes()).map_err(Into::into))
}

/// An RGBA f32 image (row by row) as a single-layer EXR, written atomically (read back by
/// [`crate::compare::metrics::read_rgba_exr`]).
pub fn write_rgba_exr(path: &Path, width: u32, height: u32, pixels: &[[f32; 4]]) -> Result<()> {
    use exr::prelude::*;
    anyhow::ensure!(
        pixels.len() == width as usize * height as usize,
        "{} pixels for a {width} x {height} image",
        pixels.len()
    );
    let size = (width as usize, height as usize);
    let channel = |c: usize, name: &str| {
        AnyChannel::new(
            name,
            FlatSamples::F32(pixels.iter().map(|p| p[c]).collect()),
        )
    };
    let channels = AnyChannels::sort(
        ["R", "G", "B", "A"]
            .iter()
            .enumerate()
            .map(|(c, name)| channel(c, name))
            .collect(),
    );
    let layer = Layer::new(
        size,
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    write_atomically(path, |w| {
        Image::from_layer(layer)
            .write()
            .to_buffered(w)
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))
    })
}

/// Loads a scene file and prints the loader's warnings.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let scene =
        restir_scene::load_path(path).with_context(|| format!("loading {}", path.display()))?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}
