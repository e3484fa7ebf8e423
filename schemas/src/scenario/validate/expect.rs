//! `[expect]`: tolerances and an allowance for followers out of range, each in its range.

use super::{Checker, Range};
use crate::scenario::Scenario;

/// `expect.final_position_error_m`.
const POSITION_ERROR_M: Range = Range::new(1e-6, 1e3, "m");
/// `expect.final_heading_error_rad`: no heading error exceeds π.
const HEADING_ERROR_RAD: Range = Range::new(1e-6, std::f64::consts::PI, "rad");
/// `expect.leader_out_of_range_s`.
const OUT_OF_RANGE_S: Range = Range::new(0.0, 86_400.0, "s");

pub(super) fn check_expect(c: &mut Checker, s: &Scenario) {
    let e = &s.expect;
    c.range(
        "expect.final_position_error_m",
        e.final_position_error_m,
        POSITION_ERROR_M,
    );
    c.range(
        "expect.final_heading_error_rad",
        e.final_heading_error_rad,
        HEADING_ERROR_RAD,
    );
    c.range(
        "expect.leader_out_of_range_s",
        e.leader_out_of_range_s,
        OUT_OF_RANGE_S,
    );
}
