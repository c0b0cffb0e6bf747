//! The persistent pipeline cache: wgpu's [`wgpu::PipelineCache`] (a `VkPipelineCache`) loaded
//! from, and saved to, one file per adapter, driver and shader version under the user's cache
//! directory, so that a second run does not compile again what the driver can keep.
//!
//! The directory is `$RESTIR_CACHE_DIR`, else `$XDG_CACHE_HOME/restir`, else
//! `$HOME/.cache/restir`; `RESTIR_CACHE_DIR=off` turns the cache off. The file name is
//! wgpu's [`wgpu::util::pipeline_cache_key`] (vendor and device), a hash of the driver's name
//! and version, and [`shader_hash`] (every WGSL source and the generated prelude): new shaders
//! or a new driver start a new file instead of growing an old one with entries nothing will
//! ask for again, and the few most recent files are kept ([`KEEP_FILES`]). Every
//! specialization of those sources shares the file (the driver keys its entries by the
//! SPIR-V, so a configuration only adds entries).
//!
//! Nothing here can stop a render: a file that is missing, truncated, corrupt (its checksum,
//! below) or stale (another wgpu, driver or device: wgpu checks its own header) is ignored and
//! written again; a directory that cannot be written gives one warning on stderr. A file is
//! written whole to a temporary name and renamed over the old one, so that a reader never sees
//! half of one (two processes saving at once: the last rename wins, and the other's new
//! entries are compiled again some day).

use std::{
    fs,
    io::Write as _,
    path::{Path, PathBuf},
    sync::{
        atomic::{AtomicBool, AtomicU64, Ordering},
        Mutex,
    },
};

/// The environment variable naming the cache directory; [`OFF`] turns the cache off.
pub const CACHE_DIR_VARIABLE: &str = "RESTIR_CACHE_DIR";
/// The value of [`CACHE_DIR_VARIABLE`] that turns the cache off.
pub const OFF: &str = "off";
/// Cache files kept in the directory, the most recently written (older shader or driver
/// versions beyond them are deleted).
pub const KEEP_FILES: usize = 8;

/// Our header before wgpu's data: magic, then the FNV-1a hash and the length of the data.
const MAGIC: &[u8; 8] = b"RSTRPLC1";
const HEADER: usize = 24;
const PREFIX: &str = "restir-pipelines-";
const SUFFIX: &str = ".bin";

/// FNV-1a, 64 bit: stable across Rust versions and platforms.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A hash of every WGSL source the renderer compiles (the shared modules, the passes, the
/// generated prelude of shared constants) and of `extra`: what the cache file of this build's
/// shaders is named by.
pub fn sources_hash<'a>(sources: impl IntoIterator<Item = &'a str>, extra: &str) -> u64 {
    let mut all = String::new();
    for s in sources {
        all.push_str(s);
        all.push('\0');
    }
    all.push_str(extra);
    fnv1a(all.as_bytes())
}

/// [`sources_hash`] of this build's shaders, with the versions of wgpu and naga (which turn
/// the WGSL into SPIR-V) and of the file format.
pub fn shader_hash() -> u64 {
    let library = crate::shaders::LIBRARY.iter().map(|(_, s)| *s);
    let passes = crate::passes::ALL.iter().map(|p| p.source);
    let prelude = crate::constants::prelude();
    sources_hash(
        library.chain(passes).chain([prelude.as_str()]),
        concat!(
            "wgpu 30, restir-gpu ",
            env!("CARGO_PKG_VERSION"),
            ", format 1"
        ),
    )
}

/// Where cache files go: `None` when the cache is off or no directory can be named.
pub fn cache_dir() -> Option<PathBuf> {
    cache_dir_from(&|name| std::env::var_os(name))
}

/// [`cache_dir`] from the environment that `var` reads.
pub fn cache_dir_from(var: &dyn Fn(&str) -> Option<std::ffi::OsString>) -> Option<PathBuf> {
    let set = |name| var(name).filter(|v| !v.is_empty());
    if let Some(dir) = set(CACHE_DIR_VARIABLE) {
        return (dir != OFF).then(|| PathBuf::from(dir));
    }
    if let Some(xdg) = set("XDG_CACHE_HOME") {
        return Some(PathBuf::from(xdg).join("restir"));
    }
    set("HOME").map(|home| PathBuf::from(home).join(".cache").join("restir"))
}

/// The cache file's name for `info` and shaders of hash `shaders`: `None` where wgpu keeps
/// no pipeline cache for the backend.
pub fn file_name(info: &wgpu::AdapterInfo, shaders: u64) -> Option<String> {
    let adapter = wgpu::util::pipeline_cache_key(info)?;
    let driver = fnv1a(format!("{}\0{}", info.driver, info.driver_info).as_bytes());
    Some(format!(
        "{PREFIX}{adapter}-{driver:016x}-{shaders:016x}{SUFFIX}"
    ))
}

/// `data` in the file format: our header, then wgpu's bytes.
fn encode(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&fnv1a(data).to_le_bytes());
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(data);
    out
}

