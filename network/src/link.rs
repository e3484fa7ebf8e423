//! One directed link of one channel: what happens to each message sent on it — carried
//! after a delay, or lost, and why. Every decision is drawn from the link's own ChaCha8
//! stream, so a link's fates depend only on the run's seed and what was sent on it, never
//! on the other links or on wall time.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, LogNormal, Pareto};
use swarm_schemas::scenario::comm::{
    Burst, ChannelName, Jitter, Link as LinkSpec, Override, RangeLoss, Selector,
};

const NS_PER_S: f64 = 1e9;

/// What became of a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fate {
    /// Delivered at this simulated time, ns.
    Delivered(u64),
    /// Lost at random (`loss`, `burst`, `range_loss`).
    Lost,
    /// Not sent: sooner than 1/`rate_hz` after the last message carried.
    RateLimited,
    /// Sent inside a blackout window.
    Blackout,
}

/// The model of one link at one instant: the channel's, with the overrides in force.
#[derive(Debug, Clone, Default, PartialEq)]
struct Model {
    latency_s: f64,
    jitter: Option<Jitter>,
    loss: f64,
    burst: Option<Burst>,
    rate_hz: Option<f64>,
    range_loss: Option<RangeLoss>,
    reorder: bool,
}

impl Model {
    fn from_spec(spec: &LinkSpec) -> Model {
        Model {
            latency_s: spec.latency_s,
            jitter: spec.jitter,
            loss: spec.loss,
            burst: spec.burst,
            rate_hz: spec.rate_hz,
            range_loss: spec.range_loss,
            reorder: spec.reorder,
        }
    }

    fn with(&self, o: &Override) -> Model {
        Model {
            latency_s: o.latency_s.unwrap_or(self.latency_s),
            jitter: o.jitter.or(self.jitter),
            loss: o.loss.unwrap_or(self.loss),
            burst: o.burst.or(self.burst),
            rate_hz: o.rate_hz.or(self.rate_hz),
            range_loss: o.range_loss.or(self.range_loss),
            reorder: self.reorder,
        }
    }
}

/// The ends of a link: vehicle `from` to vehicle `to`, or to the world (`None`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ends {
    pub from: usize,
    pub to: Option<usize>,
}

/// One directed link and its state.
#[derive(Debug, Clone)]
pub struct LinkState {
    /// The channel's model; `None`: perfect, every message delivered when sent.
    base: Option<Model>,
    /// The overrides and blackouts that can match this link (their windows decide).
    overrides: Vec<(Selector, Override)>,
    blackouts: Vec<Selector>,
    rng: ChaCha8Rng,
    /// Gilbert–Elliott state: in the bad state.
    bad: bool,
    /// When the last message carried was sent (for `rate_hz`), ns.
    last_carried_ns: Option<u64>,
    /// Latest delivery so far, so that FIFO links never reorder.
    last_delivery_ns: u64,
}

/// Everything a link is built from.
pub struct LinkSetup<'a> {
    pub channel: ChannelName,
    pub ends: Ends,
    pub spec: Option<&'a LinkSpec>,
    pub overrides: &'a [Override],
    pub blackouts: &'a [Selector],
    /// The group of each vehicle, for selectors with `group`.
    pub group_of: &'a dyn Fn(usize) -> Option<usize>,
    /// The link's random stream, rooted in the run's seed.
    pub rng: ChaCha8Rng,
}

impl LinkState {
    pub fn new(setup: LinkSetup<'_>) -> LinkState {
        let LinkSetup {
            channel,
            ends,
            spec,
            overrides,
            blackouts,
            group_of,
            rng,
        } = setup;
        // Every selector part but the window is fixed for a link: test it once, with a
        // time that any window of the selector contains.
        let touches = |on: &Selector| on.selects(channel, ends.from, ends.to, on.from_s, group_of);
        LinkState {
            base: spec.map(Model::from_spec),
            overrides: overrides
                .iter()
                .map(|o| (o.selector(), o.clone()))
                .filter(|(on, _)| touches(on))
                .collect(),
            blackouts: blackouts.iter().filter(|on| touches(on)).cloned().collect(),
            rng,
            bad: false,
            last_carried_ns: None,
            last_delivery_ns: 0,
        }
    }

