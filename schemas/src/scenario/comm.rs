//! `[comm]`: the links of a run in simulated time — how late, how often and whether each
//! message gets through (DESIGN.md, "Communication, in simulated time"). Absent: perfect
//! links, every message delivered at once, as if there were no network.
//!
//! ```toml
//! [comm.command]                # agent → its vehicle's actuators, via the world
//! latency_s = 0.005
//! jitter = { kind = "uniform", width_s = 0.002 }
//! loss = 0.05
//! [comm.beacon]                 # group leader → each follower
//! latency_s = 0.01
//! burst = { good_to_bad = 0.01, bad_to_good = 0.2 }
//! range_loss = { at_edge = 0.5 }
//! [[comm.override]]             # vehicle 3's commands from t = 5 s on
//! channel = "command"
//! vehicles = [3]
//! from_s = 5.0
//! latency_s = 0.05
//! [[comm.blackout]]             # every link of vehicles 1 and 2 silent for 2 s
//! vehicles = [1, 2]
//! from_s = 10.0
//! to_s = 12.0
//! [comm.failsafe]               # a vehicle with no command for 0.5 s has its motors cut
//! after_s = 0.5
//! action = "cut"
//! [comm.neighbour_state]        # each vehicle's state → each vehicle in its sensing radius
//! latency_s = 0.02
//! rate_hz = 50
//! ```
//!
//! With `own_state` or `neighbour_state`, an agent perceives its own state and its
//! neighbours' only as those links deliver them, each with its age (the other of the two
//! channels is then a perfect link); without either, it reads the frame as the world
//! publishes it.

use serde::{Deserialize, Serialize};

use super::validate::range::Range;
use super::{Problem, Scenario};

/// A latency, or the width of a uniform jitter, s.
const DELAY_S: Range = Range::new(0.0, 10.0, "s");
/// A jitter's median or scale, s.
const JITTER_SCALE_S: Range = Range::new(1e-6, 10.0, "s");
/// The log-normal jitter's σ.
const JITTER_SIGMA: Range = Range::new(0.0, 10.0, "");
/// The Pareto jitter's shape.
const JITTER_SHAPE: Range = Range::new(0.01, 100.0, "");
/// A link's `rate_hz`.
const RATE_HZ: Range = Range::new(0.01, 1e6, "Hz");
/// `range_loss.exponent`.
const RANGE_LOSS_EXPONENT: Range = Range::new(0.01, 100.0, "");
/// `neighbour_timeout_s` and `failsafe.after_s`.
const TIMEOUT_S: Range = Range::new(1e-4, 60.0, "s");
/// `from_s`, `to_s` of an override or blackout.
const WINDOW_S: Range = Range::new(0.0, 86_400.0, "s");

/// `[comm]`: the channels' link models, their per-link departures, blackouts and the
/// command failsafe.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comm {
    /// Commands, from each agent to its vehicle. Absent: perfect.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<Link>,
    /// Beacons, from each group leader to each of its followers. Absent: perfect.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beacon: Option<Link>,
    /// Each vehicle's measured state, to its own agent, once per control period. Absent
    /// (with `neighbour_state` given): perfect.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own_state: Option<Link>,
    /// Each vehicle's state, to every vehicle inside its sensing radius when sent, once
    /// per control period. Absent (with `own_state` given): perfect.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_state: Option<Link>,
    /// With a state channel: a neighbour whose newest state is older than this is no
    /// longer perceived, s: in [1e-4, 60]. Default [`Comm::DEFAULT_NEIGHBOUR_TIMEOUT_S`]. Make it
    /// longer than the link's latency, jitter and update interval together, or neighbours
    /// flicker out of sight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_timeout_s: Option<f64>,
    /// Departures from the channels' models on some links, some of the time; later
    /// entries win where several match.
    #[serde(default, rename = "override", skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<Override>,
    /// Windows in which links deliver nothing.
    #[serde(default, rename = "blackout", skip_serializing_if = "Vec::is_empty")]
    pub blackouts: Vec<Blackout>,
    /// What the world does for a vehicle whose commands stop arriving.
    #[serde(default)]
    pub failsafe: Failsafe,
}

impl Comm {
    /// How long a neighbour's state is used, without `neighbour_timeout_s`.
    pub const DEFAULT_NEIGHBOUR_TIMEOUT_S: f64 = 0.1;

