use super::*;
use crate::{RunId, Services, create_node, remove_run_resources};

#[test]
fn strategies_parse_and_print_back() {
    for text in ["event", "yield", "spin:20us", "spin:1ms"] {
        assert_eq!(WaitStrategy::parse(text).unwrap().to_string(), text);
    }
    assert_eq!(
        WaitStrategy::parse("spin"),
        Ok(WaitStrategy::Spin {
            budget: DEFAULT_SPIN
        })
    );
    for bad in ["busy", "spin:", "spin:fast", "spin:1s", "event:1ms"] {
        assert!(WaitStrategy::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn every_strategy_returns_what_is_ready_and_times_out_without_it() {
    let run = RunId::generate();
    {
        let node = create_node(&run, "world").unwrap();
        let services = Services::open(&node, &run, 1).unwrap();
        let listener = services.command_ready_listener().unwrap();
        // A budget and a timeout far longer than four polls take even on a loaded
        // machine: a polling strategy returns at the fourth, long before either.
        let strategies = [
            WaitStrategy::Event,
            WaitStrategy::Spin {
                budget: Duration::from_secs(5),
            },
            WaitStrategy::Yield,
        ];
        for strategy in strategies {
            let short = Duration::from_millis(2);
            assert!(!strategy.wait(&listener, short, || false).unwrap());
            let mut polls = 0;
            let timeout = match strategy {
                WaitStrategy::Event => short,
                _ => Duration::from_secs(10),
            };
            let came = strategy.wait(&listener, timeout, || {
                polls += 1;
                polls > 3
            });
            // Only a polling strategy looks before the timeout.
            assert_eq!(came.unwrap(), strategy != WaitStrategy::Event, "{strategy}");
            let looked = if strategy == WaitStrategy::Event {
                0
            } else {
                4
            };
            assert_eq!(polls, looked, "{strategy}");
        }
    }
    remove_run_resources(&run).unwrap();
}
