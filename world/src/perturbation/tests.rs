use super::*;

#[test]
fn default_perturbation_leaves_the_body_nominal() {
    let nominal = RigidBody {
        mass: 0.35,
        inertia: Vector3::new(0.002, 0.003, 0.004),
    };
    assert_eq!(Unperturbed.at(3, 1.5).body(&nominal), nominal);
}
