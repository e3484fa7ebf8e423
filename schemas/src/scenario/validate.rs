//! Checks of everything in a scenario that parses but cannot be right: non-positive masses,
//! radii out of order, rates that do not divide, non-finite numbers, overlapping starts.
//! One module per table of the file, each with the documented range of every number of
//! its table as a [`Range`] const at its top; each problem names the key it is about,
//! which the caller locates in the text.

mod adaptation;
mod attitude_loop;
mod avoidance;
mod controller;
mod crash;
mod expect;
mod external;
mod fleet;
mod leader_follower;
mod obstacles;
pub(super) mod range;
mod reference;
mod safety_filter;
mod timing;
mod truth;

pub(super) use range::Range;

use super::{Problem, Scenario, Signal};
use crate::GRAVITY_M_S2 as GRAVITY;

/// Where anything may be, per NED axis: starts, reference points, obstacles.
const POSITION_M: Range = Range::symmetric(1e4, "m");
/// A phase: more than a turn either way.
const PHASE_RAD: Range = Range::symmetric(10.0, "rad");
/// An offset from a formation's base point, per axis.
const OFFSET_M: Range = Range::symmetric(1e3, "m");

/// The radius of a ring start's or an ellipse formation's random displacements.
const JITTER_M: Range = Range::new(0.0, 100.0, "m");

/// The ranges of a [`Signal`]'s parts where it is used; phases are in [`PHASE_RAD`].
struct SignalRanges {
    offset: Range,
    rate: Range,
    amplitude: Range,
    frequency: Range,
}

/// Every problem of `s`, unlocated.
pub(super) fn check(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker::default();
    if s.name.trim().is_empty() {
        c.fail("name", "must not be empty");
    }
    timing::check_timing(&mut c, s);
    fleet::check_fleet(&mut c, s);
    reference::check_reference(&mut c, s);
    leader_follower::check_groups(&mut c, s);
    obstacles::check_obstacles(&mut c, s);
    controller::check_controller(&mut c, s);
    avoidance::check_avoidance(&mut c, s);
    if let Some(filter) = &s.safety_filter {
        safety_filter::check_safety_filter(&mut c, s, filter);
    }
    if let Some(truth) = &s.truth {
        truth::check_truth(&mut c, truth);
    }
    if let Some(comm) = &s.comm {
        c.problems.extend(super::comm::check(comm, s));
    }
    if let Some(external) = &s.external {
        external::check_external(&mut c, s, external);
    }
    crash::check_crash(&mut c, s);
    expect::check_expect(&mut c, s);
    c.problems
}

/// The problems found so far, and the checks every table uses.
#[derive(Default)]
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn fail(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.problems.push(Problem {
            key: key.into(),
            location: None,
            message: message.into(),
        });
    }

    /// Within `range` (and so finite); returns whether it was, so callers skip
    /// comparisons with values already refused.
    fn range(&mut self, key: &str, value: f64, range: Range) -> bool {
        match range.refuse(value) {
            Some(message) => {
                self.fail(key, message);
                false
            }
            None => true,
        }
    }

    /// A count of 1 to `max` (rows or columns of a grid).
    fn count(&mut self, key: &str, n: usize, max: usize) {
        if !(1..=max).contains(&n) {
            self.fail(key, format!("must be between 1 and {max}, got {n}"));
        }
    }

    /// Every component within `range`, each refused under its own key (`key.0`, …).
    fn components(&mut self, key: &str, v: &[f64], range: Range) -> bool {
        let mut ok = true;
        for (i, x) in v.iter().enumerate() {
            ok &= self.range(&format!("{key}.{i}"), *x, range);
        }
        ok
    }

    fn signal(&mut self, key: &str, s: &Signal, r: &SignalRanges) {
        self.range(&format!("{key}.offset"), s.offset, r.offset);
        self.range(&format!("{key}.rate"), s.rate, r.rate);
        for (i, sine) in s.sines.iter().enumerate() {
            let key = format!("{key}.sines.{i}");
            self.range(&format!("{key}.amplitude"), sine.amplitude, r.amplitude);
            self.range(
                &format!("{key}.frequency_rad_s"),
                sine.frequency_rad_s,
                r.frequency,
            );
            self.range(&format!("{key}.phase_rad"), sine.phase_rad, PHASE_RAD);
        }
    }

    /// A rate (rad/s or 1/s) of a filter or observer stepped at the control period:
    /// within `range`, and rate × period at most 0.5, or the discrete one departs from
    /// the continuous design.
    fn discrete_rate(&mut self, key: &str, rate: f64, range: Range, s: &Scenario) {
        let product = rate * s.timing.control_period_s;
        if self.range(key, rate, range) && product > 0.5 {
            self.fail(
                key,
                format!("times control_period_s must be at most 0.5 for the discrete filter to be accurate, got {product}"),
            );
        }
    }
}
