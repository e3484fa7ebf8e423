//! The grid of a sweep: the levels of each axis (latency, jitter, loss, seed), their
//! cartesian product in a fixed order, the overrides each point runs with, shards of the
//! grid, and the parsers of the lists a user types.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::comm::{Jitter, Link};

use swarm_schemas::channel::Channel;
use swarm_supervisor::overrides::{DEFAULT_CHANNELS, Overrides, duration_s, link_of};

/// The levels of one link setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Not swept: every point runs with the scenario's own setting, one level. The value
    /// is that setting when one number says it for every channel of the scenario (`None`
    /// when the channels differ or the jitter is not uniform).
    Scenario(Option<f64>),
    /// The values given on the command line, in that order.
    Swept(Vec<f64>),
}

impl Axis {
    /// Number of levels (at least one).
    pub fn level_count(&self) -> usize {
        match self {
            Axis::Scenario(_) => 1,
            Axis::Swept(values) => values.len(),
        }
    }

    /// The value of level `i`, as the results report it.
    pub fn value(&self, i: usize) -> Option<f64> {
        match self {
            Axis::Scenario(value) => *value,
            Axis::Swept(values) => Some(values[i]),
        }
    }

    /// The override level `i` sets (none for the scenario's own setting).
    fn override_at(&self, i: usize) -> Option<f64> {
        match self {
            Axis::Scenario(_) => None,
            Axis::Swept(values) => Some(values[i]),
        }
    }
}

/// Every point of a sweep: the cartesian product of the axes, latency slowest, seed
/// fastest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepGrid {
    /// The channels whose links the axes set (`--links`).
    #[serde(default = "default_links")]
    pub links: Vec<Channel>,
    /// Latency of every link of those channels, s.
    pub latency_s: Axis,
    /// Width of the uniform jitter of every link of those channels, s.
    pub jitter_s: Axis,
    /// Loss probability of every link of those channels.
    pub loss: Axis,
    pub seeds: Vec<u64>,
}

fn default_links() -> Vec<Channel> {
    DEFAULT_CHANNELS.to_vec()
}

/// One point of a grid, by its index in grid order and the level it takes on each axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Point {
    pub index: usize,
    pub latency: usize,
    pub jitter: usize,
    pub loss: usize,
    pub seed: usize,
}

impl SweepGrid {
    /// The grid of `scenario` with the given lists on the `links` channels (empty: the
    /// default ones); an axis not given keeps the scenario's own setting (its seed, for
    /// the seeds).
    pub fn new(
        scenario: &Scenario,
        links: &[Channel],
        latency_s: Option<Vec<f64>>,
        jitter_s: Option<Vec<f64>>,
        loss: Option<Vec<f64>>,
        seeds: Option<Vec<u64>>,
    ) -> SweepGrid {
        let links = match links {
            [] => default_links(),
            given => given.to_vec(),
        };
        let axis = |given: Option<Vec<f64>>, own: fn(&Link) -> Option<f64>| match given {
            Some(values) => Axis::Swept(values),
            None => Axis::Scenario(own_setting(scenario, &links, own)),
        };
        SweepGrid {
            latency_s: axis(latency_s, |l| Some(l.latency_s)),
            jitter_s: axis(jitter_s, |l| match l.jitter {
                None => Some(0.0),
                Some(Jitter::Uniform { width_s }) => Some(width_s),
                Some(_) => None,
            }),
            loss: axis(loss, |l| Some(l.loss)),
            seeds: seeds.unwrap_or_else(|| vec![scenario.seed]),
            links,
        }
    }

    /// Number of points (at least one).
    pub fn point_count(&self) -> usize {
        self.latency_s.level_count()
            * self.jitter_s.level_count()
            * self.loss.level_count()
            * self.seeds.len()
    }

