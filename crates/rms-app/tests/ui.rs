//! Native UI tests with egui_kittest: the app with its simulation thread, driven through
//! its widgets and keys; each test checks that the action reached the simulation (the
//! status and telemetry coming back), not the widget.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rms_app::SimApp;
use rms_app::link::ThreadLink;
use std::time::{Duration, Instant};

fn harness() -> Harness<'static, SimApp> {
    let app = SimApp::new(Box::new(ThreadLink::spawn(None)));
    Harness::builder().with_size([1400.0, 900.0]).build_ui_state(|ui, app: &mut SimApp| app.show(ui), app)
}

/// The app with a pool of two simulation threads for its sweeps and tuning.
fn harness_with_pool() -> Harness<'static, SimApp> {
    let app = SimApp::new(Box::new(ThreadLink::spawn(None)))
        .with_pool(Box::new(|| Box::new(ThreadLink::spawn(None))), 2);
    Harness::builder().with_size([1400.0, 900.0]).build_ui_state(|ui, app: &mut SimApp| app.show(ui), app)
}

/// Steps frames until `done` holds (10 s of wall time at most).
fn wait(h: &mut Harness<'static, SimApp>, what: &str, done: impl Fn(&SimApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "timed out waiting for {what}: {}",
            h.state().status_json()
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn choosing_gain_1_then_gain_2_reaches_the_simulation() {
    let mut h = harness();
    wait(&mut h, "the first status", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    assert_eq!(h.state().status().unwrap().settings.gains, rms_core::GainSet::Gain2.gains());
    h.get_by_label("gains").click();
    h.run_steps(3);
    h.get_by_label("Gain 1").click();
    wait(&mut h, "Gain 1", |a| a.status().unwrap().settings.gains == rms_core::GainSet::Gain1.gains());
    h.get_by_label("gains").click();
    h.run_steps(3);
    h.get_by_label("Gain 2").click();
    wait(&mut h, "Gain 2", |a| a.status().unwrap().settings.gains == rms_core::GainSet::Gain2.gains());
}

#[test]
fn toggling_the_payload_switches_the_plant_and_its_limits() {
    let mut h = harness();
    wait(&mut h, "the first status", |a| a.status().is_some());
    assert!(h.state().status().unwrap().settings.payload);
    h.get_by_label("payload").click();
    wait(&mut h, "unloaded", |a| !a.status().unwrap().settings.payload);
    let limits = h.state().status().unwrap().limits;
    assert_eq!(limits, rms_core::Params::default().rate_limits.unloaded);
}

#[test]
fn holding_a_hand_controller_key_commands_and_moves_the_arm() {
    let mut h = harness();
    wait(&mut h, "running", |a| a.status().is_some_and(|s| s.running && s.t > 0.1));
    h.key_down(eframe::egui::Key::D);
    wait(&mut h, "the ẋ command", |a| a.status().unwrap().command.rates[1] > 0.0);
    assert_eq!(
        h.state().status().unwrap().command.rates[1],
        rms_core::Params::default().rate_limits.loaded.x_dot
    );
    wait(&mut h, "measured ẋ", |a| a.latest().is_some_and(|t| t.pose_rate[1] > 1e-4));
    h.key_up(eframe::egui::Key::D);
    wait(&mut h, "the command back to zero", |a| a.status().unwrap().command.rates == [0.0; 3]);
}

#[test]
fn without_a_wgpu_render_state_the_arm_view_says_so() {
    let mut h = harness();
    wait(&mut h, "the first sample", |a| a.latest().is_some());
    h.run_steps(2);
    h.get_by_label(rms_app::arm_view::NO_WGPU);
}

#[test]
fn a_bad_replay_file_is_reported_and_changes_nothing() {
    let mut h = harness();
    wait(&mut h, "the first status", |a| a.status().is_some_and(|s| s.scenario == "fig13" && s.t > 0.1));
    // A recording of fig11 with a runaway motor rate in its start state.
    let mut runner =
        rms_protocol::Runner::new(rms_core::Params::default(), rms_protocol::scenario("fig11").unwrap())
            .unwrap();
    let mut replay = runner.replay();
    runner.handle(rms_protocol::Command::Step { samples: 1 });
    replay.start.state.plant.qmd[0] = 1e9;
    let text = serde_json::to_string(&replay).unwrap();
    let history = h.state().history_len();
    h.state_mut().load_replay(&text);
    h.step();
    let app = h.state();
    assert!(app.errors().last().is_some_and(|e| e.contains("motor rate of joint 1")), "{:?}", app.errors());
    assert_eq!(app.status().unwrap().scenario, "fig13", "the run goes on unchanged");
    assert!(app.history_len() >= history, "its plots are kept");
    // A type error names the field.
    h.state_mut().load_replay(&text.replacen("\"sample\":0", "\"sample\":\"0\"", 1));
    assert!(
        h.state().errors().last().is_some_and(|e| e.contains("start.state.sample")),
        "{:?}",
        h.state().errors()
    );
}

#[test]
fn choosing_the_reports_discontinuous_link_friction_reaches_the_simulation() {
    let mut h = harness();
    wait(&mut h, "the first status", |a| a.status().is_some());
    assert_eq!(h.state().status().unwrap().settings.link_friction, rms_core::LinkFriction::Sticking);
    h.get_by_label("discontinuous").click();
    wait(&mut h, "discontinuous link friction", |a| {
        a.status().unwrap().settings.link_friction == rms_core::LinkFriction::Discontinuous
    });
    h.get_by_label("sticking").click();
    wait(&mut h, "sticking again", |a| {
        a.status().unwrap().settings.link_friction == rms_core::LinkFriction::Sticking
    });
}

#[test]
fn the_governor_checkbox_reaches_the_simulation_and_its_scale_the_plots() {
    let mut h = harness();
    wait(&mut h, "the first status", |a| a.status().is_some());
    assert_eq!(h.state().status().unwrap().settings.governor, rms_core::Governor::Off);
    h.get_by_label("governor").click();
    wait(&mut h, "the governor on", |a| a.status().unwrap().settings.governor == rms_core::Governor::On);
    // fig13 runs without the torque limit: with none, the plot has no σ to show.
    h.run_steps(2);
    assert!(h.query_by_label_contains("governor scale σ × limit").is_none());
    h.get_by_label("torque limit").click();
    wait(&mut h, "the torque limit on", |a| a.status().unwrap().settings.torque_limit);
    wait(&mut h, "a sample with the limit", |a| a.latest().is_some_and(|t| t.tau_limit[0] > 0.0));
    h.run_steps(2);
    assert!(h.query_by_label_contains("governor scale σ × limit").is_some(), "the torque plot names σ");
    h.get_by_label("governor").click();
    wait(&mut h, "the governor off", |a| a.status().unwrap().settings.governor == rms_core::Governor::Off);
}

#[test]
fn the_observed_link_states_checkbox_reaches_the_controller_and_its_error_the_plots() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    assert_eq!(h.state().status().unwrap().settings.link_states, rms_core::LinkStates::Measured);
    assert!(h.query_by_label_contains("link angle estimate").is_none());
    h.get_by_label("observed link states").click();
    wait(&mut h, "observed link states", |a| {
        a.status().unwrap().settings.link_states == rms_core::LinkStates::Observed
    });
    // The controller now reads the observer's estimates: off the links, within the
    // ambiguity the motor measurements leave.
    wait(&mut h, "an estimate off the link angles", |a| {
        a.latest().is_some_and(|t| (0..3).any(|j| t.ql_est[j] != t.ql[j]))
    });
    let t = *h.state().latest().unwrap();
    let bound = rms_core::observer::ambiguity(&rms_core::Params::default());
    assert!((0..3).all(|j| (t.ql_est[j] - t.ql[j]).abs() < bound), "{:?} against {:?}", t.ql_est, t.ql);
    h.run_steps(2);
    assert!(h.query_by_label_contains("link angle estimate − link angle").is_some(), "the error is plotted");
    assert!(h.query_by_label_contains("gear deflection").is_none(), "in the deflections' place");
    h.get_by_label("observed link states").click();
    wait(&mut h, "measured again", |a| {
        a.status().unwrap().settings.link_states == rms_core::LinkStates::Measured
    });
}

#[test]
fn the_rms_controller_hides_the_gains_and_a_changed_run_says_so() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    assert!(h.query_by_label("gains").is_some(), "the modified controller shows its gains");
    assert!(!h.state().state().modified());
    h.get_by_label("RMS").click();
    wait(&mut h, "the RMS controller", |a| {
        a.status().unwrap().settings.controller == rms_core::ControllerKind::Rms
    });
    h.run_steps(2);
    assert!(h.query_by_label("gains").is_none(), "the RMS controller has no gain set to choose");
    assert!(h.state().state().modified());
    assert!(h.state().status_json().contains("\"modified\":true"));
    assert!(h.query_by_label_contains("(settings changed)").is_some(), "the title says the run was changed");
}

