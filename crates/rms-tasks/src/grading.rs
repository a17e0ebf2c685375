//! How a flight is graded, spelled out: the score's deductions one by one (what the score
//! is made of, [`deductions`]), the three skill categories of NASA's robotics instructors
//! marked plus, check or minus against the task's reference flight ([`categories`]), and
//! the 1 to 5 evaluation per category over a task's attempts ([`evaluation`]).
//! `docs/TRAINING.md` states the rules.

use crate::sheet::{Sheet, State};
use crate::spec::Task;
use serde::{Deserialize, Serialize};

/// One deduction from the 100 points a flight starts with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deduction {
    /// The measure, as the debrief names it.
    pub measure: &'static str,
    /// Its value on this flight, in `unit`.
    pub value: f64,
    /// The allowance before points are lost (par time, par inputs, a ratio of 1), in `unit`.
    pub allowed: f64,
    /// The measure's unit (`s`, `m`, `inputs`, `tolerances`, or `×` for a ratio).
    pub unit: &'static str,
    /// Points per `unit` beyond the allowance (the task's weight).
    pub weight: f64,
    /// Points taken off: `weight · max(0, value − allowed)` (capped as the score is).
    pub points: f64,
}

/// Every deduction of `sheet` under `task`'s scoring, in the order the score sums them:
/// time, path, uncommanded motion, torque limit, rate limit, inputs, final error. Their
/// sum, off 100 and clamped to [0, 100], is the sheet's score.
pub fn deductions(task: &Task, sheet: &Sheet) -> [Deduction; 7] {
    let sc = &task.scoring;
    let w = sc.weights;
    let ratio = path_ratio(sheet);
    let final_error = if sheet.final_error.is_finite() { sheet.final_error.min(100.0) } else { 100.0 };
    let d = |measure, value: f64, allowed: f64, unit, weight: f64| Deduction {
        measure,
        value,
        allowed,
        unit,
        weight,
        points: weight * (value - allowed).max(0.0),
    };
    [
        d("time", sheet.elapsed_s, sc.par_time, "s", w.time),
        d("path / straight line", ratio, 1.0, "×", w.path),
        d("peak uncommanded motion", sheet.peak_uncommanded_m, 0.0, "m", w.uncommanded),
        d("at the torque limit", sheet.torque_limit_s, 0.0, "s", w.torque_limit),
        d("rate-limit saturation", sheet.rate_limit_s, 0.0, "s", w.rate_limit),
        d("hand-controller inputs", f64::from(sheet.inputs), f64::from(sc.par_inputs), "inputs", w.inputs),
        d(FINAL_ERROR, final_error, 0.0, "tolerances", w.final_error),
    ]
}

/// The score of `sheet`: 100 less its [`deductions`], clamped to [0, 100].
pub fn score(task: &Task, sheet: &Sheet) -> f64 {
    let penalty = deductions(task, sheet).iter().fold(0.0, |sum, d| sum + d.points);
    (100.0 - penalty).clamp(0.0, 100.0)
}

/// The grade of a flight scoring `score`: A to D at or above the task's four grades, F
/// below them, and F for a flight that failed or timed out.
pub fn grade(task: &Task, state: &State, score: f64) -> &'static str {
    if !matches!(state, State::Passed | State::Flying) {
        return "F";
    }
    ["A", "B", "C", "D"]
        .into_iter()
        .zip(task.scoring.grades)
        .find(|(_, g)| score >= *g)
        .map_or("F", |(l, _)| l)
}

/// The three skill categories NASA's robotics instructors grade each lesson in (Forman,
/// "Objective performance metrics for improved space telerobotics training", MIT 2011).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// General Situational Awareness: clearances, zones, the arm's limits, its motion.
    Awareness,
    /// Maneuvers/Task Performance: time, route and accuracy.
    Task,
    /// Hand-Controller Techniques: how few, how coordinated and how smooth the inputs.
    HandController,
}

impl Category {
    /// The three, in the instructors' order.
    pub const ALL: [Category; 3] = [Category::Awareness, Category::Task, Category::HandController];

    /// The instructors' name of the category.
    pub fn title(self) -> &'static str {
        match self {
            Category::Awareness => "General Situational Awareness",
            Category::Task => "Maneuvers/Task Performance",
            Category::HandController => "Hand-Controller Techniques",
        }
    }
}

/// A category's mark on one flight, against the task's reference flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mark {
    /// Ahead of the reference flight.
    Plus,
    /// At it.
    Check,
    /// Behind it.
    Minus,
}

impl Mark {
    /// `+`, `✓` or `−`.
    pub fn symbol(self) -> &'static str {
        match self {
            Mark::Plus => "+",
            Mark::Check => "✓",
            Mark::Minus => "−",
        }
    }

    /// +1, 0 or −1.
    pub fn value(self) -> i32 {
        match self {
            Mark::Plus => 1,
            Mark::Check => 0,
            Mark::Minus => -1,
        }
    }
}

