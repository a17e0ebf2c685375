//! A long rest: the arm stops after the command, the filter states decay, and no state
//! becomes a subnormal number (arithmetic on those is many times slower, on x86 and in
//! WebAssembly; the core flushes negligible filter states to zero).

mod common;
use common::scenario;
use rms_core::{Params, Simulation};

fn subnormals(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Number(n) if n.as_f64().is_some_and(f64::is_subnormal) => {
            out.push(format!("{path} = {n}"));
        }
        serde_json::Value::Array(a) => {
            a.iter().enumerate().for_each(|(i, x)| subnormals(x, &format!("{path}[{i}]"), out))
        }
        serde_json::Value::Object(o) => {
            o.iter().for_each(|(k, x)| subnormals(x, &format!("{path}.{k}"), out))
        }
        _ => {}
    }
}

#[test]
fn twenty_minutes_at_rest_leave_no_subnormal_state() {
    let sc = scenario("fig11");
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    sim.run_until(1200.0, |_| {}).unwrap();
    let t = sim.telemetry();
    assert!(t.qld.iter().all(|v| *v == 0.0), "the links have come to rest: {:?}", t.qld);
    let mut found = Vec::new();
    subnormals(&serde_json::to_value(sim.state()).unwrap(), "state", &mut found);
    assert!(found.is_empty(), "subnormal states: {found:?}");
}