#[test]
fn changing_the_gains_reruns_the_case_before_and_after_with_a_measures_table() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13" && s.t > 0.2));
    assert!(h.state().whatif().is_none());
    h.get_by_label("gains").click();
    h.run_steps(3);
    h.get_by_label("Gain 1").click();
    wait(&mut h, "the what-if re-runs done", |a| a.whatif().is_some_and(|w| w.done));
    let w = h.state().whatif().unwrap();
    assert!(w.describe().contains("K_pℓ 5 → 1"), "{}", w.describe());
    assert!(!w.hand_flown(), "fig13 re-runs as written");
    assert!((w.end - 40.0).abs() < 1e-9, "the scenario's whole duration");
    // Both re-runs cover the case from t = 0, each with its own gains.
    assert!(w.before.history.len() > 4000 && w.after.history.len() > 4000);
    // Each re-runs fig13's own command: the θ̇ step (0.003 rad/s, less where a joint's rate
    // limit binds), ended at 10 s.
    for run in [&w.before, &w.after] {
        let mut history = run.history.clone();
        history.prepare();
        let commanded = |t: f64| history.points(rms_app::history::Quantity::RateRef(0), t)[0].y;
        assert!(commanded(5.0) > 0.002 && commanded(11.0) == 0.0, "{} {}", commanded(5.0), commanded(11.0));
    }
    let rows = w.rows();
    let peak = rows.iter().find(|r| r.0 == "peak uncommanded").unwrap();
    assert!(peak.2 < peak.3, "Gain 2 (before) has less uncommanded motion than Gain 1: {peak:?}");
    assert!(h.state().status_json().contains("\"done\":true"));
    h.run_steps(2);
    h.get_by_label("What-if");
    h.get_by_label("Close").click();
    h.run_steps(2);
    assert!(h.state().whatif().is_none());
}

