//! The trainee's logbook: every attempt at every task, across sessions (the platform layer
//! keeps it: the browser's local storage), with its sheet and its three categories' marks;
//! plotted per task (score and categories against attempt), exported and imported as one
//! JSON file an instructor can collect.

use eframe::egui;
use egui_plot::{Line, MarkerShape, Plot, PlotPoints, Points};
use rms_tasks::{Category, Mark, Sheet};
use serde::{Deserialize, Serialize};

/// The logbook file's format tag.
pub const FORMAT: &str = "rms-logbook-1";

/// One attempt as the logbook keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Logged {
    /// The task's name.
    pub task: String,
    /// Its score sheet.
    pub sheet: Sheet,
    /// The three categories' marks against the task's reference flight (none while the
    /// reference flight was not yet flown again).
    pub marks: Option<[Mark; 3]>,
}

/// Every attempt, oldest first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Logbook {
    /// [`FORMAT`].
    pub format: String,
    /// The attempts.
    pub attempts: Vec<Logged>,
}

impl Default for Logbook {
    fn default() -> Self {
        Self { format: FORMAT.into(), attempts: Vec::new() }
    }
}

impl Logbook {
    /// Reads a logbook file: `None` if the text is not one (it may be another file), an
    /// error if it says it is one and is malformed.
    pub fn read(text: &str) -> Option<Result<Self, String>> {
        let value: serde_json::Value = serde_json::from_str(text).ok()?;
        if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return None;
        }
        Some(serde_json::from_value(value).map_err(|e| format!("this logbook file is malformed: {e}")))
    }

    /// Adds the attempts of `other` that this one does not have; returns how many.
    pub fn merge(&mut self, other: Logbook) -> usize {
        let before = self.attempts.len();
        for a in other.attempts {
            if !self.attempts.contains(&a) {
                self.attempts.push(a);
            }
        }
        self.attempts.len() - before
    }

    /// The attempts at `task`, oldest first.
    pub fn of<'a>(&'a self, task: &'a str) -> impl Iterator<Item = &'a Logged> + 'a {
        self.attempts.iter().filter(move |a| a.task == task)
    }

    /// The 1 to 5 evaluation per category over the attempts at `task` that have marks
    /// (`rms_tasks::evaluation`).
    pub fn evaluations(&self, task: &str) -> [Option<u8>; 3] {
        std::array::from_fn(|k| {
            let marks: Vec<Mark> = self.of(task).filter_map(|a| a.marks.map(|m| m[k])).collect();
            rms_tasks::evaluation(&marks)
        })
    }

    /// The progress plots of `task`: the score against the attempt, and each category's
    /// mark (+1 plus, 0 check, −1 minus) against it. Returns the plot's response.
    pub fn plot(&self, ui: &mut egui::Ui, task: &str) -> egui::Response {
        let attempts: Vec<&Logged> = self.of(task).collect();
        let score: Vec<[f64; 2]> =
            attempts.iter().enumerate().map(|(i, a)| [(i + 1) as f64, a.sheet.score]).collect();
        let colors = [
            egui::Color32::from_rgb(90, 160, 240),
            egui::Color32::from_rgb(120, 220, 140),
            egui::Color32::from_rgb(240, 150, 60),
        ];
        ui.horizontal(|ui| {
            ui.small("Score (white) and the categories' marks (+1 plus, 0 check, −1 minus, right axis) by attempt:");
        });
        ui.horizontal_wrapped(|ui| {
            for (c, color) in Category::ALL.into_iter().zip(colors) {
                ui.label(egui::RichText::new("■").small().color(color));
                ui.small(c.title());
            }
        });
        let n = attempts.len().max(2) as f64;
        Plot::new(("logbook", task))
            .height(130.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .include_x(0.5)
            .include_x(n + 0.5)
            .include_y(-10.0)
            .include_y(110.0)
            .x_axis_label("attempt")
            .show(ui, |p| {
                p.line(Line::new("score", PlotPoints::from(score.clone())).color(egui::Color32::WHITE));
                p.points(Points::new("score", score).radius(3.0).filled(true).color(egui::Color32::WHITE));
                for (k, color) in colors.into_iter().enumerate() {
                    // A mark drawn on the score's scale: −1 at 10, 0 at 50, +1 at 90, each
                    // category a little apart so that equal marks do not hide each other.
                    let marks: Vec<[f64; 2]> = attempts
                        .iter()
                        .enumerate()
                        .filter_map(|(i, a)| {
                            let m = a.marks?[k];
                            Some([
                                (i + 1) as f64 + 0.12 * (k as f64 - 1.0),
                                50.0 + 40.0 * f64::from(m.value()),
                            ])
                        })
                        .collect();
                    p.points(
                        Points::new(Category::ALL[k].title(), marks)
                            .radius(4.0)
                            .shape(MarkerShape::Diamond)
                            .filled(true)
                            .color(color),
                    );
                }
            })
            .response
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn logged(score: f64, marks: Option<[Mark; 3]>) -> Logged {
        let reference = rms_protocol::reference("fast").unwrap();
        let mut sheet = reference.sheet;
        sheet.score = score;
        Logged { task: "fast".into(), sheet, marks }
    }

    #[test]
    fn a_logbook_round_trips_merges_without_doubles_and_other_files_are_not_one() {
        let mut book = Logbook::default();
        book.attempts.push(logged(80.0, Some([Mark::Plus, Mark::Check, Mark::Minus])));
        let text = rms_protocol::to_json(&book);
        assert_eq!(Logbook::read(&text), Some(Ok(book.clone())));
        let mut other = book.clone();
        other.attempts.push(logged(90.0, None));
        assert_eq!(book.merge(other), 1, "the attempt both have is not doubled");
        assert_eq!(book.evaluations("fast"), [Some(5), Some(3), Some(1)]);
        assert!(Logbook::read("{\"format\":\"rms-replay-3\"}").is_none(), "a replay is not a logbook");
        let bad = Logbook::read("{\"format\":\"rms-logbook-1\",\"attempts\":3}");
        assert!(bad.is_some_and(|r| r.unwrap_err().contains("malformed")));
    }
}
