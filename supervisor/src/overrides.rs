//! Changes to a scenario given on the command line (`--duration`, `--seed`, and the quick
//! link settings `--latency`, `--jitter`, `--loss`): merged into the file's values before
//! the scenario is validated, once, here, so every check sees what will run.

use std::path::Path;

use swarm_schemas::Scenario;
use swarm_schemas::scenario::ScenarioError;
use swarm_schemas::scenario::comm::{Comm, Jitter, Link};

/// Command-line overrides of a scenario.
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct Overrides {
    /// Simulated time to run instead of the scenario's duration.
    #[arg(long, value_name = "SECONDS", value_parser = positive)]
    pub duration: Option<f64>,
    /// Seed instead of the scenario's.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Latency of every command and beacon link, e.g. `5ms` (a bare number is seconds);
    /// replaces `[comm.command]`/`[comm.beacon]` `latency_s`.
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub latency: Option<f64>,
    /// Uniform jitter of every command and beacon link, from 0 to this, e.g. `1ms`.
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub jitter: Option<f64>,
    /// Probability that a command or a beacon is lost, in [0, 1].
    #[arg(long, value_name = "P")]
    pub loss: Option<f64>,
}

impl Overrides {
    /// Loads `path` with these overrides and validates the result.
    pub fn load(&self, path: &Path) -> Result<Scenario, ScenarioError> {
        let keys = self.keys();
        Scenario::load_with(path, &keys, |s| self.apply(s))
    }

    /// The scenario keys these overrides set.
    fn keys(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        if self.duration.is_some() {
            keys.push("timing.duration_s");
        }
        if self.seed.is_some() {
            keys.push("seed");
        }
        for (set, fields) in [
            (
                self.latency.is_some(),
                ["comm.command.latency_s", "comm.beacon.latency_s"],
            ),
            (
                self.jitter.is_some(),
                ["comm.command.jitter", "comm.beacon.jitter"],
            ),
            (
                self.loss.is_some(),
                ["comm.command.loss", "comm.beacon.loss"],
            ),
        ] {
            if set {
                keys.extend(fields);
            }
        }
        keys
    }

    /// Writes the overrides into `s`.
    pub fn apply(&self, s: &mut Scenario) {
        if let Some(duration) = self.duration {
            s.timing.duration_s = duration;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if self.latency.is_none() && self.jitter.is_none() && self.loss.is_none() {
            return;
        }
        let comm = s.comm.get_or_insert_with(Comm::default);
        for link in [&mut comm.command, &mut comm.beacon] {
            let link = link.get_or_insert_with(Link::default);
            if let Some(latency) = self.latency {
                link.latency_s = latency;
            }
            if let Some(width) = self.jitter {
                link.jitter = Some(Jitter::Uniform { width_s: width });
            }
            if let Some(loss) = self.loss {
                link.loss = loss;
            }
        }
    }
}

/// A positive finite number of seconds (or other unit), for `value_parser`.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        Ok(s) => Err(format!("must be a positive number, got {s}")),
        Err(e) => Err(e.to_string()),
    }
}

/// A duration in seconds from `5ms`, `250us`, `1.5s`, `2ns` or a bare number of seconds.
pub fn duration_s(text: &str) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .find(|c: char| c.is_ascii_alphabetic() || c == 'µ')
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let scale = match unit {
        "" | "s" => 1.0,
        "ms" => 1e-3,
        "us" | "µs" => 1e-6,
        "ns" => 1e-9,
        other => {
            return Err(format!(
                "unknown unit `{other}` (hint: use s, ms, us or ns)"
            ));
        }
    };
    match number.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v * scale),
        Ok(v) => Err(format!("must be a duration >= 0, got {v}")),
        Err(_) => Err(format!("`{text}` is not a duration (e.g. 5ms, 0.5s, 0)")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_parse_with_their_units() {
        for (text, seconds) in [
            ("5ms", 5e-3),
            ("0", 0.0),
            ("1.5s", 1.5),
            ("250us", 250e-6),
            ("250µs", 250e-6),
            ("2ns", 2e-9),
            ("0.01", 0.01),
        ] {
            let got = duration_s(text).unwrap();
            assert!((got - seconds).abs() < 1e-15, "{text}: {got}");
        }
        for bad in ["-1ms", "5 min", "ms", "fast", "5h"] {
            assert!(duration_s(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn overrides_are_validated_and_named_as_set_on_the_command_line() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/c1-goal.toml");
        let quick = Overrides {
            latency: Some(0.005),
            loss: Some(0.1),
            ..Overrides::default()
        };
        let s = quick.load(Path::new(path)).unwrap();
        let comm = s.comm.expect("the flags create [comm]");
        assert_eq!(comm.command.as_ref().unwrap().latency_s, 0.005);
        assert_eq!(comm.beacon.as_ref().unwrap().loss, 0.1);
        let impossible = Overrides {
            loss: Some(1.5),
            ..Overrides::default()
        };
        let message = impossible.load(Path::new(path)).unwrap_err().to_string();
        assert!(
            message.contains("comm.command.loss") && message.contains("set on the command line"),
            "{message}"
        );
    }
}