    /// Whether agents perceive states through the state channels rather than the frame:
    /// with a state channel's table, or an override or blackout naming one.
    pub fn models_states(&self) -> bool {
        let names_states =
            |c: ChannelName| matches!(c, ChannelName::OwnState | ChannelName::NeighbourState);
        self.own_state.is_some()
            || self.neighbour_state.is_some()
            || self.overrides.iter().any(|o| names_states(o.channel))
            || self.blackouts.iter().any(|b| names_states(b.channel))
    }

    /// How long a neighbour's newest state stays in use, s.
    pub fn neighbour_timeout_s(&self) -> f64 {
        self.neighbour_timeout_s
            .unwrap_or(Self::DEFAULT_NEIGHBOUR_TIMEOUT_S)
    }
}

/// One channel's link model, the same on each of its links (each link draws its own
/// random numbers, seeded from the run's seed).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Fixed delay, s: in [0, 10].
    #[serde(default)]
    pub latency_s: f64,
    /// Random delay added to the latency; none if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<Jitter>,
    /// Probability that a message is lost, in [0, 1] (the good state's, with `burst`).
    #[serde(default)]
    pub loss: f64,
    /// Bursty loss: a Gilbert–Elliott two-state chain stepped once per message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst: Option<Burst>,
    /// Most messages per second the link carries, Hz: in [0.01, 1e6]; a message sent sooner than
    /// 1/rate after the last one carried is not sent. Absent: every message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// Loss that rises with the distance between the ends, towards the sensing radius
    /// (links between vehicles: beacons, neighbour states).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_loss: Option<RangeLoss>,
    /// Let a message overtake an earlier one whose jitter was larger. Default false:
    /// first in, first out.
    #[serde(default)]
    pub reorder: bool,
}

/// The random part of a link's delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Jitter {
    /// Uniform in [0, width_s]; width_s in [0, 10] s.
    Uniform { width_s: f64 },
    /// Log-normal: median_s · exp(σ N(0, 1)); a heavy right tail for σ ≳ 1. median_s in
    /// [1e-6, 10] s, σ in [0, 10].
    LogNormal { median_s: f64, sigma: f64 },
    /// Pareto with scale x_m = scale_s and shape α = shape (> 1 for a finite mean): the
    /// heaviest tail, for links that now and then stall. scale_s in [1e-6, 10] s, shape in
    /// [0.01, 100].
    Pareto { scale_s: f64, shape: f64 },
}

/// A Gilbert–Elliott chain: in the good state messages are lost with the link's `loss`,
/// in the bad state with `loss_bad`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Burst {
    /// Probability per message of going from good to bad, in [0, 1].
    pub good_to_bad: f64,
    /// Probability per message of going from bad to good, in (0, 1].
    pub bad_to_good: f64,
    /// Loss probability in the bad state, in [0, 1]. Default 1.
    #[serde(default = "one")]
    pub loss_bad: f64,
}

/// Extra loss at distance d between the ends: `at_edge` · (d / sensing radius)^exponent,
/// combined with the link's own loss as independent causes; beyond the radius the
/// receiver ignores the message anyway.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeLoss {
    /// Loss probability added at the sensing radius, in [0, 1].
    pub at_edge: f64,
    /// How fast it rises with distance: in [0.01, 100]. Default 2.
    #[serde(default = "two")]
    pub exponent: f64,
}

/// Which channel an override or blackout applies to.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChannelName {
    #[default]
    All,
    Command,
    Beacon,
    OwnState,
    NeighbourState,
}

