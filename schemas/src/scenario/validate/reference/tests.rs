use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

const ELLIPSE: &str = "formation = { kind = \"ellipse\", semi_x_m = 5.0, semi_y_m = 5.0 }";

fn random_formation(area: &str, spacing: &str) -> String {
    let random =
        format!("formation = {{ kind = \"random\", area_m = {area}, min_spacing_m = {spacing} }}");
    C1_GOAL.replace(ELLIPSE, &random)
}

#[test]
fn a_random_formation_is_seeded_spaced_centred_and_not_the_starts_draw() {
    let text = random_formation("[12.0, 8.0]", "2.5");
    let s = Scenario::parse(&text, "random.toml").unwrap();
    let offsets = |s: &Scenario| -> Vec<[f64; 3]> {
        (0..12)
            .map(|i| s.reference.formation.offset(i, 12, s.seed))
            .collect()
    };
    let drawn = offsets(&s);
    assert_eq!(drawn, offsets(&s), "the same seed, the same formation");
    for (i, a) in drawn.iter().enumerate() {
        assert!(
            a[0].abs() <= 6.0 && a[1].abs() <= 4.0 && a[2] == 0.0,
            "centred on the base point: {a:?}"
        );
        for b in &drawn[i + 1..] {
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) >= 2.5);
        }
    }
    let other = Scenario::parse(&text.replace("seed = 1", "seed = 2"), "random.toml").unwrap();
    assert_ne!(drawn, offsets(&other), "another seed, another formation");
    // Random starts over the same rectangle draw from another stream.
    let starts =
        crate::scenario::fleet::random_starts(&[12.0, 8.0], &[-6.0, -4.0, 0.0], 2.5, 12, s.seed);
    assert_ne!(starts, drawn);
}

#[test]
fn a_random_formation_out_of_range_or_too_tight_is_located() {
    let text = random_formation("[12.0, 2500.0]", "0.2");
    let p = problems(&text);
    let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "reference.formation.area_m.1",
            "reference.formation.min_spacing_m"
        ],
        "{p:?}"
    );
    assert!(p[0].message.contains("[0, 2000] m"), "{}", p[0].message);
    assert!(
        p[1].message.contains("safety radius 0.3 m"),
        "{}",
        p[1].message
    );
    let line = text.lines().position(|l| l.contains("\"random\"")).unwrap() + 1;
    assert!(
        p.iter().all(|p| p.location.map(|(l, _)| l) == Some(line)),
        "{p:?}"
    );
}

#[test]
fn a_random_formation_that_cannot_fit_is_refused_with_a_hint() {
    // Twelve 1.5 m apart in 2 m × 2 m: the densest packing holds 6.
    let p = problems(&random_formation("[2.0, 2.0]", "1.5"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.formation.min_spacing_m");
    assert!(
        p[0].message.contains("densest packing holds 6"),
        "{}",
        p[0].message
    );
    // 4 m × 4 m passes the packing bound but random placement finds no room.
    let p = problems(&random_formation("[4.0, 4.0]", "1.5"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.formation");
    assert!(p[0].message.contains("found room for"), "{}", p[0].message);
}

#[test]
fn groups_draw_their_random_follower_formations_apart() {
    let text = grouped().replace(
            "[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 3.0\nsemi_y_m = 3.0",
            "[reference.followers.formation]\nkind = \"random\"\narea_m = [6.0, 6.0]\nmin_spacing_m = 1.5\nclear_of_base = true",
        );
    // c1-goal refuses groups (only c4 and c5 fly them); nothing else is wrong.
    assert_eq!(group_problems(&text), []);
    let s = unvalidated(&text);
    let followers = s.reference.followers.as_ref().unwrap();
    let shape = |g: usize| -> Vec<[f64; 3]> {
        let group = &s.fleet.groups[g];
        (0..group.followers.len())
            .map(|k| followers.offset(g, group, k, s.seed))
            .collect()
    };
    assert_ne!(shape(0), shape(1), "each group its own draw");
    assert_ne!(shape(1), shape(2));
    // Kept clear of the leader at the base point: every follower 1.5 m from it.
    let near = (0..3)
        .flat_map(shape)
        .map(|o| o[0].hypot(o[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(near >= 1.5, "{near}");
    let leaders: Vec<[f64; 3]> = s.reference.formation.random_offsets(3, s.seed);
    assert!(leaders.is_empty(), "the leaders' ellipse is not random");
    // Too many followers for the area: refused once, at the shared formation.
    let p = group_problems(&text.replace("area_m = [6.0, 6.0]", "area_m = [0.5, 0.5]"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.followers.formation.min_spacing_m");
}

#[test]
fn an_ellipse_with_jitter_moves_each_offset_within_it_by_its_own_seeded_draw() {
    let jittered =
        "formation = { kind = \"ellipse\", semi_x_m = 5.0, semi_y_m = 5.0, jitter_m = 0.4 }";
    let plain = Scenario::parse(C1_GOAL, "plain.toml").unwrap();
    let s = Scenario::parse(&C1_GOAL.replace(ELLIPSE, jittered), "jitter.toml").unwrap();
    let other = Scenario::parse(
        &C1_GOAL
            .replace(ELLIPSE, jittered)
            .replace("seed = 1", "seed = 2"),
        "jitter.toml",
    )
    .unwrap();
    for i in 0..12 {
        let thesis = plain.reference.formation.offset(i, 12, plain.seed);
        let a = s.reference.formation.offset(i, 12, s.seed);
        let moved = (a[0] - thesis[0]).hypot(a[1] - thesis[1]);
        assert!(
            moved > 0.0 && moved <= 0.4 && a[2] == 0.0,
            "{i}: {a:?} vs {thesis:?}"
        );
        assert_ne!(a, other.reference.formation.offset(i, 12, other.seed));
    }
    // Without jitter the thesis's (4.36) exactly, and the field is not written back.
    let angle = 3.0 * std::f64::consts::TAU / 12.0;
    assert_eq!(
        plain.reference.formation.offset(3, 12, 1),
        [5.0 * angle.sin(), 5.0 * angle.cos(), 0.0]
    );
    let written = serde_json::to_string(&plain.reference.formation).unwrap();
    assert!(!written.contains("jitter"), "{written}");
    let p = problems(&C1_GOAL.replace(ELLIPSE, &jittered.replace("0.4", "-1.0")));
    assert_eq!(p[0].key, "reference.formation.jitter_m", "{p:?}");
    // Twelve on a 0.5 m circle are 0.26 m apart: a jitter that brings two inside the
    // safety radius is refused; the same circle without jitter is the file's choice.
    let small = jittered.replace("5.0", "0.5").replace("0.4", "0.2");
    let p = problems(&C1_GOAL.replace(ELLIPSE, &small));
    assert_eq!(p[0].key, "reference.formation.jitter_m", "{p:?}");
    assert!(p[0].message.contains("inside the safety radius"), "{p:?}");
    let unjittered = small.replace(", jitter_m = 0.2", "");
    assert!(Scenario::parse(&C1_GOAL.replace(ELLIPSE, &unjittered), "e.toml").is_ok());
}