    /// The number of points, `None` when an axis has no level (a `sweep.json` someone
    /// edited) or the product overflows.
    pub fn checked_point_count(&self) -> Option<usize> {
        [
            self.latency_s.level_count(),
            self.jitter_s.level_count(),
            self.loss.level_count(),
            self.seeds.len(),
        ]
        .into_iter()
        .try_fold(1usize, |n, levels| n.checked_mul(levels).filter(|&n| n > 0))
    }

    /// The point at `index` (< [`SweepGrid::point_count`]).
    pub fn point(&self, index: usize) -> Point {
        let mut rest = index;
        let mut digit = |base: usize| {
            let d = rest % base;
            rest /= base;
            d
        };
        let seed = digit(self.seeds.len());
        let loss = digit(self.loss.level_count());
        let jitter = digit(self.jitter_s.level_count());
        let latency = digit(self.latency_s.level_count());
        Point {
            index,
            latency,
            jitter,
            loss,
            seed,
        }
    }

    /// What point `p` changes in the scenario, `duration_s` included.
    pub fn overrides(&self, p: &Point, duration_s: Option<f64>) -> Overrides {
        Overrides {
            duration: duration_s,
            seed: Some(self.seeds[p.seed]),
            latency: self.latency_s.override_at(p.latency),
            jitter: self.jitter_s.override_at(p.jitter),
            loss: self.loss.override_at(p.loss),
            links: self.links.clone(),
            agent_cmd: None,
        }
    }

    /// Point `p` in words, e.g. `latency 5 ms, loss 0.1, seed 3` (only the swept axes).
    pub fn describe(&self, p: &Point) -> String {
        let parts: Vec<String> = self
            .levels(p)
            .iter()
            .map(|(axis, value)| format!("{axis} {value}"))
            .collect();
        parts.join(", ")
    }

    /// A directory name for point `p`: its index and its swept levels, e.g.
    /// `07_latency-5ms_loss-0.1_seed-3`.
    pub fn dir_name(&self, p: &Point) -> String {
        let width = (self.point_count().max(2) - 1).to_string().len();
        let mut name = format!("{:0width$}", p.index);
        for (axis, value) in self.levels(p) {
            name.push_str(&format!("_{axis}-{}", value.replace(' ', "")));
        }
        name
    }

    /// The swept axes' levels at `p`, and the seed, named.
    fn levels(&self, p: &Point) -> Vec<(&'static str, String)> {
        let mut levels = Vec::new();
        if let Axis::Swept(v) = &self.latency_s {
            levels.push(("latency", milliseconds(v[p.latency])));
        }
        if let Axis::Swept(v) = &self.jitter_s {
            levels.push(("jitter", milliseconds(v[p.jitter])));
        }
        if let Axis::Swept(v) = &self.loss {
            levels.push(("loss", v[p.loss].to_string()));
        }
        levels.push(("seed", self.seeds[p.seed].to_string()));
        levels
    }
}

/// `seconds` in milliseconds for people: `0 ms`, `2.5 ms`.
pub fn milliseconds(seconds: f64) -> String {
    format!("{} ms", in_ms(seconds))
}

/// `seconds` in milliseconds without the float noise of the conversion (0.005 · 1000 is
/// 5.000000000000001), to the nanosecond.
pub fn in_ms(seconds: f64) -> f64 {
    (seconds * 1e9).round() / 1e6
}

/// The setting `get` reads from the scenario's links when every link that carries
/// messages has the same one: the command link, and the beacon link in a leader–follower
/// fleet. A channel without a table is perfect.
fn own_setting(
    scenario: &Scenario,
    links: &[Channel],
    get: fn(&Link) -> Option<f64>,
) -> Option<f64> {
    let perfect = Link::default();
    let mut values = links
        .iter()
        // Without groups the beacon channel carries nothing.
        .filter(|&&c| c != Channel::Beacon || !scenario.fleet.groups.is_empty())
        .map(|c| {
            let link = scenario.comm.as_ref().and_then(|comm| link_of(comm, *c));
            get(link.unwrap_or(&perfect))
        });
    let first = values.next().unwrap_or(get(&perfect))?;
    values.all(|v| v == Some(first)).then_some(first)
}

