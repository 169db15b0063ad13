//! A small strictly convex QP with a diagonal Hessian, exactly, without clarabel:
//!
//! ```text
//! minimise ½ xᵀ K x   over x ∈ ℝ⁶,   subject to   c_iᵀ x ≥ d_i   (i = 1 … m),   K = diag(k), k > 0
//! ```
//!
//! the frictionless stiffness QP of the simulator's settle (docs/design.md §9), solved about a
//! hundred thousand times per rollout build. With `y = K^{1/2} x` it is the least-distance
//! problem `min ½‖y‖²` s.t. `g_iᵀ y ≥ d_i`, `g_i = K^{-1/2} c_i`, which Lawson and Hanson
//! (*Solving Least Squares Problems*, 1974, ch. 23, algorithm LDP) turn into a nonnegative least
//! squares in seven rows: with `e_i = [g_i; d_i]` and `f = [0; 1]`, `u = argmin_{u ≥ 0}
//! ‖Σ u_i e_i − f‖` and `r = Σ u_i e_i − f`, the problem is infeasible when `r = 0`, else
//! `y = −r₁…₆ / r₇` and the constraints' multipliers are `λ = u / (−r₇)`, so that `K x = Σ λ_i c_i`
//! (stationarity holds by construction).
//!
//! The NNLS is [`super::nnls::gram_nnls`] on the columns' Gram matrix; an answer is returned only
//! when its KKT conditions are verified (primal feasibility of every row and complementarity, to
//! [`FEASIBILITY`]), so that a caller can fall back to an interior-point solver otherwise.

use super::nnls::gram_nnls;
use nalgebra::Vector6;

/// The most rows solved here; a problem with more goes to the caller's fallback. (A round peg's
/// 72-vertex cap on a floor, with its rim on a chamfer, gives settles of up to 162 rows.)
pub const MAX_ROWS: usize = 176;

/// Problems of up to this many rows use arrays of this size (a peg's box, a few dozen rows);
/// larger ones arrays of [`MAX_ROWS`].
const SMALL_ROWS: usize = 48;

/// A row may be violated, and an active row's slack may be, by this much relative to the
/// problem's scale `max(max_i |d_i|, max_i ‖c_i‖ ‖x‖)` (the stiffness QP's clarabel tolerances
/// are 10⁻¹⁰).
pub const FEASIBILITY: f64 = 1e-10;

/// One constraint `cᵀx ≥ d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// `c`.
    pub c: Vector6<f64>,
    /// `d`.
    pub d: f64,
}

/// The answer: `x` and each row's multiplier `λ_i ≥ 0`, with `K x = Σ λ_i c_i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The minimiser.
    pub x: Vector6<f64>,
    /// One multiplier per row, in the rows' order.
    pub multipliers: Vec<f64>,
}

/// How [`solve`] ended without an answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unsolved {
    /// More than [`MAX_ROWS`] rows, a non-positive or non-finite stiffness, or a non-finite row.
    Unsupported,
    /// The NNLS found the rows contradictory (`r = 0`).
    Infeasible,
    /// The NNLS did not finish, or its answer failed the KKT check.
    Inaccurate,
}

/// `min ½ xᵀ diag(k) x` s.t. every row, exactly (see the module's documentation).
pub fn solve(k: &Vector6<f64>, rows: &[Row]) -> Result<Solution, Unsolved> {
    let m = rows.len();
    if m > MAX_ROWS
        || k.iter().any(|v| !(v.is_finite() && *v > 0.0))
        || rows
            .iter()
            .any(|r| !r.d.is_finite() || r.c.iter().any(|v| !v.is_finite()))
    {
        return Err(Unsolved::Unsupported);
    }
    if m == 0 {
        return Ok(Solution {
            x: Vector6::zeros(),
            multipliers: Vec::new(),
        });
    }
    let root = k.map(f64::sqrt);
    // The columns e_i = [K^{-1/2} c_i; d_i].
    let columns: Vec<[f64; 7]> = rows
        .iter()
        .map(|r| {
            let g = r.c.component_div(&root);
            [g[0], g[1], g[2], g[3], g[4], g[5], r.d]
        })
        .collect();
    let u = if m <= SMALL_ROWS {
        least_squares::<SMALL_ROWS>(&columns)?.to_vec()
    } else {
        least_squares::<MAX_ROWS>(&columns)?.to_vec()
    };
    let mut r = [0.0f64; 7];
    for (i, col) in columns.iter().enumerate() {
        for t in 0..7 {
            r[t] += u[i] * col[t];
        }
    }
    r[6] -= 1.0;
    // ‖r‖² = 1 − dᵀu = 1 / (1 + ‖y‖²) at the optimum; zero when the rows are contradictory.
    if -r[6] <= 1e-12 {
        return Err(Unsolved::Infeasible);
    }
    let y = Vector6::from_fn(|t, _| -r[t] / r[6]);
    let x = y.component_div(&root);
    let multipliers: Vec<f64> = u[..m].iter().map(|v| v / -r[6]).collect();
    let scale = rows
        .iter()
        .map(|r| r.d.abs().max(r.c.norm() * x.norm()))
        .fold(f64::MIN_POSITIVE, f64::max);
    let tolerance = FEASIBILITY * scale;
    let verified = rows.iter().zip(&multipliers).all(|(row, &l)| {
        let slack = row.c.dot(&x) - row.d;
        slack >= -tolerance && (l == 0.0 || slack <= tolerance)
    });
    if !verified {
        return Err(Unsolved::Inaccurate);
    }
    let tight: Vec<usize> = (0..m)
        .filter(|&i| rows[i].c.dot(&x) - rows[i].d <= tolerance)
        .collect();
    let multipliers = spread(rows, &tight, multipliers);
    Ok(Solution { x, multipliers })
}

