//! `swarm margin`: its arguments and handler over `swarm_experiments::margin`.

use std::io::Write;
use std::path::PathBuf;

use swarm_experiments::grid;
use swarm_experiments::margin::{self, Margin, MarginError, MarginRequest, Varied};
use swarm_schemas::channel::Channel;
use swarm_supervisor::exit_codes;
use swarm_supervisor::overrides::{Overrides, channel_parser, duration_s};

use crate::sweep::RunsArgs;

#[derive(Debug, clap::Args)]
pub struct MarginArgs {
    /// The scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// The setting to vary on every link of the `--links` channels.
    #[arg(long, value_name = "SETTING", default_value = "latency",
          value_parser = clap::builder::PossibleValuesParser::new(Varied::ALL.map(Varied::name)))]
    pub vary: String,
    /// The channels whose links are varied [default: command,beacon]; `own_state`,
    /// `neighbour_state` vary the delay of what the agents perceive.
    #[arg(long, value_name = "CHANNEL,...", value_delimiter = ',', value_parser = channel_parser())]
    pub links: Vec<Channel>,
    /// Search each channel on its own (the others as the scenario has them) and rank them,
    /// the one with the smallest margin first; each search's margin.json in DIR/<channel>/.
    #[arg(long, conflicts_with = "links")]
    pub per_channel: bool,
    /// The range searched, LOW,HIGH: durations for latency and jitter (a bare number is
    /// seconds) [default: 0,200ms], probabilities for loss [default: 0,1].
    #[arg(long, value_name = "LOW,HIGH")]
    pub range: Option<String>,
    /// Stop when the bracket is this narrow: a duration, or a probability for loss
    /// [default: the scenario's control period for latency and jitter (a message takes
    /// effect at the next control tick, so finer steps change nothing), 0.01 for loss].
    #[arg(long, value_name = "STEP")]
    pub resolution: Option<String>,
    /// Latency of the varied links while another setting varies [default: the scenario's].
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub latency: Option<f64>,
    /// Jitter width of the varied links while another setting varies.
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub jitter: Option<f64>,
    /// Loss of the varied links while another setting varies, e.g. `--loss 0.1` for the
    /// latency margin at 10 % loss.
    #[arg(long, value_name = "P", value_parser = probability)]
    pub loss: Option<f64>,
    /// The seeds every value is run with, the runs' duration, the runs at once.
    #[command(flatten)]
    pub runs: RunsArgs,
    /// Directory for margin.json [default: out/margin/<scenario name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// One probability in [0, 1].
fn probability(text: &str) -> Result<f64, String> {
    match grid::probability_list(text)?.0.as_slice() {
        [p] => Ok(*p),
        _ => Err(format!("`{text}` is not one probability")),
    }
}

/// Parses `text` as one value of `varied`'s kind.
fn value(varied: Varied, text: &str) -> anyhow::Result<f64> {
    let levels = match varied {
        Varied::Latency | Varied::Jitter => grid::duration_list(text),
        Varied::Loss => grid::probability_list(text),
    };
    match levels.map_err(anyhow::Error::msg)?.0.as_slice() {
        [v] => Ok(*v),
        _ => anyhow::bail!("`{text}` is not one value"),
    }
}

pub(crate) fn margin(args: MarginArgs) -> anyhow::Result<i32> {
    match search(args) {
        // A reader that stopped reading (`| head`) is not an error of the search.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(exit_codes::OK)
        }
        outcome => outcome,
    }
}

