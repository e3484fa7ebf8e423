//! The statistics of every element of the link model, measured over many messages on one
//! link and checked against the setting: loss within a binomial bound, delays inside
//! their support with the right centre, bursts as long as the chain says, the rate, the
//! windows and the order of delivery.

use swarm_network::link::LinkSetup;
use swarm_network::{Ends, Fate, LinkState};
use swarm_schemas::scenario::comm::{
    Blackout, Burst, ChannelName, Jitter, Link as LinkSpec, Override, RangeLoss,
};

const PERIOD_NS: u64 = 2_000_000;
const SEED: u64 = 7;
const ENDS: Ends = Ends { from: 3, to: None };

fn link_with(
    spec: LinkSpec,
    overrides: &[Override],
    blackouts: &[Blackout],
    seed: u64,
) -> LinkState {
    LinkState::new(LinkSetup {
        channel: ChannelName::Command,
        ends: ENDS,
        spec: Some(&spec),
        overrides,
        blackouts,
        group_of: &|_| None,
        rng: LinkState::stream(seed, 0, 0, ENDS),
    })
}

fn link(spec: LinkSpec) -> LinkState {
    link_with(spec, &[], &[], SEED)
}

/// The fates of `n` messages sent one control period apart, `distance_m` apart.
fn fates(link: &mut LinkState, n: u64, distance_m: Option<f64>) -> Vec<(u64, Fate)> {
    (0..n)
        .map(|k| (k * PERIOD_NS, link.send(k * PERIOD_NS, distance_m, 10.0)))
        .collect()
}

fn lost_share(fates: &[(u64, Fate)]) -> f64 {
    fates.iter().filter(|(_, f)| *f == Fate::Lost).count() as f64 / fates.len() as f64
}

/// |measured − p| within 5 standard deviations of a binomial share of n.
fn assert_share(measured: f64, p: f64, n: usize, what: &str) {
    let sigma = (p * (1.0 - p) / n as f64).sqrt();
    assert!(
        (measured - p).abs() <= 5.0 * sigma + 1e-12,
        "{what}: measured {measured:.4}, expected {p:.4} ± {:.4}",
        5.0 * sigma
    );
}

fn delays_s(fates: &[(u64, Fate)]) -> Vec<f64> {
    fates
        .iter()
        .filter_map(|&(sent, f)| match f {
            Fate::Delivered(at) => Some((at - sent) as f64 * 1e-9),
            _ => None,
        })
        .collect()
}

#[test]
fn bernoulli_loss_matches_its_probability() {
    for p in [0.01, 0.1, 0.5] {
        let f = fates(
            &mut link(LinkSpec {
                loss: p,
                ..LinkSpec::default()
            }),
            20_000,
            None,
        );
        assert_share(lost_share(&f), p, f.len(), &format!("loss {p}"));
    }
}

#[test]
fn fixed_latency_delays_every_message_exactly() {
    let spec = LinkSpec {
        latency_s: 0.005,
        ..LinkSpec::default()
    };
    for (sent, fate) in fates(&mut link(spec), 1_000, None) {
        assert_eq!(fate, Fate::Delivered(sent + 5_000_000));
    }
}

#[test]
fn uniform_jitter_stays_in_its_interval_and_keeps_fifo_order() {
    let spec = LinkSpec {
        latency_s: 0.001,
        jitter: Some(Jitter::Uniform { width_s: 0.004 }),
        ..LinkSpec::default()
    };
    let f = fates(&mut link(spec.clone()), 20_000, None);
    let mut last = 0;
    for &(_, fate) in &f {
        let Fate::Delivered(at) = fate else {
            panic!("no loss is set")
        };
        assert!(at >= last, "FIFO: delivered at {at} after {last}");
        last = at;
    }
    // Without FIFO the raw delays are the model's: uniform on [1, 5] ms, mean 3 ms.
    let raw = delays_s(&fates(
        &mut link(LinkSpec {
            reorder: true,
            ..spec
        }),
        20_000,
        None,
    ));
    assert!(
        raw.iter()
            .all(|d| (0.001 - 1e-9..=0.005 + 1e-9).contains(d))
    );
    let mean = raw.iter().sum::<f64>() / raw.len() as f64;
    // σ of U(0, 4 ms) is 1.15 ms; 5σ/√n ≈ 0.04 ms.
    assert!((mean - 0.003).abs() < 4e-5, "mean delay {mean}");
    let overtaken = raw
        .windows(2)
        .filter(|w| w[1] + PERIOD_NS as f64 * 1e-9 < w[0])
        .count();
    assert!(
        overtaken > 0,
        "with reorder, a fast message overtakes a slow one"
    );
}

#[test]
fn log_normal_jitter_has_its_median_and_a_heavy_tail() {
    let spec = LinkSpec {
        jitter: Some(Jitter::LogNormal {
            median_s: 0.002,
            sigma: 1.0,
        }),
        reorder: true,
        ..LinkSpec::default()
    };
    let mut d = delays_s(&fates(&mut link(spec), 20_000, None));
    d.sort_by(f64::total_cmp);
    let median = d[d.len() / 2];
    assert!((median / 0.002 - 1.0).abs() < 0.05, "median {median}");
    // P(X > median · e^{2σ}) = P(Z > 2) ≈ 2.3 %: a tail a uniform jitter never has.
    let beyond = 0.002 * 2f64.exp();
    let tail = d.iter().filter(|&&x| x > beyond).count();
    let share = tail as f64 / d.len() as f64;
    assert_share(share, 0.02275, d.len(), "log-normal tail beyond median·e²");
}

