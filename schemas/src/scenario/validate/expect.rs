//! `[expect]`: positive tolerances, and a non-negative allowance for followers out of range.

use super::Checker;
use crate::scenario::Scenario;

pub(super) fn check_expect(c: &mut Checker, s: &Scenario) {
    c.positive(
        "expect.final_position_error_m",
        s.expect.final_position_error_m,
    );
    c.positive(
        "expect.final_heading_error_rad",
        s.expect.final_heading_error_rad,
    );
    let out_of_range = s.expect.leader_out_of_range_s;
    if c.finite("expect.leader_out_of_range_s", out_of_range) && out_of_range < 0.0 {
        c.fail(
            "expect.leader_out_of_range_s",
            format!("must be >= 0, got {out_of_range}"),
        );
    }
}
