//! Checks of everything in a scenario that parses but cannot be right: non-positive masses,
//! radii out of order, rates that do not divide, non-finite numbers, overlapping starts.
//! One module per table of the file; each problem names the key it is about, which the
//! caller locates in the text.

mod adaptation;
mod attitude_loop;
mod avoidance;
mod controller;
mod crash;
mod expect;
mod fleet;
mod leader_follower;
mod obstacles;
mod reference;
mod timing;
mod truth;

use super::{Problem, Scenario, Signal};
use crate::GRAVITY_M_S2 as GRAVITY;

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
    if let Some(truth) = &s.truth {
        truth::check_truth(&mut c, truth);
    }
    if let Some(comm) = &s.comm {
        c.problems.extend(super::comm::check(comm, s));
    }
    if let Some(rule) = &s.crash {
        crash::check_crash(&mut c, s, rule);
    }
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

    /// Finite; returns whether it was, so callers skip comparisons with NaN.
    fn finite(&mut self, key: &str, value: f64) -> bool {
        if !value.is_finite() {
            self.fail(key, format!("must be a finite number, got {value}"));
        }
        value.is_finite()
    }

    fn positive(&mut self, key: &str, value: f64) -> bool {
        let ok = self.finite(key, value) && value > 0.0;
        if value.is_finite() && !ok {
            self.fail(key, format!("must be > 0, got {value}"));
        }
        ok
    }

    fn vector(&mut self, key: &str, v: &[f64; 3]) -> bool {
        v.iter().all(|x| x.is_finite()) || {
            self.fail(key, format!("must have finite components, got {v:?}"));
            false
        }
    }

    fn signal(&mut self, key: &str, s: &Signal) {
        self.finite(&format!("{key}.offset"), s.offset);
        self.finite(&format!("{key}.rate"), s.rate);
        for (i, sine) in s.sines.iter().enumerate() {
            self.finite(&format!("{key}.sines.{i}.amplitude"), sine.amplitude);
            self.finite(
                &format!("{key}.sines.{i}.frequency_rad_s"),
                sine.frequency_rad_s,
            );
            self.finite(&format!("{key}.sines.{i}.phase_rad"), sine.phase_rad);
        }
    }

    /// A positive rate (rad/s or 1/s) of a filter or observer stepped at the control
    /// period: rate × period at most 0.5, or the discrete one departs from the continuous
    /// design.
    fn discrete_rate(&mut self, key: &str, rate: f64, s: &Scenario) {
        let product = rate * s.timing.control_period_s;
        if self.positive(key, rate) && product > 0.5 {
            self.fail(
                key,
                format!("times control_period_s must be at most 0.5 for the discrete filter to be accurate, got {product}"),
            );
        }
    }
}