/// Which part of a grid one invocation runs: the points whose index modulo `count` is
/// `index` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The indices of a grid of `len` points this shard runs, in grid order.
    pub fn indices(self, len: usize) -> impl Iterator<Item = usize> {
        (self.index..len).step_by(self.count)
    }

    /// How many of a grid of `len` points this shard runs (`indices(len).count()`,
    /// without walking them).
    pub fn len(self, len: usize) -> usize {
        (len.saturating_sub(self.index)).div_ceil(self.count.max(1))
    }

    /// Whether it is a part of some grid: `index < count`.
    pub fn is_valid(self) -> bool {
        self.index < self.count
    }

    /// Whether this is the whole grid.
    pub fn is_all(self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/N`: shard I (0-based) of N.
    fn from_str(text: &str) -> Result<Shard, String> {
        let malformed = || format!("`{text}` is not a shard (hint: write I/N, e.g. 0/4)");
        let (index, count) = text.split_once('/').ok_or_else(malformed)?;
        let index: usize = index.trim().parse().map_err(|_| malformed())?;
        let count: usize = count.trim().parse().map_err(|_| malformed())?;
        if count == 0 {
            return Err("the number of shards must be at least 1".to_owned());
        }
        if index >= count {
            return Err(format!(
                "shard index {index} is out of range for {count} shards (0 to {})",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }
}

/// A list of link settings given on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels(pub Vec<f64>);

/// A list of seeds given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

/// `0,2ms,5ms`: durations as `--latency` takes them (a bare number is seconds).
pub fn duration_list(text: &str) -> Result<Levels, String> {
    list(text, duration_s).map(Levels)
}

/// `0,0.1,0.3`: probabilities in [0, 1].
pub fn probability_list(text: &str) -> Result<Levels, String> {
    list(text, |item| match item.parse::<f64>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        Ok(p) => Err(format!("{p} is not a probability in [0, 1]")),
        Err(_) => Err(format!("`{item}` is not a probability (e.g. 0.1)")),
    })
    .map(Levels)
}

/// `1-10`, `1,4,7` or both, `1-3,7`: seeds, ranges inclusive.
pub fn seed_list(text: &str) -> Result<Seeds, String> {
    let ranges = list(text, |item| {
        let number = |n: &str| {
            n.trim()
                .parse::<u64>()
                .map_err(|_| format!("`{item}` is not a seed or a range of seeds (e.g. 7, 1-10)"))
        };
        match item.split_once('-') {
            None => number(item).map(|n| (n, n)),
            Some((first, last)) => {
                let (first, last) = (number(first)?, number(last)?);
                if first > last {
                    return Err(format!(
                        "the range {item} is empty (hint: write {last}-{first})"
                    ));
                }
                Ok((first, last))
            }
        }
    })?;
    let mut seeds: Vec<u64> = Vec::new();
    for (first, last) in ranges {
        for seed in first..=last {
            if seeds.contains(&seed) {
                return Err(format!("seed {seed} is given twice"));
            }
            seeds.push(seed);
        }
    }
    Ok(Seeds(seeds))
}

/// A comma-separated list of at least one item, each parsed by `item`, none twice.
fn list<T: PartialEq + fmt::Debug>(
    text: &str,
    item: impl Fn(&str) -> Result<T, String>,
) -> Result<Vec<T>, String> {
    let mut values = Vec::new();
    for (n, part) in text.split(',').enumerate() {
        let part = part.trim();
        if part.is_empty() {
            return Err(format!(
                "item {} of the list is empty (hint: separate the values by single commas, e.g. 0,0.1,0.3)",
                n + 1
            ));
        }
        let value = item(part)?;
        if values.contains(&value) {
            return Err(format!("`{part}` is given twice"));
        }
        values.push(value);
    }
    Ok(values)
}

#[cfg(test)]
mod tests;
