//! The report's markdown (`docs/REPORT.md`) and its figures: our runs beside the report's
//! figures, the claims judged ([`crate::claims`]), the tuning and link-friction sections.

use crate::claims::*;
use crate::figures;
use rms_core::{Measures, Params, Scenario, measure};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |t| format!("{t:.2}"))
}

fn measures_table(out: &mut String, names: &[String], runs: &BTreeMap<String, Measures>) {
    out.push_str(
        "| run | peak uncommanded | final uncommanded | peak uncommanded rate | overshoot | settling (s) | final rate error | final position error | θ̇ above the cut-off (RMS) | peak torque (N m) | peak demand (N m) | at torque limit (s) |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for name in names {
        let m = &runs[name];
        let _ = writeln!(
            out,
            "| {name} | {:.3e} | {:.3e} | {:.3e} | {:.1} % | {} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {:.3} | {:.2} |",
            m.peak_uncommanded,
            m.final_uncommanded,
            m.peak_uncommanded_rate,
            100.0 * m.overshoot,
            fmt_opt(m.settling_time),
            m.final_rate_error,
            m.final_position_error,
            m.hf_theta_rate_rms,
            m.peak_torque,
            m.peak_torque_demand,
            m.time_at_torque_limit
        );
    }
}

/// The path of `target` as seen from the directory of `from` (a file), for links.
fn relative(target: &Path, from: &Path) -> String {
    let base = from.parent().unwrap_or(Path::new(""));
    let t = target.strip_prefix(base).unwrap_or(target);
    t.to_string_lossy().replace('\\', "/")
}

/// Renders every scenario of `scenarios_dir` into `out_dir`, the pairs and the
/// configurations, and, if `report` is given, writes the report there.
pub fn figures(
    scenarios_dir: &Path,
    out_dir: &Path,
    report: Option<&Path>,
    claims_text: &str,
) -> Result<usize, String> {
    let claims = parse_claims(claims_text)?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let runs = run_all(scenarios_dir, &claims.variants)?;
    for name in &runs.names {
        figures::run_figure(out_dir, &runs.scenarios[name], &runs.traces[name])?;
    }
    let mut count = runs.names.len();
    for group in &claims.groups {
        for [a, b] in &group.pairs {
            let get = |n: &String| {
                runs.scenarios
                    .get(n)
                    .zip(runs.traces.get(n))
                    .ok_or_else(|| format!("claims: no run `{n}` to pair"))
            };
            let (sa, ta) = get(a)?;
            let (sb, tb) = get(b)?;
            figures::pair_figure(out_dir, (sa, ta), (sb, tb))?;
            count += 1;
        }
    }
    for c in &claims.configurations {
        figures::configuration_figure(out_dir, &format!("fig{}", c.figure), &c.caption, c.angles, c.payload)?;
        count += 1;
    }
    if let Some(report) = report {
        let mut text = write_report(&claims, &runs.measures, &runs.scenarios, out_dir, report)?;
        let factor = claims
            .words
            .iter()
            .find(|w| w.word == "exhibits a high frequency oscillation")
            .map_or(2.0, |w| w.factor);
        link_friction_section(&mut text, &runs, factor)?;
        tuning_section(&mut text, &runs)?;
        unloaded_tuning_section(&mut text, &runs)?;
        governor_section(&mut text, &runs, out_dir, report)?;
        robustness_section(&mut text, &runs, out_dir, report)?;
        observer_section(&mut text, &runs, out_dir, report)?;
        poles_section(&mut text, &runs)?;
        std::fs::write(report, text).map_err(|e| format!("cannot write {}: {e}", report.display()))?;
    }
    Ok(count)
}

/// Beyond the report (ours): the command governor on every torque-limited run against
/// clamping, and Fig. 23 clamped against governed as a figure.
fn governor_section(out: &mut String, runs: &Runs, out_dir: &Path, report: &Path) -> Result<(), String> {
    let names: Vec<&String> = runs
        .names
        .iter()
        .filter(|n| n.trim_start_matches("fig").parse::<u32>().is_ok() && runs.scenarios[*n].torque_limit)
        .collect();
    let Some(fig23) = runs.scenarios.get("fig23") else { return Ok(()) };
    let governed = |sc: &Scenario| Scenario { governor: rms_core::Governor::On, ..sc.clone() };
    let g = rms_core::governor::GovernorParams::default();
    let _ = write!(
        out,
        "\n## Beyond the report: saturation avoidance (ours)\n\nThe report's future work (sec. 6, \"Saturation \
         Avoidance\"; sec. 5: \"it may be advisable to reduce the commanded velocity when input saturation occurs\"), \
         built: a command governor (`governor: on` in a scenario, `--governor on` in `rmsim run` and `compare`, the page's \
         governor checkbox, Python's `governor=\"on\"`). Each sample it predicts the motor torque demand of the \
         operator's command from the control law at the sample's start; a command that would not saturate passes \
         unchanged, and so does one whose saturation, flown ahead clamped, is a spike of at most {:.0} ms that does \
         not come back within {:.0} ms; else the commanded rates move towards the operator's only as far as keeps the \
         demand within {:.0} % of the limit, and no faster than a {} s ramp (MODEL_NOTES, \"The command governor\"). \
         The report's runs \
         are clamped, as it has them; here every torque-limited run is flown again with the governor.\n\n\
         | run | controller | peak uncommanded, clamped | governed | at the torque limit (s), clamped | governed |\n\
         |---|---|---|---|---|---|\n",
        1e3 * g.horizon,
        1e3 * g.horizon * rms_core::governor::LOOKAHEAD,
        100.0 * g.demand_fraction,
        g.rise_time
    );
    let mut worst: Option<(String, f64)> = None;
    for name in names {
        let sc = &runs.scenarios[name];
        let clamped = &runs.measures[name];
        let ours = measure(sc, &Params::default(), &crate::simulate(Params::default(), &governed(sc))?);
        let ratio = ours.peak_uncommanded / clamped.peak_uncommanded;
        if worst.as_ref().is_none_or(|(_, r)| ratio > *r) {
            worst = Some((name.clone(), ratio));
        }
        let _ = writeln!(
            out,
            "| {name} | {} | {:.3e} | {:.3e} | {:.2} | {:.2} |",
            crate::figures::controller_label(sc),
            clamped.peak_uncommanded,
            ours.peak_uncommanded,
            clamped.time_at_torque_limit,
            ours.time_at_torque_limit
        );
    }
    let mut ours = governed(fig23);
    ours.name = "fig23_governed".into();
    ours.title = "Fig. 23 with the command governor".into();
    let trace = crate::simulate(Params::default(), &ours)?;
    let clamped_trace = runs.traces.get("fig23").ok_or("no run fig23")?;
    crate::figures::pair_figure(out_dir, (fig23, clamped_trace), (&ours, &trace))?;
    let m = measure(&ours, &Params::default(), &trace);
    let img = relative(&out_dir.join("fig23_vs_fig23_governed.png"), report);
    // When the governed command first reaches the operator's, and when it has fallen to
    // 1 % of it after the command ends.
    let level = fig23.command.level;
    let end = fig23.command.start + fig23.command.hold.unwrap_or(fig23.duration);
    let reached = trace.iter().find(|s| (s.pose_rate_ref[2] - level).abs() < 1e-9).map(|s| s.t);
    let stopped =
        trace.iter().find(|s| s.t > end && s.pose_rate_ref[2].abs() < 0.01 * level).map(|s| s.t - end);
    let after = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("after {t:.1} s"));
    let later = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.1} s"));
    let (worst_name, worst_ratio) = worst.unwrap_or_default();
    let _ = write!(
        out,
        "\nFig. 23 governed: {:.2} s at the torque limit (clamped {:.2} s of 40) and a peak uncommanded deviation of \
         {:.2e} m (clamped {:.2e} m; the RMS controller's, Fig. 21, {:.2e} m); the commanded ẏ reaches the full \
         {level} m/s {} and falls to 1 % of it {} after the command ends. The case the governor makes worst is \
         {worst_name} ({worst_ratio:.2} times clamping's peak uncommanded motion; MODEL_NOTES says why).\n\n\
         ![fig23 against fig23 governed]({img})\n",
        m.time_at_torque_limit,
        runs.measures["fig23"].time_at_torque_limit,
        m.peak_uncommanded,
        runs.measures["fig23"].peak_uncommanded,
        runs.measures.get("fig21").map_or(f64::NAN, |m| m.peak_uncommanded),
        after(reached),
        later(stopped),
    );
    Ok(())
}

