use super::*;
use crate::integrator::rk4_step;

#[test]
fn constant_force_gives_the_exact_parabola() {
    let (mass, h, steps) = (0.5, 1e-3, 3_000);
    let force = Vector3::new(0.4, -0.2, -1.0);
    let start = PointMassState {
        position: Vector3::new(1.0, 2.0, -3.0),
        velocity: Vector3::new(0.5, 0.0, -0.25),
    };
    let mut state = start;
    for k in 0..steps {
        state = rk4_step(&state, k as f64 * h, h, |_, x| {
            rates(x, &force, mass, &Vector3::zeros())
        });
    }
    let t = steps as f64 * h;
    let a = force / mass;
    let position = start.position + start.velocity * t + a * (0.5 * t * t);
    let velocity = start.velocity + a * t;
    // Only rounding separates RK4 from the parabola; observed 5e-13.
    assert!((state.position - position).norm() < 1e-11);
    assert!((state.velocity - velocity).norm() < 1e-11);
}
