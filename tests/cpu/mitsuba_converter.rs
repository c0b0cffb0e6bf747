//! The independent renderer's converter (`scripts/mitsuba_reference.py`) against closed forms:
//! runs its Python tests (`scripts/test_mitsuba_reference.py`: point, spot, directional and
//! area lights on a plane, one-sided and mirrored emitters, shared meshes under non-uniform
//! scale, image orientation, base-colour and emissive textures, the depth convention, the
//! refusal of what it cannot convert exactly). A missing Python or Mitsuba is a failure
//! (`scripts/ensure-mitsuba.sh` installs Mitsuba), never a skip.

use std::process::Command;

#[test]
fn the_mitsuba_converter_passes_its_closed_form_tests() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = Command::new("python3")
        .current_dir(root)
        .args([
            "-m",
            "unittest",
            "discover",
            "-s",
            "scripts",
            "-p",
            "test_*.py",
        ])
        .output()
        .expect("running python3 (the converter's tests need Python 3 with Mitsuba 3: scripts/ensure-mitsuba.sh)");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the converter's tests failed (Mitsuba 3 and numpy installed? scripts/ensure-mitsuba.sh):\n{log}"
    );
    // unittest's summary: "Ran N tests" and "OK"; no test ran is a failure too.
    let ran = log
        .lines()
        .find_map(|l| {
            l.strip_prefix("Ran ")?
                .split_whitespace()
                .next()?
                .parse::<u32>()
                .ok()
        })
        .unwrap_or(0);
    assert!(ran >= 10, "only {ran} converter tests ran:\n{log}");
}
