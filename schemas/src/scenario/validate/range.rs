//! The documented range of a scenario number, and the message for one outside it.

/// A closed interval `[lo, hi]` in `unit` (empty for a pure number).
#[derive(Debug, Clone, Copy)]
pub(in crate::scenario) struct Range {
    pub lo: f64,
    pub hi: f64,
    pub unit: &'static str,
}

impl Range {
    pub const fn new(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range { lo, hi, unit }
    }

    /// `[-bound, bound]`.
    pub const fn symmetric(bound: f64, unit: &'static str) -> Range {
        Range::new(-bound, bound, unit)
    }

    /// Why `value` is refused, if it is: not finite, or outside the range.
    pub fn refuse(&self, value: f64) -> Option<String> {
        let finite = if value.is_finite() {
            if (self.lo..=self.hi).contains(&value) {
                return None;
            }
            ""
        } else {
            "a finite number "
        };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        Some(format!(
            "must be {finite}in [{}, {}]{unit}, got {}",
            number(self.lo),
            number(self.hi),
            number(value)
        ))
    }
}

/// `value` as a user reads it: plain for ordinary magnitudes, `1e12` for the others
/// (`Display` writes every digit of 1e308).
fn number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e9).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Every gain k1, k2 (and k3, k4 of the attitude loop), 1/s.
pub(in crate::scenario) const GAIN_1_S: Range = Range::new(1e-3, 100.0, "1/s");

#[cfg(test)]
mod tests;