/// Declares a struct whose keys are those of a [`Selector`] followed by the `extra` ones,
/// each optional: the selector keys written once for `[[comm.blackout]]` and
/// `[[comm.override]]`. (serde's `flatten` would nest a `Selector` instead, but it does
/// not combine with `deny_unknown_fields`, which names the keys a typo could have meant.)
macro_rules! selected {
    (
        $(#[$attr:meta])*
        pub struct $name:ident { $($(#[$extra_attr:meta])* $extra:ident: $ty:ty,)* }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            #[serde(default)]
            pub channel: ChannelName,
            #[serde(default, skip_serializing_if = "Vec::is_empty")]
            pub vehicles: Vec<usize>,
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub group: Option<usize>,
            #[serde(default)]
            pub from_s: f64,
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub to_s: Option<f64>,
            $(
                $(#[$extra_attr])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $extra: Option<$ty>,
            )*
        }
    };
}

selected! {
    /// Which links, and when: a link matches if it touches one of `vehicles` (sender or
    /// receiver; every link if empty) and, with `group`, lies inside that group, for
    /// messages sent in [from_s, to_s). Both times in [0, 86 400] s, `to_s` after `from_s`.
    pub struct Selector {}
}

selected! {
    /// `[[comm.override]]`: the link fields given replace the channel's on the links and in
    /// the window its selector fields (those of [`Selector`]) name, each in the range the
    /// channel's field has ([`Link`]).
    pub struct Override {
        latency_s: f64,
        jitter: Jitter,
        loss: f64,
        burst: Burst,
        rate_hz: f64,
        range_loss: RangeLoss,
    }
}

/// `[[comm.blackout]]`: the selected links deliver nothing sent in the window.
pub type Blackout = Selector;

impl Override {
    /// The links and window it applies to.
    pub fn selector(&self) -> Selector {
        Selector {
            channel: self.channel,
            vehicles: self.vehicles.clone(),
            group: self.group,
            from_s: self.from_s,
            to_s: self.to_s,
        }
    }
}

/// `[comm.failsafe]`: a vehicle whose newest applied command is older than `after_s`
/// gets `action`. Default: it holds its last command for ever.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failsafe {
    /// Age of the newest command after which the failsafe acts, s: in [1e-4, 60]; absent:
    /// never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub after_s: Option<f64>,
    #[serde(default)]
    pub action: FailsafeAction,
}

/// What a failsafe does to the vehicle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailsafeAction {
    /// Keep the last command (zero-order hold).
    #[default]
    Hold,
    /// Cut the motors: no thrust, no torque (no force for a point mass).
    Cut,
}

fn one() -> f64 {
    1.0
}

fn two() -> f64 {
    2.0
}

impl Selector {
    /// Whether a message sent at `time_s` on `channel` from vehicle `from` to `to` (`None`:
    /// the world) is selected; `group_of` gives a vehicle's group.
    pub fn selects(
        &self,
        channel: ChannelName,
        from: usize,
        to: Option<usize>,
        time_s: f64,
        group_of: impl Fn(usize) -> Option<usize>,
    ) -> bool {
        let channel_ok = self.channel == ChannelName::All || self.channel == channel;
        let touches = |v: usize| from == v || to == Some(v);
        let vehicles_ok = self.vehicles.is_empty() || self.vehicles.iter().any(|&v| touches(v));
        let group_ok = self
            .group
            .is_none_or(|g| group_of(from) == Some(g) && to.is_none_or(|t| group_of(t) == Some(g)));
        let window_ok = time_s >= self.from_s && self.to_s.is_none_or(|to_s| time_s < to_s);
        channel_ok && vehicles_ok && group_ok && window_ok
    }
}

/// Every problem of `comm` in scenario `s`, with its key path.
pub(super) fn check(comm: &Comm, s: &Scenario) -> Vec<Problem> {
    let mut problems = Vec::new();
    let mut fail = |key: String, message: String| {
        problems.push(Problem {
            key,
            location: None,
            message,
        })
    };
    let link = |key: &str, l: &Link, fail: &mut dyn FnMut(String, String)| {
        check_delay(&format!("{key}.latency_s"), l.latency_s, fail);
        check_link_parts(
            key,
            l.jitter,
            Some(l.loss),
            l.burst,
            l.rate_hz,
            l.range_loss,
            fail,
        );
    };
    if let Some(l) = &comm.command {
        link("comm.command", l, &mut fail);
        if l.range_loss.is_some() {
            fail(
                "comm.command.range_loss".into(),
                "applies to links between vehicles (comm.beacon, comm.neighbour_state), \
                 not commands"
                    .into(),
            );
        }
    }
    if let Some(l) = &comm.beacon {
        link("comm.beacon", l, &mut fail);
    }
    if let Some(l) = &comm.own_state {
        link("comm.own_state", l, &mut fail);
        if l.range_loss.is_some() {
            fail(
                "comm.own_state.range_loss".into(),
                "applies to links between vehicles (comm.beacon, comm.neighbour_state), \
                 not a vehicle's own state"
                    .into(),
            );
        }
    }
    if let Some(l) = &comm.neighbour_state {
        link("comm.neighbour_state", l, &mut fail);
    }
    if let Some(t) = comm.neighbour_timeout_s
        && check_range("comm.neighbour_timeout_s", t, TIMEOUT_S, &mut fail)
        && !comm.models_states()
    {
        fail(
            "comm.neighbour_timeout_s".into(),
            "applies only with comm.own_state or comm.neighbour_state".into(),
        );
    }
    for (i, o) in comm.overrides.iter().enumerate() {
        let key = format!("comm.override[{i}]");
        check_selector(&key, &o.selector(), s, &mut fail);
        if let Some(latency) = o.latency_s {
            check_delay(&format!("{key}.latency_s"), latency, &mut fail);
        }
        check_link_parts(
            &key,
            o.jitter,
            o.loss,
            o.burst,
            o.rate_hz,
            o.range_loss,
            &mut fail,
        );
    }
    for (i, b) in comm.blackouts.iter().enumerate() {
        check_selector(&format!("comm.blackout[{i}]"), b, s, &mut fail);
    }
    if let Some(after) = comm.failsafe.after_s {
        check_range("comm.failsafe.after_s", after, TIMEOUT_S, &mut fail);
    }
    problems
}

/// Refuses `value` outside `range`; returns whether it was inside.
fn check_range(key: &str, value: f64, range: Range, fail: &mut dyn FnMut(String, String)) -> bool {
    range.refuse(value).map(|m| fail(key.into(), m)).is_none()
}

fn check_delay(key: &str, value: f64, fail: &mut dyn FnMut(String, String)) {
    check_range(key, value, DELAY_S, fail);
}

fn check_probability(key: &str, value: f64, fail: &mut dyn FnMut(String, String)) {
    if !(0.0..=1.0).contains(&value) {
        fail(
            key.into(),
            format!("must be a probability in [0, 1], got {value}"),
        );
    }
}

fn check_link_parts(
    key: &str,
    jitter: Option<Jitter>,
    loss: Option<f64>,
    burst: Option<Burst>,
    rate_hz: Option<f64>,
    range_loss: Option<RangeLoss>,
    fail: &mut dyn FnMut(String, String),
) {
    let jitter_key = |name: &str| format!("{key}.jitter.{name}");
    match jitter {
        Some(Jitter::Uniform { width_s }) => check_delay(&jitter_key("width_s"), width_s, fail),
        Some(Jitter::LogNormal { median_s, sigma }) => {
            check_range(&jitter_key("median_s"), median_s, JITTER_SCALE_S, fail);
            check_range(&jitter_key("sigma"), sigma, JITTER_SIGMA, fail);
        }
        Some(Jitter::Pareto { scale_s, shape }) => {
            check_range(&jitter_key("scale_s"), scale_s, JITTER_SCALE_S, fail);
            check_range(&jitter_key("shape"), shape, JITTER_SHAPE, fail);
        }
        None => {}
    }
    if let Some(loss) = loss {
        check_probability(&format!("{key}.loss"), loss, fail);
    }
    if let Some(b) = burst {
        check_probability(&format!("{key}.burst.good_to_bad"), b.good_to_bad, fail);
        check_probability(&format!("{key}.burst.loss_bad"), b.loss_bad, fail);
        if !(b.bad_to_good > 0.0 && b.bad_to_good <= 1.0) {
            fail(
                format!("{key}.burst.bad_to_good"),
                format!(
                    "must be in (0, 1], got {} (0 would keep the link bad for ever)",
                    b.bad_to_good
                ),
            );
        }
    }
    if let Some(rate) = rate_hz {
        check_range(&format!("{key}.rate_hz"), rate, RATE_HZ, fail);
    }
    if let Some(r) = range_loss {
        check_probability(&format!("{key}.range_loss.at_edge"), r.at_edge, fail);
        let exponent_key = format!("{key}.range_loss.exponent");
        check_range(&exponent_key, r.exponent, RANGE_LOSS_EXPONENT, fail);
    }
}

fn check_selector(key: &str, on: &Selector, s: &Scenario, fail: &mut dyn FnMut(String, String)) {
    for &v in &on.vehicles {
        if v >= s.fleet.count {
            fail(
                format!("{key}.vehicles"),
                format!(
                    "names vehicle {v}, but the fleet has {} (0 to {})",
                    s.fleet.count,
                    s.fleet.count.saturating_sub(1)
                ),
            );
        }
    }
    if let Some(g) = on.group
        && g >= s.fleet.groups.len()
    {
        fail(
            format!("{key}.group"),
            format!(
                "names group {g}, but the fleet has {} groups",
                s.fleet.groups.len()
            ),
        );
    }
    check_range(&format!("{key}.from_s"), on.from_s, WINDOW_S, fail);
    if let Some(to) = on.to_s
        && check_range(&format!("{key}.to_s"), to, WINDOW_S, fail)
        && to <= on.from_s
    {
        fail(
            format!("{key}.to_s"),
            format!("must be a time after from_s = {} s, got {to}", on.from_s),
        );
    }
    if on.channel == ChannelName::Beacon && s.fleet.groups.is_empty() {
        fail(
            format!("{key}.channel"),
            "is `beacon`, but the fleet has no groups".into(),
        );
    }
}
