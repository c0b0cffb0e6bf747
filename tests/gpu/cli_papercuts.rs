//! What a new user trips on, run through the binary: an output's extension decides its format
//! (`-o out.png` is an error naming `--png`, before any rendering), and an option the chosen
//! method never reads is a warning that names it (defaults never warn).

use std::path::Path;

use crate::common::cli::{files_in, restir, scratch};

/// The first bytes of an OpenEXR file (its magic number, little endian 20000630).
const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];
/// The first bytes of a PNG file.
const PNG_MAGIC: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// `restir render` of the bundled box at 8 x 8, 1 spp, with `args`: (success, stderr).
fn render(args: &[&str]) -> (bool, String) {
    let out = restir()
        .args(["render", "--width", "8", "--height", "8", "--spp", "1"])
        .args(args)
        .output()
        .unwrap();
    (out.status.success(), String::from_utf8(out.stderr).unwrap())
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// No scene was loaded and no device opened: `render` prints both before it renders.
fn nothing_started(err: &str) {
    assert!(
        !err.contains("loaded ") && !err.contains("traversal:"),
        "the error must come before the scene loads: {err}"
    );
}

#[test]
fn a_png_output_name_is_an_error_that_names_png() {
    let dir = scratch("papercuts-png");
    let (ok, err) = render(&["-o", s(&dir.join("out.png"))]);
    assert!(!ok, "-o out.png must fail: {err}");
    let exr = dir.join("out.exr");
    let png = dir.join("out.png");
    assert!(
        err.contains(&format!("-o {} --png {}", s(&exr), s(&png))),
        "{err}"
    );
    nothing_started(&err);
    assert_eq!(
        files_in(&dir),
        Vec::<String>::new(),
        "no file, no EXR in a .png"
    );

    // --png given another name is the same error, the other way round.
    let (ok, err) = render(&["-o", s(&exr), "--png", s(&dir.join("preview.exr"))]);
    assert!(
        !ok && err.contains("--png") && err.contains("preview.png"),
        "{err}"
    );
    nothing_started(&err);
    assert_eq!(files_in(&dir), Vec::<String>::new());
}

#[test]
fn other_output_names_are_errors_before_rendering() {
    let dir = scratch("papercuts-txt");
    for name in ["out.txt", "out"] {
        let (ok, err) = render(&["-o", s(&dir.join(name))]);
        assert!(!ok, "-o {name} must fail: {err}");
        assert!(err.contains(".exr"), "names the accepted extension: {err}");
        nothing_started(&err);
    }
    // The frames' patterns as well.
    let (ok, err) = render(&["--frames", "0..1", "-o", s(&dir.join("f.%04d.txt"))]);
    assert!(!ok && err.contains(".exr"), "{err}");
    nothing_started(&err);
    assert_eq!(files_in(&dir), Vec::<String>::new(), "no file left");

    // merge writes EXR too: the name is checked before the parts are read.
    let out = restir()
        .args(["merge", s(&dir.join("missing.exr")), "-o"])
        .arg(dir.join("full.png"))
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success() && err.contains("full.exr"), "{err}");
    assert_eq!(files_in(&dir), Vec::<String>::new());
}

#[test]
fn options_the_method_ignores_warn_and_defaults_do_not() {
    let dir = scratch("papercuts-warn");
    let (exr, png) = (dir.join("a.exr"), dir.join("a.png"));
    // A default run: no warning about options, and each file is the format its name says.
    let (ok, err) = render(&["-o", s(&exr), "--png", s(&png)]);
    assert!(ok, "{err}");
    assert!(
        !err.contains("not apply"),
        "a default run warns of nothing: {err}"
    );
    assert_eq!(std::fs::read(&exr).unwrap()[..4], EXR_MAGIC);
    assert_eq!(std::fs::read(&png).unwrap()[..8], PNG_MAGIC);

    let (ok, err) = render(&["-o", s(&exr), "--bias", "pairwise", "--method", "nee"]);
    assert!(ok, "a warning, not an error: {err}");
    let warning = "warning: --bias does not apply to --method nee (restir only); ignored";
    assert_eq!(
        err.lines()
            .filter(|l| l.contains("not apply"))
            .collect::<Vec<_>>(),
        [warning],
        "{err}"
    );

    // Options that apply to the method do not warn.
    for args in [
        &["--method", "nee", "--nee-strategy", "light"][..],
        &["--method", "ris", "--candidates", "4"],
        &["--bias", "mis", "--neighbors", "3"],
    ] {
        let (ok, err) = render(&[&["-o", s(&exr)], args].concat());
        assert!(ok && !err.contains("not apply"), "{args:?}: {err}");
    }
}
