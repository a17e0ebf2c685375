//! Links that open the same setup: the page's URL query carries the scenario or the task
//! (`?scenario=fig13`, `?task=berth`, the file's stem), the controller
//! (`controller=rms|modified`), the gains (`gains=gain1|gain2|gain3`, or four numbers
//! `kp_link,kv_link,kp_motor,kv_motor`), the report's future work (`governor=on|off`,
//! `link_states=measured|observed`) and the faults (`faults=`, a JSON array of
//! `{"at": s, "fault": {…}}` or `{"when": {…}, "fault": {…}}`, as a task file schedules
//! them: neither `at` nor `when` is from the start) and the numerical scheme the run was made
//! with (`scheme=exponential|fixed|adaptive`: a link without it, made before links carried
//! it, opens under the fixed scheme, as it was made). Every value is checked; a malformed one
//! is an error naming it, and the page then says so and opens nothing. A parameter the
//! page does not know (a newer page's, a typo) is named and ignored: the rest opens.

use rms_core::fault::Scheduled;
use rms_core::{ControllerKind, GainSet, Gains, Governor, LinkStates, Scheme};

/// What a link sets up.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Link {
    /// A bundled task's name.
    pub task: Option<String>,
    /// A bundled scenario's name.
    pub scenario: Option<String>,
    /// The controller.
    pub controller: Option<ControllerKind>,
    /// The modified controller's gains.
    pub gains: Option<Gains>,
    /// The command governor.
    pub governor: Option<Governor>,
    /// Where the modified controller's link states come from.
    pub link_states: Option<LinkStates>,
    /// Faults.
    pub faults: Vec<Scheduled>,
    /// The numerical scheme (`numerics.scheme`) the run was made with.
    pub scheme: Option<Scheme>,
    /// The parameters that are not the page's, in the order given: ignored.
    pub unknown: Vec<String>,
}

/// The parameters a link may have.
pub const KEYS: [&str; 8] =
    ["task", "scenario", "controller", "gains", "governor", "link_states", "faults", "scheme"];

impl Link {
    /// The scheme the link's run opens under: the one it names; the fixed scheme where it
    /// sets something up and names none (a link made before links carried the scheme);
    /// `None` for a query that sets nothing up (the page's run keeps its scheme).
    pub fn opened_scheme(&self) -> Option<Scheme> {
        let sets_up = self.task.is_some()
            || self.scenario.is_some()
            || self.controller.is_some()
            || self.gains.is_some()
            || self.governor.is_some()
            || self.link_states.is_some()
            || !self.faults.is_empty();
        self.scheme.or(sets_up.then_some(Scheme::Fixed))
    }

    /// What the page says of the ignored parameters, if there are any.
    pub fn unknown_note(&self) -> Option<String> {
        let keys: Vec<String> = self.unknown.iter().map(|k| format!("`{k}`")).collect();
        (!keys.is_empty()).then(|| {
            let s = if keys.len() == 1 { "" } else { "s" };
            format!("link: unknown parameter{s} {} ignored (a link has {})", keys.join(", "), KEYS.join(", "))
        })
    }
}