#[test]
fn pareto_jitter_is_never_below_its_scale() {
    let spec = LinkSpec {
        jitter: Some(Jitter::Pareto {
            scale_s: 0.001,
            shape: 2.0,
        }),
        reorder: true,
        ..LinkSpec::default()
    };
    let d = delays_s(&fates(&mut link(spec), 20_000, None));
    assert!(d.iter().all(|&x| x >= 0.001 - 1e-9));
    // P(X > 2 x_m) = 2^-α = 1/4.
    let share = d.iter().filter(|&&x| x > 0.002).count() as f64 / d.len() as f64;
    assert_share(share, 0.25, d.len(), "Pareto tail beyond 2 x_m");
}

#[test]
fn gilbert_elliott_loss_comes_in_bursts_of_the_chains_length() {
    let (g2b, b2g) = (0.02, 0.25);
    let spec = LinkSpec {
        burst: Some(Burst {
            good_to_bad: g2b,
            bad_to_good: b2g,
            loss_bad: 1.0,
        }),
        ..LinkSpec::default()
    };
    let f = fates(&mut link(spec), 200_000, None);
    let lost: Vec<bool> = f.iter().map(|(_, x)| *x == Fate::Lost).collect();
    // Stationary share of the bad state: g2b / (g2b + b2g).
    let share = lost.iter().filter(|&&l| l).count() as f64 / lost.len() as f64;
    let expected = g2b / (g2b + b2g);
    assert!(
        (share / expected - 1.0).abs() < 0.1,
        "loss {share:.4} vs {expected:.4}"
    );
    // Bursts last 1 / b2g messages on average (geometric).
    let bursts = lost.windows(2).filter(|w| !w[0] && w[1]).count();
    let mean_burst = lost.iter().filter(|&&l| l).count() as f64 / bursts as f64;
    assert!(
        (mean_burst * b2g - 1.0).abs() < 0.1,
        "mean burst {mean_burst:.2}"
    );
}

#[test]
fn rate_carries_one_message_per_interval() {
    let spec = LinkSpec {
        rate_hz: Some(50.0),
        ..LinkSpec::default()
    };
    let f = fates(&mut link(spec), 1_000, None);
    let carried: Vec<u64> = f
        .iter()
        .filter(|(_, x)| matches!(x, Fate::Delivered(_)))
        .map(|(sent, _)| *sent)
        .collect();
    assert_eq!(carried.len(), 100, "500 Hz sends through a 50 Hz link");
    assert!(carried.windows(2).all(|w| w[1] - w[0] == 20_000_000));
}

#[test]
fn range_loss_rises_towards_the_sensing_radius() {
    let spec = LinkSpec {
        range_loss: Some(RangeLoss {
            at_edge: 0.5,
            exponent: 2.0,
        }),
        ..LinkSpec::default()
    };
    let near = fates(&mut link(spec.clone()), 20_000, Some(0.0));
    assert_eq!(lost_share(&near), 0.0);
    let half = fates(&mut link(spec.clone()), 20_000, Some(5.0));
    assert_share(lost_share(&half), 0.125, half.len(), "range loss at r/2");
    let edge = fates(&mut link(spec), 20_000, Some(10.0));
    assert_share(lost_share(&edge), 0.5, edge.len(), "range loss at r");
}

#[test]
fn blackouts_and_overrides_act_only_on_their_links_and_windows() {
    let blackout = Blackout {
        vehicles: vec![3],
        from_s: 1.0,
        to_s: Some(2.0),
        ..Blackout::default()
    };
    let slow = Override {
        vehicles: vec![3],
        from_s: 3.0,
        latency_s: Some(0.05),
        ..Override::default()
    };
    let other = Override {
        vehicles: vec![4],
        latency_s: Some(1.0),
        ..Override::default()
    };
    let mut l = link_with(LinkSpec::default(), &[slow, other], &[blackout], SEED);
    for (sent, fate) in fates(&mut l, 2_500, None) {
        let t = sent as f64 * 1e-9;
        let expected = if (1.0..2.0).contains(&t) {
            Fate::Blackout
        } else if t >= 3.0 {
            Fate::Delivered(sent + 50_000_000)
        } else {
            Fate::Delivered(sent)
        };
        assert_eq!(fate, expected, "t = {t}");
    }
}

#[test]
fn a_link_repeats_its_fates_for_a_seed_and_changes_with_it() {
    let spec = LinkSpec {
        loss: 0.3,
        jitter: Some(Jitter::Uniform { width_s: 0.01 }),
        ..LinkSpec::default()
    };
    let run = |seed| fates(&mut link_with(spec.clone(), &[], &[], seed), 1_000, None);
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}
