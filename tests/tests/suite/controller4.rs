//! Controller 4 (thesis §4.5) on its shipped scenarios, in-process: adaptive leader–follower
//! quadrotors under unknown, varying mass and inertia and the disturbances of (4.160)/(4.163)
//! meet the formation claims of Theorem 4.4 (no pair inside the safety distance, final
//! errors within the files' tolerances, no follower beyond its leader's sensing radius),
//! with every adaptive estimate bounded and inside its projection interval at every tick.

use crate::controller3::assert_meets_claims_with_bounded_estimates;

#[test]
fn c4_one_leader_flies_its_ellipse_of_twelve_with_bounded_estimates() {
    assert_meets_claims_with_bounded_estimates("c4-one-leader");
}

#[test]
fn c4_four_leaders_fly_their_four_shapes_with_bounded_estimates() {
    assert_meets_claims_with_bounded_estimates("c4-four-leaders");
}
