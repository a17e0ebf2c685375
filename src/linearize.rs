//! `rmsim linearize` and `rmsim poles`: the sampled closed loop linearized at a scenario's
//! time ([`rms_core::linear`]), as matrices or as its poles.

use crate::{LinearArgs, load_params, load_scenario};
use rms_core::Simulation;
use rms_core::linear::{LinearModel, Rules, SpringBranch};
use std::fmt::Write as _;

/// The model of `args.scenario` at `args.at` s: the run stepped to the first sample at or
/// after that time, frozen there.
fn model(args: &LinearArgs) -> Result<(String, LinearModel), String> {
    let scenario = load_scenario(&args.scenario)?;
    let params = load_params(args.params.as_deref())?;
    let spring = if args.engaged { SpringBranch::Engaged } else { SpringBranch::Tangent };
    // The flag by its name first (the core names the field `at`).
    rms_core::Range::new(0.0, scenario.duration, "s")
        .check("--at", args.at)
        .map_err(|e| format!("{e} (the scenario's duration)"))?;
    let model =
        Simulation::linearized_at(params, &scenario, args.at, Rules { spring }).map_err(|e| e.to_string())?;
    Ok((scenario.name, model))
}

/// What the model was taken at, in words: the rules' choices.
fn describe(name: &str, m: &LinearModel) -> String {
    let op = &m.operating_point;
    let joints = |flags: &[bool; 3]| {
        let on: Vec<String> = (0..3).filter(|&j| flags[j]).map(|j| (j + 1).to_string()).collect();
        if on.is_empty() { "none".to_string() } else { on.join(", ") }
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name} at t = {:.4} s: {} states, {} inputs, {} outputs, dt = {} s",
        op.t,
        m.states.len(),
        m.inputs.len(),
        m.outputs.len(),
        m.dt
    );
    let _ = writeln!(
        out,
        "spring ({}): δ = [{:.4}, {:.4}, {:.4}] rad, stiffness [{:.4}, {:.4}, {:.4}] N m/rad (motor side)",
        match op.spring {
            SpringBranch::Tangent => "tangent",
            SpringBranch::Engaged => "engaged",
        },
        op.gear_deflection[0],
        op.gear_deflection[1],
        op.gear_deflection[2],
        op.stiffness[0],
        op.stiffness[1],
        op.stiffness[2]
    );
    let _ = writeln!(
        out,
        "held by stiction, taken on the slip branch: motors {}; links {}; torque at its limit: {}; rate scale {:.4} \
         (frozen); command [{}, {}, {}]",
        joints(&op.motor_stuck),
        joints(&op.link_stuck),
        joints(&op.torque_saturated),
        op.rate_scale,
        op.command[0],
        op.command[1],
        op.command[2]
    );
    out
}

/// `rmsim linearize`: the matrices as JSON (`A`, `B`, `C`, `D` as row lists, `dt`, the
/// names), or the model's description and its states' names.
pub(crate) fn linearize(args: &LinearArgs) -> Result<(), String> {
    let (name, m) = model(args)?;
    if args.json {
        out!("{}", serde_json::to_string(&m).map_err(|e| e.to_string())?);
    } else {
        out!(
            "{}states: {}\ninputs: {}\noutputs: {}\n(the matrices: --json)",
            describe(&name, &m),
            m.states.join(" "),
            m.inputs.join(" "),
            m.outputs.join(" ")
        );
    }
    Ok(())
}

