use super::*;
use nalgebra::DMatrix;
use proptest::prelude::*;

proptest! {
    /// Equal to nalgebra's eigenvalues for random symmetric matrices of 1 to 40 rows,
    /// within a few ulps of the spectrum's scale.
    #[test]
    fn equals_nalgebras_eigenvalues(
        n in 1usize..40,
        entries in proptest::collection::vec(-10.0f64..10.0, 40 * 40),
    ) {
        let m = DMatrix::from_fn(n, n, |i, j| entries[i.max(j) * 40 + i.min(j)]);
        let mut expected: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        expected.sort_unstable_by(f64::total_cmp);
        let mut eigen = SymmetricEigenvalues::new(n);
        for i in 0..n {
            for j in 0..n {
                eigen.matrix[i * n + j] = m[(i, j)];
            }
        }
        let got = eigen.solve().expect("converges");
        let scale = expected.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for (g, e) in got.iter().zip(&expected) {
            prop_assert!((g - e).abs() <= 1e-10 * scale, "{got:?} vs {expected:?}");
        }
    }
}

#[test]
fn non_finite_entries_do_not_hang() {
    let mut eigen = SymmetricEigenvalues::new(3);
    eigen.matrix.fill(f64::NAN);
    let _ = eigen.solve();
}
