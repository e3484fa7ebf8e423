use super::*;

impl Integrable for f64 {
    type Rate = f64;

    fn advanced(&self, rate: &f64, h: f64) -> f64 {
        self + rate * h
    }
}

#[test]
fn rk4_is_exact_for_a_cubic_in_time() {
    // ẋ = 3t² + 2t + 1 from x(1) = 0: x(t) = t³ + t² + t − 3.
    let x = rk4_step(&0.0, 1.0, 0.5, |t, _| 3.0 * t * t + 2.0 * t + 1.0);
    let exact = 1.5f64.powi(3) + 1.5f64.powi(2) + 1.5 - 3.0;
    assert!((x - exact).abs() < 1e-15);
}

#[test]
fn rk4_error_shrinks_with_the_fourth_power_of_the_step() {
    // ẋ = x from x(0) = 1 over one unit of time; exact e.
    let error = |steps: u32| {
        let h = 1.0 / f64::from(steps);
        let x = (0..steps).fold(1.0, |x, k| rk4_step(&x, f64::from(k) * h, h, |_, x| *x));
        (x - std::f64::consts::E).abs()
    };
    let ratio = error(20) / error(40);
    assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
}