/// Parses a URL query (with or without its leading `?`).
pub fn parse(query: &str) -> Result<Link, String> {
    let mut link = Link::default();
    for (key, value) in form_urlencoded::parse(query.trim_start_matches('?').as_bytes()) {
        let bad = |what: &str| format!("link: `{key}={value}`: {what}");
        match key.as_ref() {
            "task" => {
                if rms_protocol::task(&value).is_none() {
                    let names: Vec<&str> = rms_protocol::TASKS.iter().map(|(n, _, _)| *n).collect();
                    return Err(bad(&format!("no such task (one of {})", names.join(", "))));
                }
                link.task = Some(value.to_string());
            }
            "scenario" => {
                if rms_protocol::scenario(&value).is_none() {
                    return Err(bad("no such scenario (fig11 … fig41, as in the menu)"));
                }
                link.scenario = Some(value.to_string());
            }
            "controller" => {
                link.controller = Some(match value.as_ref() {
                    "rms" => ControllerKind::Rms,
                    "modified" => ControllerKind::Modified,
                    _ => return Err(bad("`rms` or `modified`")),
                })
            }
            "gains" => {
                let set = GainSet::ALL.into_iter().find(|s| {
                    serde_json::to_value(s).ok().and_then(|v| v.as_str().map(|n| n == value)).unwrap_or(false)
                });
                let gains = match set {
                    Some(s) => s.gains(),
                    None => {
                        let v: Vec<f64> = value
                            .split(',')
                            .map(|x| x.trim().parse::<f64>())
                            .collect::<Result<_, _>>()
                            .map_err(|_| {
                                bad("gain1, gain2, gain3, or four numbers kp_link,kv_link,kp_motor,kv_motor")
                            })?;
                        let [kp_link, kv_link, kp_motor, kv_motor] = v[..] else {
                            return Err(bad("four numbers kp_link,kv_link,kp_motor,kv_motor"));
                        };
                        Gains { kp_link, kv_link, kp_motor, kv_motor }
                    }
                };
                gains.validate().map_err(|e| bad(&e.to_string()))?;
                link.gains = Some(gains);
            }
            "governor" => {
                link.governor = Some(match value.as_ref() {
                    "on" => Governor::On,
                    "off" => Governor::Off,
                    _ => return Err(bad("`on` or `off`")),
                })
            }
            "link_states" => {
                link.link_states = Some(match value.as_ref() {
                    "measured" => LinkStates::Measured,
                    "observed" => LinkStates::Observed,
                    _ => return Err(bad("`measured` or `observed`")),
                })
            }
            "faults" => {
                let faults: Vec<Scheduled> =
                    rms_core::json::from_str(&value).map_err(|e| bad(&e.to_string()))?;
                check(&faults).map_err(|e| bad(&e))?;
                link.faults = faults;
            }
            "scheme" => {
                link.scheme = Some(match value.as_ref() {
                    "exponential" => Scheme::Exponential,
                    "fixed" => Scheme::Fixed,
                    "adaptive" => Scheme::Adaptive,
                    _ => return Err(bad("`exponential`, `fixed` or `adaptive`")),
                })
            }
            other => link.unknown.push(other.to_string()),
        }
    }
    if link.task.is_some() && link.scenario.is_some() {
        return Err("link: give `task` or `scenario`, not both".into());
    }
    Ok(link)
}

/// Checks faults as the worker would take them: each one's numbers, and at most
/// [`rms_protocol::MAX_ARMED`] waiting on a condition.
pub fn check(faults: &[Scheduled]) -> Result<(), String> {
    for f in faults {
        f.validate(rms_core::Scenario::MAX_DURATION).map_err(|e| e.to_string())?;
    }
    if faults.iter().filter(|f| f.when.is_some()).count() > rms_protocol::MAX_ARMED {
        return Err(format!("at most {} faults on a condition", rms_protocol::MAX_ARMED));
    }
    Ok(())
}

/// The query of `link` (without `?`), which [`parse`] reads back.
pub fn query(link: &Link) -> String {
    let mut q = form_urlencoded::Serializer::new(String::new());
    if let Some(t) = &link.task {
        q.append_pair("task", t);
    }
    if let Some(s) = &link.scenario {
        q.append_pair("scenario", s);
    }
    match link.controller {
        Some(ControllerKind::Rms) => {
            q.append_pair("controller", "rms");
        }
        Some(ControllerKind::Modified) => {
            q.append_pair("controller", "modified");
        }
        // No controller (a coasting arm) is no link's choice: the scenario's own stands.
        Some(ControllerKind::Off) | None => {}
    }
    if let Some(g) = link.gains {
        let named = GainSet::ALL.into_iter().find(|s| s.gains() == g);
        let text =
            match named.and_then(|s| serde_json::to_value(s).ok()).and_then(|v| v.as_str().map(String::from))
            {
                Some(name) => name,
                None => format!("{},{},{},{}", g.kp_link, g.kv_link, g.kp_motor, g.kv_motor),
            };
        q.append_pair("gains", &text);
    }
    match link.governor {
        Some(Governor::On) => {
            q.append_pair("governor", "on");
        }
        Some(Governor::Off) => {
            q.append_pair("governor", "off");
        }
        None => {}
    }
    match link.link_states {
        Some(LinkStates::Observed) => {
            q.append_pair("link_states", "observed");
        }
        Some(LinkStates::Measured) => {
            q.append_pair("link_states", "measured");
        }
        None => {}
    }
    if !link.faults.is_empty() {
        q.append_pair("faults", &rms_protocol::to_json(&link.faults));
    }
    if let Some(scheme) = link.scheme {
        q.append_pair(
            "scheme",
            match scheme {
                Scheme::Exponential => "exponential",
                Scheme::Fixed => "fixed",
                Scheme::Adaptive => "adaptive",
            },
        );
    }
    q.finish()
}