/// wgpu's bytes of a cache file, or why the file cannot be used.
fn decode(file: &[u8]) -> Result<&[u8], &'static str> {
    if file.len() < HEADER || &file[..8] != MAGIC {
        return Err("not a restir pipeline cache");
    }
    let word = |i: usize| u64::from_le_bytes(file[i..i + 8].try_into().expect("8 bytes"));
    let data = &file[HEADER..];
    if word(16) != data.len() as u64 {
        return Err("truncated");
    }
    if word(8) != fnv1a(data) {
        return Err("its checksum does not match");
    }
    Ok(data)
}

/// How a cache came to be, for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadState {
    /// No file yet: every pipeline is compiled.
    Empty,
    /// The file's data were given to wgpu (which starts empty where they are for another
    /// wgpu or driver version).
    Loaded,
    /// The file could not be read or was corrupt, or the driver refused it: ignored.
    Ignored,
}

/// What `--stats-json` reports of the cache.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CacheReport {
    pub file: String,
    pub state: LoadState,
    /// Bytes of driver data loaded, and in the last save (0 before one).
    pub loaded_bytes: u64,
    pub saved_bytes: u64,
}

/// A device's pipeline cache and the file it persists to.
pub struct PipelineCache {
    cache: wgpu::PipelineCache,
    path: PathBuf,
    state: LoadState,
    loaded_bytes: u64,
    /// The hash and length of the data last loaded or saved: a save of the same is skipped.
    last: Mutex<(u64, usize)>,
    saved_bytes: AtomicU64,
    /// Pipelines were created since the last save.
    dirty: AtomicBool,
    warned: AtomicBool,
}

impl PipelineCache {
    /// The cache of `device` (which must have [`wgpu::Features::PIPELINE_CACHE`]) from its file
    /// in `dir`, if one is there and usable. `None` where the backend keeps no cache, or the
    /// file is there but cannot be read (one warning: the cache is off for this run).
    pub fn open(device: &wgpu::Device, info: &wgpu::AdapterInfo, dir: &Path) -> Option<Self> {
        use std::io::ErrorKind;
        let path = dir.join(file_name(info, shader_hash())?);
        let (bytes, problem) = match fs::read(&path) {
            Ok(file) => match decode(&file) {
                Ok(data) => (Some(data.to_vec()), None),
                Err(why) => (None, Some(why.to_string())),
            },
            // No file yet (or no directory: a save makes it, or says why it cannot).
            Err(e) if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::NotADirectory) => {
                (None, None)
            }
            Err(e) => {
                eprintln!(
                    "warning: cannot read the pipeline cache {} ({e}): going on without it; \
                     set {CACHE_DIR_VARIABLE} to another directory, or to `{OFF}`",
                    path.display()
                );
                return None;
            }
        };
        let mut state = if problem.is_some() {
            LoadState::Ignored
        } else if bytes.is_some() {
            LoadState::Loaded
        } else {
            LoadState::Empty
        };
        let cache = bytes.as_deref().and_then(|data| {
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            // SAFETY: the data are what `get_data` gave an earlier run (the file's checksum
            // says the bytes are as written; wgpu checks that they are for this adapter and
            // driver, and with `fallback` starts empty where they are not).
            let cache = unsafe {
                device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                    label: Some("restir pipelines"),
                    data: Some(data),
                    fallback: true,
                })
            };
            pollster::block_on(scope.pop()).is_none().then_some(cache)
        });
        if bytes.is_some() && cache.is_none() {
            state = LoadState::Ignored;
        }
        if let Some(why) = problem {
            eprintln!(
                "warning: ignoring the pipeline cache {} ({why}); it is written again",
                path.display()
            );
        }
        let cache = cache.unwrap_or_else(|| {
            // SAFETY: no initial data.
            unsafe {
                device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                    label: Some("restir pipelines"),
                    data: None,
                    fallback: true,
                })
            }
        });
        let loaded = if state == LoadState::Loaded {
            bytes.unwrap_or_default()
        } else {
            Vec::new()
        };
        Some(Self {
            cache,
            path,
            state,
            loaded_bytes: loaded.len() as u64,
            last: Mutex::new((fnv1a(&loaded), loaded.len())),
            saved_bytes: AtomicU64::new(0),
            dirty: AtomicBool::new(false),
            warned: AtomicBool::new(false),
        })
    }

    /// The cache to create pipelines with; they mark it for the next [`Self::save`].
    pub fn get(&self) -> &wgpu::PipelineCache {
        self.dirty.store(true, Ordering::Relaxed);
        &self.cache
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn report(&self) -> CacheReport {
        CacheReport {
            file: self.path.display().to_string(),
            state: self.state,
            loaded_bytes: self.loaded_bytes,
            saved_bytes: self.saved_bytes.load(Ordering::Relaxed),
        }
    }

    /// Writes the cache's data to its file if pipelines were created since the last save and
    /// the data changed. A failure is a warning (once per cache), never an error.
    pub fn save(&self) {
        if !self.dirty.swap(false, Ordering::Relaxed) {
            return;
        }
        let Some(data) = self.cache.get_data() else {
            return;
        };
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let key = (fnv1a(&data), data.len());
        if *last == key {
            return;
        }
        match write_atomically(&self.path, &encode(&data)) {
            Ok(()) => {
                *last = key;
                self.saved_bytes.store(data.len() as u64, Ordering::Relaxed);
                prune(self.path.parent().unwrap_or(Path::new(".")), KEEP_FILES);
            }
            Err(e) => {
                if !self.warned.swap(true, Ordering::Relaxed) {
                    eprintln!(
                        "warning: cannot write the pipeline cache {} ({e}): the shaders will \
                         be compiled again next run; set {CACHE_DIR_VARIABLE} to a writable \
                         directory, or to `{OFF}`",
                        self.path.display()
                    );
                }
            }
        }
    }
}