/// The NNLS `argmin_{u ≥ 0} ‖Σ u_i e_i − [0; 1]‖` of the columns `e_i`, in arrays of `N ≥ m`.
fn least_squares<const N: usize>(columns: &[[f64; 7]]) -> Result<[f64; N], Unsolved> {
    let m = columns.len();
    let mut gram = [[0.0f64; N]; N];
    let mut atf = [0.0f64; N];
    for i in 0..m {
        atf[i] = columns[i][6];
        for j in 0..=i {
            let v: f64 = (0..7).map(|t| columns[i][t] * columns[j][t]).sum();
            gram[i][j] = v;
            gram[j][i] = v;
        }
    }
    let largest = (0..m).map(|i| gram[i][i].sqrt()).fold(0.0, f64::max);
    gram_nnls(&gram, &atf, m, 1e-13 * largest.max(f64::MIN_POSITIVE)).ok_or(Unsolved::Inaccurate)
}

/// Of the multipliers on the `tight` rows that give the same `Σ λ_i c_i`, the least-norm ones
/// when they are nonnegative; else `basic` itself. The NNLS answers with a basic solution — a
/// box flat on a plane held by two diagonal corners of its four — where the multipliers are not
/// unique; the least-norm ones share the load as an interior-point solver's answer does (all
/// four corners), and are the same whatever the solver.
fn spread(rows: &[Row], tight: &[usize], basic: Vec<f64>) -> Vec<f64> {
    let loaded = tight.iter().filter(|&&i| basic[i] > 0.0).count();
    if tight.len() <= loaded || tight.len() < 2 {
        return basic;
    }
    let total: Vector6<f64> = tight.iter().map(|&i| rows[i].c * basic[i]).sum();
    let c = nalgebra::DMatrix::from_fn(6, tight.len(), |r, j| rows[tight[j]].c[r]);
    let svd = c.clone().svd(true, true);
    let cutoff = 1e-10 * svd.singular_values.max();
    let Ok(mu) = svd.solve(&total, cutoff) else {
        return basic;
    };
    let largest = mu.iter().copied().fold(0.0, f64::max);
    let exact = (&c * &mu - total).norm() <= 1e-9 * total.norm().max(f64::MIN_POSITIVE);
    if !exact || mu.iter().any(|&v| v < -1e-12 * largest) {
        return basic;
    }
    let mut out = vec![0.0; rows.len()];
    for (j, &i) in tight.iter().enumerate() {
        out[i] = mu[j].max(0.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::random::test_uniform as uniform;

    #[test]
    fn one_row_is_the_weighted_projection() {
        // min ½(2x² + 8y²) s.t. x + y ≥ 1: x = 4/5, y = 1/5, λ = 8/5.
        let k = Vector6::new(2.0, 8.0, 1.0, 1.0, 1.0, 1.0);
        let row = Row {
            c: Vector6::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            d: 1.0,
        };
        let s = solve(&k, &[row]).unwrap();
        assert!((s.x - Vector6::new(0.8, 0.2, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-14);
        assert!((s.multipliers[0] - 1.6).abs() < 1e-14);
        // A row the origin already meets is inactive.
        let slack = Row { d: -1.0, ..row };
        let s = solve(&k, &[slack]).unwrap();
        assert_eq!((s.x, s.multipliers), (Vector6::zeros(), vec![0.0]));
    }

    #[test]
    fn a_flat_face_shares_its_load_among_its_corners() {
        // Four corners of a 2 × 2 face at z = 0 pressed by x = [0, 0, −1 mm]: the 2 N along z is
        // carried by all four alike, not by two diagonal ones.
        let k = Vector6::new(2000.0, 2000.0, 2000.0, 20.0, 20.0, 20.0);
        let rows: Vec<Row> = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|&(px, py)| {
                // h = [n; ρ × n] with n = +z at ρ = (px, py, 0) cm: the row keeps the corner at
                // or above the plane it would sink 1 mm under.
                let rho = nalgebra::Vector3::new(0.01 * px, 0.01 * py, 0.0);
                let n = nalgebra::Vector3::z();
                let m = rho.cross(&n);
                Row {
                    c: Vector6::new(n.x, n.y, n.z, m.x, m.y, m.z),
                    d: 0.001,
                }
            })
            .collect();
        let s = solve(&k, &rows).unwrap();
        assert!((s.x - Vector6::new(0.0, 0.0, 0.001, 0.0, 0.0, 0.0)).norm() < 1e-15);
        for l in &s.multipliers {
            assert!((l - 0.5).abs() < 1e-12, "{:?}", s.multipliers);
        }
    }

    #[test]
    fn contradictory_rows_are_infeasible() {
        let x = Vector6::x();
        let rows = [Row { c: x, d: 1.0 }, Row { c: -x, d: 0.0 }];
        assert_eq!(
            solve(&Vector6::repeat(1.0), &rows),
            Err(Unsolved::Infeasible)
        );
    }

    #[test]
    fn random_problems_meet_their_kkt_conditions_and_clarabel() {
        use crate::solve::conic::{Cone, ConicProblem, Sparse, Tolerances, solve_conic};
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut solved = 0;
        for trial in 0..500 {
            // Every tenth problem with 50 to 169 rows, as a round peg's settles have.
            let m = if trial % 10 == 9 {
                50 + trial % 120
            } else {
                1 + trial % 30
            };
            let k = Vector6::from_fn(|i, _| {
                let base = if i < 3 { 2000.0 } else { 20.0 };
                base * (1.5 + uniform(&mut s))
            });
            // Rows about a feasible point x0 (some tight there, as contacts are), so that the
            // problem is feasible: cᵀx0 ≥ d.
            let x0 = Vector6::from_fn(|_, _| 1e-3 * uniform(&mut s));
            let rows: Vec<Row> = (0..m)
                .map(|_| {
                    let c =
                        Vector6::from_fn(|i, _| uniform(&mut s) * if i < 3 { 1.0 } else { 0.03 });
                    let slack = if uniform(&mut s) > 0.0 {
                        0.0
                    } else {
                        1e-3 * uniform(&mut s).abs()
                    };
                    Row {
                        c,
                        d: c.dot(&x0) - slack,
                    }
                })
                .collect();
            let Ok(ours) = solve(&k, &rows) else { continue };
            solved += 1;
            let kx = Vector6::from_fn(|i, _| k[i] * ours.x[i]);
            let sum: Vector6<f64> = rows
                .iter()
                .zip(&ours.multipliers)
                .map(|(r, l)| r.c * *l)
                .sum();
            assert!(
                (kx - sum).norm() <= 1e-9 * kx.norm().max(1e-9),
                "stationarity"
            );
            let mut p = Sparse::new(6, 6);
            for i in 0..6 {
                p.put(i, i, k[i]);
            }
            let mut a = Sparse::new(m, 6);
            for (i, r) in rows.iter().enumerate() {
                for j in 0..6 {
                    a.put(i, j, -r.c[j]);
                }
            }
            let reference = solve_conic(
                &ConicProblem {
                    p,
                    q: vec![0.0; 6],
                    a,
                    b: rows.iter().map(|r| -r.d).collect(),
                    cones: vec![Cone::Nonnegative(m)],
                },
                Tolerances {
                    gap_abs: 1e-14,
                    gap_rel: 1e-12,
                    feas: 1e-12,
                },
            );
            if reference.status.failure().is_some() {
                continue;
            }
            let x = Vector6::from_iterator(reference.x.iter().copied());
            let energy = |x: &Vector6<f64>| 0.5 * (0..6).map(|i| k[i] * x[i] * x[i]).sum::<f64>();
            let worst = |x: &Vector6<f64>| {
                rows.iter()
                    .map(|r| r.d - r.c.dot(x))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            // Within FEASIBILITY of the rows' scale (10⁻³ m here): round-off, 10⁻¹⁵ at most.
            assert!(
                worst(&ours.x) <= 1e-13,
                "trial {trial}: a row violated by {:e}",
                worst(&ours.x)
            );
            assert!(energy(&ours.x) <= energy(&x) * (1.0 + 1e-8) + 1e-18);
            // K is strongly convex with modulus k_min, so any point of energy E lies within
            // √(2 (E − E*) / k_min) of the optimum: clarabel's, feasible to its tolerance, bounds
            // how far ours can be from it (clarabel's `AlmostSolved` answers, 1 in these 500,
            // were 6 % off and of higher energy; its `Solved` ones up to 8·10⁻⁵ relative).
            let k_min = k.iter().copied().fold(f64::INFINITY, f64::min);
            let gap = (energy(&x) - energy(&ours.x)).max(0.0);
            assert!(
                (ours.x - x).norm() <= (2.0 * gap / k_min).sqrt() * 1.001 + 1e-10,
                "trial {trial}: {:?} against clarabel's {:?} ({:?})",
                ours.x,
                x,
                reference.status
            );
        }
        assert!(solved >= 490, "only {solved} of 500 solved");
    }
}
