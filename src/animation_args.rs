//! `restir render`'s animation options (`--frames`, `--fps`, `--orbit`, `--camera-path`,
//! `--temporal`) and the file-name patterns of the frames' outputs.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;

/// `--frames A..B` (both inclusive) or `--frames N` (one frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u32,
    pub last: u32,
}

impl FrameRange {
    pub fn count(&self) -> u32 {
        self.last - self.first + 1
    }
}

impl std::str::FromStr for FrameRange {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a frame range: give A..B, the first and last frame numbers \
                 (both rendered), e.g. 0..59, or one frame number N"
            )
        };
        let number = |n: &str| n.trim().parse::<u32>().map_err(|_| bad());
        let (first, last) = match s.split_once("..") {
            Some((a, b)) => (number(a)?, number(b.strip_prefix('=').unwrap_or(b))?),
            None => (number(s)?, number(s)?),
        };
        if last < first {
            return Err(format!(
                "`{s}`: the last frame {last} comes before the first {first}; give A..B with \
                 A <= B"
            ));
        }
        Ok(FrameRange { first, last })
    }
}

/// What moves the camera over the frames, and whether frames reuse each other.
#[derive(Args, Debug, Clone)]
pub struct AnimationArgs {
    /// Render frames A to B (both included) of an animation, one image each; frame f is at
    /// time f / --fps. -o (and --png) then name each frame's file with a printf pattern
    /// holding the frame number, e.g. out.%04d.exr. The camera moves as the scene's glTF
    /// animation, --orbit or --camera-path say (the scene itself stays still).
    #[arg(long, value_name = "A..B")]
    pub frames: Option<FrameRange>,
    /// Frames per second of --frames.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Move the camera along the keyframes of this JSON file (docs/USAGE.md, "Animation"),
    /// instead of the scene's animation.
    #[arg(
        long,
        value_name = "FILE.json",
        requires = "frames",
        conflicts_with = "orbit"
    )]
    pub camera_path: Option<PathBuf>,
    /// Circle the scene once in this many seconds, instead of the scene's animation: about
    /// the vertical axis (+Y) through the centre of its bounds, looking at the centre from
    /// the default camera's distance (the whole scene in view), --orbit-elevation up.
    #[arg(long, value_name = "SECONDS", requires = "frames")]
    pub orbit: Option<f32>,
    /// The orbit's height: degrees above the horizontal plane through the scene's centre.
    #[arg(long, value_name = "DEGREES", default_value_t = 30.0)]
    pub orbit_elevation: f32,
    /// Reuse the previous frame's reservoirs, reprojected into the frame's camera (restir
    /// with --frames only) [default: on for restir with --frames, unless --region or --tile]
    #[arg(long, overrides_with = "no_temporal", requires = "frames")]
    pub temporal: bool,
    /// Render each frame on its own, with no reuse from the previous frame.
    #[arg(long)]
    pub no_temporal: bool,
}

impl AnimationArgs {
    /// Whether frames reuse the previous frame: as asked, else on for restir with --frames
    /// over the whole image.
    pub fn temporal(&self, restir: bool, whole_image: bool) -> bool {
        match (self.temporal, self.no_temporal) {
            (true, _) => true,
            (_, true) => false,
            _ => restir && whole_image && self.frames.is_some(),
        }
    }

    /// `--fps`, checked.
    pub fn fps(&self) -> Result<f64> {
        anyhow::ensure!(
            self.fps.is_finite() && self.fps > 0.0,
            "--fps {} must be a positive number of frames per second",
            self.fps
        );
        Ok(self.fps)
    }
}

/// A file-name pattern of frames: `%d` or `%0Nd` (N from 1 to 9) where the frame number goes,
/// `%%` for a percent sign.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePattern {
    /// The path as given.
    pub path: PathBuf,
    /// Whether it holds a frame number at all.
    pub numbered: bool,
}

impl FramePattern {
    /// Checks `path` as the pattern of option `option` for `frames`: a frame number at most
    /// once, in the file name, and one when there is more than one frame.
    pub fn new(path: &Path, option: &str, frames: FrameRange) -> Result<FramePattern> {
        let text = path.to_string_lossy();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let in_name = count_fields(&name).map_err(|e| anyhow::anyhow!("{option} {text}: {e}"))?;
        let in_path = count_fields(&text).map_err(|e| anyhow::anyhow!("{option} {text}: {e}"))?;
        anyhow::ensure!(
            in_path == in_name,
            "{option} {text}: the frame number goes in the file name, not in a folder"
        );
        anyhow::ensure!(
            in_name <= 1,
            "{option} {text}: give the frame number once (one %d or %04d)"
        );
        let numbered = in_name == 1;
        anyhow::ensure!(
            numbered || frames.count() == 1,
            "{option} {text} names one file, but --frames {}..{} renders {} frames: give a \
             pattern with the frame number, e.g. {option} {}",
            frames.first,
            frames.last,
            frames.count(),
            example(path),
        );
        Ok(FramePattern {
            path: path.to_owned(),
            numbered,
        })
    }