#[test]
fn a_hand_flown_run_replays_its_input_and_is_measured_on_all_three_axes() {
    let mut h = harness();
    wait(&mut h, "running", |a| a.status().is_some_and(|s| s.running && s.t > 0.1));
    h.key_down(eframe::egui::Key::D);
    wait(&mut h, "measured ẋ", |a| a.latest().is_some_and(|t| t.pose_rate[1] > 1e-4));
    h.key_up(eframe::egui::Key::D);
    wait(&mut h, "the command back to zero", |a| a.status().unwrap().command.rates == [0.0; 3]);
    h.get_by_label("torque limit").click();
    wait(&mut h, "the what-if re-runs done", |a| a.whatif().is_some_and(|w| w.done));
    let w = h.state().whatif().unwrap();
    assert!(w.hand_flown());
    assert!(w.describe().contains("torque limit false → true"), "{}", w.describe());
    let rows = w.rows();
    assert_eq!(rows.len(), 6, "peak and final deviation on θ, x and y");
    // The recorded ẋ input made both re-runs move in x: the commanded pose moved away.
    assert!(w.before.history.len() > 10 && w.end > 0.1);
}

/// Hovers and clicks the sweep's heat map at fractions `(fx, fy)` of its width and height
/// from its top left corner.
fn click_sweep_map(h: &mut Harness<'static, SimApp>, fx: f32, fy: f32) {
    let status: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    let r: Vec<f32> = serde_json::from_value(status["rects"]["sweep_map"].clone()).unwrap();
    let at = eframe::egui::pos2(r[0] + r[2] * fx, r[1] + r[3] * fy);
    h.event(eframe::egui::Event::PointerMoved(at));
    h.run_steps(2);
    for pressed in [true, false] {
        h.event(eframe::egui::Event::PointerButton {
            pos: at,
            button: eframe::egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        });
        h.step();
    }
}

