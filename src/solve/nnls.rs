//! Lawson–Hanson nonnegative least squares for small dense problems — the force QP (6 rows, at
//! most 16 columns) and the motion SOCP's infeasibility screen (at most 7 rows) — with a KKT
//! certificate so that a caller can trust an answer or fall back to clarabel.
//!
//! `min_{x ≥ 0} ½‖A x − b‖²`. The passive-set least-squares steps use an SVD, so rank-deficient
//! passive sets (dependent contact columns) take the minimum-norm solution instead of failing.

use nalgebra::{DMatrix, DVector, Vector6};

/// Relative tolerance of the certificate and of the algorithm's sign tests.
const REL_TOL: f64 = 1e-9;

fn scale_of(a: &DMatrix<f64>, b: &DVector<f64>) -> f64 {
    let amax = a.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    (amax * b.norm()).max(f64::MIN_POSITIVE)
}

fn columns(a: &DMatrix<f64>, pick: impl Fn(usize) -> bool) -> (DMatrix<f64>, Vec<usize>) {
    let idx: Vec<usize> = (0..a.ncols()).filter(|&j| pick(j)).collect();
    let m = DMatrix::from_fn(a.nrows(), idx.len(), |i, j| a[(i, idx[j])]);
    (m, idx)
}

/// The gradient `Aᵀ(A x − b)`.
fn gradient(a: &DMatrix<f64>, b: &DVector<f64>, x: &[f64]) -> Vec<f64> {
    let r = a * DVector::from_column_slice(x) - b;
    (a.transpose() * r).iter().copied().collect()
}

fn dense(a: &[Vector6<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(6, a.len(), |i, j| a[j][i])
}

/// Lawson–Hanson for six-row columns `a` (the force QP's `Ŵ`).
pub fn nnls(a: &[Vector6<f64>], b: &Vector6<f64>) -> Option<Vec<f64>> {
    nnls_dense(&dense(a), &DVector::from_column_slice(b.as_slice()))
}

/// Lawson–Hanson (*Solving Least Squares Problems*, 1974, ch. 23). `None` if it does not finish
/// within its iteration budget.
pub fn nnls_dense(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<Vec<f64>> {
    let k = a.ncols();
    let tol = REL_TOL * scale_of(a, b);
    let mut x = vec![0.0; k];
    let mut passive = vec![false; k];
    let budget = 3 * k + 10;
    for _ in 0..budget {
        let g = gradient(a, b, &x);
        // The most promising active column: steepest descent −g.
        let Some(j) = (0..k)
            .filter(|&j| !passive[j])
            .max_by(|&i, &j| (-g[i]).total_cmp(&-g[j]))
            .filter(|&j| -g[j] > tol)
        else {
            return Some(x);
        };
        passive[j] = true;
        let mut inner = 0;
        loop {
            inner += 1;
            if inner > budget {
                return None;
            }
            let (m, idx) = columns(a, |i| passive[i]);
            let svd = m.svd(true, true);
            let cutoff = 1e-10 * svd.singular_values.max();
            let z_p = svd.solve(b, cutoff).ok()?;
            let mut z = vec![0.0; k];
            for (t, &i) in idx.iter().enumerate() {
                z[i] = z_p[t];
            }
            if idx.iter().all(|&i| z[i] > 0.0) {
                x = z;
                break;
            }
            // Step from x toward z as far as feasibility allows; drop the columns that hit zero.
            let alpha = idx
                .iter()
                .filter(|&&i| z[i] <= 0.0)
                .map(|&i| x[i] / (x[i] - z[i]))
                .fold(f64::INFINITY, f64::min);
            let floor = 1e-14 * x.iter().chain(&z).fold(0.0f64, |m, v| m.max(v.abs()));
            for &i in &idx {
                x[i] += alpha * (z[i] - x[i]);
                if x[i] <= floor {
                    x[i] = 0.0;
                    passive[i] = false;
                }
            }
            if !passive.iter().any(|&p| p) {
                break;
            }
        }
    }
    None
}

/// Whether `x` satisfies the KKT conditions of `min_{x ≥ 0} ½‖A x − b‖²` to a relative
/// tolerance: `x ≥ 0`, gradient `g ≥ 0` where `x = 0`, `g = 0` where `x > 0`. The problem is
/// convex, so this certifies that `A x` is the optimum (up to the tolerance).
pub fn kkt_certified(a: &[Vector6<f64>], b: &Vector6<f64>, x: &[f64]) -> bool {
    let (a, b) = (dense(a), DVector::from_column_slice(b.as_slice()));
    let tol = 1e3 * REL_TOL * scale_of(&a, &b);
    let g = gradient(&a, &b, x);
    x.iter().all(|v| *v >= 0.0 && v.is_finite())
        && x.iter().zip(&g).all(|(xi, gi)| {
            if *xi > 0.0 {
                gi.abs() <= tol
            } else {
                *gi >= -tol
            }
        })
}