/// `rmsim poles`: the closed-loop poles, by frequency, with `|z|`, the frequency and the
/// damping of the continuous pole each samples.
pub(crate) fn poles(args: &LinearArgs) -> Result<(), String> {
    let (name, m) = model(args)?;
    let (poles, reference) = (m.loop_poles(), m.reference_poles());
    let edge = rms_core::linear::UNIT_CIRCLE;
    let outside = poles.iter().filter(|p| p.magnitude > 1.0 + edge).count();
    if args.json {
        let v = serde_json::json!({
            "scenario": name,
            "t": m.operating_point.t,
            "dt": m.dt,
            "stable": outside == 0,
            "poles": poles,
            "reference_poles": reference,
            "operating_point": m.operating_point,
        });
        out!("{v}");
        return Ok(());
    }
    let mut text = describe(&name, &m);
    let table = |text: &mut String, poles: &[rms_core::linear::Pole]| {
        let _ = writeln!(text, "{:>12} {:>12} {:>12} {:>10} {:>9}", "Re z", "Im z", "|z|", "f (Hz)", "ζ");
        for p in poles {
            let _ = writeln!(
                text,
                "{:>12.6} {:>12.6} {:>12.8} {:>10.4} {:>9.4}",
                p.re, p.im, p.magnitude, p.frequency, p.damping
            );
        }
    };
    let _ = writeln!(text, "the closed loop's poles:");
    table(&mut text, &poles);
    let _ = writeln!(
        text,
        "{}",
        if outside == 0 {
            "no pole outside the unit circle: stable about this point".to_string()
        } else {
            format!("{outside} of {} poles outside the unit circle: not stable about this point", poles.len())
        }
    );
    let _ = writeln!(text, "the reference's (the desired angles integrating the resolved command):");
    table(&mut text, &reference);
    out!("{}", text.trim_end());
    Ok(())
}

/// The frequencies of `rmsim bode`, Hz: 400 log-spaced from 0.01 Hz to 0.98 of the Nyquist
/// frequency.
fn frequencies(dt: f64) -> Vec<f64> {
    let (lo, hi) = (0.01f64, 0.98 / (2.0 * dt));
    (0..400).map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / 399.0).exp()).collect()
}