/// An axis of the sweep form: name, from, to, count, logarithmic.
type AxisSpec = (&'static str, f64, f64, usize, bool);

/// The app with a worker pool, fig13 running, a sweep over axes `x` and `y` run to its end
/// on the Sweep tab, on observed link states and with the governor as `(observed,
/// governed)` says.
fn swept(x: AxisSpec, y: AxisSpec, (observed, governed): (bool, bool)) -> Harness<'static, SimApp> {
    let mut h = harness_with_pool();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    h.state_mut().set_tab(rms_app::app::Tab::Sweep);
    h.state_mut().sweep_form().set_axes(x, y);
    h.state_mut().sweep_form().set_variant(observed, governed);
    h.run_steps(2);
    h.get_by_label("Run sweep").click();
    wait(&mut h, "the sweep done", |a| a.sweep().is_some_and(|j| j.is_over()));
    h
}

#[test]
fn a_sweep_fills_its_heat_map_from_the_pool_and_a_click_loads_the_cell_gains() {
    let mut h = swept(("kp_motor", 1.0, 4.0, 3, false), ("kp_link", 1.0, 9.0, 2, true), (false, false));
    let job = h.state().sweep().unwrap();
    assert_eq!((job.done(), job.pool, job.cancelled), (6, 2, false), "{:?}", job.errors);
    // Each cell is the run the CLI makes of those gains (the same core function).
    let cell = job.cells[4].clone().unwrap();
    assert_eq!(cell, job.grid.run(4).unwrap());
    assert_eq!((cell.x, cell.y), (2.5, 9.0));
    let json = h.state().status_json();
    assert!(json.contains("\"sweep\":{\"done\":6,\"total\":6,\"workers\":2,\"over\":true"), "{json}");
    // Click cell (1, 1): x = 2.5, y = 9 (rows count up from the bottom).
    click_sweep_map(&mut h, 0.5, 0.25);
    let want = h.state().sweep().unwrap().grid.gains(4);
    wait(&mut h, "the cell's gains running", |a| {
        a.status().is_some_and(|s| s.settings.gains == want && s.t < 5.0)
    });
    assert_eq!((want.kp_motor, want.kp_link), (2.5, 9.0));
}

/// The sweep tab's "on observed link states" and "with the command governor": every cell is
/// the core's run of the scenario with them (the same function as `rmsim sweep
/// --link-states observed --governor on`), and a clicked cell flies with them live.
#[test]
fn a_sweep_on_observed_link_states_with_the_governor_runs_and_flies_each_cell_with_them() {
    let mut h = swept(("kp_motor", 2.0, 4.0, 2, false), ("kp_link", 4.0, 8.0, 2, false), (true, true));
    let job = h.state().sweep().unwrap();
    assert_eq!(job.done(), 4, "{:?}", job.errors);
    let grid = job.grid.clone();
    assert_eq!(grid.scenario.link_states, rms_core::LinkStates::Observed);
    assert_eq!(grid.scenario.governor, rms_core::Governor::On);
    assert_eq!(job.cells[3].clone().unwrap(), grid.run(3).unwrap(), "the core's run of the cell");
    // Measured link states give another run of the same gains.
    let mut measured = grid.clone();
    measured.scenario.link_states = rms_core::LinkStates::Measured;
    assert_ne!(measured.run(3).unwrap(), grid.run(3).unwrap());
    click_sweep_map(&mut h, 0.75, 0.25);
    wait(&mut h, "the cell's run a second in", |a| {
        a.status().is_some_and(|s| s.settings.gains == grid.gains(3) && s.t > 1.0 && s.t < 5.0)
    });
    let settings = h.state().status().unwrap().settings;
    assert_eq!(
        (settings.link_states, settings.governor),
        (rms_core::LinkStates::Observed, rms_core::Governor::On)
    );
}

