//! Links: a query names the task or scenario, the controller, the gains and the faults;
//! it reads back what it wrote; bad values are refused with the key and value; and a link
//! with faults opens a run that has them at their times, and one with a scheme (or none, an
//! old link: the fixed scheme) a run under it.

use egui_kittest::Harness;
use rms_app::SimApp;
use rms_app::link::ThreadLink;
use rms_app::share::{Link, parse, query};
use rms_core::fault::{Scheduled, Trigger};
use rms_core::{ControllerKind, Fault, GainSet, Gains};
use std::time::{Duration, Instant};

#[test]
fn a_query_reads_back_what_it_wrote() {
    let link = Link {
        task: Some("berth".into()),
        scenario: None,
        controller: Some(ControllerKind::Modified),
        gains: Some(Gains { kp_link: 2.5, ..GainSet::Gain2.gains() }),
        governor: Some(rms_core::Governor::On),
        link_states: Some(rms_core::LinkStates::Observed),
        faults: vec![
            Scheduled { at: Some(12.5), when: None, fault: Fault::DriveLost { joint: 2 } },
            Scheduled { at: None, when: None, fault: Fault::AxisNoise { axis: 1, amplitude: 0.002 } },
            Scheduled {
                at: None,
                when: Some(Trigger::JointAbove { joint: 1, angle: 1.4 }),
                fault: Fault::JointLocked { joint: 1 },
            },
        ],
        scheme: Some(rms_core::Scheme::Fixed),
        unknown: Vec::new(),
    };
    let q = query(&link);
    assert_eq!(parse(&q).unwrap(), link, "{q}");
    assert_eq!(parse("?scenario=fig13&gains=gain1").unwrap().gains, Some(GainSet::Gain1.gains()));
}

#[test]
fn bad_links_name_the_key_and_value() {
    for (q, needle) in [
        ("task=nope", "no such task"),
        ("scenario=fig99", "no such scenario"),
        ("controller=pid", "`rms` or `modified`"),
        ("gains=1,2,3", "four numbers"),
        ("gains=1,2,3,-4", "kv_motor"),
        ("faults=[{\"fault\":{\"kind\":\"drive_lost\",\"joint\":7}}]", "joint"),
        ("faults=nonsense", "faults=nonsense"),
        (
            "faults=[{\"at\":1,\"when\":{\"kind\":\"joint_above\",\"joint\":0,\"angle\":1},\"fault\":{\"kind\":\"joint_locked\",\"joint\":0}}]",
            "not both",
        ),
        (
            "faults=[{\"when\":{\"kind\":\"joint_above\",\"joint\":4,\"angle\":1},\"fault\":{\"kind\":\"joint_locked\",\"joint\":0}}]",
            "trigger `joint` = 4",
        ),
        ("task=berth&scenario=fig13", "not both"),
        ("governor=yes", "`on` or `off`"),
        ("link_states=estimated", "`measured` or `observed`"),
        ("scheme=rk45", "`exponential`, `fixed` or `adaptive`"),
        ("speed=9&task=nope", "no such task"),
    ] {
        let e = parse(q).unwrap_err();
        assert!(e.contains(needle), "{q}: {e}");
    }
}

#[test]
fn an_unknown_parameter_is_named_and_the_rest_opens() {
    let link = parse("?task=berth&speed=99&zoom=2").unwrap();
    assert_eq!(link.task.as_deref(), Some("berth"));
    assert_eq!(link.unknown, ["speed", "zoom"]);
    let note = link.unknown_note().unwrap();
    assert!(note.contains("`speed`, `zoom`") && note.contains("ignored"), "{note}");
    assert_eq!(parse("task=berth").unwrap().unknown_note(), None);

    let app = SimApp::new(Box::new(ThreadLink::spawn(None)));
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    h.state_mut().open_link("task=berth&speed=99");
    let start = Instant::now();
    while h.state().status().is_none_or(|s| s.scenario != "berth") {
        h.step();
        assert!(start.elapsed() < Duration::from_secs(20), "{}", h.state().status_json());
        std::thread::sleep(Duration::from_millis(5));
    }
    let status: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
    assert!(status["link_note"].as_str().unwrap().contains("`speed`"), "{status}");
    assert!(status["link_error"].is_null(), "{status}");
}