/// Writes `bytes` to a temporary file beside `path` and renames it over `path`.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = path.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir)?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp = path.with_extension(format!("{}.{n}.tmp", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&temp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

/// Deletes all but the `keep` most recently written cache files of `dir` (only files named as
/// this module names them: the directory may hold other things).
fn prune(dir: &Path, keep: usize) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.starts_with(PREFIX) && name.ends_with(SUFFIX)
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .collect();
    files.sort_by_key(|f| std::cmp::Reverse(f.0));
    for (_, path) in files.into_iter().skip(keep) {
        let _ = fs::remove_file(path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_format_round_trips_and_rejects_damage() {
        let data = b"some driver bytes".to_vec();
        let file = encode(&data);
        assert_eq!(decode(&file), Ok(&data[..]));
        let mut flipped = file.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(decode(&flipped).is_err());
        assert!(decode(&file[..file.len() - 1]).is_err());
        assert!(decode(&file[..10]).is_err());
        assert!(decode(b"garbage garbage garbage garbage").is_err());
    }

    #[test]
    fn the_directory_follows_the_environment() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| std::ffi::OsString::from(v))
            }
        };
        let all = env(&[
            ("RESTIR_CACHE_DIR", "/x"),
            ("XDG_CACHE_HOME", "/y"),
            ("HOME", "/h"),
        ]);
        assert_eq!(cache_dir_from(&all), Some(PathBuf::from("/x")));
        let off = env(&[("RESTIR_CACHE_DIR", "off"), ("HOME", "/h")]);
        assert_eq!(cache_dir_from(&off), None);
        let xdg = env(&[
            ("RESTIR_CACHE_DIR", ""),
            ("XDG_CACHE_HOME", "/y"),
            ("HOME", "/h"),
        ]);
        assert_eq!(cache_dir_from(&xdg), Some(PathBuf::from("/y/restir")));
        let home = env(&[("HOME", "/h")]);
        assert_eq!(
            cache_dir_from(&home),
            Some(PathBuf::from("/h/.cache/restir"))
        );
        assert_eq!(cache_dir_from(&env(&[])), None);
    }

    #[test]
    fn the_key_changes_with_the_shaders_and_the_driver() {
        let base = sources_hash(["fn a() {}", "fn b() {}"], "v");
        assert_ne!(base, sources_hash(["fn a() {}", "fn b() { }"], "v"));
        assert_ne!(base, sources_hash(["fn a() {}fn b() {}"], "v"));
        assert_ne!(base, sources_hash(["fn a() {}", "fn b() {}"], "w"));
        let info = wgpu::AdapterInfo {
            name: "llvmpipe".into(),
            vendor: 0x10005,
            driver: "llvmpipe".into(),
            driver_info: "Mesa 25.0.7".into(),
            ..wgpu::AdapterInfo::new(wgpu::DeviceType::Cpu, wgpu::Backend::Vulkan)
        };
        let name = file_name(&info, base).unwrap();
        assert_ne!(name, file_name(&info, base + 1).unwrap());
        let newer = wgpu::AdapterInfo {
            driver_info: "Mesa 25.1.0".into(),
            ..info.clone()
        };
        assert_ne!(name, file_name(&newer, base).unwrap());
        let gl = wgpu::AdapterInfo {
            backend: wgpu::Backend::Gl,
            ..info
        };
        assert_eq!(file_name(&gl, base), None);
    }

    #[test]
    fn pruning_keeps_the_newest_cache_files_and_nothing_else_is_touched() {
        let dir = std::env::temp_dir().join(format!("restir-prune-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        for i in 0..5 {
            let path = dir.join(format!("{PREFIX}{i}{SUFFIX}"));
            fs::write(&path, b"x").unwrap();
            let t = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1000 + i);
            fs::File::options()
                .write(true)
                .open(&path)
                .unwrap()
                .set_modified(t)
                .unwrap();
        }
        fs::write(dir.join("other.bin"), b"y").unwrap();
        prune(&dir, 2);
        let mut left: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let expected = [format!("{PREFIX}3{SUFFIX}"), format!("{PREFIX}4{SUFFIX}")];
        assert_eq!(left, ["other.bin", &expected[0], &expected[1]]);
        fs::remove_dir_all(&dir).unwrap();
    }
}