#[test]
fn a_sweep_of_model_errors_runs_each_cell_with_its_model_and_a_click_flies_it() {
    let mut h = swept(("mass", 0.5, 2.0, 2, true), ("spring", 0.5, 2.0, 2, false), (false, false));
    let job = h.state().sweep().unwrap();
    assert_eq!(job.done(), 4, "{:?}", job.errors);
    let grid = job.grid.clone();
    assert_eq!(job.cells[3].clone().unwrap(), grid.run(3).unwrap(), "the core's run of the cell's model");
    // Click the top-right cell: the controller believes the arm and the spring twice the plant's.
    click_sweep_map(&mut h, 0.75, 0.25);
    wait(&mut h, "the cell's run started", |a| a.status().is_some_and(|s| s.t < 0.5));
    wait(&mut h, "the cell's run a second in", |a| {
        a.state().params.controller.mass == 2.0 && a.status().is_some_and(|s| s.t > 1.0 && s.t < 5.0)
    });
    assert_eq!(h.state().state().params.controller.spring, 2.0);
    // The worker flies it under the cell's parameters: the same bits as the core's run.
    let seen = *h.state().latest().unwrap();
    let mut sc = grid.scenario.clone();
    sc.gains = rms_core::scenario::GainChoice::Custom(grid.gains(3));
    let mut sim = rms_core::Simulation::new(grid.params(3), &sc).unwrap();
    let mut same = None;
    sim.run_until(seen.t + 0.1, |s| {
        if s.t == seen.t {
            same = Some(*s);
        }
    })
    .unwrap();
    assert_eq!(same.map(|s| s.ql), Some(seen.ql), "at t = {}", seen.t);
    // The next task runs under the report's parameters again.
    h.state_mut().load_task("joints");
    wait(&mut h, "the task a second in", |a| {
        a.status().is_some_and(|s| s.scenario == "joints" && s.t > 1.0 && s.t < 5.0)
    });
    assert_eq!(h.state().state().params, rms_core::Params::default());
    let seen = *h.state().latest().unwrap();
    let mut sim = rms_protocol::task("joints").unwrap().start(&rms_core::Params::default()).unwrap();
    let mut same = None;
    sim.run_until(seen.t + 0.1, |s| {
        if s.t == seen.t {
            same = Some(*s);
        }
    })
    .unwrap();
    assert_eq!(
        same.map(|s| s.ql),
        Some(seen.ql),
        "the task under the report's parameters, at t = {}",
        seen.t
    );
}

#[test]
fn tuning_in_the_page_finds_the_cores_gains_and_loads_them() {
    let mut h = harness_with_pool();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    h.state_mut().set_tab(rms_app::app::Tab::Sweep);
    h.state_mut().sweep_form().set_tune_iterations(4);
    h.run_steps(2);
    h.get_by_label("Tune").click();
    wait(&mut h, "the tuning done", |a| a.tune().is_some_and(|t| t.is_over()));
    let t = h.state().tune().unwrap();
    assert_eq!(t.error, None);
    let found = t.result.clone().unwrap();
    assert_eq!(
        found,
        rms_core::tune::tune(&t.spec).unwrap(),
        "the worker's result is the core's, bit for bit"
    );
    assert!(found.best.cost <= found.start.cost && found.path.len() > 5);
    assert_eq!(t.progress, found.path, "every evaluation was streamed before the result, in order");
    assert!(t.best_path().len() >= 2, "the map draws the best so far");
    assert!(h.state().status_json().contains("\"tune\":{\"over\":true"));
    h.run_steps(2);
    h.get_by_label("Load the tuned gains").click();
    let want = found.best.gains;
    wait(&mut h, "the tuned gains running", |a| a.status().is_some_and(|s| s.settings.gains == want));
}