#[test]
fn a_link_with_faults_opens_a_run_that_has_them() {
    let app = SimApp::new(Box::new(ThreadLink::spawn(None)));
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    // The third waits for a condition that does not come in this run: it stays armed.
    let faults = r#"[{"at":0.5,"fault":{"kind":"drive_lost","joint":1}},{"fault":{"kind":"latency","seconds":1.5}},{"when":{"kind":"joint_below","joint":0,"angle":-9},"fault":{"kind":"joint_locked","joint":0}}]"#;
    let q = format!("scenario=fig23&controller=rms&faults={}", faults.replace('"', "%22"));
    h.state_mut().open_link(&q);
    let start = Instant::now();
    loop {
        h.step();
        let done = h.state().status().is_some_and(|s| s.scenario == "fig23" && s.t > 1.0);
        if done {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "{}", h.state().status_json());
        std::thread::sleep(Duration::from_millis(5));
    }
    let st = h.state().status().unwrap();
    assert_eq!(st.settings.controller, ControllerKind::Rms);
    assert_eq!(st.faults, [Fault::Latency { seconds: 1.5 }, Fault::DriveLost { joint: 1 }]);
    assert_eq!(h.state().latest().unwrap().tau[1], 0.0, "joint 2's drive is lost");
    assert_eq!(st.armed.len(), 1, "{:?}", st.armed);
    assert!(st.armed[0].contains("joint 1 locked"), "{:?}", st.armed);
    // The page's own link carries them on.
    let again = parse(&h.state().share_query()).unwrap();
    assert_eq!(again.scenario.as_deref(), Some("fig23"));
    assert_eq!(again.faults.len(), 3);
    assert_eq!(again.faults[2].when, Some(Trigger::JointBelow { joint: 0, angle: -9.0 }));
    // A bad link changes nothing and says why.
    h.state_mut().open_link("task=nope");
    h.step();
    assert!(h.state().status_json().contains("no such task"));
    assert_eq!(h.state().status().unwrap().scenario, "fig23");
}

#[test]
fn a_link_opens_the_governor_and_the_observed_link_states_and_a_copied_link_keeps_them() {
    let app = SimApp::new(Box::new(ThreadLink::spawn(None)));
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    h.state_mut().open_link("scenario=fig14&governor=on&link_states=observed");
    let start = Instant::now();
    while h.state().status().is_none_or(|s| {
        s.scenario != "fig14"
            || s.settings.governor != rms_core::Governor::On
            || s.settings.link_states != rms_core::LinkStates::Observed
    }) {
        h.step();
        assert!(start.elapsed() < Duration::from_secs(20), "{}", h.state().status_json());
        std::thread::sleep(Duration::from_millis(5));
    }
    let q = h.state().share_query();
    let back = parse(&q).unwrap();
    assert_eq!(back.scenario.as_deref(), Some("fig14"));
    assert_eq!(
        (back.governor, back.link_states),
        (Some(rms_core::Governor::On), Some(rms_core::LinkStates::Observed)),
        "{q}"
    );
}

/// The page runs under the default scheme and its own link names it; a link that names a
/// scheme opens its run under it, and one made before links carried the scheme (none named)
/// under the fixed scheme, as it was made: the worker's samples are those of a native run
/// under that scheme, to the bit, and not those under the other.
#[test]
fn a_link_opens_under_its_scheme_and_an_old_link_under_the_fixed_scheme() {
    use rms_core::Scheme;
    let harness = || {
        Harness::builder().with_size([1400.0, 900.0]).build_ui_state(
            |ui, app: &mut SimApp| app.show(ui),
            SimApp::new(Box::new(ThreadLink::spawn(None))),
        )
    };
    assert!(harness().state().share_query().contains("scheme=exponential"), "the default");
    for (q, scheme, other) in [
        ("scenario=fig13", Scheme::Fixed, Scheme::Exponential),
        ("scenario=fig13&scheme=exponential", Scheme::Exponential, Scheme::Fixed),
        ("governor=off", Scheme::Fixed, Scheme::Exponential),
    ] {
        let mut h = harness();
        h.state_mut().open_link(q);
        let start = Instant::now();
        while h.state().status().is_none_or(|s| s.scenario != "fig13" || s.t < 0.3) {
            h.step();
            assert!(start.elapsed() < Duration::from_secs(20), "{q}: {}", h.state().status_json());
            std::thread::sleep(Duration::from_millis(5));
        }
        let latest = *h.state().latest().unwrap();
        let native = |scheme: Scheme| {
            let mut params = rms_core::Params::default();
            params.numerics.scheme = scheme;
            let mut sim =
                rms_core::Simulation::new(params, &rms_protocol::scenario("fig13").unwrap()).unwrap();
            let mut at = None;
            sim.run_until(latest.t, |s| {
                if s.t == latest.t {
                    at = Some(s.ql);
                }
            })
            .unwrap();
            at.unwrap()
        };
        assert_eq!(latest.ql, native(scheme), "{q}: the run is under {scheme:?}");
        assert_ne!(latest.ql, native(other), "{q}");
        let name = serde_json::to_value(scheme).unwrap();
        let back = parse(&h.state().share_query()).unwrap();
        assert_eq!(back.scheme, Some(scheme), "{q}: the copied link names {name}");
    }
}
