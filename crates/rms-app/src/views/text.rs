//! Text with combining dots drawn: egui lays a combining mark (U+0307, the dot of `θ̇`)
//! out as a glyph of its own beside its letter, so these widgets lay the text out without
//! the marks and paint each dot over the letter before it.

use eframe::egui;
use std::sync::Arc;

/// The combining dot above.
pub const DOT: char = '\u{307}';

/// A text laid out with its dots: the galley (without the marks) and each dot's centre
/// relative to the galley's top left, with the dots' radius, in points.
pub struct Dotted {
    /// The text without its combining dots.
    pub galley: Arc<egui::Galley>,
    /// The dots' centres from the galley's top left.
    pub dots: Vec<egui::Vec2>,
    /// Their radius.
    pub radius: f32,
}

impl Dotted {
    /// Lays `text` out in `font` and `color`, wrapped at `wrap` points.
    pub fn new(ui: &egui::Ui, text: &str, font: egui::FontId, color: egui::Color32, wrap: f32) -> Self {
        // The letters that carry a dot, as indices into the text without its marks.
        let mut dotted = Vec::new();
        let mut plain = String::with_capacity(text.len());
        let mut n = 0usize;
        for c in text.chars() {
            if c == DOT {
                if let Some(last) = n.checked_sub(1) {
                    dotted.push(last);
                }
            } else {
                plain.push(c);
                n += 1;
            }
        }
        let size = font.size;
        let galley = ui.painter().layout(plain, font, color, wrap);
        let mut dots = Vec::new();
        let mut index = 0usize;
        for row in &galley.rows {
            for g in &row.row.glyphs {
                if dotted.contains(&index) {
                    // Over the letter's middle, a tenth of the size above its top (a θ is
                    // three quarters of the size tall, about a capital's height), inside
                    // the row's ascent.
                    let x = row.pos.x + g.pos.x + 0.5 * g.advance_width;
                    let y = row.pos.y + g.pos.y - 0.85 * size;
                    dots.push(egui::vec2(x, y));
                }
                index += 1;
            }
            // A row ending in a newline has that newline out of its glyphs.
            if row.ends_with_newline {
                index += 1;
            }
        }
        Self { galley, dots, radius: (0.06 * size).max(0.9) }
    }

    /// Paints the dots for the galley drawn at `origin`.
    pub fn paint_dots(&self, painter: &egui::Painter, origin: egui::Pos2, color: egui::Color32) {
        for d in &self.dots {
            painter.circle_filled(origin + *d, self.radius, color);
        }
    }
}

fn font(ui: &egui::Ui, style: egui::TextStyle) -> egui::FontId {
    style.resolve(ui.style())
}

/// A label in `style` and `color` (the text colour when `None`), dots drawn, wrapped to the
/// width there is where the layout wraps.
pub fn label_in(
    ui: &mut egui::Ui,
    text: &str,
    style: egui::TextStyle,
    color: Option<egui::Color32>,
) -> egui::Response {
    let color = color.unwrap_or_else(|| ui.visuals().text_color());
    let wrap = if ui.wrap_mode() == egui::TextWrapMode::Wrap {
        ui.available_width().max(40.0)
    } else {
        f32::INFINITY
    };
    let t = Dotted::new(ui, text, font(ui, style), color, wrap);
    let response = ui.add(egui::Label::new(t.galley.clone()));
    t.paint_dots(ui.painter(), response.rect.min, color);
    response
}

/// A label in the body style, dots drawn.
pub fn label(ui: &mut egui::Ui, text: &str) -> egui::Response {
    label_in(ui, text, egui::TextStyle::Body, None)
}

/// A small label, dots drawn.
pub fn small(ui: &mut egui::Ui, text: &str) -> egui::Response {
    label_in(ui, text, egui::TextStyle::Small, None)
}

/// A button, dots drawn.
pub fn button(ui: &mut egui::Ui, text: &str) -> egui::Response {
    let color = ui.visuals().text_color();
    let t = Dotted::new(ui, text, font(ui, egui::TextStyle::Button), color, f32::INFINITY);
    let size = t.galley.size();
    let response = ui.add(egui::Button::new(t.galley.clone()));
    // The button centres its text.
    let origin = response.rect.center() - 0.5 * size;
    let color = ui.style().interact(&response).text_color();
    t.paint_dots(ui.painter(), origin, color);
    response
}