#[test]
fn comparing_with_the_rms_controller_runs_both_side_by_side_on_the_same_input() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13" && s.t > 0.2));
    h.get_by_label("compare with").click();
    h.run_steps(3);
    h.get_by_label("RMS controller").click();
    wait(&mut h, "the twin running", |a| {
        a.status().is_some_and(|s| s.twin.is_some() && s.t > 1.0) && a.state().twin_latest.is_some()
    });
    let st = h.state().status().unwrap().clone();
    let twin = st.twin.clone().unwrap();
    assert_eq!(twin.settings.controller, rms_core::ControllerKind::Rms);
    assert_eq!(st.settings.controller, rms_core::ControllerKind::Modified, "the run keeps its own");
    // The twin's latest sample is the RMS controller's run of fig13 at that time.
    let b = h.state().state().twin_latest.unwrap();
    let mut sc = rms_protocol::scenario("fig13").unwrap();
    sc.controller = rms_core::ControllerKind::Rms;
    let mut alone = rms_core::Simulation::new(rms_core::Params::default(), &sc).unwrap();
    while alone.telemetry().t < b.t {
        alone.step_sample().unwrap();
    }
    assert_eq!(*alone.telemetry(), b);
    assert!(h.state().state().twin_history.len() > 10 && h.state().history_len() > 10);
    assert!(h.state().status_json().contains("\"twin_telemetry\":{"));
    // The plots' key names the second run's line style.
    assert!(h.query_by_label_contains("dotted: B (compared)").is_some());
}

#[test]
fn a_task_from_the_menu_flown_with_the_keys_passes_and_opens_its_debrief() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13"));
    h.get_by_label("training task").click();
    h.run_steps(3);
    h.get_by_label("task: A fast unloaded move under the rate limits").click();
    wait(&mut h, "the task loaded", |a| a.status().is_some_and(|s| s.scenario == "fast" && s.task.is_some()));
    assert!(!h.state().status().unwrap().settings.payload, "the task's setup: unloaded");
    h.get_by_label("5×").click();
    h.run_steps(2);
    // Full stick in −x (A) until close to the target at x = 10.469 m.
    h.key_down(eframe::egui::Key::A);
    wait(&mut h, "close to the target", |a| a.latest().is_some_and(|t| t.pose[1] < 10.56));
    h.key_up(eframe::egui::Key::A);
    wait(&mut h, "the task's end", |a| {
        a.status().and_then(|s| s.task.as_ref()).is_some_and(|t| t.state != rms_tasks::State::Flying)
    });
    let sheet = h.state().status().unwrap().task.clone().unwrap();
    assert_eq!(sheet.state, rms_tasks::State::Passed, "{sheet:?}");
    assert!(sheet.inputs >= 2 && sheet.score > 0.0);
    h.run_steps(3);
    let json = h.state().status_json();
    assert!(json.contains("\"task\":{\"name\":\"fast\",\"state\":\"passed\""), "{json}");
    assert!(json.contains("\"debrief\":true") && json.contains("\"attempts\":1"), "{json}");
    assert!(h.query_by_label("Fly again").is_some(), "the debrief is open");
    assert!(h.query_all_by_label_contains("reference flight").next().is_some());
    // The best attempt is kept for the platform layer to save.
    assert!(h.state_mut().debrief().best_changed);
    // The recording, flown again in the page, scores what the live run scored, to the
    // bit; the debrief draws its track, the best's (this one, with its flight kept) and
    // the reference's.
    wait(&mut h, "the flight replayed", |a| a.status_json().contains("\"replayed\":{\"score\""));
    let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    assert_eq!(v["task"]["replayed"]["score"].as_f64().unwrap().to_bits(), sheet.score.to_bits(), "{v}");
    h.run_steps(3);
    let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    let tracks: Vec<u64> =
        v["task"]["tracks"].as_array().unwrap().iter().map(|n| n.as_u64().unwrap()).collect();
    assert!(tracks.iter().all(|&n| n > 10), "{tracks:?}");
    // The score page lists every deduction; the tracks page says the replay scores the same.
    assert!(h.query_by_label("Deductions from 100 points").is_some());
    assert!(h.query_by_label_contains("Maneuvers/Task Performance").is_some(), "the categories");
    h.get_by_label("Tracks").click();
    h.run_steps(3);
    assert!(h.query_by_label_contains("scores the same").is_some());
    let best = h.state_mut().debrief().best.get("fast").cloned().unwrap();
    assert!(best.flight.is_some() && best.sheet == sheet, "the best keeps its flight");
}