    /// A link's stream: one per (domain, channel, sender, receiver), from `seed`.
    pub fn stream(seed: u64, domain: u64, channel: u64, ends: Ends) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ domain);
        let to = ends.to.map_or(0xF_FFFF, |t| t as u64 & 0xF_FFFF);
        rng.set_stream((channel << 40) | ((ends.from as u64 & 0xF_FFFF) << 20) | to);
        rng
    }

    /// Whether messages on this link always arrive when sent.
    pub fn is_perfect(&self) -> bool {
        self.base.is_none() && self.overrides.is_empty() && self.blackouts.is_empty()
    }

    /// The fate of a message sent at `sent_ns` over `distance_m` (between vehicles) with
    /// `radius_m` the sensing radius.
    pub fn send(&mut self, sent_ns: u64, distance_m: Option<f64>, radius_m: f64) -> Fate {
        if self.is_perfect() {
            return Fate::Delivered(sent_ns);
        }
        let t = sent_ns as f64 / NS_PER_S;
        if self
            .blackouts
            .iter()
            .any(|on| on.from_s <= t && on.to_s.is_none_or(|to| t < to))
        {
            return Fate::Blackout;
        }
        let mut model = self.base.clone().unwrap_or_default();
        for (on, o) in &self.overrides {
            if on.from_s <= t && on.to_s.is_none_or(|to| t < to) {
                model = model.with(o);
            }
        }
        if let (Some(rate), Some(last)) = (model.rate_hz, self.last_carried_ns)
            && ((sent_ns - last) as f64) < NS_PER_S / rate - 0.5
        {
            return Fate::RateLimited;
        }
        self.last_carried_ns = Some(sent_ns);
        if self.lost(&model, distance_m, radius_m) {
            return Fate::Lost;
        }
        let delay_s = model.latency_s + self.jitter(model.jitter);
        let mut at = sent_ns + (delay_s * NS_PER_S).round() as u64;
        if !model.reorder {
            at = at.max(self.last_delivery_ns);
        }
        self.last_delivery_ns = self.last_delivery_ns.max(at);
        Fate::Delivered(at)
    }

    /// Steps the Gilbert–Elliott chain and draws the loss of one message.
    fn lost(&mut self, model: &Model, distance_m: Option<f64>, radius_m: f64) -> bool {
        let mut p = model.loss;
        if let Some(b) = model.burst {
            let flip = if self.bad {
                b.bad_to_good
            } else {
                b.good_to_bad
            };
            if self.rng.random::<f64>() < flip {
                self.bad = !self.bad;
            }
            if self.bad {
                p = b.loss_bad;
            }
        }
        if let (Some(r), Some(d)) = (model.range_loss, distance_m) {
            let edge = r.at_edge * (d / radius_m).max(0.0).powf(r.exponent);
            p = 1.0 - (1.0 - p) * (1.0 - edge.min(1.0));
        }
        p > 0.0 && self.rng.random::<f64>() < p
    }

    fn jitter(&mut self, jitter: Option<Jitter>) -> f64 {
        match jitter {
            None => 0.0,
            Some(Jitter::Uniform { width_s }) => width_s * self.rng.random::<f64>(),
            Some(Jitter::LogNormal { median_s, sigma }) => {
                LogNormal::new(median_s.ln(), sigma).map_or(median_s, |d| d.sample(&mut self.rng))
            }
            Some(Jitter::Pareto { scale_s, shape }) => {
                Pareto::new(scale_s, shape).map_or(scale_s, |d| d.sample(&mut self.rng))
            }
        }
    }
}