    /// The file of frame `frame`.
    pub fn frame(&self, frame: u32) -> PathBuf {
        if !self.numbered {
            return self.path.clone();
        }
        let name = self.path.file_name().expect("checked").to_string_lossy();
        self.path.with_file_name(expand(&name, frame))
    }
}

/// `out.exr` -> `out.%04d.exr`.
fn example(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map_or("out".into(), |s| s.to_string_lossy());
    let ext = path
        .extension()
        .map_or("exr".into(), |s| s.to_string_lossy());
    path.with_file_name(format!("{stem}.%04d.{ext}"))
        .display()
        .to_string()
}

/// The width of each `%d` / `%0Nd` of `text` (0 for `%d`), in order.
fn fields(text: &str) -> Result<Vec<(usize, usize, usize)>, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'%' {
            i += 1;
            continue;
        }
        if bytes.get(i + 1) == Some(&b'%') {
            i += 2;
            continue;
        }
        let rest = &text[i + 1..];
        let (width, len) = if rest.starts_with('d') {
            (0, 2)
        } else if let Some(d) = rest
            .strip_prefix('0')
            .and_then(|r| r.chars().next())
            .filter(|c| ('1'..='9').contains(c))
            .filter(|_| rest.as_bytes().get(2) == Some(&b'd'))
        {
            (d as usize - '0' as usize, 4)
        } else {
            return Err(format!(
                "a % starts {:?}, which is not a frame number: use %d or %0Nd (N from 1 to 9), \
                 and %% for a percent sign",
                &text[i..]
            ));
        };
        out.push((i, len, width));
        i += len;
    }
    Ok(out)
}

fn count_fields(text: &str) -> Result<usize, String> {
    fields(text).map(|f| f.len())
}

/// `text` with its frame-number fields replaced by `frame` and `%%` by `%`.
fn expand(text: &str, frame: u32) -> String {
    let fields = fields(text).expect("checked when the pattern was made");
    let mut out = String::new();
    let mut at = 0;
    for (start, len, width) in fields {
        out.push_str(&text[at..start].replace("%%", "%"));
        out.push_str(&format!("{frame:0width$}"));
        at = start + len;
    }
    out.push_str(&text[at..].replace("%%", "%"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        let r = |s: &str| s.parse::<FrameRange>();
        assert_eq!(r("0..59"), Ok(FrameRange { first: 0, last: 59 }));
        assert_eq!(r("3..=4"), Ok(FrameRange { first: 3, last: 4 }));
        assert_eq!(r("7").unwrap().count(), 1);
        for bad in ["", "a..b", "5..2", "-1..3", "1..", "1,2"] {
            assert!(r(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn patterns() {
        let frames = FrameRange { first: 0, last: 9 };
        let p = FramePattern::new(Path::new("dir/out.%04d.exr"), "-o", frames).unwrap();
        assert_eq!(p.frame(7), PathBuf::from("dir/out.0007.exr"));
        assert_eq!(p.frame(123456), PathBuf::from("dir/out.123456.exr"));
        let p = FramePattern::new(Path::new("f%d-100%%.png"), "--png", frames).unwrap();
        assert_eq!(p.frame(12), PathBuf::from("f12-100%.png"));
        let e = FramePattern::new(Path::new("dir/out.exr"), "-o", frames).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("renders 10 frames") && e.contains("dir/out.%04d.exr"),
            "{e}"
        );
        let one = FrameRange { first: 4, last: 4 };
        let p = FramePattern::new(Path::new("still.exr"), "-o", one).unwrap();
        assert_eq!(p.frame(4), PathBuf::from("still.exr"));
        for bad in [
            "a%d%d.exr",
            "%d/a.exr",
            "a%s.exr",
            "a%4d.exr",
            "a%010d.exr",
            "a%",
        ] {
            assert!(
                FramePattern::new(Path::new(bad), "-o", frames).is_err(),
                "{bad}"
            );
        }
    }
}
