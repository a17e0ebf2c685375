//! Allowed ranges of input numbers, and the error that names a number outside its range.
//!
//! Every number a user gives (a parameter, a scenario field, a gain typed in the UI, a
//! hand-controller rate) has a closed range with a unit, checked before a run. The ranges
//! are physically meaningful: generous around the report's values, tight enough that no
//! accepted value makes the arithmetic meaningless (a sample period of `1e-300` s, a motor
//! inertia of `5e-324` kg m², a mass of `1.8e308` kg).

use std::fmt;

/// A closed range `[min, max]` with the unit of its numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// The unit, e.g. `kg m²`; empty for a dimensionless number.
    pub unit: &'static str,
}

impl Range {
    /// The range `[min, max]` in `unit`.
    pub const fn new(min: f64, max: f64, unit: &'static str) -> Self {
        Self { min, max, unit }
    }

    /// Whether `value` is finite and inside the range.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite() && value >= self.min && value <= self.max
    }

    /// `Ok` where `value` is inside the range, otherwise the error naming `field`.
    pub fn check(&self, field: impl Into<String>, value: f64) -> Result<(), OutOfRange> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(OutOfRange { field: field.into(), value, range: *self })
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "in [{}, {}]", short(self.min), short(self.max))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A number outside its allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfRange {
    /// Path of the field, e.g. `servo.n`, `arm.lengths[2]` or `gains.kp_link`.
    pub field: String,
    /// The rejected value.
    pub value: f64,
    /// The allowed range.
    pub range: Range,
}

impl fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}", self.field, short_beside(self.value, [self.range.min, self.range.max]))?;
        if !self.range.unit.is_empty() {
            write!(f, " {}", self.range.unit)?;
        }
        write!(f, " is out of range: must be {}", self.range)
    }
}

impl std::error::Error for OutOfRange {}

/// `value` in short form for a message: plain between `1e-4` and `1e6`, otherwise with an
/// exponent (`1e308`, not 309 digits), at most six significant digits either way.
pub fn short(value: f64) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs();
    let six = format!("{value:.5e}");
    let shortest = format!("{value:e}");
    let exp_form = if shortest.len() <= six.len() { shortest } else { trim_mantissa(&six) };
    if value == 0.0 || (1e-4..1e6).contains(&magnitude) {
        let plain = format!("{value}");
        // Plain form, unless the number has more than six significant digits.
        let digits = plain.chars().filter(char::is_ascii_digit).collect::<String>();
        if digits.trim_start_matches('0').trim_end_matches('0').len() <= 6 {
            return plain;
        }
        let parsed: f64 = exp_form.parse().unwrap_or(value);
        return format!("{parsed}");
    }
    exp_form
}

/// `value` in short form, or in full where the short form would read as `bound`.
fn short_beside(value: f64, bounds: [f64; 2]) -> String {
    let text = short(value);
    if bounds.iter().any(|b| *b != value && short(*b) == text) { format!("{value}") } else { text }
}

/// `1.23400e5` → `1.234e5`.
fn trim_mantissa(text: &str) -> String {
    match text.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_form_of_numbers() {
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(1.7976931348623157e308), "1.79769e308");
        assert_eq!(short(5e-324), "5e-324");
        assert_eq!(short(0.00875), "0.00875");
        assert_eq!(short(1841.95), "1841.95");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(-3.0), "-3");
        assert_eq!(short(1.0 / 3.0), "0.333333");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(-f64::INFINITY), "-inf");
    }

    #[test]
    fn out_of_range_names_field_value_unit_and_range() {
        let r = Range::new(1e-7, 1.0, "kg m²");
        let e = r.check("servo.jm", 5e-324).unwrap_err();
        assert_eq!(e.to_string(), "`servo.jm` = 5e-324 kg m² is out of range: must be in [1e-7, 1] kg m²");
        assert!(r.check("servo.jm", f64::NAN).is_err());
        assert!(r.check("servo.jm", 3.6755e-4).is_ok());
        let e = Range::new(0.1, 1.0, "").check("servo.eta_f", 1.0000001).unwrap_err();
        assert!(e.to_string().starts_with("`servo.eta_f` = 1.0000001 is"), "{e}");
    }
}