/// Where one measure of a flight stands against the reference flight's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing {
    /// Better by more than the margin.
    Ahead,
    /// Within the margin.
    At,
    /// Worse by more than the margin.
    Behind,
}

/// One measure compared with the reference flight's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compared {
    /// The measure.
    pub measure: &'static str,
    /// This flight's value, in `unit`.
    pub value: f64,
    /// The reference flight's, in `unit`.
    pub reference: f64,
    /// The unit.
    pub unit: &'static str,
    /// Where this flight stands.
    pub standing: Standing,
}

/// A category marked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Marked {
    /// The category.
    pub category: Category,
    /// Its mark.
    pub mark: Mark,
    /// Why, when a rule outranks the measures (a zone entered, the task not done).
    pub overruled: Option<&'static str>,
    /// Its measures against the reference flight's.
    pub measures: Vec<Compared>,
}

/// The relative margin within which a measure is "at" the reference: 10 %.
pub const MARGIN: f64 = 0.10;

/// A measure of a category: its name, unit, absolute slack (added to the relative
/// margin, so that a reference of zero has one), whether higher is better, and its value.
struct Measure {
    name: &'static str,
    unit: &'static str,
    slack: f64,
    higher_is_better: bool,
    value: fn(&Sheet) -> f64,
}

const fn measure(
    name: &'static str,
    unit: &'static str,
    slack: f64,
    higher_is_better: bool,
    value: fn(&Sheet) -> f64,
) -> Measure {
    Measure { name, unit, slack, higher_is_better, value }
}

fn path_ratio(s: &Sheet) -> f64 {
    if s.straight_m > 1e-6 { s.path_m / s.straight_m } else { 1.0 }
}

/// The measures of each category.
fn measures(c: Category) -> &'static [Measure] {
    const AWARENESS: [Measure; 3] = [
        measure("in keep-out zones", "s", 0.0, false, |s| s.keep_out_s),
        measure("at the torque limit", "s", 0.5, false, |s| s.torque_limit_s),
        measure("peak uncommanded motion", "m", 0.005, false, |s| s.peak_uncommanded_m),
    ];
    const TASK: [Measure; 3] = [
        measure("time", "s", 1.0, false, |s| s.elapsed_s),
        measure("path / straight line", "×", 0.02, false, path_ratio),
        measure("final error", "tolerances", 0.1, false, |s| s.final_error),
    ];
    const HAND: [Measure; 4] = [
        measure("hand-controller inputs", "inputs", 1.0, false, |s| f64::from(s.inputs)),
        measure("multi-axis inputs", "share", 0.05, true, |s| s.multi_axis),
        measure("roughness", "of the rate limit", 0.02, false, |s| s.roughness),
        measure("rate-limit saturation", "s", 0.5, false, |s| s.rate_limit_s),
    ];
    match c {
        Category::Awareness => &AWARENESS,
        Category::Task => &TASK,
        Category::HandController => &HAND,
    }
}

/// Where `value` stands against `reference` for a measure (lower is better unless
/// `higher_is_better`): at within `MARGIN · |reference| + slack`.
fn standing(value: f64, reference: f64, slack: f64, higher_is_better: bool) -> Standing {
    let band = MARGIN * reference.abs() + slack;
    let better = if higher_is_better { value - reference } else { reference - value };
    if !better.is_finite() {
        Standing::Behind
    } else if better > band {
        Standing::Ahead
    } else if better < -band {
        Standing::Behind
    } else {
        Standing::At
    }
}

/// The three categories of `this` flight marked against the `reference` flight of the same
/// task: each measure ahead, at or behind the reference's (within 10 % of it plus the
/// measure's slack is "at"); a category is plus with more measures ahead than behind,
/// minus with more behind than ahead, check otherwise. Two rules outrank the measures: a
/// keep-out zone entered makes Situational Awareness minus, and a flight that did not pass
/// makes Task Performance minus.
pub fn categories(this: &Sheet, reference: &Sheet) -> [Marked; 3] {
    Category::ALL.map(|category| {
        let measures: Vec<Compared> = measures(category)
            .iter()
            .map(|m| {
                let (value, r) = ((m.value)(this), (m.value)(reference));
                Compared {
                    measure: m.name,
                    value,
                    reference: r,
                    unit: m.unit,
                    standing: standing(value, r, m.slack, m.higher_is_better),
                }
            })
            .collect();
        let count = |s| measures.iter().filter(|m| m.standing == s).count();
        let (ahead, behind) = (count(Standing::Ahead), count(Standing::Behind));
        let overruled = match category {
            Category::Awareness if this.keep_out_s > 0.0 => Some("a keep-out zone was entered"),
            Category::Task if this.state != State::Passed => Some("the task was not done"),
            _ => None,
        };
        let mark = if overruled.is_some() || behind > ahead {
            Mark::Minus
        } else if ahead > behind {
            Mark::Plus
        } else {
            Mark::Check
        };
        Marked { category, mark, overruled, measures }
    })
}