#[test]
fn the_instructor_injects_a_fault_now_and_arms_one_for_a_joint_angle() {
    // Tall enough for the whole panel to be on screen.
    let app = SimApp::new(Box::new(ThreadLink::spawn(None)));
    let mut h = Harness::builder()
        .with_size([1400.0, 1200.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13" && s.t > 0.2));
    h.get_by_label("Instructor: faults").click();
    h.run_steps(3);
    h.get_by_label("Inject").click();
    wait(&mut h, "joint 3's drive lost", |a| {
        a.status().unwrap().faults == [rms_core::Fault::DriveLost { joint: 2 }]
    });
    wait(&mut h, "no torque on joint 3", |a| a.latest().is_some_and(|t| t.tau[2] == 0.0));
    assert!(h.query_by_label_contains("in force: joint 3 drive lost").is_some());
    h.get_by_label("joint above").click();
    h.run_steps(2);
    h.get_by_label("Arm the fault").click();
    wait(&mut h, "armed", |a| a.status().unwrap().armed.len() == 1);
    h.get_by_label("Clear all faults").click();
    wait(&mut h, "cleared", |a| a.status().unwrap().faults.is_empty());
}

#[test]
fn help_replays_the_tour_page_by_page() {
    let mut h = harness();
    wait(&mut h, "running", |a| a.status().is_some());
    assert!(!h.state().tour.is_open(), "natively no first-visit tour");
    h.get_by_label("Help").click();
    h.run_steps(4);
    assert!(h.state().tour.is_open());
    for _ in 0..4 {
        h.get_by_label("Next").click();
        h.run_steps(4);
    }
    h.get_by_label("Start flying").click();
    h.run_steps(2);
    assert!(!h.state().tour.is_open() && h.state().tour.done_changed);
}

#[test]
fn the_notice_of_a_replaced_worker_can_be_dismissed() {
    let app = SimApp::new(Box::new(rms_app::link::LockstepLink::new(1.0 / 60.0)));
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    h.run_steps(90);
    h.state_mut().crash_runner(rms_app::link::Crash::Panic);
    let start = Instant::now();
    while h.state().state().recovered.is_none() {
        h.step();
        assert!(start.elapsed() < Duration::from_secs(20), "{}", h.state().status_json());
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(2);
    h.get_by_label("Dismiss").click();
    h.run_steps(2);
    assert!(h.state().state().recovered.is_none(), "dismissed");
    h.run_steps(30);
    assert!(h.state().state().recovered.is_none(), "stays dismissed while the run goes on");
    let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    assert_eq!(v["recoveries"].as_array().map(Vec::len), Some(1), "the recovery is still reported: {v}");
}

#[test]
fn a_logbook_file_is_imported_once_and_a_malformed_one_is_refused() {
    use rms_app::views::logbook::{Logbook, Logged};
    let mut app = SimApp::new(Box::new(rms_app::link::LockstepLink::new(1.0 / 60.0)));
    let sheet = rms_protocol::reference("fast").unwrap().sheet;
    let mut book = Logbook::default();
    book.attempts.push(Logged { task: "fast".into(), sheet, marks: Some([rms_tasks::Mark::Check; 3]) });
    let text = rms_protocol::to_json(&book);
    app.load_file(&text);
    assert_eq!(app.debrief().logbook.attempts.len(), 1);
    assert!(app.debrief().logbook_changed, "to be saved by the platform layer");
    app.load_file(&text);
    assert_eq!(app.debrief().logbook.attempts.len(), 1, "the same attempt is not doubled");
    assert!(app.status_json().contains("\"imported\":0"));
    app.load_file("{\"format\":\"rms-logbook-1\",\"attempts\":[{\"task\":3}]}");
    assert!(
        app.errors().last().is_some_and(|e| e.contains("logbook file is malformed")),
        "{:?}",
        app.errors()
    );
    assert_eq!(app.debrief().logbook.attempts.len(), 1, "a bad file changes nothing");
}

/// The Analysis tab's model from `rmsStatus()`: the operating point's time and the live
/// settings' poles as `[re, im]`.
fn analysis_poles(app: &SimApp) -> Option<(f64, Vec<[f64; 2]>)> {
    let v: serde_json::Value = serde_json::from_str(&app.status_json()).ok()?;
    let a = &v["analysis"];
    let poles = a["current"]["result"]["Ok"]["poles"].as_array()?;
    let t = a["t"].as_f64()?;
    Some((t, poles.iter().map(|p| [p["re"].as_f64().unwrap(), p["im"].as_f64().unwrap()]).collect()))
}

#[test]
fn the_analysis_tab_linearizes_the_run_and_an_edited_gain_moves_its_poles() {
    let mut h = harness();
    wait(&mut h, "fig13 running", |a| a.status().is_some_and(|s| s.scenario == "fig13" && s.t > 0.5));
    h.get_by_label("Analysis").click();
    wait(&mut h, "the model at the run's state", |a| analysis_poles(a).is_some());
    let (t, gain2) = analysis_poles(h.state()).unwrap();
    assert!(t > 0.5, "the point is the run's state when the tab opened: {t}");
    assert!(!gain2.is_empty());
    let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    let ok = &v["analysis"]["current"]["result"]["Ok"];
    assert_eq!(ok["margins"].as_array().unwrap().len(), 3);
    assert_eq!(ok["passivity"][0]["port"], "torque");
    assert!(ok["bode"].as_array().unwrap().len() > 100);
    for probe in ["plot_poles", "plot_bode", "analysis_table", "plot_energy"] {
        assert!(v["rects"][probe].is_array(), "{probe} drawn");
    }
    // Gain 1: the same point, other poles.
    h.get_by_label("gains").click();
    h.run_steps(3);
    h.get_by_label("Gain 1").click();
    wait(&mut h, "Gain 1's model", |a| {
        a.status().is_some_and(|s| s.settings.gains == rms_core::GainSet::Gain1.gains())
            && analysis_poles(a).is_some_and(|(_, p)| p != gain2)
    });
    assert_eq!(analysis_poles(h.state()).unwrap().0, t, "at the same point");
    // The engaged springs: another model again, at the same point (once the gain's what-if
    // table, which moves the tab down, is drawn).
    wait(&mut h, "the what-if", |a| a.whatif().is_some_and(|w| w.done));
    h.run_steps(2);
    // The engaged springs: a model on K_G at every joint, at the same point.
    h.get_by_label("springs engaged (K_G)").click();
    let k_g = rms_core::Params::default().servo.k_g;
    wait(&mut h, "the engaged springs' model", |a| {
        let v: serde_json::Value = serde_json::from_str(&a.status_json()).unwrap();
        let stiffness = &v["analysis"]["current"]["result"]["Ok"]["stiffness"];
        v["analysis"]["engaged"] == true && (0..3).all(|j| stiffness[j].as_f64() == Some(k_g))
    });
    assert_eq!(analysis_poles(h.state()).unwrap().0, t, "at the same point");
    // Compared with the RMS controller: the run restarts beside B, the tab takes the new
    // run's state and shows B's model beside A's at that point.
    h.get_by_label("compare with").click();
    h.run_steps(3);
    h.get_by_label("RMS controller").click();
    wait(&mut h, "B's model beside A's", |a| {
        let v: serde_json::Value = serde_json::from_str(&a.status_json()).unwrap();
        let b = &v["analysis"]["compared"]["result"]["Ok"]["poles"];
        a.status().is_some_and(|s| s.twin.is_some()) && b.is_array() && analysis_poles(a).is_some()
    });
    let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    assert_ne!(
        v["analysis"]["compared"]["result"]["Ok"]["poles"],
        v["analysis"]["current"]["result"]["Ok"]["poles"]
    );
    assert!(
        v["analysis"]["t"].as_f64().unwrap() < t + 1.0,
        "the restarted run's state: {}",
        v["analysis"]["t"]
    );
}
