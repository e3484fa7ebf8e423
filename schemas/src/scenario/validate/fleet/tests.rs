use crate::scenario::fixtures::*;

#[test]
fn non_positive_mass_is_located() {
    let text = C1_GOAL.replace("mass_kg = 0.35", "mass_kg = -0.35");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.model.mass_kg");
    let line = text.lines().position(|l| l.starts_with("mass_kg")).unwrap() + 1;
    assert_eq!(p[0].location, Some((line, 11)));
    assert!(p[0].message.contains("[0.01, 100] kg"), "{p:?}");
}

#[test]
fn empty_fleet_is_rejected() {
    let text = C1_GOAL.replace("count = 12", "count = 0");
    assert_eq!(problems(&text)[0].key, "fleet.count");
}

fn random_start(area: &str, spacing: &str) -> String {
    C1_GOAL.replace(
        "kind = \"grid\"\nrows = 3\ncolumns = 4\nspacing_m = 1.5",
        &format!("kind = \"random\"\narea_m = {area}\nmin_spacing_m = {spacing}"),
    )
}

#[test]
fn random_starts_are_seeded_spaced_and_inside_their_area() {
    let text = random_start("[10.0, 6.0]", "1.5");
    let s = crate::scenario::Scenario::parse(&text, "random.toml").unwrap();
    let starts = s.start_positions();
    assert_eq!(
        starts,
        s.start_positions(),
        "the same seed, the same starts"
    );
    for (i, a) in starts.iter().enumerate() {
        assert!(
            (0.0..=10.0).contains(&a[0]) && (0.0..=6.0).contains(&a[1]),
            "{a:?}"
        );
        for b in &starts[i + 1..] {
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) >= 1.5);
        }
    }
    let other =
        crate::scenario::Scenario::parse(&text.replace("seed = 1", "seed = 2"), "random.toml")
            .unwrap();
    assert_ne!(
        starts,
        other.start_positions(),
        "another seed, other starts"
    );
}

#[test]
fn random_starts_that_cannot_fit_are_refused_with_a_hint() {
    // Twelve 1.5 m apart in 2 m × 2 m: the densest packing holds 6.
    let p = problems(&random_start("[2.0, 2.0]", "1.5"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.start.min_spacing_m");
    assert!(
        p[0].message.contains("densest packing holds 6"),
        "{}",
        p[0].message
    );
    // 4 m × 4 m passes the packing bound (15) but random placement finds no room.
    let p = problems(&random_start("[4.0, 4.0]", "1.5"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.start");
    assert!(
        p[0].message.contains("random placement found room for"),
        "{}",
        p[0].message
    );
    assert!(p[0].location.is_some());
}

#[test]
fn overlapping_starts_are_rejected() {
    let text = C1_GOAL.replace("spacing_m = 1.5", "spacing_m = 0.2");
    let p = problems(&text);
    assert!(
        p.iter()
            .any(|p| p.key == "fleet.start" && p.message.contains("safety radius")),
        "{p:?}"
    );
}

fn ring_start(radius: &str, jitter: &str) -> String {
    C1_GOAL.replace(
        "kind = \"grid\"\nrows = 3\ncolumns = 4\nspacing_m = 1.5",
        &format!(
            "kind = \"ring\"\ncentre_m = [0.0, 0.0, -5.0]\nradius_m = {radius}\njitter_m = {jitter}"
        ),
    )
}

#[test]
fn a_ring_places_every_vehicle_within_its_jitter_of_the_circle_and_the_seed_moves_them() {
    let s = crate::scenario::Scenario::parse(&ring_start("8.0", "0.5"), "ring.toml").unwrap();
    let starts = s.start_positions();
    assert_eq!(starts.len(), 12);
    for (i, p) in starts.iter().enumerate() {
        let angle = i as f64 * std::f64::consts::TAU / 12.0;
        let (x, y) = (8.0 * angle.sin(), 8.0 * angle.cos());
        let off = (p[0] - x).hypot(p[1] - y);
        assert!(off <= 0.5 && p[2] == -5.0, "vehicle {i}: {p:?}");
    }
    // Displaced, and otherwise by another seed; the first vehicles keep their draws in a
    // larger fleet.
    let plain = crate::scenario::Scenario::parse(&ring_start("8.0", "0.0"), "ring.toml").unwrap();
    assert!(
        starts
            .iter()
            .zip(plain.start_positions())
            .all(|(a, b)| a != &b)
    );
    let text = ring_start("8.0", "0.5");
    let other = crate::scenario::Scenario::parse(&text.replace("seed = 1", "seed = 2"), "r.toml");
    assert_ne!(starts, other.unwrap().start_positions());
    let more = text.replace("count = 12", "count = 13");
    let more = crate::scenario::Scenario::parse(&more, "r.toml").unwrap();
    let [dx, dy] =
        crate::scenario::fleet::jitter(0.5, 3, 1 ^ crate::scenario::fleet::RANDOM_START_DOMAIN);
    let angle = 3.0 * std::f64::consts::TAU / 13.0;
    assert_eq!(more.start_positions()[3][0], 8.0 * angle.sin() + dx);
    assert_eq!(more.start_positions()[3][1], 8.0 * angle.cos() + dy);
}

#[test]
fn a_ring_whose_jitter_brings_starts_inside_the_safety_radius_is_refused() {
    // Twelve on a 0.3 m circle are 0.16 m apart; 100 m of jitter is beyond the range.
    let p = problems(&ring_start("0.3", "0.0"));
    assert_eq!(p[0].key, "fleet.start", "{p:?}");
    assert!(p[0].message.contains("inside the safety radius"), "{p:?}");
    let p = problems(&ring_start("8.0", "101.0"));
    assert_eq!(p[0].key, "fleet.start.jitter_m", "{p:?}");
    assert!(crate::scenario::Scenario::parse(&ring_start("8.0", "0.5"), "r.toml").is_ok());
}