fn search(args: MarginArgs) -> anyhow::Result<i32> {
    let varied = Varied::from_name(&args.vary).expect("one of the names offered");
    let range = match &args.range {
        None => varied.default_range(),
        Some(text) => match text.split_once(',') {
            Some((low, high)) => (value(varied, low)?, value(varied, high)?),
            None => anyhow::bail!("--range {text}: give LOW,HIGH, e.g. 0,100ms"),
        },
    };
    let scenario = Overrides::default().load(&args.scenario)?;
    let resolution = match &args.resolution {
        Some(text) => value(varied, text)?,
        None => match varied {
            Varied::Latency | Varied::Jitter => scenario.timing.control_period_s,
            Varied::Loss => 0.01,
        },
    };
    let jobs = args.runs.jobs();
    let request = |links: Vec<Channel>, out: Option<PathBuf>| MarginRequest {
        scenario: args.scenario.clone(),
        varied,
        links,
        latency_s: args.latency,
        jitter_s: args.jitter,
        loss: args.loss,
        seeds: args.runs.seeds.clone().map(|s| s.0),
        range,
        resolution,
        duration_s: args.runs.duration,
        jobs,
        out,
    };
    let mut stdout = std::io::stdout().lock();
    if !args.per_channel {
        let (found, dir) = margin::search(&request(args.links.clone(), args.out.clone()))?;
        write_margin(&mut stdout, &found)?;
        writeln!(stdout, "  wrote {}", dir.join("margin.json").display())?;
        return Ok(exit_codes::OK);
    }
    let base = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/margin").join(&scenario.name));
    let channels = Channel::ALL.into_iter().filter(|c| match c {
        Channel::Beacon => !scenario.fleet.groups.is_empty(),
        Channel::NeighbourState => scenario.fleet.count > 1,
        Channel::Command | Channel::OwnState => true,
    });
    let mut found = Vec::new();
    for channel in channels {
        match margin::search(&request(vec![channel], Some(base.join(channel.name())))) {
            Ok((m, _)) => {
                write_margin(&mut stdout, &m)?;
                found.push(m);
            }
            // A channel the scenario refuses the range on (a delay-aware filter's bounds)
            // is reported and left out of the ranking; the others go on.
            Err(e @ MarginError::Value { .. }) => {
                let why = swarm_supervisor::error_chain::chain(&e);
                writeln!(stdout, "{} left out: {why}", channel.name())?;
            }
            Err(e) => return Err(e.into()),
        }
    }
    if found.is_empty() {
        anyhow::bail!("no channel admits the range: every search was refused");
    }
    // The smallest margin first; none (the low end fails) before any.
    found.sort_by(|a, b| {
        let key = |m: &Margin| m.margin.unwrap_or(-1.0);
        key(a).total_cmp(&key(b))
    });
    writeln!(
        stdout,
        "most sensitive first: {}",
        found
            .iter()
            .map(|m| format!("{} {}", m.links[0].name(), m.describe()))
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    writeln!(stdout, "  wrote {}/<channel>/margin.json", base.display())?;
    Ok(exit_codes::OK)
}

/// The search's outcome in a few lines.
fn write_margin(out: &mut impl Write, m: &Margin) -> std::io::Result<()> {
    let links: Vec<&str> = m.links.iter().map(|c| c.name()).collect();
    let seeds = m.seeds.len();
    writeln!(
        out,
        "{} margin of {} on {} ({} seed{}, resolution {}): {}",
        m.varied.name(),
        m.scenario,
        links.join(","),
        seeds,
        if seeds == 1 { "" } else { "s" },
        m.varied.show(m.resolution),
        m.describe()
    )?;
    if let Some(p) = m.passing {
        writeln!(
            out,
            "  at the margin: {} distinct outcome{} of {seeds} seed{} all ok (95 % interval {:.1}–{:.1} %)",
            p.runs,
            if p.runs == 1 { "" } else { "s" },
            if seeds == 1 { "" } else { "s" },
            100.0 * p.lower_95,
            100.0 * p.upper_95
        )?;
    }
    if let Some(f) = m.first_failing
        && let Some(probe) = m.probes.iter().find(|p| p.value == f)
        && let Some(run) = probe.runs.iter().find(|r| !r.ok)
    {
        let why = if run.crashed > 0 {
            format!("{} vehicle(s) crashed or diverged", run.crashed)
        } else if run.collisions > 0 {
            format!("{} collision(s)", run.collisions)
        } else {
            format!("final error {:.3} m beyond expect", run.final_error_max_m)
        };
        writeln!(
            out,
            "  at {}: seed {} fails, {why}",
            m.varied.show(f),
            run.seed
        )?;
    }
    let probes: Vec<String> = m
        .probes
        .iter()
        .map(|p| {
            format!(
                "{} {}",
                m.varied.show(p.value),
                if p.passed { "ok" } else { "fails" }
            )
        })
        .collect();
    writeln!(out, "  {} runs; probes: {}", m.runs, probes.join(", "))
}
