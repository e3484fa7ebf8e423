use super::Range;

#[test]
fn messages_give_the_range_and_a_readable_value() {
    let mass = Range::new(0.01, 100.0, "kg");
    assert_eq!(mass.refuse(0.35), None);
    assert_eq!(mass.refuse(100.0), None);
    assert_eq!(
        mass.refuse(1e12).unwrap(),
        "must be in [0.01, 100] kg, got 1e12"
    );
    assert_eq!(
        Range::symmetric(1e4, "m").refuse(f64::NAN).unwrap(),
        "must be a finite number in [-10000, 10000] m, got NaN"
    );
    assert_eq!(
        Range::new(1e-12, 1e-3, "").refuse(-2.5e-13).unwrap(),
        "must be in [1e-12, 0.001], got -2.5e-13"
    );
}
