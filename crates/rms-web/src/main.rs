//! The simulator's page, first stage: the simulation core runs the report's loaded θ̇ step
//! cases in WebAssembly and the page shows their section-5 measures and the speed reached.
//! The interactive UI (egui, Web Worker, hand controller) replaces this page.

#[cfg(target_arch = "wasm32")]
mod page {
    use rms_core::{Params, Scenario, Simulation, measure};

    const SCENARIOS: [&str; 4] = [
        include_str!("../../../assets/scenarios/fig11.json"),
        include_str!("../../../assets/scenarios/fig12.json"),
        include_str!("../../../assets/scenarios/fig13.json"),
        include_str!("../../../assets/scenarios/fig14.json"),
    ];

    fn rows(now: impl Fn() -> f64) -> Result<String, String> {
        let mut html = String::from(
            "<table><tr><th>run</th><th>caption</th><th>peak uncommanded</th><th>peak torque demand (N m)</th>\
             <th>time at torque limit (s)</th><th>× real time</th></tr>",
        );
        for text in SCENARIOS {
            let sc = Scenario::from_json(text)?;
            let mut sim = Simulation::new(Params::default(), &sc).map_err(|e| e.to_string())?;
            let mut samples = Vec::new();
            let start = now();
            sim.run_until(sc.duration, |s| samples.push(*s)).map_err(|e| e.to_string())?;
            let seconds = (now() - start) / 1000.0;
            let m = measure(&sc, &samples);
            html.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{:.3e}</td><td>{:.3}</td><td>{:.2}</td><td>{:.0}</td></tr>",
                sc.name,
                sc.title,
                m.peak_uncommanded,
                m.peak_torque_demand,
                m.time_at_torque_limit,
                sc.duration / seconds.max(1e-6)
            ));
        }
        html.push_str("</table>");
        Ok(html)
    }

    pub fn show() {
        let Some(window) = web_sys::window() else { return };
        let performance = window.performance();
        let now = move || performance.as_ref().map_or(0.0, |p| p.now());
        let html = rows(now).unwrap_or_else(|e| format!("<p class=\"error\">{e}</p>"));
        if let Some(el) = window.document().and_then(|d| d.get_element_by_id("results")) {
            el.set_inner_html(&html);
        }
    }
}

fn main() {
    #[cfg(target_arch = "wasm32")]
    page::show();
    #[cfg(not(target_arch = "wasm32"))]
    println!("rms-web is the browser page; serve it with the README's first command.");
}