/// Beyond the report (ours): the closed loop's poles, linearized at rest at the report's
/// loaded and unloaded configurations (Figs. 13 and 31) for the RMS controller and Gains
/// 1, 2 and 3, and at Fig. 13's 5 s in motion.
fn poles_section(out: &mut String, runs: &Runs) -> Result<(), String> {
    use rms_core::linear::{Pole, Rules, SpringBranch};
    use rms_core::scenario::GainChoice;
    use rms_core::{ControllerKind, GainSet};
    let (Some(loaded), Some(unloaded)) = (runs.scenarios.get("fig13"), runs.scenarios.get("fig31")) else {
        return Ok(());
    };
    let _ = write!(
        out,
        "\n## Beyond the report: the closed loop's poles (ours)\n\nThe report argues its gains from where the \
         closed-loop poles go. `rmsim poles SCEN --at T` linearizes the sampled closed loop at a time of a run, frozen \
         there (`rmsim linearize` gives the matrices; MODEL_NOTES, \"The closed loop linearized\"): the plant's state, \
         the tachometer filter's, the controller's sampled state, over one 8.75 ms sample with the fixed sub-steps. \
         At rest every spring sits at δ = 0, where its δ² law has no stiffness, so these are taken on the engaged \
         branch (`--engaged`, K_G), with the motors and links held by stiction on their slip branch (friction and \
         its compensation without slope: back-EMF and the tachometer loop the only damping). The poles of the \
         reference (the desired angles integrating the command) are left out. The margins are each joint's loop \
         broken at its held digital output with the other two closed (`rmsim margins`); the least over the joints \
         is given (a negative margin: that loop alone closes unstable).\n\n\
         | configuration | controller | stable | least damped pole: f (Hz), ζ | every pole with ζ < 0.1 | gain margin \
         (dB) | phase margin (°) |\n|---|---|---|---|---|---|---|\n"
    );
    let variants: [(&str, Option<GainSet>); 4] = [
        ("RMS", None),
        ("Gain 1", Some(GainSet::Gain1)),
        ("Gain 2", Some(GainSet::Gain2)),
        ("Gain 3", Some(GainSet::Gain3)),
    ];
    let mut unstable = Vec::new();
    // The unloaded arm's fastest oscillating pole per controller: (label, Hz, ζ).
    let mut fastest: Vec<(&str, f64, f64)> = Vec::new();
    for (where_, base) in [("loaded (Fig. 13's)", loaded), ("unloaded (Fig. 31's)", unloaded)] {
        for (label, gains) in variants {
            let mut sc = base.clone();
            match gains {
                None => sc.controller = ControllerKind::Rms,
                Some(g) => {
                    sc.controller = ControllerKind::Modified;
                    sc.gains = GainChoice::Named(g);
                }
            }
            let sim = rms_core::Simulation::new(Params::default(), &sc).map_err(|e| e.to_string())?;
            let m = sim.linearize(Rules { spring: SpringBranch::Engaged }).map_err(|e| e.to_string())?;
            let poles = m.loop_poles();
            let oscillating: Vec<&Pole> = poles.iter().filter(|p| p.im > 0.0).collect();
            let least = oscillating.iter().min_by(|a, b| a.damping.total_cmp(&b.damping));
            let light: Vec<String> = oscillating
                .iter()
                .filter(|p| p.damping < 0.1)
                .map(|p| format!("{:.2} Hz, {:.3}", p.frequency, p.damping))
                .collect();
            if !m.stable() {
                unstable.push(format!("{label} {where_}"));
            }
            if std::ptr::eq(base, unloaded)
                && let Some(p) = oscillating.iter().max_by(|a, b| a.frequency.total_cmp(&b.frequency))
            {
                fastest.push((label, p.frequency, p.damping));
            }
            let margins: Vec<rms_core::linear::Margins> = (0..3).map(|j| m.margins(j)).collect();
            let least_of = |f: fn(&rms_core::linear::Margins) -> Option<(f64, f64)>| {
                margins
                    .iter()
                    .filter_map(|g| f(g).map(|(v, hz)| (v, hz, g.joint)))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map_or("none".to_string(), |(v, hz, j)| format!("{v:.1} (joint {j}, {hz:.2} Hz)"))
            };
            let gm = least_of(|g| g.gain_margin_db.zip(g.phase_crossover_hz));
            let pm = least_of(|g| g.phase_margin_deg.zip(g.gain_crossover_hz));
            let _ = writeln!(
                out,
                "| {where_} | {label} | {} | {} | {} | {gm} | {pm} |",
                if m.stable() { "yes" } else { "**no**" },
                least.map_or("none".to_string(), |p| format!("{:.2} Hz, {:.3}", p.frequency, p.damping)),
                if light.is_empty() { "none".to_string() } else { light.join("; ") }
            );
        }
    }
    // In motion: Fig. 13 at 5 s, on the tangent of its springs.
    let mut sim = rms_core::Simulation::new(Params::default(), loaded).map_err(|e| e.to_string())?;
    sim.run_until(5.0, |_| {}).map_err(|e| e.to_string())?;
    let m = sim.linearize(Rules::default()).map_err(|e| e.to_string())?;
    let worst = m.loop_poles().into_iter().max_by(|a, b| a.magnitude.total_cmp(&b.magnitude));
    let filters: Vec<String> = [
        ("H", rms_core::settings::TachFilterKind::H),
        ("H1", rms_core::settings::TachFilterKind::H1),
        ("H2 (MODEL.md's roots, all in the left half plane)", rms_core::settings::TachFilterKind::H2),
    ]
    .into_iter()
    .map(|(n, k)| {
        let p = Params::default();
        let r =
            rms_core::filters::positive_real(&rms_core::filters::TachFilter::new(k, &p.rms, &p.band_pass));
        match r.negative.as_slice() {
            [] => format!("{n} is positive real"),
            bands => format!(
                "{n} is not: its real part is negative on {} rad/s (least {:.3} V s/rad at {:.2} rad/s)",
                bands.iter().map(|[a, b]| format!("{a:.3}–{b:.2}")).collect::<Vec<_>>().join(", "),
                r.min_real,
                r.at
            ),
        }
    })
    .collect();
    let fast: Vec<String> = fastest.iter().map(|(l, f, z)| format!("{l} {f:.1} Hz, ζ {z:.3}")).collect();
    let at_rest = if unstable.is_empty() {
        "Linearized at rest, every controller here is stable.".to_string()
    } else {
        format!(
            "Linearized at rest, {} {} not stable: a negatively damped mode that the nonlinear runs of the report's \
             cases do not show growing, since the backlash band (no stiffness near δ = 0) and the Coulomb friction's \
             jump bound it — the shape of a limit cycle rather than a divergence.",
            unstable.join(" and "),
            if unstable.len() == 1 { "is" } else { "are" }
        )
    };
    // In motion: which motors turn inside the friction compensation's band at the point.
    let band = Params::default().modified.motor_comp_band;
    let inside: Vec<String> = (0..3)
        .filter(|&j| sim.state().plant.qmd[j] != 0.0 && sim.state().plant.qmd[j].abs() < band)
        .map(|j| (j + 1).to_string())
        .collect();
    let motion = match worst {
        Some(p) if p.magnitude > 1.0 + rms_core::linear::UNIT_CIRCLE => format!(
            "In motion, Fig. 13 at 5 s on its springs' tangents has its largest pole at |z| = {:.2} ({:.1} Hz{}); \
             {} inside the {band} rad/s band of the friction compensation \
             `T_mf sat(θ̇m/band)` (our smoothing of the report's T_m(θ̇m), MODEL_NOTES), whose slope there feeds back \
             more than back-EMF and the tachometer loop damp; the test \
             `inside_the_band_the_model_is_the_map_at_the_samples_start` finds the pole in the differenced \
             nonlinear map too.",
            p.magnitude,
            p.frequency,
            if p.im == 0.0 { ", real" } else { "" },
            match inside.len() {
                0 => "no motor turns".to_string(),
                1 => format!("the motor of joint {} turns", inside[0]),
                _ => format!("the motors of joints {} turn", inside.join(", ")),
            }
        ),
        Some(p) => format!(
            "In motion, Fig. 13 at 5 s is stable about its point (largest pole |z| = {:.4}).",
            p.magnitude
        ),
        None => String::new(),
    };
    let _ = write!(
        out,
        "\n{at_rest} The unloaded arm's fastest mode is lightly damped under every controller ({}; the sample rate is \
         114 Hz): where its damping is negative, it is a candidate for the unloaded θ̇ oscillation of the modified \
         controller (Figs. 36–41), beside the report's own explanation (gains tuned for the loaded case). {motion} \
         `rmsim bode` draws the commanded-to-arm rate response at such a point.\n\nThe report's passivity argument \
         needs the tachometer filter positive real (\"positive real\" filters H1, H2). On the filters as simulated \
         (`rmsim passivity`, Re H(jω) ≥ 0 on 1e-3 to 1e4 rad/s): {}.\n",
        fast.join("; "),
        filters.join("; "),
    );
    passivity_section(out, runs, &fastest)
}

