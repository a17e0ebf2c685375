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
    let type_error = tmp("type-error.json");
    std::fs::write(&type_error, r#"{"servo": {"n": "1841.95"}}"#).unwrap();
    let tiny_period = tmp("tiny-period.json");
    std::fs::write(&tiny_period, r#"{"numerics": {"sample_period": 1e-300}}"#).unwrap();
    let custom_gains = tmp("custom-gains.json");
    let fig13 = std::fs::read_to_string("assets/scenarios/fig13.json").unwrap();
    let typo = fig13.replace(
        r#""gains": "gain2""#,
        r#""gains": {"kp_lnk": 1, "kv_link": 1, "kp_motor": 1, "kv_motor": 1}"#,
    );
    assert_ne!(typo, fig13);
    std::fs::write(&custom_gains, typo).unwrap();
    let out = tmp("never.csv");
    let out = out.to_str().unwrap();
    // fig13 run with a parameter file.
    let with_params = |p: &std::path::Path| -> Vec<String> {
        ["run", "assets/scenarios/fig13.json", "--csv", out, "--params", p.to_str().unwrap()]
            .map(String::from)
            .to_vec()
    };
    let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (args(&["run", "no/such/file.json", "--csv", out]), "cannot read"),
        (args(&["run", bad_scenario.to_str().unwrap(), "--csv", out]), "missing field"),
        (with_params(&bad_params), "servo.n"),
        (
            args(&["compare", "assets/scenarios/fig13.json", "--params", bad_params.to_str().unwrap()]),
            "servo.n",
        ),
        (args(&["run", "assets/scenarios/fig13.json", "--csv", "/no/such/dir/out.csv"]), "cannot create"),
        (with_params(&type_error), "`servo.n`: invalid type"),
        (
            with_params(&tiny_period),
            "`numerics.sample_period` = 1e-300 s is out of range: must be in [0.0001, 0.1] s",
        ),
        (args(&["run", custom_gains.to_str().unwrap(), "--csv", out]), "kp_lnk"),
        (
            args(&["run", "assets/scenarios/fig23.json", "--csv", out, "--governor", "maybe"]),
            "--governor `maybe`: must be `off` or `on`",
        ),
        (args(&["compare", "assets/scenarios/fig23.json", "--governor", "1"]), "--governor `1`"),
        (
            args(&[
                "sweep",
                "assets/scenarios/fig23.json",
                "--x",
                "kp_link=1:2:2",
                "--y",
                "kv_link=1:2:2",
                "--csv",
                out,
                "--governor",
                "yes",
            ]),
            "--governor `yes`",
        ),
        (
            args(&["run", "assets/scenarios/fig13.json", "--csv", out, "--link-states", "estimated"]),
            "--link-states `estimated`: must be `measured` or `observed`",
        ),
        (args(&["tune", "assets/scenarios/fig13.json", "--link-states", "both"]), "--link-states `both`"),
    ];
    for (args, needle) in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = rmsim(&refs);
        assert!(!o.status.success(), "{args:?} should fail");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line expected:\n{err}");
        assert!(err.contains(needle) && err.starts_with("rmsim: "), "{args:?}: {err}");
    }
    let o = rmsim(&["frobnicate"]);
    assert!(!o.status.success());
}

