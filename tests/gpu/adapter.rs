//! The device `restir` renders on: RESTIR_ADAPTER picks the Vulkan adapter (on lavapipe in CI,
//! the only one; any machine has an adapter 0).

use crate::common::cli::{read_json, scratch, tiny_render};

/// RESTIR_ADAPTER picks the Vulkan adapter by index or by a part of its name; one it does not
/// name is an error that lists the adapters and leaves no file.
#[test]
fn restir_adapter_picks_the_device() {
    let dir = scratch("adapter");
    let render = |adapter: &str| {
        let (mut command, stats) = tiny_render(&dir);
        let out = command.env("RESTIR_ADAPTER", adapter).output().unwrap();
        (out, stats)
    };
    let (out, stats) = render("0");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let adapter = read_json(&stats)["adapter"].as_str().unwrap().to_string();
    // The adapter's name, upper-cased, names it too.
    let name = adapter.split(" (").next().unwrap().to_uppercase();
    let (out, stats) = render(&name);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read_json(&stats)["adapter"], adapter.as_str());
    std::fs::remove_file(dir.join("a.exr")).unwrap();
    for wanted in ["no-such-adapter", "99"] {
        let (out, _) = render(wanted);
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(!out.status.success(), "{wanted}: {err}");
        assert!(
            err.contains("RESTIR_ADAPTER") && err.contains("0: "),
            "{wanted}: {err}"
        );
        assert!(!dir.join("a.exr").exists(), "no output file");
    }
}
