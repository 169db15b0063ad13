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

/// The most columns [`nearest_in_cone`] takes: a state's elementary contacts.
const INLINE_COLUMNS: usize = crate::contact::MAX_CONTACTS;

/// The point of the cone `{Σ λ_i a_i : λ ≥ 0}` nearest `b`, with its distance: Lawson–Hanson as
/// [`nnls_dense`], on the columns' Gram matrix in fixed arrays ([`gram_nnls`]), so that it
/// allocates nothing (the map's query runs in a robot's control loop). `None` for more than
/// `MAX_CONTACTS` columns or a search that does not finish within its budget.
pub fn nearest_in_cone(a: &[Vector6<f64>], b: &Vector6<f64>) -> Option<(Vector6<f64>, f64)> {
    let k = a.len();
    if k > INLINE_COLUMNS {
        return None;
    }
    let mut gram = [[0.0f64; INLINE_COLUMNS]; INLINE_COLUMNS];
    let mut atb = [0.0f64; INLINE_COLUMNS];
    for i in 0..k {
        atb[i] = a[i].dot(b);
        for j in 0..k {
            gram[i][j] = a[i].dot(&a[j]);
        }
    }
    let amax = a.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let tol = REL_TOL * (amax * b.norm()).max(f64::MIN_POSITIVE);
    let x = gram_nnls(&gram, &atb, k, tol)?;
    let p: Vector6<f64> = (0..k).map(|i| a[i] * x[i]).sum();
    Some((p, (p - b).norm()))
}

/// Lawson–Hanson on the normal equations of `min_{x ≥ 0} ½‖A x − b‖²`, given the Gram matrix
/// `G = AᵀA` and `Aᵀb` of its first `k ≤ N` columns in fixed arrays: a column enters while the
/// negative gradient `Aᵀb − G x` exceeds `tol` on it. Each passive set's least squares is a
/// Cholesky solve of its normal equations; a passive column that makes them singular (dependent
/// on the others, which exact arithmetic never adds) ends the search at the last feasible point.
/// `None` when the search does not finish within its budget.
pub fn gram_nnls<const N: usize>(
    gram: &[[f64; N]; N],
    atb: &[f64; N],
    k: usize,
    tol: f64,
) -> Option<[f64; N]> {
    let mut x = [0.0f64; N];
    let mut passive = [false; N];
    let budget = 3 * k + 10;
    'outer: for _ in 0..budget {
        // The negative gradient Aᵀ(b − A x).
        let w = |i: usize| atb[i] - (0..k).map(|j| gram[i][j] * x[j]).sum::<f64>();
        let Some(j) = (0..k)
            .filter(|&j| !passive[j])
            .max_by(|&p, &q| w(p).total_cmp(&w(q)))
            .filter(|&j| w(j) > tol)
        else {
            return Some(x);
        };
        passive[j] = true;
        for _ in 0..budget {
            let Some(z) = passive_solve(gram, atb, &passive, k) else {
                break 'outer;
            };
            if (0..k).filter(|&i| passive[i]).all(|i| z[i] > 0.0) {
                x = z;
                continue 'outer;
            }
            let alpha = (0..k)
                .filter(|&i| passive[i] && z[i] <= 0.0)
                .map(|i| x[i] / (x[i] - z[i]))
                .fold(f64::INFINITY, f64::min);
            let floor = 1e-14 * x.iter().chain(&z).fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..k {
                if passive[i] {
                    x[i] += alpha * (z[i] - x[i]);
                    if x[i] <= floor {
                        x[i] = 0.0;
                        passive[i] = false;
                    }
                }
            }
            if !passive.iter().any(|&p| p) {
                continue 'outer;
            }
        }
        return None;
    }
    Some(x)
}

/// The least squares on the passive columns by Cholesky of their Gram submatrix; zero elsewhere.
/// `None` when the submatrix is not numerically positive definite.
fn passive_solve<const N: usize>(
    gram: &[[f64; N]; N],
    atb: &[f64; N],
    passive: &[bool; N],
    k: usize,
) -> Option<[f64; N]> {
    let mut idx = [0usize; N];
    let mut n = 0;
    for i in (0..k).filter(|&i| passive[i]) {
        idx[n] = i;
        n += 1;
    }
    let mut l = [[0.0f64; N]; N];
    let scale = (0..n).map(|t| gram[idx[t]][idx[t]]).fold(0.0, f64::max);
    for r in 0..n {
        for c in 0..=r {
            let mut v = gram[idx[r]][idx[c]];
            for (a, b) in l[r][..c].iter().zip(&l[c][..c]) {
                v -= a * b;
            }
            if r == c {
                if v <= 1e-12 * scale {
                    return None;
                }
                l[r][r] = v.sqrt();
            } else {
                l[r][c] = v / l[c][c];
            }
        }
    }
    let mut y = [0.0f64; N];
    for r in 0..n {
        let mut v = atb[idx[r]];
        for t in 0..r {
            v -= l[r][t] * y[t];
        }
        y[r] = v / l[r][r];
    }
    let mut z_p = [0.0f64; N];
    for r in (0..n).rev() {
        let mut v = y[r];
        for t in r + 1..n {
            v -= l[t][r] * z_p[t];
        }
        z_p[r] = v / l[r][r];
    }
    let mut z = [0.0f64; N];
    for t in 0..n {
        z[idx[t]] = z_p[t];
    }
    Some(z)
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

#[cfg(test)]
mod tests {
    use super::*;

    use crate::random::test_uniform as uniform;

    #[test]
    fn the_inline_cone_projection_agrees_with_the_dense_nnls() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for trial in 0..2_000 {
            let k = 1 + trial % INLINE_COLUMNS;
            let mut a: Vec<Vector6<f64>> = (0..k)
                .map(|_| Vector6::from_fn(|_, _| uniform(&mut s)).normalize())
                .collect();
            // Dependent columns, as a flat face's four corners are: one the sum of two others.
            if k >= 3 && trial % 3 == 0 {
                a[2] = (a[0] + a[1]).normalize();
            }
            let b = Vector6::from_fn(|_, _| 5.0 * uniform(&mut s));
            let x = nnls(&a, &b).expect("the dense NNLS finishes");
            let dense: Vector6<f64> = a.iter().zip(&x).map(|(c, x)| c * *x).sum();
            let (p, d) = nearest_in_cone(&a, &b).expect("the inline NNLS finishes");
            assert!(
                (d - (dense - b).norm()).abs() < 1e-8 && (p - dense).norm() < 1e-6,
                "k = {k}: inline {d} at {p:?}, dense {} at {dense:?}",
                (dense - b).norm()
            );
        }
        // A point inside is its own nearest; more columns than a state holds is refused.
        let a = [Vector6::x(), Vector6::y()];
        let (p, d) = nearest_in_cone(&a, &Vector6::new(2.0, 3.0, 0.0, 0.0, 0.0, 0.0)).unwrap();
        assert!(d < 1e-12 && (p - Vector6::new(2.0, 3.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12);
        assert!(nearest_in_cone(&[Vector6::x(); INLINE_COLUMNS + 1], &Vector6::x()).is_none());
    }
}
