//! Command lines clap accepts and refuses, and the handlers' small helpers.

use crate::app::Cli;
use clap::Parser;

fn parses(line: &str) -> bool {
    Cli::try_parse_from(line.split_whitespace()).is_ok()
}

#[test]
fn command_lines() {
    let valid = [
        "swarm run s.toml",
        "swarm run s.toml --out dir --duration 2.5 --seed 7",
        "swarm run s.toml --clock realtime --speed 2",
        "swarm run s.toml --in-process",
        "swarm run s.toml --manual-agent 3 --manual-agent 4 --deadline 5",
        "swarm run s.toml --record none",
        "swarm run s.toml --record /frame,tf,scene --tf-rate 10",
        "swarm run s.toml --record all --tf-rate 0.5",
        "swarm run s.toml --sample-rate 50 --tf-rate 25",
        "swarm run s.toml --full-rate --record frame,telemetry",
        "swarm bench --clock realtime",
        "swarm bench --clock realtime --vehicles 2 --seconds 3 --speed 0.5 --rt-priority 10",
        "swarm run s.toml --restart-agents",
        "swarm run s.toml --restart-agents 5 --duration 3",
        "swarm check a.toml b.toml",
        "swarm world --run r1 --scenario s.toml --clock realtime --speed 0.5",
        "swarm agent --run r1 --id 3 --scenario s.toml",
        "swarm sweep s.toml",
        "swarm sweep s.toml --latency 0,2ms,5ms --jitter 0,1ms --loss 0,0.1 --seeds 1-10",
        "swarm sweep s.toml --seeds 1,4,7 --duration 2 --jobs 2 --out dir --shard 1/3",
        "swarm sweep s.toml --processes --latency 5ms",
        "swarm sweep merge a b --out c",
        "swarm recover out/run.mcap",
        "swarm recover out/run.mcap --out fixed.mcap",
        "swarm report out/c1-goal",
        "swarm report out/c1-goal/run.mcap --out figures",
        "swarm clean",
        "swarm clean --dry-run",
        "swarm verify out/c1-goal",
        "swarm verify out/c1-goal/run.mcap",
        "swarm replay out/c1-goal --agent 3",
        "swarm replay out/c1-goal/run.mcap --agent 0 --scenario s.toml",
        "swarm replay out/c1-goal",
        "swarm replay out/c1-goal --speed 2 --from 1 --to 3 --loop --wait",
    ];
    let invalid = [
        "swarm",
        "swarm run",
        "swarm run s.toml --duration -1",
        "swarm run s.toml --duration nan",
        "swarm run s.toml --clock sometimes",
        "swarm run s.toml --in-process --manual-agent 2",
        "swarm run s.toml --in-process --restart-agents",
        "swarm run s.toml --restart-agents -1",
        "swarm run s.toml --in-process --speed 2",
        "swarm run s.toml --record /frame,/nothing",
        "swarm run s.toml --record frame,",
        "swarm run s.toml --tf-rate 0",
        "swarm run s.toml --in-process --record none",
        "swarm run s.toml --sample-rate 0",
        "swarm run s.toml --full-rate --sample-rate 50",
        "swarm run s.toml --full-rate --tf-rate 10",
        "swarm run s.toml --in-process --full-rate",
        "swarm bench --clock realtime --seconds 0",
        "swarm bench --clock realtime --seconds 2 --ticks 100",
        "swarm bench --rt-priority 0",
        "swarm bench --vehicles 0",
        "swarm bench --clock realtime --vehicles 2,0",
        "swarm check",
        "swarm agent --run r1 --scenario s.toml",
        "swarm agent --run r1 --id -1 --scenario s.toml",
        "swarm sweep",
        "swarm sweep s.toml --latency 0,,5ms",
        "swarm sweep s.toml --latency 5min",
        "swarm sweep s.toml --loss 0,1.5",
        "swarm sweep s.toml --seeds 5-3",
        "swarm sweep s.toml --shard 2/2",
        "swarm sweep s.toml --shard 2",
        "swarm sweep s.toml --jobs 0",
        "swarm sweep s.toml --processes --jobs 2",
        "swarm sweep merge",
        "swarm sweep merge a --latency 5ms",
        "swarm recover",
        "swarm report",
        "swarm report a b",
        "swarm report out --out",
        "swarm clean out/run.mcap",
        "swarm verify",
        "swarm verify a b",
        "swarm replay",
        "swarm replay out/c1-goal --agent 1 --speed 2",
        "swarm replay out/c1-goal --from -1",
        "swarm replay out/c1-goal --speed 0",
        "swarm replay out/c1-goal --agent -1",
        "swarm replay out/c1-goal --scenario s.toml",
        "swarm replay out/c1-goal --agent 1 --scenario",
    ];
    for line in valid {
        assert!(parses(line), "should parse: {line}");
    }
    for line in invalid {
        assert!(!parses(line), "should be refused: {line}");
    }
}

#[test]
fn the_record_help_names_every_topic() {
    use clap::CommandFactory;
    let cli = Cli::command();
    let run = cli.find_subcommand("run").unwrap();
    let record = run
        .get_arguments()
        .find(|a| a.get_id() == "record")
        .unwrap();
    let help = record.get_long_help().unwrap().to_string();
    for topic in swarm_recorder::Topic::ALL {
        assert!(
            help.contains(topic.name()),
            "{} not in: {help}",
            topic.name()
        );
    }
}

#[test]
fn speed_factor_keeps_the_digits_that_matter() {
    use crate::terminal_summary::speed_factor;
    assert_eq!(speed_factor(241.7), "242×");
    assert_eq!(speed_factor(1.49), "1.5×");
    assert_eq!(speed_factor(0.18), "0.18×");
    assert_eq!(speed_factor(0.004), "0.004×");
}

#[test]
fn vehicle_ids_read_as_ranges() {
    use crate::terminal_summary::id_ranges;
    assert_eq!(id_ranges(&[3]), "3");
    assert_eq!(id_ranges(&[0, 1, 2, 3, 7, 9, 10]), "0–3, 7, 9–10");
    assert_eq!(id_ranges(&(0..1000).collect::<Vec<_>>()), "0–999");
}
