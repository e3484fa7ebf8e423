//! The eigenvalues of a symmetric matrix in place, with no allocation: Householder
//! reduction to tridiagonal form, then the QL algorithm with implicit shifts, eigenvalues
//! only (Wilkinson and Reinsch's `tred2` and `tql1`). nalgebra's decomposition does the
//! same but allocates its work vectors on every call, and a run's metrics take one at
//! 50 Hz in the loop the allocation tests hold to none; the tests below check this one
//! against nalgebra's.

/// Work space for the eigenvalues of symmetric matrices of one size.
#[derive(Debug, Clone)]
pub struct SymmetricEigenvalues {
    n: usize,
    /// The matrix, row-major; its lower triangle is overwritten.
    pub matrix: Vec<f64>,
    diagonal: Vec<f64>,
    off_diagonal: Vec<f64>,
}

/// QL iterations per eigenvalue before giving up (a few suffice; the bound only stops a
/// matrix of non-finite numbers).
const MAX_ITERATIONS: usize = 64;

impl SymmetricEigenvalues {
    pub fn new(n: usize) -> Self {
        SymmetricEigenvalues {
            n,
            matrix: vec![0.0; n * n],
            diagonal: vec![0.0; n],
            off_diagonal: vec![0.0; n],
        }
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// The eigenvalues of the symmetric `matrix` in ascending order (`matrix` is spent);
    /// `None` if the iteration does not converge (non-finite entries).
    pub fn solve(&mut self) -> Option<&[f64]> {
        self.tridiagonalise();
        self.ql()?;
        self.diagonal.sort_unstable_by(f64::total_cmp);
        Some(&self.diagonal)
    }

    /// Householder reduction of the lower triangle: `diagonal` and `off_diagonal` (from
    /// index 1) of a similar tridiagonal matrix.
    fn tridiagonalise(&mut self) {
        let n = self.n;
        let (a, d, e) = (&mut self.matrix, &mut self.diagonal, &mut self.off_diagonal);
        for i in (1..n).rev() {
            let l = i - 1;
            let row = i * n;
            if l == 0 {
                e[i] = a[row + l];
                continue;
            }
            let scale: f64 = (0..=l).map(|k| a[row + k].abs()).sum();
            if scale == 0.0 {
                e[i] = a[row + l];
                continue;
            }
            let mut h = 0.0;
            for k in 0..=l {
                a[row + k] /= scale;
                h += a[row + k] * a[row + k];
            }
            let f = a[row + l];
            let g = if f >= 0.0 { -h.sqrt() } else { h.sqrt() };
            e[i] = scale * g;
            h -= f * g;
            a[row + l] = f - g;
            // p = A u / h into e[0..=l], and K = uᵀp / 2h.
            let mut f = 0.0;
            for j in 0..=l {
                let mut g = 0.0;
                for k in 0..=j {
                    g += a[j * n + k] * a[row + k];
                }
                for k in j + 1..=l {
                    g += a[k * n + j] * a[row + k];
                }
                e[j] = g / h;
                f += e[j] * a[row + j];
            }
            let hh = f / (h + h);
            // A ← A − u qᵀ − q uᵀ with q = p − K u, lower triangle only.
            for j in 0..=l {
                let f = a[row + j];
                let g = e[j] - hh * f;
                e[j] = g;
                for k in 0..=j {
                    a[j * n + k] -= f * e[k] + g * a[row + k];
                }
            }
        }
        for (i, d) in d.iter_mut().enumerate() {
            *d = a[i * n + i];
        }
    }

    /// Implicit-shift QL on the tridiagonal matrix; its eigenvalues into `diagonal`.
    fn ql(&mut self) -> Option<()> {
        let n = self.n;
        let (d, e) = (&mut self.diagonal, &mut self.off_diagonal);
        if n == 0 {
            return Some(());
        }
        for i in 1..n {
            e[i - 1] = e[i];
        }
        e[n - 1] = 0.0;
        for l in 0..n {
            let mut iterations = 0;
            loop {
                // The first negligible off-diagonal element at or after l.
                let mut m = l;
                while m + 1 < n && e[m].abs() > f64::EPSILON * (d[m].abs() + d[m + 1].abs()) {
                    m += 1;
                }
                if m == l {
                    break;
                }
                iterations += 1;
                if iterations > MAX_ITERATIONS {
                    return None;
                }
                let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
                let mut r = g.hypot(1.0);
                g = d[m] - d[l] + e[l] / (g + r.copysign(g));
                let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
                let mut underflow = false;
                for i in (l..m).rev() {
                    let f = s * e[i];
                    let b = c * e[i];
                    r = f.hypot(g);
                    e[i + 1] = r;
                    if r == 0.0 {
                        d[i + 1] -= p;
                        e[m] = 0.0;
                        underflow = true;
                        break;
                    }
                    s = f / r;
                    c = g / r;
                    g = d[i + 1] - p;
                    r = (d[i] - g) * s + 2.0 * c * b;
                    p = s * r;
                    d[i + 1] = g + p;
                    g = c * r - b;
                }
                if underflow {
                    continue;
                }
                d[l] -= p;
                e[l] = g;
                e[m] = 0.0;
            }
        }
        Some(())
    }
}

#[cfg(test)]
mod tests;
