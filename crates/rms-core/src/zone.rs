//! Boxes in the arm's plane: the keep-out zones of a task and the boxes that trigger a
//! fault when the end effector enters them.

use crate::range::Range;
use serde::{Deserialize, Serialize};

/// A box the end effector and the payload must not enter, `[x, y]` corners in m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    /// Lower left corner, m.
    pub min: [f64; 2],
    /// Upper right corner, m.
    pub max: [f64; 2],
}

impl Zone {
    /// Checks the corners: in `[-100, 100]` m, `min` ≤ `max`; the error names the field as
    /// `{name} min[k]` or `{name} max[k]`.
    pub fn validate(&self, name: &str) -> Result<(), crate::range::OutOfRange> {
        for k in 0..2 {
            Range::new(-100.0, 100.0, "m").check(format!("{name} min[{k}]"), self.min[k])?;
            Range::new(self.min[k], 100.0, "m").check(format!("{name} max[{k}]"), self.max[k])?;
        }
        Ok(())
    }

    /// Whether point `p` (m) is inside.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (self.min[0]..=self.max[0]).contains(&p[0]) && (self.min[1]..=self.max[1]).contains(&p[1])
    }
}