/// How many of a task's latest attempts the evaluation weighs.
pub const EVALUATED: usize = 5;

/// The final evaluation of a category, 1 to 5, over a task's attempts' marks (oldest
/// first): the latest [`EVALUATED`] count +1 for plus, 0 for check, −1 for minus, and the
/// evaluation is `3 + round(2 · mean)`: 5 for all plus, 3 for all check (or an even mix),
/// 1 for all minus. `None` without an attempt.
pub fn evaluation(marks: &[Mark]) -> Option<u8> {
    let latest = &marks[marks.len().saturating_sub(EVALUATED)..];
    if latest.is_empty() {
        return None;
    }
    let mean = f64::from(latest.iter().map(|m| m.value()).sum::<i32>()) / latest.len() as f64;
    Some((3.0 + (2.0 * mean).round()).clamp(1.0, 5.0) as u8)
}

/// The running verdict of a flight under way: `on track` while the par time has not passed
/// and the points lost so far (but for the final error, which is where the flight ends,
/// not how it went) would still grade D or better; `at risk` otherwise.
pub fn outlook(task: &Task, sheet: &Sheet) -> &'static str {
    let lost: f64 =
        deductions(task, sheet).iter().filter(|d| d.measure != FINAL_ERROR).map(|d| d.points).sum();
    let least = task.scoring.grades[3];
    if 100.0 - lost >= least && sheet.elapsed_s <= task.scoring.par_time { "on track" } else { "at risk" }
}

/// The name of the final error's deduction (it counts only once the flight ends).
pub const FINAL_ERROR: &str = "final error";

#[cfg(test)]
mod tests {
    use super::*;

    fn sheet() -> Sheet {
        Sheet {
            name: "t".into(),
            state: State::Passed,
            elapsed_s: 40.0,
            path_m: 1.1,
            straight_m: 1.0,
            peak_uncommanded_m: 0.01,
            torque_limit_s: 2.0,
            rate_limit_s: 3.0,
            keep_out_s: 0.0,
            final_error: 0.5,
            inputs: 12,
            multi_axis: 0.5,
            roughness: 0.2,
            waypoints: 0,
            score: 0.0,
            grade: "F".into(),
            faults: Vec::new(),
        }
    }

    #[test]
    fn the_same_flight_is_at_the_reference_in_every_category() {
        let s = sheet();
        for m in categories(&s, &s) {
            assert_eq!(m.mark, Mark::Check, "{m:?}");
            assert!(m.measures.iter().all(|c| c.standing == Standing::At));
        }
    }

    #[test]
    fn a_quicker_straighter_flight_is_ahead_and_a_zone_entered_is_minus() {
        let reference = sheet();
        let mut s = sheet();
        s.elapsed_s = 30.0;
        s.path_m = 1.0;
        let [aware, task, hand] = categories(&s, &reference);
        assert_eq!(task.mark, Mark::Plus, "{task:?}");
        assert_eq!((aware.mark, hand.mark), (Mark::Check, Mark::Check));
        s.keep_out_s = 0.01;
        s.state = State::Failed { reason: "zone".into() };
        let [aware, task, _] = categories(&s, &reference);
        assert_eq!((aware.mark, task.mark), (Mark::Minus, Mark::Minus));
        assert!(aware.overruled.is_some() && task.overruled.is_some());
    }

    #[test]
    fn more_inputs_and_less_coordination_are_behind() {
        let reference = sheet();
        let mut s = sheet();
        s.inputs = 30;
        s.multi_axis = 0.1;
        let hand = &categories(&s, &reference)[2];
        assert_eq!(hand.mark, Mark::Minus);
        assert_eq!(hand.measures[1].standing, Standing::Behind, "a lower multi-axis share is behind");
    }

    #[test]
    fn the_evaluation_runs_from_one_to_five_over_the_latest_five() {
        use Mark::*;
        assert_eq!(evaluation(&[]), None);
        assert_eq!(evaluation(&[Plus; 3]), Some(5));
        assert_eq!(evaluation(&[Check, Check]), Some(3));
        assert_eq!(evaluation(&[Minus]), Some(1));
        assert_eq!(evaluation(&[Plus, Minus]), Some(3));
        // Mean 0.4: 3 + round(0.8) = 4; mean 0.2: 3 + round(0.4) = 3.
        assert_eq!(evaluation(&[Plus, Plus, Plus, Check, Minus]), Some(4));
        assert_eq!(evaluation(&[Plus, Plus, Check, Check, Minus]), Some(3));
        // Only the latest five count: the early minuses are forgotten.
        assert_eq!(evaluation(&[Minus, Minus, Plus, Plus, Plus, Plus, Plus]), Some(5));
    }
}
