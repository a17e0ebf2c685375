//! The `rmsim` command line: `run` writes the CSV, `compare` prints the measures, bad
//! files and flags give a one-line error and a non-zero exit.

use std::path::PathBuf;
use std::process::{Command, Output};

fn rmsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmsim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rmsim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const COLUMNS: &str = "t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,ql1,ql2,ql3,qld1,qld2,qld3,qmdn1,qmdn2,qmdn3,tau1,tau2,tau3";

#[test]
fn run_writes_one_row_per_controller_sample() {
    let out = tmp("fig13.csv");
    let o = rmsim(&["run", "assets/scenarios/fig13.json", "--csv", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(COLUMNS), "{header}");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    // 40 s at 8.75 ms: samples 0 ..= 4571.
    assert_eq!(rows.len(), 4572);
    let width = header.split(',').count();
    assert!(rows.iter().all(|r| r.len() == width));
    for (k, r) in rows.iter().enumerate().take(100) {
        assert!((r[0] - k as f64 * 0.00875).abs() < 1e-12);
    }
    // The first row is the initial pose (54).
    assert!((rows[0][1] - 0.05).abs() < 1e-12 && (rows[0][2] - 13.469).abs() < 5e-4);
    // θ is commanded: θ_ref rises 10 s at the (limited) rate, and θ follows it.
    let last = rows.last().unwrap();
    assert!(last[7] > 0.05 + 0.01 && (last[1] - last[7]).abs() < 1e-4);
}

#[test]
fn compare_prints_the_measures_of_every_run() {
    let o = rmsim(&["compare", "assets/scenarios/fig11.json", "assets/scenarios/fig13.json"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for needle in ["fig11", "fig13", "peak_unc", "overshoot", "settle_s", "peak_tau", "sat_s"] {
        assert!(text.contains(needle), "missing {needle}:\n{text}");
    }
    let o = rmsim(&["compare", "--json", "assets/scenarios/fig14.json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v[0]["name"], "fig14");
    assert!(v[0]["time_at_torque_limit"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_input_gives_a_one_line_error_and_failure() {
    let bad_params = tmp("bad-params.json");
    std::fs::write(&bad_params, r#"{"servo": {"n": -1}}"#).unwrap();
    let bad_scenario = tmp("bad-scenario.json");
    std::fs::write(&bad_scenario, r#"{"name": "x"}"#).unwrap();
    let out = tmp("never.csv");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["run", "no/such/file.json", "--csv", out.to_str().unwrap()], "cannot read"),
        (vec!["run", bad_scenario.to_str().unwrap(), "--csv", out.to_str().unwrap()], "missing field"),
        (
            vec![
                "run",
                "assets/scenarios/fig13.json",
                "--csv",
                out.to_str().unwrap(),
                "--params",
                bad_params.to_str().unwrap(),
            ],
            "servo.n",
        ),
        (vec!["compare", "assets/scenarios/fig13.json", "--params", bad_params.to_str().unwrap()], "servo.n"),
        (vec!["run", "assets/scenarios/fig13.json", "--csv", "/no/such/dir/out.csv"], "cannot create"),
    ];
    for (args, needle) in cases {
        let o = rmsim(&args);
        assert!(!o.status.success(), "{args:?} should fail");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line expected:\n{err}");
        assert!(err.contains(needle) && err.starts_with("rmsim: "), "{args:?}: {err}");
    }
    let o = rmsim(&["frobnicate"]);
    assert!(!o.status.success());
}