#[test]
fn the_csv_is_never_the_input_and_never_left_half_written() {
    // Refused: the output would overwrite the scenario.
    let scenario = tmp("fig13-copy.json");
    std::fs::copy("assets/scenarios/fig13.json", &scenario).unwrap();
    let before = std::fs::read(&scenario).unwrap();
    let o = rmsim(&["run", scenario.to_str().unwrap(), "--csv", scenario.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("is the input file"));
    assert_eq!(std::fs::read(&scenario).unwrap(), before);

    // A run that stops leaves its rows in OUT.csv.partial, named in the error, not at OUT.csv.
    let strict = tmp("strict.json");
    std::fs::write(&strict, r#"{"numerics": {"max_link_rate": 1e-3}}"#).unwrap();
    let out = tmp("stopped.csv");
    let partial = tmp("stopped.csv.partial");
    let o = rmsim(&[
        "run",
        "assets/scenarios/fig13.json",
        "--csv",
        out.to_str().unwrap(),
        "--params",
        strict.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("link rate of joint") && err.contains("stopped.csv.partial"), "{err}");
    assert!(!out.exists());
    let rows = std::fs::read_to_string(&partial).unwrap().lines().count();
    assert!(rows > 1 && rows < 4572, "{rows} lines in the partial file");

    // A complete run replaces the partial file by the CSV.
    let o = rmsim(&["run", "assets/scenarios/fig12.json", "--csv", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(out.exists() && !partial.exists(), "the partial file became the CSV");
}

#[test]
fn compare_reports_a_stopped_run_in_its_row_and_goes_on() {
    let strict = tmp("strict-compare.json");
    std::fs::write(&strict, r#"{"numerics": {"max_link_rate": 2e-3}}"#).unwrap();
    // fig13 (θ step) moves a link faster than 2e-3 rad/s and stops; fig11 still gets its row.
    let o = rmsim(&[
        "compare",
        "--json",
        "assets/scenarios/fig13.json",
        "assets/scenarios/fig11.json",
        "--params",
        strict.to_str().unwrap(),
    ]);
    assert!(!o.status.success(), "a stopped run makes the exit status non-zero");
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2, "both runs reported");
    assert!(rows[0]["stopped"]["quantity"].as_str().unwrap().contains("link rate"), "{:?}", rows[0]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs stopped before their end"));
}

#[test]
fn a_short_soak_runs_every_controller_to_its_end_with_flat_memory() {
    let o = rmsim(&["soak", "--hours", "0.25"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(text.matches("ran to the end").count(), 8, "{text}");
    assert!(text.contains("resident memory"), "{text}");
}

/// The CSV rows of a file, split into fields.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn a_sweep_cell_is_the_compare_run_of_its_gains_to_the_last_digit() {
    let csv = tmp("sweep.csv");
    let png = tmp("sweep.png");
    let o = rmsim(&[
        "sweep",
        "assets/scenarios/fig14.json",
        "--x",
        "kp_motor=1:4:2",
        "--y",
        "kv_link=1:4.5:2",
        "--log-x",
        "--csv",
        csv.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = csv_rows(&csv);
    assert_eq!(
        rows[0].join(","),
        "kp_motor,kv_link,peak_uncommanded,final_uncommanded,peak_uncommanded_rate,overshoot,settling_time,\
         final_rate_error,final_position_error,peak_torque,peak_torque_demand,time_at_torque_limit,stopped"
    );
    assert_eq!(rows.len(), 5, "2 × 2 cells");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // The last cell, kp_motor = 4 and kv_link = 4.5, is fig14's own gains but for kp_link
    // and kv_motor, which stay fig14's: Gain 2 itself.
    let last = rows.last().unwrap();
    assert_eq!((last[0].as_str(), last[1].as_str()), ("4", "4.5"));
    let compare_csv = tmp("compare.csv");
    let o = rmsim(&["compare", "assets/scenarios/fig14.json", "--csv", compare_csv.to_str().unwrap()]);
    assert!(o.status.success());
    let compared = csv_rows(&compare_csv);
    assert_eq!(compared[0][0], "run");
    assert_eq!(compared[0][1..], rows[0][2..], "the same measure columns");
    assert_eq!(compared[1][1..], last[2..], "the sweep cell and compare agree to the last digit");
}

#[test]
fn sweep_refuses_bad_axes_and_the_rms_controller() {
    let csv = tmp("never-sweep.csv");
    for (args, needle) in [
        (vec!["assets/scenarios/fig13.json", "--x", "kp_motor=1:4", "--y", "kv_link=1:2:2"], "NAME=LO:HI:N"),
        (vec!["assets/scenarios/fig13.json", "--x", "kp_motr=1:4:2", "--y", "kv_link=1:2:2"], "NAME=LO:HI:N"),
        (vec!["assets/scenarios/fig13.json", "--x", "kp_motor=1:4:65", "--y", "kv_link=1:2:2"], "[1, 64]"),
        (
            vec!["assets/scenarios/fig13.json", "--x", "kp_motor=0:4:3", "--y", "kv_link=1:2:2", "--log-x"],
            "LO > 0",
        ),
        (
            vec!["assets/scenarios/fig13.json", "--x", "kp_motor=1:4:2", "--y", "kp_motor=1:2:2"],
            "same `kp_motor`",
        ),
        (
            vec!["assets/scenarios/fig11.json", "--x", "kp_motor=1:4:2", "--y", "kv_link=1:2:2"],
            "Rms controller",
        ),
    ] {
        let mut all = vec!["sweep"];
        all.extend(args);
        all.extend(["--csv", csv.to_str().unwrap()]);
        let o = rmsim(&all);
        assert!(!o.status.success(), "{all:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}

#[test]
fn robust_maps_model_errors_as_sweep_does_and_refuses_gains() {
    let (csv, png, again) = (tmp("robust.csv"), tmp("robust.png"), tmp("robust-sweep.csv"));
    let args = ["assets/scenarios/fig13.json", "--x", "mass=0.5:2:3", "--y", "spring=0.5:2:2", "--log-x"];
    let mut all = vec!["robust"];
    all.extend(args);
    all.extend(["--csv", csv.to_str().unwrap(), "--png", png.to_str().unwrap()]);
    let o = rmsim(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = csv_rows(&csv);
    assert_eq!((rows[0][0].as_str(), rows[0][1].as_str()), ("mass", "spring"));
    assert_eq!(rows.len(), 7);
    let masses: Vec<&str> = rows[1..4].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(masses, ["0.5", "1", "2"], "logarithmically spaced");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    // `sweep` takes the same axes and gives the same numbers.
    let mut all = vec!["sweep"];
    all.extend(args);
    all.extend(["--csv", again.to_str().unwrap()]);
    assert!(rmsim(&all).status.success());
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&again).unwrap());
    let o = rmsim(&[
        "robust",
        "assets/scenarios/fig13.json",
        "--x",
        "kp_link=1:2:2",
        "--y",
        "spring=0.5:2:2",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--x `kp_link`: robust varies the controller's model")
    );
}

#[test]
fn tune_is_deterministic_and_never_worse_than_its_start() {
    let args =
        ["tune", "assets/scenarios/fig13.json", "assets/scenarios/fig14.json", "--iterations", "4", "--json"];
    let a = rmsim(&args);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = rmsim(&args);
    assert_eq!(a.stdout, b.stdout, "the same scenarios, start and seed give the same path");
    let t: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    let (start, best) = (t["start"]["cost"].as_f64().unwrap(), t["best"]["cost"].as_f64().unwrap());
    assert!(best <= start, "best {best} against start {start}");
    assert!(t["path"].as_array().unwrap().len() >= 5, "the initial simplex at least");
    assert_eq!(t["start"]["gains"]["kp_motor"], 4.0, "from Gain 2");
    assert_eq!(t["outcomes"].as_array().unwrap().len(), 2);
    let o = rmsim(&["tune", "assets/scenarios/fig11.json"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("modified controller"));
}

#[test]
fn task_scores_every_shipped_reference_flight_as_passed_and_the_flights_are_current() {
    for name in ["joints", "berth", "waypoints", "keep_out", "fast", "drive_lost", "joint_lock"] {
        let task = format!("assets/tasks/{name}.json");
        let shipped = format!("assets/tasks/{name}.flight.json");
        let o = rmsim(&["task", &task, "--replay", &shipped, "--json"]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["name"], name);
        assert_eq!(v["state"], "passed", "{name}: {v}");
        assert!(v["elapsed_s"].as_f64().unwrap() > 1.0 && v["score"].as_f64().unwrap() > 50.0, "{name}: {v}");
        // The reference pilot flies the same flight today (regenerate with `--reference`).
        let fresh = tmp(&format!("{name}.flight.json"));
        let o = rmsim(&["task", &task, "--reference", fresh.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        assert_eq!(
            std::fs::read_to_string(&fresh).unwrap(),
            std::fs::read_to_string(root.join(&shipped)).unwrap(),
            "{shipped} is stale: rmsim task {task} --reference {shipped}"
        );
    }
    // A flight of another task is refused, with a non-zero exit.
    let o = rmsim(&["task", "assets/tasks/fast.json", "--replay", "assets/tasks/berth.flight.json"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not start where task `fast` does"));
}

#[test]
fn a_closed_output_pipe_ends_rmsim_quietly() {
    // The reader goes before rmsim writes (`rmsim … | head`): no panic, status 0.
    let mut child = Command::new(env!("CARGO_BIN_EXE_rmsim"))
        .args(["task", "assets/tasks/joint_lock.json", "--replay", "assets/tasks/joint_lock.flight.json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("panicked"), "{:?}: {err}", o.status);
}

#[test]
fn linearize_prints_the_matrices_and_poles_the_loop_s_poles() {
    let o = rmsim(&["linearize", "assets/scenarios/fig13.json", "--at", "0.5", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let n = v["states"].as_array().unwrap().len();
    assert_eq!(n, 24, "links, motors, two filter states per joint, z, the desired angles");
    let rows =
        |k: &str| v[k].as_array().unwrap().iter().map(|r| r.as_array().unwrap().len()).collect::<Vec<_>>();
    assert_eq!(rows("A"), vec![n; n]);
    assert_eq!(rows("B"), vec![3; n]);
    assert_eq!(rows("C"), vec![n; 9]);
    assert_eq!(v["dt"], 0.00875);
    assert_eq!(v["inputs"][0], "theta_dot_cmd");
    assert!(v["operating_point"]["t"].as_f64().unwrap() >= 0.5);
    // The poles at rest on the engaged springs: Gain 2 loaded is not stable about rest
    // (REPORT.md), the RMS controller is.
    let poles = |scenario: &str| {
        let o = rmsim(&["poles", scenario, "--at", "0", "--engaged", "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let (gain2, rms) = (poles("assets/scenarios/fig13.json"), poles("assets/scenarios/fig11.json"));
    assert_eq!((gain2["stable"].as_bool(), rms["stable"].as_bool()), (Some(false), Some(true)));
    assert_eq!(gain2["poles"].as_array().unwrap().len(), 21);
    assert_eq!(gain2["reference_poles"].as_array().unwrap().len(), 3);
    let text = rmsim(&["poles", "assets/scenarios/fig11.json", "--at", "0", "--engaged"]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("stable about this point") && text.contains("spring (engaged)"), "{text}");
    // The margins of the RMS controller at rest, loaded: about 20 dB and 78° on every joint.
    let o = rmsim(&["margins", "assets/scenarios/fig11.json", "--at", "0", "--engaged", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for m in v["margins"].as_array().unwrap() {
        assert!(m["gain_margin_db"].as_f64().unwrap() > 15.0, "{m}");
        assert!(m["phase_margin_deg"].as_f64().unwrap() > 60.0, "{m}");
    }
    // The filters against positive realness: H fails below 1/τ = 10 rad/s, H1 and H2 pass.
    let o = rmsim(&["passivity", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let band = &v["H"]["negative"][0];
    assert!(band[1].as_f64().unwrap() > 9.5 && band[1].as_f64().unwrap() < 10.0, "{v}");
    assert!(
        v["H1"]["negative"].as_array().unwrap().is_empty()
            && v["H2"]["negative"].as_array().unwrap().is_empty()
    );
    // A time outside the run is refused by name.
    let o = rmsim(&["poles", "assets/scenarios/fig13.json", "--at", "41"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--at"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bode_writes_the_frequency_response_and_its_plot() {
    let (csv, png) = (tmp("bode.csv"), tmp("bode.png"));
    let o = rmsim(&[
        "bode",
        "assets/scenarios/fig11.json",
        "--at",
        "0",
        "--engaged",
        "--csv",
        csv.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "f_hz,theta_mag_db,theta_phase_deg,x_mag_db,x_phase_deg,y_mag_db,y_phase_deg"
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 400);
    // The arm follows a slow command: within 3 dB and 30° at 0.01 Hz; far above its modes,
    // nothing (below −60 dB at the top).
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    assert!((first[0] - 0.01).abs() < 1e-12 && first[1].abs() < 3.0 && first[2].abs() < 30.0, "{first:?}");
    assert!(last[1] < -60.0, "{last:?}");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

/// `rmsim bench` times both schemes of fig11 in both models and prints, with `--json`, one
/// object per run and model with the measured scheme's speed (the exponential one, and the
/// adaptive one with `--scheme adaptive`), the fixed scheme's beside it, the speed-up, both
/// errors and the measured scheme's steps per sample. No speed is asserted: only that the
/// numbers are there, converged and consistent; an unknown scheme is refused.
#[test]
fn bench_prints_both_schemes_side_by_side() {
    for name in ["implicit", "fixed"] {
        let bad = rmsim(&["bench", "--repeat", "1", "--scheme", name]);
        assert!(!bad.status.success());
        assert!(
            String::from_utf8_lossy(&bad.stderr).contains(&format!("unknown scheme \"{name}\"")),
            "{bad:?}"
        );
    }
    for scheme in ["exponential", "adaptive"] {
        bench_of(scheme);
    }
}

fn bench_of(scheme: &str) {
    let o = rmsim(&["bench", "--repeat", "1", "--reference", "8", "--json", "--scheme", scheme]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<serde_json::Value> =
        String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(
        lines.iter().map(|v| v["model"].as_str().unwrap()).collect::<Vec<_>>(),
        ["simplified", "full"]
    );
    for v in &lines {
        assert_eq!(v["name"], "fig11");
        let f = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"));
        assert!(f("speedup") > 0.0 && f("speedup").is_finite(), "{v}");
        // Samples per second over the multiple of real time: samples per simulated second.
        let per_second = f("samples_per_s") / f("speed_x");
        assert!((per_second * 0.00875 - 1.0).abs() < 1e-3, "{per_second} samples per simulated second: {v}");
        assert!(f("error_rad") < 1e-6 && f("fixed_error_rad") < 1e-6, "{v}");
        assert!(
            f("steps_per_sample_mean") >= 1.0 && f("steps_per_sample_max") >= f("steps_per_sample_mean"),
            "{v}"
        );
    }
}

/// `rmsim bench --sweep` runs the page's sweep on one thread and on two; with `--json` one
/// object whose rates are the cells' simulated time over each wall time (the cells agreeing
/// to the last digit, or the command fails).
#[test]
fn bench_sweep_times_one_thread_against_two() {
    let o = rmsim(&["bench", "--sweep", "--cells", "2", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    let f = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"));
    assert_eq!(
        (v["sweep"].as_str(), v["scheme"].as_str(), f("cells_per_axis"), f("runs")),
        (Some("fig13"), Some("exponential"), 2.0, 4.0),
        "{v}"
    );
    // Both rates are of the same simulated time: four runs of up to 40 s (a run that
    // diverges, as the corner of the highest gains does, counts to its stop).
    let simulated = f("one_thread_s") * f("one_thread_speed_x");
    assert!(simulated > 120.0 && simulated <= 160.0 + 1e-9, "{v}");
    for threads in ["one_thread", "two_threads"] {
        let seconds = f(&format!("{threads}_s"));
        assert!((seconds * f(&format!("{threads}_speed_x")) / simulated - 1.0).abs() < 1e-9, "{v}");
        assert!((f(&format!("{threads}_runs_per_s")) * seconds - 4.0).abs() < 1e-9, "{v}");
    }
    assert!((f("scaling") - f("one_thread_s") / f("two_threads_s")).abs() < 1e-12, "{v}");
    // Values per axis 2 to 64, named; the bench's other flags are not the sweep's.
    for (args, needed) in [
        (&["bench", "--sweep", "--cells", "1"][..], "--cells"),
        (&["bench", "--sweep", "--cells", "65"][..], "--cells"),
        (&["bench", "--cells", "8"][..], "--sweep"),
        (&["bench", "--sweep", "--scheme", "adaptive"][..], "--scheme"),
        (&["bench", "--sweep", "--all"][..], "--all"),
    ] {
        let bad = rmsim(args);
        let stderr = String::from_utf8_lossy(&bad.stderr);
        assert!(!bad.status.success() && stderr.contains(needed), "{args:?}: {stderr}");
    }
}
