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
    let states = Overrides {
        latency: Some(0.02),
        links: vec![Channel::NeighbourState],
        ..Overrides::default()
    };
    let comm = states.load(Path::new(path)).unwrap().comm.unwrap();
    assert_eq!(comm.neighbour_state.unwrap().latency_s, 0.02);
    assert!(comm.command.is_none() && comm.beacon.is_none());
    let perfect = Overrides {
        links: vec![Channel::OwnState],
        ..Overrides::default()
    };
    let comm = perfect.load(Path::new(path)).unwrap().comm.unwrap();
    assert_eq!(comm.own_state, Some(Link::default()));
}
