use super::*;

#[test]
fn airborne_body_is_untouched() {
    let (mut p, mut v) = (Vector3::new(1.0, 2.0, -0.5), Vector3::new(1.0, 0.0, 3.0));
    assert_eq!(rest_on_ground(&mut p, &mut v), 0.0);
    assert_eq!(
        (p, v),
        (Vector3::new(1.0, 2.0, -0.5), Vector3::new(1.0, 0.0, 3.0))
    );
}

#[test]
fn body_below_ground_rests_on_it_without_sliding() {
    let (mut p, mut v) = (Vector3::new(1.0, 2.0, 0.01), Vector3::new(1.0, -2.0, 3.0));
    assert_eq!(rest_on_ground(&mut p, &mut v), 3.0);
    assert_eq!((p, v), (Vector3::new(1.0, 2.0, 0.0), Vector3::zeros()));
}