/// `rmsim bode`: the frequency response from each commanded end-effector rate to the same
/// rate of the arm (`θ̇cmd → θ̇`, `ẋcmd → ẋ`, `ẏcmd → ẏ`) as CSV (`f_hz`, then magnitude in dB
/// and phase in degrees per axis) and, with `--png`, as a Bode plot.
pub(crate) fn bode(args: &crate::BodeArgs) -> Result<(), String> {
    if args.at.json {
        return Err("bode writes its response as CSV (--csv) and a plot (--png), not JSON".into());
    }
    let (name, m) = model(&args.at)?;
    if m.inputs[0] != "theta_dot_cmd" {
        return Err(format!(
            "bode: {name} at t = {:.4} s commands joint rates; the response drawn is from commanded end-effector \
             rates (a time before the command, or an end-effector command)",
            m.operating_point.t
        ));
    }
    let hz = frequencies(m.dt);
    let axes = ["theta", "x", "y"];
    let responses: Vec<Vec<nalgebra::Complex<f64>>> =
        (0..3).map(|i| m.frequency_response(i, i, &hz)).collect();
    let db = |g: &nalgebra::Complex<f64>| 20.0 * g.norm().log10();
    // The phase unwrapped along the frequencies (continuous, in degrees).
    let phases: Vec<Vec<f64>> = responses
        .iter()
        .map(|r| {
            let mut last: Option<f64> = None;
            r.iter()
                .map(|g| {
                    let mut p = g.arg().to_degrees();
                    if let Some(l) = last {
                        p += 360.0 * ((l - p) / 360.0).round();
                    }
                    last = Some(p);
                    p
                })
                .collect()
        })
        .collect();
    let mut text = String::from("f_hz");
    for a in axes {
        let _ = write!(text, ",{a}_mag_db,{a}_phase_deg");
    }
    text.push('\n');
    for (k, f) in hz.iter().enumerate() {
        let _ = write!(text, "{f}");
        for (r, p) in responses.iter().zip(&phases) {
            let _ = write!(text, ",{},{}", db(&r[k]), p[k]);
        }
        text.push('\n');
    }
    std::fs::write(&args.csv, text).map_err(|e| format!("cannot write {}: {e}", args.csv.display()))?;
    if let Some(png) = &args.png {
        use plotters::prelude::*;
        crate::figures::register_font();
        let title =
            format!("{name} at t = {:.2} s: commanded rate to end-effector rate", m.operating_point.t);
        crate::figures::png_file(png, (900, 700), |root| {
            let e = |e: &dyn std::fmt::Debug| format!("drawing failed: {e:?}");
            root.fill(&WHITE).map_err(|x| e(&x))?;
            let root = root.titled(&title, ("sans-serif", 18)).map_err(|x| e(&x))?;
            let (top, bottom) = root.split_vertically(340);
            let colors = [RGBColor(90, 90, 90), RGBColor(40, 110, 200), RGBColor(230, 120, 30)];
            let (lo, hi) = (hz[0], hz[hz.len() - 1]);
            let points = |v: Vec<f64>| -> Vec<(f64, f64)> {
                hz.iter().copied().zip(v).filter(|p| p.1.is_finite()).collect()
            };
            let magnitudes: Vec<Vec<(f64, f64)>> =
                responses.iter().map(|r| points(r.iter().map(db).collect())).collect();
            let phase_points: Vec<Vec<(f64, f64)>> = phases.iter().map(|p| points(p.clone())).collect();
            for (area, label, data) in
                [(&top, "magnitude (dB)", magnitudes), (&bottom, "phase (degrees, unwrapped)", phase_points)]
            {
                let (y0, y1) = data
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
                let pad = ((y1 - y0) * 0.05).max(1.0);
                let mut chart = ChartBuilder::on(area)
                    .margin(12)
                    .x_label_area_size(36)
                    .y_label_area_size(60)
                    .build_cartesian_2d((lo..hi).log_scale(), (y0 - pad)..(y1 + pad))
                    .map_err(|x| e(&x))?;
                chart
                    .configure_mesh()
                    .x_desc("frequency (Hz)")
                    .y_desc(label)
                    .label_style(("sans-serif", 13))
                    .draw()
                    .map_err(|x| e(&x))?;
                for (i, points) in data.into_iter().enumerate() {
                    let c = colors[i];
                    chart
                        .draw_series(LineSeries::new(points, c.stroke_width(2)))
                        .map_err(|x| e(&x))?
                        .label(["θ̇", "ẋ", "ẏ"][i])
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(|x| e(&x))?;
            }
            root.present().map_err(|x| e(&x))
        })?;
    }
    out!(
        "{}: {} frequencies, 0.01 to {:.1} Hz, written to {}",
        name,
        hz.len(),
        hz[hz.len() - 1],
        args.csv.display()
    );
    Ok(())
}

/// `rmsim margins`: each joint's loop broken at its held digital output, the other two
/// closed: gain margin (dB) at the phase crossover and phase margin (degrees) at the gain
/// crossover, with their frequencies.
pub(crate) fn margins(args: &LinearArgs) -> Result<(), String> {
    let (name, m) = model(args)?;
    let margins: Vec<rms_core::linear::Margins> = (0..3).map(|j| m.margins(j)).collect();
    if args.json {
        let v = serde_json::json!({
            "scenario": name,
            "t": m.operating_point.t,
            "stable": m.stable(),
            "margins": margins,
            "operating_point": m.operating_point,
        });
        out!("{v}");
        return Ok(());
    }
    let mut text = describe(&name, &m);
    let opt = |v: Option<f64>, unit: &str| v.map_or("none".to_string(), |x| format!("{x:.2} {unit}"));
    let _ = writeln!(
        text,
        "each joint's loop broken at its held digital output, the others closed (closed loop {}):",
        if m.stable() { "stable" } else { "not stable" }
    );
    for g in &margins {
        let _ = writeln!(
            text,
            "joint {}: gain margin {} at {}; phase margin {} at {}",
            g.joint,
            opt(g.gain_margin_db, "dB"),
            opt(g.phase_crossover_hz, "Hz"),
            opt(g.phase_margin_deg, "°"),
            opt(g.gain_crossover_hz, "Hz")
        );
    }
    out!("{}", text.trim_end());
    Ok(())
}

/// The frequencies at which `rmsim passivity` prints each port's index, Hz.
const DECADES: [f64; 4] = [0.01, 0.1, 1.0, 10.0];

/// `rmsim passivity`: each tachometer filter (`H`, `H1`, `H2`, as simulated) against
/// positive realness, `Re H(jω) ≥ 0` on 1e-3 to 1e4 rad/s: the least real part, where,
/// and the bands where it is negative; with `at`, the plant's motor ports at that point of
/// a scenario's run ([`rms_core::linear::PlantPassivity`]): the least index and where.
pub(crate) fn passivity(
    params: Option<&std::path::Path>,
    at: Option<&LinearArgs>,
    json: bool,
) -> Result<(), String> {
    use rms_core::filters::{TachFilter, positive_real};
    use rms_core::linear::{PASSIVE_SLACK, active_bands, least};
    use rms_core::settings::TachFilterKind;
    let p = load_params(params)?;
    let kinds = [("H", TachFilterKind::H), ("H1", TachFilterKind::H1), ("H2", TachFilterKind::H2)];
    let results: Vec<(&str, rms_core::filters::PositiveReal)> =
        kinds.iter().map(|(n, k)| (*n, positive_real(&TachFilter::new(*k, &p.rms, &p.band_pass)))).collect();
    let plant = at.map(model).transpose()?;
    let ports = plant.as_ref().map(|(_, m)| {
        let check = m.plant_passivity_grid();
        let port = |name: &str, index: &[f64]| {
            let (low, hz) = least(&check.hz, index);
            (name.to_string(), low, hz, low >= -PASSIVE_SLACK, active_bands(&check.hz, index))
        };
        let ports =
            [port("torque", &check.torque), port("voltage", &check.voltage), port("sampled", &check.sampled)];
        (ports, m.plant_passivity(&DECADES), check.unstable_modes)
    });
    if json {
        let mut v: serde_json::Map<String, serde_json::Value> = results
            .iter()
            .map(|(n, r)| (n.to_string(), serde_json::to_value(r).unwrap_or(serde_json::Value::Null)))
            .collect();
        if let (Some((name, m)), Some((ports, decades, unstable))) = (&plant, &ports) {
            let at_decades = [&decades.torque, &decades.voltage, &decades.sampled];
            let each: serde_json::Map<String, serde_json::Value> = ports
                .iter()
                .zip(at_decades)
                .zip(unstable)
                .map(|(((n, low, hz, passive, bands), at), unstable)| {
                    let v = serde_json::json!({
                        "least_index": low, "at_hz": hz, "passive": passive, "active_hz": bands,
                        "decades_hz": DECADES, "index_at_decades": at, "unstable_modes": unstable,
                    });
                    (n.clone(), v)
                })
                .collect();
            v.insert(
                "plant".into(),
                serde_json::json!({"scenario": name, "t": m.operating_point.t, "ports": each}),
            );
        }
        out!("{}", serde_json::Value::Object(v));
        return Ok(());
    }
    for (n, r) in &results {
        let bands: Vec<String> = r.negative.iter().map(|[a, b]| format!("{a:.3e}–{b:.3e} rad/s")).collect();
        out!(
            "{n}: {} (least Re H(jω) = {:.4e} V s/rad at {:.3e} rad/s)",
            if bands.is_empty() {
                "positive real on 1e-3–1e4 rad/s".to_string()
            } else {
                format!("Re H(jω) < 0 on {}", bands.join(", "))
            },
            r.min_real,
            r.at
        );
    }
    if let (Some((name, m)), Some((ports, decades, unstable))) = (&plant, &ports) {
        let mut text = describe(name, m);
        let _ = writeln!(
            text,
            "the plant's motor ports, ν = λ_min(G + Gᴴ)/(2 σ_max(G)) over 1e-3 Hz to the Nyquist frequency \
             (ν ≥ 0: passive; one port: cos arg G):"
        );
        let what = [
            "motor torque → motor rate (the mechanical plant)",
            "held voltage → motor rate (back-EMF and tachometer loop closed)",
            "held voltage → motor rate, sampled (hold and sub-steps)",
        ];
        let at_decades = [&decades.torque, &decades.voltage, &decades.sampled];
        for ((((_, low, hz, passive, bands), what), at), unstable) in
            ports.iter().zip(what).zip(at_decades).zip(unstable)
        {
            let bands: Vec<String> = bands.iter().map(|[a, b]| format!("{a:.3e}–{b:.3e} Hz")).collect();
            let decades: Vec<String> =
                DECADES.iter().zip(at.iter()).map(|(f, v)| format!("{v:.2e} at {f} Hz")).collect();
            let _ = writeln!(
                text,
                "  {what}: {} (least ν = {low:.4} at {hz:.4} Hz; ν = {}){}",
                if *passive { "passive".to_string() } else { format!("ν < 0 on {}", bands.join(", ")) },
                decades.join(", "),
                if *unstable > 0 {
                    let s = if *unstable == 1 { "" } else { "s" };
                    format!("; its frozen model has {unstable} unstable mode{s}, so ν says less")
                } else {
                    String::new()
                }
            );
        }
        out!("{}", text.trim_end());
    }
    Ok(())
}