/// Beyond the report (ours): the plant's motor ports against passivity, linearized at rest
/// and in motion, continuous and sampled; and the energy monitor over every run.
fn passivity_section(out: &mut String, runs: &Runs, fastest: &[(&str, f64, f64)]) -> Result<(), String> {
    use rms_core::linear::{PASSIVE_SLACK, Rules, SpringBranch, active_bands, least};
    use rms_core::passivity::{deepest_fall, finer, integrator_error, shortfalls, tolerance};
    let (Some(loaded), Some(unloaded)) = (runs.scenarios.get("fig13"), runs.scenarios.get("fig31")) else {
        return Ok(());
    };
    let _ = write!(
        out,
        "\n## Beyond the report: passivity of the plant and along every run (ours)\n\nThe report's design starts \
         from \"the passive pairs are the motor torque and motor velocity\". The plant is MIMO, coupled through the \
         mass matrix, so a port passes where `ν(ω) = λ_min(G + Gᴴ)/(2 σ_max(G)) ≥ 0` for its 3 × 3 transfer matrix G \
         (for one joint, cos arg G). `rmsim passivity SCEN --at T` checks three ports of the linearized plant: motor \
         torque to motor rate (the mechanical plant alone), held voltage to motor rate (back-EMF and the analog \
         tachometer loop closed), and the same sampled (the held voltage over a sample, with the fixed sub-steps, to \
         the motor rate at the samples), on 1e-3 Hz to the Nyquist frequency, with the count of unstable modes of \
         each port's model where it has any (the index then says less):\n\n\
         | point | torque → rate | voltage → rate | sampled voltage → rate |\n|---|---|---|---|\n"
    );
    let describe = |hz: &[f64], index: &[f64], unstable: usize| {
        let (low, at) = least(hz, index);
        let verdict = if low >= -PASSIVE_SLACK {
            format!("passive (least ν {:.3})", low.max(0.0))
        } else {
            let bands: Vec<String> =
                active_bands(hz, index).iter().map(|[a, b]| format!("{}–{} Hz", sig(*a), sig(*b))).collect();
            format!("ν < 0 on {} (least {low:.3} at {} Hz)", bands.join(", "), sig(at))
        };
        match unstable {
            0 => verdict,
            1 => format!("{verdict}; 1 unstable mode"),
            n => format!("{verdict}; {n} unstable modes"),
        }
    };
    // The band that reaches the Nyquist frequency at rest (the hold's), the widest of them.
    let mut sampled_band: Option<[f64; 2]> = None;
    let mut in_motion_at_1hz = Vec::new();
    for (label, base, at, spring) in [
        ("Fig. 13 at rest, engaged", loaded, 0.0, SpringBranch::Engaged),
        ("Fig. 31 at rest, engaged", unloaded, 0.0, SpringBranch::Engaged),
        ("Fig. 13 at 5 s, tangent", loaded, 5.0, SpringBranch::Tangent),
        ("Fig. 31 at 5 s, tangent", unloaded, 5.0, SpringBranch::Tangent),
    ] {
        let m = rms_core::Simulation::linearized_at(Params::default(), base, at, Rules { spring })
            .map_err(|e| e.to_string())?;
        let c = m.plant_passivity_grid();
        if at > 0.0 {
            let one = m.plant_passivity(&[1.0]);
            in_motion_at_1hz.push(format!("{:.1e}", one.torque[0]));
        } else if let Some(&[a, b]) = active_bands(&c.hz, &c.sampled).last() {
            sampled_band = Some(sampled_band.map_or([a, b], |[a0, b0]| [a0.min(a), b0.max(b)]));
        }
        let _ = writeln!(
            out,
            "| {label} | {} | {} | {} |",
            describe(&c.hz, &c.torque, c.unstable_modes[0]),
            describe(&c.hz, &c.voltage, c.unstable_modes[1]),
            describe(&c.hz, &c.sampled, c.unstable_modes[2])
        );
    }
    let fast_in_band: Vec<String> = fastest
        .iter()
        .filter(|(_, f, _)| sampled_band.is_some_and(|[a, b]| *f >= a && *f <= b))
        .map(|(l, f, _)| format!("{l} ({f:.1} Hz)"))
        .collect();
    let _ = write!(
        out,
        "\nAt rest the mechanical plant is lossless from torque to rate (ν = 0 to rounding: links, motors and springs \
         store energy, friction on its slip branch has no slope), as the report's premise says. In motion its frozen \
         model is not: the configuration's terms (the mass matrix changing with the angles under the springs' \
         torque, the Coriolis and centrifugal terms) enter the frozen linearization as a non-symmetric stiffness and \
         an indefinite damping, which dominate the arm's free, slow response: ν reaches −0.4 to −0.5 near 1e-3 Hz \
         and falls off as 1/ω² (at 1 Hz: {}). They belong to the time-varying plant, whose storage \
         ½ δθ̇ℓᵀ M(θℓ(t)) δθ̇ℓ changes with the configuration, so the frozen test says little about them, and the \
         energy monitor below finds the nonlinear plant passive along every run. The sampling takes the port from \
         passivity at the top of the band: read at the sample instants, as the digital controller reads the \
         tachometer, the hold's lag (ωT/2, 46° at 185 rad/s) on top of the motor's own makes the sampled port \
         non-passive on {} at rest (with the rate averaged over the sample, (θm[k+1] − θm[k])/T, a held passive \
         port stays passive: the loss is the instant's reading), and in narrow bands about the lightly damped \
         resonances below, where the sub-steps' phase error tips an index near zero. {}\n\n",
        in_motion_at_1hz.join(" and "),
        sampled_band.map_or("no band".to_string(), |[a, b]| format!("{}–{} Hz", sig(a), sig(b))),
        if fast_in_band.is_empty() {
            "The unloaded arm's fastest modes lie outside that band.".to_string()
        } else {
            format!(
                "The unloaded arm's fastest mode lies inside that band under every controller, {}, the RMS \
                 controller's included, whose runs the report does not find oscillating: the band alone does not \
                 explain the modified controller's unloaded θ̇ oscillation (Figs. 36–41), though it bounds how much \
                 damping a sampled loop can add there.",
                fast_in_band.join(", ")
            )
        }
    );
    let _ = write!(
        out,
        "Along a run the monitor (`passivity_margin` and `supplied_energy1..3` in `rmsim run --csv`, plotted in the \
         page) keeps `Σ ∫ τ θ̇m dt − (E(t) − E(0))`, the energy the plant has dissipated, which a passive plant never \
         lets fall. The integrator's error on it is measured on each run, as the largest difference from the same \
         run at twice the sub-steps; a stretch is flagged where the margin lies below its highest value so far by \
         more than {} times that error (MODEL_NOTES). Over the {} runs of the report's claims (its 30 scenarios and \
         the claims' variants):\n\n| run | supplied, joints 1, 2, 3 (J) | dissipated at the end (J) | integrator's \
         error (J) | deepest fall (J) | flagged stretches |\n|---|---|---|---|---|---|\n",
        rms_core::passivity::SAFETY,
        runs.names.len()
    );
    let mut flagged_runs = Vec::new();
    let mut falls = Vec::new();
    for name in &runs.names {
        let (Some(trace), Some(sc), Some(params)) =
            (runs.traces.get(name), runs.scenarios.get(name), runs.params.get(name))
        else {
            continue;
        };
        let Some(last) = trace.last() else { continue };
        let fine =
            crate::simulate(finer(params), sc).map_err(|e| format!("{name} at twice the sub-steps: {e}"))?;
        let series = || trace.iter().map(|s| (s.t, s.passivity_margin));
        let (error, fall) = (integrator_error(trace, &fine), deepest_fall(series()));
        let flagged = shortfalls(series(), tolerance(trace, &fine));
        if !flagged.is_empty() {
            flagged_runs.push(name.clone());
        } else if fall > 0.0 {
            falls.push(format!(
                "{name} falls {} J, against an integrator's error of {} J",
                sig(fall),
                sig(error)
            ));
        }
        let _ = writeln!(
            out,
            "| {name} | {}, {}, {} | {} | {} | {} | {} |",
            sig(last.supplied_energy[0]),
            sig(last.supplied_energy[1]),
            sig(last.supplied_energy[2]),
            sig(last.passivity_margin),
            sig(error),
            sig(fall),
            if flagged.is_empty() {
                "none".to_string()
            } else {
                flagged
                    .iter()
                    .map(|s| format!("{:.2}–{:.2} s", s.start, s.end))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
    }
    let _ = writeln!(
        out,
        "\n{}",
        if flagged_runs.is_empty() {
            format!(
                "No run gives out more energy than it took in beyond the integrator's error{}: the nonlinear plant \
                 (stiction, backlash, torque limits and all) is passive from motor torque to motor rate along every \
                 run, the premise of the report's design. The report's own passivity, that of the modified \
                 controller's error system ((79)–(80)), builds on it; the monitor checks the premise, not the error \
                 system's storage.",
                if falls.is_empty() { String::new() } else { format!(" ({})", falls.join("; ")) }
            )
        } else {
            format!("Flagged: {}.", flagged_runs.join(", "))
        }
    );
    Ok(())
}

/// `v` to four significant digits: fixed from 1e-3 to 1e5, else with an exponent.
fn sig(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The model errors the observer section tries: one factor at a time (`None`: exact).
const OBSERVER_ERRORS: [Option<(&str, f64)>; 11] = [
    None,
    Some(("mass", 0.8)),
    Some(("mass", 1.25)),
    Some(("spring", 0.5)),
    Some(("spring", 2.0)),
    Some(("backlash", 0.5)),
    Some(("backlash", 2.0)),
    Some(("link_friction", 0.5)),
    Some(("link_friction", 2.0)),
    Some(("motor_friction", 0.5)),
    Some(("motor_friction", 2.0)),
];

/// Beyond the report (ours): the modified controller on the link-state observer's
/// estimates against measured link states on Figs. 13, 14 and 37, on the exact model and
/// under each model error, with the three pairs as figures.
fn observer_section(out: &mut String, runs: &Runs, out_dir: &Path, report: &Path) -> Result<(), String> {
    use rayon::prelude::*;
    use rms_core::LinkStates;
    let names: Vec<&str> =
        ["fig13", "fig14", "fig37"].into_iter().filter(|n| runs.scenarios.contains_key(*n)).collect();
    if names.is_empty() {
        return Ok(());
    }
    let bound = rms_core::observer::ambiguity(&Params::default());
    let o = rms_core::observer::ObserverParams::default();
    let observed = |sc: &Scenario| Scenario { link_states: LinkStates::Observed, ..sc.clone() };
    let _ = write!(
        out,
        "\n## Beyond the report: the modified controller on observed link states (ours)\n\nThe report's future work \
         (sec. 6, \"Observer for link variables\": the modified controller \"requires link angle and angular velocity \
         feedback\"; the RMS measures only the motors), built: a nonlinear observer (`link_states: observed` in a \
         scenario, `--link-states observed` in `rmsim run|compare|sweep|robust|tune`, the page's \"observed link \
         states\" checkbox, Python's `link_states=\"observed\"`). It predicts each sample with the controller's own \
         model of the plant (mass matrix, Coulomb frictions with their stick logic, the gear spring and backlash, the \
         tachometer filter; Coriolis and centrifugal terms left out, as the report proposes) driven by the held \
         voltage, and corrects the spring torque by the motor rate's innovation (gains α = {}, β = {}; MODEL_NOTES, \
         \"The link-state observer\"). While a motor sticks the spring torque is known only within ±T_mf, which \
         leaves the link angle known within about Δ √(T_mf/T_Δ)/N = {bound:.2e} rad inside the backlash band (the \
         ambiguity, below). Each run is flown on measured and on observed link states, on the exact model and with \
         the controller's model (the observer's with it) wrong by one factor; \"!\" marks a run that stopped \
         (diverged) and is measured to its stop.\n\n\
         | run | model error | peak uncommanded, measured (m) | observed (m) | observed / measured | worst estimate \
         error (× ambiguity) | at the torque limit (s), measured | observed |\n|---|---|---|---|---|---|---|---|\n",
        o.torque_gain, o.rate_gain
    );
    let jobs: Vec<(usize, usize)> =
        (0..names.len()).flat_map(|a| (0..OBSERVER_ERRORS.len()).map(move |b| (a, b))).collect();
    type Flown = ((Measures, bool), (Measures, bool), f64);
    let results: Vec<Result<Flown, String>> = jobs
        .par_iter()
        .map(|&(a, b)| {
            let sc = &runs.scenarios[names[a]];
            let mut p = Params::default();
            if let Some((factor, value)) = OBSERVER_ERRORS[b] {
                p.controller.set_factor(factor, value);
            }
            let (m, ms) = rms_core::sweep::measured(&p, sc).map_err(|e| e.to_string())?;
            let ours = observed(sc);
            let mut sim = rms_core::Simulation::new(p.clone(), &ours).map_err(|e| e.to_string())?;
            let mut trace = Vec::new();
            let mut worst = 0.0f64;
            let stopped = sim
                .run_until(ours.duration, |s| {
                    worst = worst.max((0..3).map(|j| (s.ql_est[j] - s.ql[j]).abs()).fold(0.0, f64::max));
                    trace.push(*s);
                })
                .is_err();
            Ok(((m, ms.is_some()), (measure(&ours, &p, &trace), stopped), worst))
        })
        .collect();
    let results: Vec<Flown> = results.into_iter().collect::<Result<_, _>>()?;
    let mark = |stopped: bool| if stopped { " !" } else { "" };
    let mut exact: BTreeMap<&str, f64> = BTreeMap::new();
    let mut worst_error: Option<(String, f64)> = None;
    let (mut diverged, mut held) = (Vec::new(), Vec::new());
    for (&(a, b), ((m, ms), (ob, os), err)) in jobs.iter().zip(&results) {
        let ratio = ob.peak_uncommanded / m.peak_uncommanded;
        let error = OBSERVER_ERRORS[b].map_or("exact".to_string(), |(f, v)| format!("{f} × {v}"));
        let case = format!("{} with {error}", names[a]);
        // As the robustness section judges stability: no divergence, and not held at the
        // torque limit (at most twice the measured run's time there plus 1 s).
        let at_limit = ob.time_at_torque_limit > 2.0 * m.time_at_torque_limit + 1.0;
        let verdict = if *os {
            diverged.push(case);
            "diverged".to_string()
        } else if at_limit {
            held.push(case);
            format!("{ratio:.3}, held at the limit")
        } else {
            if OBSERVER_ERRORS[b].is_none() {
                exact.insert(names[a], ratio);
            } else if worst_error.as_ref().is_none_or(|(_, r)| ratio > *r) {
                worst_error = Some((case, ratio));
            }
            format!("{ratio:.3}")
        };
        let _ = writeln!(
            out,
            "| {} | {error} | {:.3e}{} | {:.3e}{} | {verdict} | {:.2} | {:.2} | {:.2} |",
            names[a],
            m.peak_uncommanded,
            mark(*ms),
            ob.peak_uncommanded,
            mark(*os),
            err / bound,
            m.time_at_torque_limit,
            ob.time_at_torque_limit
        );
    }
    let exact_text: Vec<String> = exact.iter().map(|(n, r)| format!("{n} {r:.3}")).collect();
    let (worst_name, worst_ratio) = worst_error.unwrap_or_default();
    let tried = jobs.len() - names.len();
    let measured_diverged = results.iter().filter(|((_, ms), _, _)| *ms).count();
    let list = |v: &[String]| if v.is_empty() { "none".to_string() } else { v.join(", ") };
    let _ = write!(
        out,
        "\nOn the exact model the observer costs nothing measurable: observed over measured peak uncommanded motion \
         is {} — its own stick logic holds its motor where the plant's is held, so the estimate stays far inside the \
         ambiguity. What it does cost is model dependence: the measured controller uses its model only in the \
         feedforward, the observed one also for its states, so a spring or backlash error that the measured \
         controller hardly notices (its link loop corrects it) becomes an estimate error of several times the \
         ambiguity, and a motor friction error shows as the ambiguity itself (the observer's motor sticks where the \
         plant's slides, or the reverse). Of the {tried} model errors tried, on observed link states {} diverge \
         ({}) and {} are held at the torque limit ({}); on measured ones {measured_diverged} diverge. Of the rest the worst is \
         {worst_name}, {worst_ratio:.1} times the measured peak uncommanded motion. An observer for the real arm \
         needs the spring law, the backlash and the motor friction identified as carefully as the mass matrix.\n\n",
        exact_text.join(", "),
        diverged.len(),
        list(&diverged),
        held.len(),
        list(&held),
    );
    for name in &names {
        let sc = &runs.scenarios[*name];
        let mut ours = observed(sc);
        ours.name = format!("{name}_observed");
        ours.title = format!("Fig. {} on observed link states", name.trim_start_matches("fig"));
        let trace = crate::simulate(Params::default(), &ours)?;
        let measured_trace = runs.traces.get(*name).ok_or_else(|| format!("no run {name}"))?;
        crate::figures::pair_figure(out_dir, (sc, measured_trace), (&ours, &trace))?;
        let img = relative(&out_dir.join(format!("{name}_vs_{name}_observed.png")), report);
        let _ = writeln!(out, "![{name} measured against observed link states]({img})\n");
    }
    Ok(())
}

/// The model factors the robustness section tries, each the controller's value over the
/// plant's (1, the exact model, is the reference).
const ROBUST_FACTORS: [f64; 8] = [0.1, 0.25, 0.5, 0.8, 1.25, 2.0, 4.0, 10.0];

/// How far a factor goes each way from the exact model before `fails`: the last tried
/// factor below 1 and above 1 that does not fail, with every one between (`None` where
/// even the nearest fails).
fn margin(factors: &[f64], fails: impl Fn(usize) -> bool) -> (Option<f64>, Option<f64>) {
    let below = factors.iter().enumerate().rev().filter(|(_, f)| **f < 1.0).take_while(|(k, _)| !fails(*k));
    let above = factors.iter().enumerate().filter(|(_, f)| **f > 1.0).take_while(|(k, _)| !fails(*k));
    (below.last().map(|(_, f)| *f), above.last().map(|(_, f)| *f))
}

/// Beyond the report (ours): Gains 1, 2 and 3 on Figs. 13, 14 and 37 with each factor of
/// the controller's model wrong, one at a time, over [`ROBUST_FACTORS`]: how far each can
/// go before a run diverges (stability) and before its peak uncommanded motion doubles
/// (performance); and maps of two factors at a time on Figs. 13 and 37, as `rmsim robust`
/// draws them.
fn robustness_section(out: &mut String, runs: &Runs, out_dir: &Path, report: &Path) -> Result<(), String> {
    use rayon::prelude::*;
    use rms_core::params::MODEL_FACTORS;
    let names: Vec<&str> =
        ["fig13", "fig14", "fig37"].into_iter().filter(|n| runs.scenarios.contains_key(*n)).collect();
    if names.is_empty() {
        return Ok(());
    }
    let sets = rms_core::GainSet::ALL;
    // Every (scenario, gain set, factor, value) run, and the exact model's per (scenario, set).
    let mut jobs = Vec::new();
    for (a, _) in names.iter().enumerate() {
        for (b, _) in sets.iter().enumerate() {
            jobs.push((a, b, None));
            for (c, _) in MODEL_FACTORS.iter().enumerate() {
                for (d, _) in ROBUST_FACTORS.iter().enumerate() {
                    jobs.push((a, b, Some((c, d))));
                }
            }
        }
    }
    let results: Vec<Result<(Measures, bool), String>> = jobs
        .par_iter()
        .map(|&(a, b, which)| {
            let mut sc = runs.scenarios[names[a]].clone();
            sc.gains = rms_core::scenario::GainChoice::Named(sets[b]);
            let mut p = Params::default();
            if let Some((c, d)) = which {
                p.controller.set_factor(MODEL_FACTORS[c], ROBUST_FACTORS[d]);
            }
            let (m, stopped) = rms_core::sweep::measured(&p, &sc).map_err(|e| e.to_string())?;
            Ok((m, stopped.is_some()))
        })
        .collect();
    let results: Vec<(Measures, bool)> = results.into_iter().collect::<Result<_, _>>()?;
    let got: BTreeMap<_, _> = jobs.iter().copied().zip(results).collect();
    let (first, last) = (ROBUST_FACTORS[0], ROBUST_FACTORS[ROBUST_FACTORS.len() - 1]);
    let range = |(lo, hi): (Option<f64>, Option<f64>)| match (lo, hi) {
        (Some(lo), Some(hi)) if lo == first && hi == last => "all".to_string(),
        (Some(lo), Some(hi)) => format!("{lo}–{hi}"),
        (None, Some(hi)) => format!("1–{hi}"),
        (Some(lo), None) => format!("{lo}–1"),
        (None, None) => "1 only".to_string(),
    };
    let factors = ROBUST_FACTORS.map(|f| f.to_string()).join(", ");
    let _ = write!(
        out,
        "\n## Beyond the report: robustness to model error (ours)\n\nThe report's future work (sec. 6, \"Robustness \
         Analysis\": the feedforward \"requires considerable amount of model information, including mass matrix, link \
         and motor frictions, and joint spring characteristics. Errors in this information needs to be evaluated in \
         terms of stability and performance\"), evaluated. The controller's model of the plant is wrong by one factor \
         at a time (the controller's value over the plant's; `params.controller`, MODEL_NOTES \"The controller's model \
         of the plant\"): `mass` (the arm's and the payload's masses and inertias in its mass matrix), `spring` (T_Δ and \
         K_G in its inverse spring), `backlash` (Δ there), `link_friction` and `motor_friction` (what it compensates). \
         Each factor is tried at {factors}; a cell gives the range of factors around 1 over which every run tried \
         stays **stable** (it does not diverge, and is not held at the torque limit: at most twice the exact model's \
         time there plus 1 s, since with the limit an unstable loop oscillates at the limit instead of running \
         away), then the range over which it **performs** (stable, and its peak uncommanded motion within twice the \
         exact model's); \"all\": every factor tried, {first} to {last}.\n\n\
         | run | gains | exact model's peak uncommanded (m) | {} |\n|---|---|---|{}\n",
        MODEL_FACTORS.join(" | "),
        "---|".repeat(MODEL_FACTORS.len())
    );
    let mut fragile: Vec<String> = Vec::new();
    for (a, name) in names.iter().enumerate() {
        for (b, set) in sets.iter().enumerate() {
            let (exact, exact_stopped) = &got[&(a, b, None)];
            let mut row = format!(
                "| {name} | {} | {} |",
                set.label(),
                if *exact_stopped {
                    "stopped".to_string()
                } else {
                    format!("{:.2e}", exact.peak_uncommanded)
                }
            );
            for (c, factor) in MODEL_FACTORS.iter().enumerate() {
                let run = |d: usize| &got[&(a, b, Some((c, d)))];
                let held = |m: &Measures| m.time_at_torque_limit > 2.0 * exact.time_at_torque_limit + 1.0;
                let unstable = margin(&ROBUST_FACTORS, |d| run(d).1 || held(&run(d).0));
                let slow = margin(&ROBUST_FACTORS, |d| {
                    let (m, stopped) = run(d);
                    *stopped || held(m) || m.peak_uncommanded > 2.0 * exact.peak_uncommanded
                });
                let _ = write!(row, " {} / {} |", range(unstable), range(slow));
                if unstable.0.is_none_or(|lo| lo > 0.5) || unstable.1.is_none_or(|hi| hi < 2.0) {
                    fragile.push(format!("{name} {} `{factor}` (stable {})", set.label(), range(unstable)));
                }
            }
            let _ = writeln!(out, "{row}");
        }
    }
    let _ = write!(
        out,
        "\nEvery gain set stays stable with each factor anywhere from half to twice the plant's{}.\n",
        if fragile.is_empty() { String::new() } else { format!(", except {}", fragile.join("; ")) }
    );
    // The maps: two factors at a time, as `rmsim robust` draws them.
    if let Some(fig13) = runs.scenarios.get("fig13") {
        let (cells, text, image) = robust_map(fig13, ("mass", "spring"), out_dir, report)?;
        // Per spring factor (a row), the largest mass factor whose runs up to it are all stable.
        let largest = |spring: f64| {
            let row = cells.iter().filter(|c| (c.y - spring).abs() < 1e-9);
            row.take_while(|c| c.stopped.is_none()).last().map_or(0.0, |c| c.x)
        };
        let (soft, exact, stiff) = (largest(0.25), largest(1.0), largest(4.0));
        let trend = if soft < exact && exact < stiff {
            "believing the spring stiffer than it is buys margin, believing it softer loses it (the feedforward \
             winds the spring by `M̂ θ̈` through the inverse of the spring it believes)"
        } else {
            "the spring's factor moves that margin little"
        };
        let lighter = cells.iter().filter(|c| c.x < 1.0).all(|c| c.stopped.is_none());
        // Which errors alone (the other factor exact) make a run diverge.
        let alone = |on_x: bool, above: bool| {
            cells.iter().any(|c| {
                let (this, other) = if on_x { (c.x, c.y) } else { (c.y, c.x) };
                (other - 1.0).abs() < 1e-9 && (this > 1.0) == above && this != 1.0 && c.stopped.is_some()
            })
        };
        let culprits = match (alone(true, true), alone(false, false)) {
            (true, true) => {
                "A mass matrix believed heavier than the arm's, or a spring believed softer than the \
                             gearbox's, each alone makes runs diverge"
            }
            (true, false) => "A mass matrix believed heavier than the arm's is what makes runs diverge",
            (false, true) => "A spring believed softer than the gearbox's is what makes runs diverge",
            (false, false) => "No error of one factor alone makes a run diverge",
        };
        let _ = write!(
            out,
            "\n{text} {culprits}; the largest mass factor with every run up to it stable is {soft:.2} at spring \
             0.25, {exact:.2} at spring 1 and {stiff:.2} at spring 4: {trend}.{}\n\n{image}\n",
            if lighter {
                " Believing the arm lighter than it is (mass below 1) costs performance, more uncommanded motion, \
                 never stability here."
            } else {
                ""
            }
        );
    }
    if let Some(fig37) = runs.scenarios.get("fig37") {
        let (_, text, image) = robust_map(fig37, ("link_friction", "motor_friction"), out_dir, report)?;
        let _ = write!(out, "\n{text}\n\n{image}\n");
    }
    Ok(())
}

/// One map of two model factors (0.25 to 4, 9 × 9, logarithmic) of `scenario`'s peak
/// uncommanded motion, written beside the figures as PNG and CSV; its cells, a paragraph
/// (the command, the counts, the range of the measure) and the image's Markdown.
fn robust_map(
    scenario: &Scenario,
    (x, y): (&str, &str),
    out_dir: &Path,
    report: &Path,
) -> Result<(Vec<rms_core::sweep::Cell>, String, String), String> {
    let axis =
        |name: &str| rms_core::sweep::GainAxis::new(name, 0.25, 4.0, 9, true).map_err(|e| e.to_string());
    let stem = format!("{}_robust_{x}_{y}", scenario.name);
    let (png, csv) = (out_dir.join(format!("{stem}.png")), out_dir.join(format!("{stem}.csv")));
    let cells = crate::sweep::sweep(crate::sweep::Sweep {
        scenario: scenario.clone(),
        params: Params::default(),
        x: axis(x)?,
        y: axis(y)?,
        metric: "peak_uncommanded".into(),
        csv: &csv,
        png: Some(&png),
    })?;
    let ran: Vec<&rms_core::sweep::Cell> = cells.iter().filter(|c| c.stopped.is_none()).collect();
    let key = |c: &&rms_core::sweep::Cell| c.measures.peak_uncommanded;
    let (lo, hi) = (
        ran.iter().min_by(|a, b| key(a).total_cmp(&key(b))),
        ran.iter().max_by(|a, b| key(a).total_cmp(&key(b))),
    );
    let exact = cells
        .iter()
        .find(|c| (c.x - 1.0).abs() < 1e-9 && (c.y - 1.0).abs() < 1e-9)
        .map_or(f64::NAN, |c| c.measures.peak_uncommanded);
    let at = |c: Option<&&rms_core::sweep::Cell>| {
        c.map_or("none".to_string(), |c| {
            format!("{:.2e} m ({x} {:.2}, {y} {:.2})", c.measures.peak_uncommanded, c.x, c.y)
        })
    };
    let text = format!(
        "`rmsim robust assets/scenarios/{}.json --x {x}=0.25:4:9 --y {y}=0.25:4:9 --log-x --log-y`: the peak \
         uncommanded motion of {} ({}) with the controller's `{x}` and `{y}` wrong together ([CSV]({})). {} of its {} \
         runs diverge; over the others the peak uncommanded motion goes from {} to {}, the exact model's {exact:.2e} m.",
        scenario.name,
        scenario.name,
        crate::figures::controller_label(scenario),
        relative(&csv, report),
        cells.len() - ran.len(),
        cells.len(),
        at(lo),
        at(hi),
    );
    let image = format!("![{}, model {x} against model {y}]({})", scenario.name, relative(&png, report));
    Ok((cells, text, image))
}

/// The tuner from Gain 2 on the loaded θ̇ step without and with the torque limit, as
/// `rmsim tune assets/scenarios/fig13.json assets/scenarios/fig14.json` runs it.
fn tuning_section(out: &mut String, runs: &Runs) -> Result<(), String> {
    let (Some(a), Some(b)) = (runs.scenarios.get("fig13"), runs.scenarios.get("fig14")) else {
        return Ok(());
    };
    let (bound, iterations, seed) = (0.5, 80, 1);
    let t = crate::tune::tune(
        &Params::default(),
        vec![a.clone(), b.clone()],
        rms_core::GainSet::Gain2.gains(),
        bound,
        iterations,
        seed,
    )?;
    let g = |x: &rms_core::Gains| {
        format!("{:.3}, {:.3}, {:.3}, {:.3}", x.kp_link, x.kv_link, x.kp_motor, x.kv_motor)
    };
    let _ = write!(
        out,
        "\n## Automatic tuning\n\n`rmsim tune assets/scenarios/fig13.json assets/scenarios/fig14.json` (Nelder–Mead on the \
         logarithms of the four gains, from Gain 2, seed {seed}, {iterations} iterations at most): the cost is, per \
         scenario, the peak uncommanded deviation and the final position error, each relative to Gain 2's, plus {} per \
         second at the torque limit beyond {bound} s. {} evaluations.\n\n\
         | gains (K_pℓ, K_vℓ, k_p, k_v) | cost |\n|---|---|\n| Gain 2: {} | {:.3} |\n| tuned: {} | {:.3} |\n\n\
         | run | peak uncommanded, Gain 2 → tuned | final position error, Gain 2 → tuned | at the torque limit (s), Gain 2 → tuned |\n|---|---|---|---|\n",
        crate::tune::LIMIT_PENALTY,
        t.path.len(),
        g(&t.start.gains),
        t.start.cost,
        g(&t.best.gains),
        t.best.cost
    );
    for o in &t.outcomes {
        let _ = writeln!(
            out,
            "| {} | {:.3e} → {:.3e} | {:.3e} → {:.3e} | {:.2} → {:.2} |",
            o.scenario, o.start.0, o.best.0, o.start.1, o.best.1, o.start.2, o.best.2
        );
    }
    out.push_str(
        "\nWhat the tuner finds is a local minimum of this cost from this start, not the best gains overall; with the \
         torque limit on (fig14) the time at the limit weighs most in it.\n",
    );
    Ok(())
}

/// The report's explanation of the oscillation ("likely caused by the feedback gains which
/// are tuned for the loaded case") tested: Gain 2 tuned on the three unloaded ramps by the
/// tuner's cost, which does not contain the high-frequency measures (else the finding would be
/// circular), and those measures compared with Gain 2's and the RMS controller's.
fn unloaded_tuning_section(out: &mut String, runs: &Runs) -> Result<(), String> {
    let pairs = [("fig36", "fig37"), ("fig38", "fig39"), ("fig40", "fig41")];
    if pairs.iter().any(|(a, b)| !runs.scenarios.contains_key(*a) || !runs.scenarios.contains_key(*b)) {
        return Ok(());
    }
    let (bound, iterations, seed) = (0.5, 40, 1);
    let scenarios: Vec<Scenario> = pairs.iter().map(|(_, b)| runs.scenarios[*b].clone()).collect();
    let t = crate::tune::tune(
        &Params::default(),
        scenarios.clone(),
        rms_core::GainSet::Gain2.gains(),
        bound,
        iterations,
        seed,
    )?;
    let g = &t.best.gains;
    let _ = write!(
        out,
        "\n## The report's explanation tested: gains tuned for the unloaded arm (ours)\n\n\
         The report: \"This oscillation is likely caused by the feedback gains which are tuned for the loaded case.\" \
         `rmsim tune` from Gain 2 on the three unloaded ramps (figs. 37, 39, 41; the same cost as above, which has no \
         high-frequency term, seed {seed}, {iterations} iterations at most, {} evaluations) finds K_pℓ {:.3}, K_vℓ {:.3}, \
         k_p {:.3}, k_v {:.3} (cost {:.3} against Gain 2's {:.3}). With them:\n\n\
         | ramp | θ̇ above {} Hz: RMS | Gain 2 | tuned | θ above {} Hz: Gain 2 → tuned | peak uncommanded: Gain 2 → tuned |\n\
         |---|---|---|---|---|---|\n",
        t.path.len(),
        g.kp_link,
        g.kv_link,
        g.kp_motor,
        g.kv_motor,
        t.best.cost,
        t.start.cost,
        rms_core::metrics::HF_CUTOFF,
        rms_core::metrics::HF_CUTOFF
    );
    let mut ratios = Vec::new();
    for ((rms, modified), sc) in pairs.iter().zip(&scenarios) {
        let mut tuned = sc.clone();
        tuned.gains = rms_core::scenario::GainChoice::Custom(*g);
        let m = measure(&tuned, &Params::default(), &crate::simulate(Params::default(), &tuned)?);
        let (r, g2) = (&runs.measures[*rms], &runs.measures[*modified]);
        ratios.push(m.hf_theta_rate_rms / g2.hf_theta_rate_rms);
        let _ = writeln!(
            out,
            "| {modified} | {:.2e} | {:.2e} | {:.2e} | {:.2e} → {:.2e} | {:.3e} → {:.3e} |",
            r.hf_theta_rate_rms,
            g2.hf_theta_rate_rms,
            m.hf_theta_rate_rms,
            g2.hf_theta_rms,
            m.hf_theta_rms,
            g2.peak_uncommanded,
            m.peak_uncommanded
        );
    }
    let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let _ = writeln!(
        out,
        "\nWith the gains tuned for the unloaded ramps, θ̇ above {} Hz is {lo:.2}–{hi:.2} times Gain 2's. {} This is a \
         finding of ours on our model, beside the report's sentence, not a check of it: our runs show no oscillation \
         of the modified controller's own to explain (the claim above), and the tuner finds a local minimum of its \
         cost from Gain 2.",
        rms_core::metrics::HF_CUTOFF,
        if hi < 0.8 {
            "The high-frequency content falls with gains tuned for the unloaded arm, as the report supposes."
        } else if lo > 1.25 {
            "The high-frequency content grows with gains tuned for the unloaded arm: the report's explanation does not \
             hold here."
        } else if lo >= 0.8 && hi <= 1.25 {
            "Within a quarter either way on every ramp: the gains tuned for the loaded case are not what sets the \
             high-frequency content here."
        } else {
            "It falls on some ramps and not on others: no single answer to the report's explanation here."
        }
    );
    Ok(())
}

/// Sub-steps of the finer discontinuous-friction runs of the link-friction section.
const FINE_SUBSTEPS: u32 = 64;

/// The unloaded runs again with the report's discontinuous link friction, at the default
/// sub-steps and at [`FINE_SUBSTEPS`], beside the sticking default: the high-frequency θ̇
/// measure and the transient.
fn link_friction_section(out: &mut String, runs: &Runs, oscillation_factor: f64) -> Result<(), String> {
    // The report's runs only: a variant's changed parameters are not carried here.
    let unloaded: Vec<&String> = runs
        .names
        .iter()
        .filter(|n| n.trim_start_matches("fig").parse::<u32>().is_ok() && !runs.scenarios[*n].payload)
        .collect();
    out.push_str(
        "## The report's link friction\n\nThe report's links have no stick logic (sec. 2.3: \"the friction function without \
         the logic is used for the links\"); ours stick by default. With `link_friction: discontinuous` (scenario field, \
         `--link-friction` in `rmsim run` and `compare`, the page's settings) the links get `T_of sgn(θ̇ℓ)` at every \
         Runge–Kutta stage, with no stick logic and no event location. A discontinuous right-hand side converges only \
         to first order, so those runs are shown at two step sizes, both of classical Runge–Kutta (the fixed scheme's \
         4 sub-steps a sample and 64). θ̇ HF is the RMS of θ̇ above the high-frequency cut-off (rad/s).\n\n\
         | run | θ̇ HF, sticking | θ̇ HF, discontinuous | θ̇ HF, discontinuous, 64 sub-steps | overshoot, sticking | overshoot, discontinuous | peak uncommanded, sticking | peak uncommanded, discontinuous |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    // θ̇ HF per run: sticking, discontinuous, discontinuous fine; the largest relative
    // difference of the transient measures between the frictions.
    let mut hf: BTreeMap<&str, [f64; 3]> = BTreeMap::new();
    let (mut overshoot_points, mut peak_relative): (f64, f64) = (0.0, 0.0);
    for name in unloaded {
        let mut sc = runs.scenarios[name].clone();
        sc.link_friction = rms_core::LinkFriction::Discontinuous;
        let mut fine = Params::default();
        fine.numerics.scheme = rms_core::Scheme::Fixed;
        fine.numerics.substeps = FINE_SUBSTEPS;
        fine.numerics.substeps_full = FINE_SUBSTEPS;
        // Classical Runge–Kutta at the fixed scheme's sub-steps, the integrator in question.
        let mut coarse = Params::default();
        coarse.numerics.scheme = rms_core::Scheme::Fixed;
        let coarse_m = measure(&sc, &coarse, &crate::simulate(coarse.clone(), &sc)?);
        let fine_m = measure(&sc, &fine, &crate::simulate(fine.clone(), &sc)?);
        let m = &runs.measures[name];
        hf.insert(name, [m.hf_theta_rate_rms, coarse_m.hf_theta_rate_rms, fine_m.hf_theta_rate_rms]);
        overshoot_points = overshoot_points.max(100.0 * (m.overshoot - coarse_m.overshoot).abs());
        let (a, b) = (m.peak_uncommanded, coarse_m.peak_uncommanded);
        peak_relative = peak_relative.max((a - b).abs() / a.max(b).max(f64::MIN_POSITIVE));
        let _ = writeln!(
            out,
            "| {name} | {:.2e} | {:.2e} | {:.2e} | {:.1} % | {:.1} % | {:.3e} | {:.3e} |",
            m.hf_theta_rate_rms,
            coarse_m.hf_theta_rate_rms,
            fine_m.hf_theta_rate_rms,
            100.0 * m.overshoot,
            100.0 * coarse_m.overshoot,
            m.peak_uncommanded,
            coarse_m.peak_uncommanded
        );
    }
    let (Some(rms), Some(modified)) = (hf.get("fig36"), hf.get("fig37")) else { return Ok(()) };
    let ratios: Vec<f64> = (0..3).map(|k| modified[k] / rms[k]).collect();
    let oscillates = ratios[1].max(ratios[2]) > oscillation_factor;
    let _ = writeln!(
        out,
        "\nAbove {} Hz the modified controller's unloaded θ̇ ramp (fig37) has {:.2} times the θ̇ content of the RMS \
         controller's (fig36) with the discontinuous friction at the fixed scheme's 4 sub-steps, {:.2} times at {FINE_SUBSTEPS}, \
         and {:.2} times with the sticking links (converged). {} Between the two frictions the unloaded runs' overshoots \
         differ by at most {:.1} percentage points and their peak uncommanded deviations by at most {:.0} %.",
        rms_core::metrics::HF_CUTOFF,
        ratios[1],
        ratios[2],
        ratios[0],
        if oscillates {
            "The discontinuous friction makes it oscillate (beyond the factor of \"exhibits a high frequency oscillation\"): \
             the report's \"high frequency oscillation in θ̇\" is consistent with that friction's numerical oscillation."
        } else {
            "The discontinuous friction does not make it oscillate (within the factor of \
             \"exhibits a high frequency oscillation\"): the oscillation the report saw is not the numerical oscillation of \
             that friction as integrated here (classical Runge–Kutta, fixed steps); the report's own integrator, which it \
             does not name, remains a candidate."
        },
        overshoot_points,
        100.0 * peak_relative
    );
    Ok(())
}

fn write_report(
    claims: &Claims,
    runs: &BTreeMap<String, Measures>,
    scenarios: &BTreeMap<String, Scenario>,
    out_dir: &Path,
    report: &Path,
) -> Result<String, String> {
    let img = |stem: &str| relative(&out_dir.join(format!("{stem}.png")), report);
    let mut out = String::new();
    out.push_str("# The report's figures, and ours\n\n");
    out.push_str(
        "Generated by `cargo run --release -- figures --out docs/figures --report docs/REPORT.md`; do not edit by \
         hand (a test regenerates it and compares). The claims and the checks that decide each verdict are in \
         `assets/report_claims.json`; the model's interpretations are in `docs/MODEL_NOTES.md`. All runs use the \
         Simplified model (the report's MATLAB model of its comparisons) and the default parameters, but for the \
         runs the report describes without showing them (the claims file's `variants`, their headings saying what \
         changed). Measures \
         (section 5): uncommanded motion is `actual − commanded` of the uncommanded coordinates (rad for θ, m for \
         x, y), overshoot and settling (5 % band) are of the commanded rate during the command, final errors are \
         at 40 s, torque is the motor torque. The captions are the report's, as its text prints them (those of Figs. 30–41 \
         do not say \"unloaded\": the section's heading does), but for Fig. 30, whose caption the text does not have. \
         Each figure's rows: the end-effector rates with the command, then (for a step command) the same rates \
         over the first 15 s at every sample, where the step's transients are; the uncommanded deviations; each \
         joint's link rate with its motor rate over N; the motor torques with their limits; the gear deflections \
         with the backlash band.\n\n",
    );
    let mut tally: BTreeMap<&str, usize> = BTreeMap::new();
    let mut body = String::new();
    body.push_str("## Model diagrams (Figs. 1–9)\n\n| Fig. | Caption | In the code |\n|---|---|---|\n");
    for d in &claims.diagrams {
        let _ = writeln!(body, "| {} | {} | {} |", d.figure, d.caption, d.code);
    }
    body.push_str("\n## Initial configurations (Figs. 10 and 15)\n\n");
    for c in &claims.configurations {
        let _ = writeln!(
            body,
            "### Fig. {}: {}\n\n{}\n\n![Fig. {}]({})\n",
            c.figure,
            c.caption,
            c.equation,
            c.figure,
            img(&format!("fig{}", c.figure))
        );
    }
    for g in &claims.groups {
        let _ = writeln!(body, "## {}\n", g.title);
        for name in &g.runs {
            let sc = scenarios.get(name).ok_or_else(|| format!("claims: no run `{name}`"))?;
            let fig = name.trim_start_matches("fig");
            let heading = match (claims.captions.get(name), fig.parse::<u32>()) {
                (Some(caption), _) => format!("Fig. {fig}: {caption}"),
                (None, Ok(_)) => {
                    format!(
                        "Fig. {fig}: {} (ours: the report's text has no caption for this figure)",
                        sc.title
                    )
                }
                (None, Err(_)) => format!("{} (a run the report describes but does not show)", sc.title),
            };
            let _ = writeln!(body, "### {heading}\n\n![{name}]({})\n", img(name));
        }
        for [a, b] in &g.pairs {
            let _ = writeln!(
                body,
                "Compared: {a} and {b}\n\n![{a} against {b}]({})\n",
                img(&format!("{a}_vs_{b}"))
            );
        }
        if !g.runs.is_empty() {
            body.push_str("Measures (`rmsim compare`):\n\n");
            measures_table(&mut body, &g.runs, runs);
            body.push('\n');
        }
        for claim in &g.claims {
            let (verdict, reason, outcomes) = judge(claim, runs, claims)?;
            *tally.entry(verdict.label()).or_insert(0) += 1;
            let lines: Vec<String> =
                outcomes.iter().map(|o| format!("{} {}", if o.holds { "✓" } else { "✗" }, o.text)).collect();
            let changed = if verdict == claim.expected {
                String::new()
            } else {
                format!(" (changed: the claims file expects {})", claim.expected.label().to_lowercase())
            };
            let _ = writeln!(
                body,
                "- The report: {}\n  **{}**{changed}: {reason}. {}",
                claim.report,
                verdict.label(),
                lines.join("; ")
            );
            if verdict != Verdict::Reproduced {
                let analysis = claim
                    .analysis
                    .as_deref()
                    .unwrap_or("No analysis recorded yet: this is a new discrepancy.");
                let _ = writeln!(body, "  Analysis: {analysis}");
            }
        }
        for u in &g.unchecked {
            *tally.entry("Unclaimed").or_insert(0) += 1;
            let _ = writeln!(body, "- The report: {}\n  **No claim of its own**: {}", u.report, u.reason);
        }
        body.push('\n');
    }
    let _ = writeln!(
        out,
        "**Of {} claims: {} reproduced, {} partly reproduced, {} not reproduced; {} more sentences of section 5 \
         and the General Observations have no claim of their own, each with the reason.**\n",
        tally.iter().filter(|(k, _)| **k != "Unclaimed").map(|(_, v)| v).sum::<usize>(),
        tally.get("Reproduced").unwrap_or(&0),
        tally.get("Partly reproduced").unwrap_or(&0),
        tally.get("Not reproduced").unwrap_or(&0),
        tally.get("Unclaimed").unwrap_or(&0)
    );
    out.push_str(
        "Verdicts follow one rule: a claim is *reproduced* when every check holds, *partly reproduced* when the \
         checks of some of the cases it names (a controller, an axis, a run) hold and those of others do not (the \
         verdict says which), *not reproduced* otherwise. A check compares one measure of a run with another run's, \
         a value or a parameter, times the factor of the report's word it stands for; two values both under the \
         measure's resolution, or two runs that both never settle, are a tie, and a tie is no pass. A claim that says \
         several things of one case (\"the uncommanded motion and steady state error\") holds for it only when all \
         hold, and a claim that names a quality (below) checks every measure of it: the claims file is refused \
         otherwise. Steady-state errors are read in the last second of the command (before a step's command stops); \
         final values at the end of the run (40 s). The words and their factors, stated once:\n\n\
         | The report's word | Factor | Read as |\n|---|---|---|\n",
    );
    for w in &claims.words {
        let _ = writeln!(out, "| {} | {} | {} |", w.word, w.factor, w.meaning);
    }
    if let Some((first, rest)) = claims.changes.split_first() {
        let _ = writeln!(out, "\n{first}\n");
        for c in rest {
            let _ = writeln!(out, "- {c}");
        }
    }
    out.push_str("\nThe qualities the report names, and the measures each covers:\n\n| Quality | The report's words | Measures |\n|---|---|---|\n");
    for q in &claims.qualities {
        let phrases: Vec<String> = q.phrases.iter().map(|p| format!("\"{p}\"")).collect();
        let _ = writeln!(out, "| {} | {} | {} |", q.quality, phrases.join(", "), q.measures.join(", "));
    }
    let _ = writeln!(
        out,
        "\nThe high-frequency measures are the RMS of θ̇ and of θ above {} Hz (fourth-order Butterworth high-pass) in \
         the run's worst {} s: the cut-off lies above the unloaded arm's two lowest modes with the motors held (1.2 and \
         3.7 Hz at (53), 0.9 and 2.8 Hz at the backlash edge) and below link 3's (26–35 Hz), fixed from the model \
         before any run was graded (`docs/MODEL_NOTES.md`). Uncommanded motion is compared coordinate by coordinate, \
         each in its unit (θ in rad, x and y in m).\n",
        rms_core::metrics::HF_CUTOFF,
        rms_core::metrics::HF_WINDOW
    );
    out.push_str(&body);
    Ok(out)
}
