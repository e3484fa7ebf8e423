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
mod tests {
    use super::Range;

    #[test]
    fn messages_give_the_range_and_a_readable_value() {
        let mass = Range::new(0.01, 100.0, "kg");
        assert_eq!(mass.refuse(0.35), None);
        assert_eq!(mass.refuse(100.0), None);
        assert_eq!(
            mass.refuse(1e12).unwrap(),
            "must be in [0.01, 100] kg, got 1e12"
        );
        assert_eq!(
            Range::symmetric(1e4, "m").refuse(f64::NAN).unwrap(),
            "must be a finite number in [-10000, 10000] m, got NaN"
        );
        assert_eq!(
            Range::new(1e-12, 1e-3, "").refuse(-2.5e-13).unwrap(),
            "must be in [1e-12, 0.001], got -2.5e-13"
        );
    }
}
