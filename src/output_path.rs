//! The names of the images the commands write: the extension says the format, and a name
//! whose extension is not the format the option writes is an error before any work starts
//! (`-o out.png` would otherwise hold OpenEXR bytes). `render -o` and `merge -o` write
//! OpenEXR (`.exr`), `render --png` a PNG preview (`.png`), in any case (`.EXR` too). Frame
//! patterns (`out.%04d.exr`) are checked as they are: their extension is the frames'.

use std::path::Path;

use anyhow::Result;

/// The extension of `path`, in lower case (None without one).
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// `restir render`'s `-o` (an EXR) and `--png` (a PNG), checked by their extensions.
pub fn check_render_outputs(exr: &Path, png: Option<&Path>) -> Result<()> {
    match extension(exr).as_deref() {
        Some("exr") => {}
        Some("png") => anyhow::bail!(
            "-o {}: -o writes the linear OpenEXR image, so its name ends in .exr; a PNG \
             preview is --png: -o {} --png {}",
            exr.display(),
            exr.with_extension("exr").display(),
            exr.display()
        ),
        _ => anyhow::bail!(
            "-o {}: -o writes an OpenEXR image: give a name ending in .exr, e.g. -o {} (and \
             --png {} for a PNG preview)",
            exr.display(),
            exr.with_extension("exr").display(),
            exr.with_extension("png").display()
        ),
    }
    if let Some(png) = png {
        anyhow::ensure!(
            extension(png).as_deref() == Some("png"),
            "--png {}: --png writes a PNG preview: give a name ending in .png, e.g. --png {} \
             (the EXR is -o)",
            png.display(),
            png.with_extension("png").display()
        );
    }
    Ok(())
}

/// `restir merge`'s `-o` (an EXR), checked by its extension.
pub fn check_merge_output(output: &Path) -> Result<()> {
    anyhow::ensure!(
        extension(output).as_deref() == Some("exr"),
        "-o {}: merge writes an OpenEXR image: give a name ending in .exr, e.g. -o {}",
        output.display(),
        output.with_extension("exr").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(exr: &str, png: Option<&str>) -> Result<(), String> {
        check_render_outputs(Path::new(exr), png.map(Path::new)).map_err(|e| e.to_string())
    }

    #[test]
    fn the_extension_names_the_format() {
        for ok in ["out.exr", "dir/OUT.EXR", "out.%04d.exr", "a.b.Exr"] {
            assert_eq!(render(ok, None), Ok(()), "{ok}");
            assert_eq!(render(ok, Some("p.%04d.PNG")), Ok(()), "{ok}");
        }
        let e = render("out.png", None).unwrap_err();
        assert!(
            e.contains("--png") && e.contains("-o out.exr --png out.png"),
            "{e}"
        );
        for bad in ["out.txt", "out", "out.exr.gz", "dir.exr/out"] {
            let e = render(bad, None).unwrap_err();
            assert!(e.contains(".exr"), "{bad}: {e}");
        }
        let e = render("out.exr", Some("preview.exr")).unwrap_err();
        assert!(e.contains("--png preview.png"), "{e}");
        assert!(render("out.exr", Some("preview")).is_err());
        assert!(check_merge_output(Path::new("full.exr")).is_ok());
        let e = check_merge_output(Path::new("full.png")).unwrap_err();
        assert!(e.to_string().contains("-o full.exr"), "{e}");
    }
}
