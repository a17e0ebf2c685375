//! `rmsim figures`: every scenario renders, and `docs/REPORT.md` matches a fresh run (its
//! measures, verdicts and figure list), so the committed report cannot drift from the code.

use std::path::Path;
use std::process::Command;

#[test]
fn every_scenario_renders_and_the_report_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("rmsim-figures-{}", std::process::id()));
    let figures = out.join("figures");
    let report = out.join("REPORT.md");
    let o = Command::new(env!("CARGO_BIN_EXE_rmsim"))
        .current_dir(root)
        .args(["figures", "--out", figures.to_str().unwrap(), "--report", report.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut scenarios = 0;
    for entry in std::fs::read_dir(root.join("assets/scenarios")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().replace(".json", "");
        scenarios += 1;
        for ext in ["png", "svg"] {
            let f = figures.join(format!("{name}.{ext}"));
            let size = std::fs::metadata(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display())).len();
            assert!(size > 20_000, "{} is only {size} bytes", f.display());
        }
    }
    assert_eq!(scenarios, 30);
    let png = std::fs::read(figures.join("fig13.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let fresh = std::fs::read_to_string(&report).unwrap();
    let committed = std::fs::read_to_string(root.join("docs/REPORT.md")).unwrap();
    assert!(
        fresh == committed,
        "docs/REPORT.md is stale: regenerate it with `cargo run --release -- figures --out docs/figures --report docs/REPORT.md`"
    );
    // Every image the report links exists among the committed figures.
    for line in committed.lines().filter(|l| l.starts_with("![")) {
        let path = line.split("](").nth(1).unwrap().trim_end_matches(')');
        assert!(root.join("docs").join(path).exists(), "missing {path}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
