//! Tests of module `margin`: the bisection's midpoints and the margin in words; the search itself is flown in the suite (`tests/tests/suite/margin.rs`).

use super::*;

#[test]
fn a_midpoint_lies_on_the_resolutions_grid_strictly_inside_the_bracket() {
    // 2 ms steps from 0: the middle of (0, 50 ms) is 25 ms, snapped to 26 ms.
    let mid = midpoint(0.0, 0.05, 0.0, 0.002).unwrap();
    assert!(
        (mid - 0.026).abs() < 1e-12 || (mid - 0.024).abs() < 1e-12,
        "{mid}"
    );
    // A bracket of one step holds no grid value; one of two steps holds its middle.
    assert_eq!(midpoint(0.008, 0.010, 0.0, 0.002), None);
    let mid = midpoint(0.008, 0.012, 0.0, 0.002).unwrap();
    assert!((mid - 0.010).abs() < 1e-12, "{mid}");
    // A grid from another origin, and a midpoint that rounds onto an end moves inside.
    let mid = midpoint(0.1, 0.4, 0.1, 0.1).unwrap();
    assert!(
        mid > 0.1 && mid < 0.4 && ((mid - 0.1) / 0.1 - ((mid - 0.1) / 0.1).round()).abs() < 1e-9
    );
    // Bisection from (0, 200 ms) at 2 ms ends in at most 7 midpoints.
    let (mut low, mut high, mut steps) = (0.0, 0.2, 0);
    while let Some(m) = midpoint(low, high, 0.0, 0.002) {
        if m < 0.0731 {
            low = m
        } else {
            high = m
        }
        steps += 1;
    }
    assert!(
        steps <= 7 && high - low <= 0.002 + 1e-12,
        "{steps} steps, [{low}, {high}]"
    );
    assert!(low <= 0.0731 && high > 0.0731);
}

#[test]
fn the_margin_in_words() {
    let mut m = Margin {
        scenario: "s".into(),
        varied: Varied::Latency,
        links: vec![Channel::Command],
        range: (0.0, 0.2),
        resolution: 0.002,
        seeds: vec![1],
        margin: Some(0.008),
        first_failing: Some(0.01),
        passing: None,
        probes: Vec::new(),
        runs: 0,
    };
    assert_eq!(m.describe(), "8 ms [10 ms]");
    m.first_failing = None;
    assert_eq!(m.describe(), "≥ 8 ms");
    m.margin = None;
    m.first_failing = Some(0.0);
    assert_eq!(m.describe(), "none: 0 ms fails");
    m.varied = Varied::Loss;
    m.margin = Some(0.35);
    m.first_failing = Some(0.36);
    assert_eq!(m.describe(), "0.35 [0.36]");
    assert_eq!(Varied::from_name("jitter"), Some(Varied::Jitter));
    assert_eq!(Varied::from_name("delay"), None);
}
