//! The one place comply poses a conic program to clarabel — the force QP ([`super::force`]), the
//! motion SOCPs ([`super::transition`]) and the simulator's stiffness QP
//! ([`crate::sim::settle`]):
//!
//! ```text
//! minimise ½ xᵀP x + qᵀx   subject to   s = b − A x ∈ K
//! ```
//!
//! `P` is given by its upper triangle, `K` as a product of zero, nonnegative and second-order
//! cones over consecutive rows of `A`. The solver runs quiet and on one thread (the callers
//! parallelise over problems); construction can fail (clarabel rejects the data), solving cannot:
//! both end in a [`ConicStatus`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

/// A cone over the next `n` rows of `b − A x`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cone {
    /// `s = 0`: equality rows.
    Zero(usize),
    /// `s ≥ 0`.
    Nonnegative(usize),
    /// `s₀ ≥ ‖(s₁, …, s_{n−1})‖`.
    SecondOrder(usize),
}

impl Cone {
    fn clarabel(self) -> SupportedConeT<f64> {
        match self {
            Cone::Zero(n) => ZeroConeT(n),
            Cone::Nonnegative(n) => NonnegativeConeT(n),
            Cone::SecondOrder(n) => SecondOrderConeT(n),
        }
    }
}

/// A sparse matrix by its entries; zeros are left out.
#[derive(Clone, Debug, PartialEq)]
pub struct Sparse {
    rows: usize,
    cols: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Sparse {
    /// The `rows × cols` zero matrix.
    pub fn new(rows: usize, cols: usize) -> Self {
        Sparse {
            rows,
            cols,
            entries: Vec::new(),
        }
    }

    /// Sets entry `(i, j)` to `v` (each entry once); a zero is left out.
    pub fn put(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(
            i < self.rows && j < self.cols,
            "({i}, {j}) outside the matrix"
        );
        if v != 0.0 {
            self.entries.push((i, j, v));
        }
    }

    fn csc(&self) -> CscMatrix<f64> {
        let (i, (j, v)) = self.entries.iter().map(|&(i, j, v)| (i, (j, v))).unzip();
        CscMatrix::new_from_triplets(self.rows, self.cols, i, j, v)
    }
}

/// Stopping tolerances (clarabel's `tol_gap_abs`, `tol_gap_rel`, `tol_feas`; default: clarabel's
/// defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    pub gap_abs: f64,
    pub gap_rel: f64,
    pub feas: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        let d = DefaultSettings::<f64>::default();
        Tolerances {
            gap_abs: d.tol_gap_abs,
            gap_rel: d.tol_gap_rel,
            feas: d.tol_feas,
        }
    }
}

/// A conic program: `min ½ xᵀP x + qᵀx` s.t. `b − A x ∈ K`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConicProblem {
    /// `n × n`, upper triangle.
    pub p: Sparse,
    /// Length `n`.
    pub q: Vec<f64>,
    /// `m × n`.
    pub a: Sparse,
    /// Length `m`.
    pub b: Vec<f64>,
    /// Over `m` rows in all, in row order.
    pub cones: Vec<Cone>,
}

/// How a conic solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum ConicStatus {
    /// Solved to the tolerances.
    Solved,
    /// clarabel's `AlmostSolved`: usable, at reduced accuracy.
    AlmostSolved,
    /// clarabel ended without a solution (`MaxIterations`, `PrimalInfeasible`, …).
    Unsolved(SolverStatus),
    /// clarabel rejected the problem data at setup: its error, as text.
    Rejected(String),
}

impl ConicStatus {
    /// Why there is no solution, as the solve stage reports it (`clarabel setup: …`,
    /// `clarabel: MaxIterations`); `None` when usable.
    pub fn failure(&self) -> Option<String> {
        match self {
            ConicStatus::Solved | ConicStatus::AlmostSolved => None,
            ConicStatus::Unsolved(s) => Some(format!("clarabel: {s:?}")),
            ConicStatus::Rejected(e) => Some(format!("clarabel setup: {e}")),
        }
    }
}

/// The answer of a conic solve.
#[derive(Clone, Debug, PartialEq)]
pub struct ConicSolution {
    /// The primal variables (empty when the problem was rejected).
    pub x: Vec<f64>,
    /// The multipliers of the cone rows (empty when the problem was rejected).
    pub z: Vec<f64>,
    pub status: ConicStatus,
}

/// Solves `problem` with clarabel: quiet, one thread, stopping at `tolerances`.
pub fn solve_conic(problem: &ConicProblem, tolerances: Tolerances) -> ConicSolution {
    let settings = DefaultSettings {
        verbose: false,
        max_threads: 1,
        tol_gap_abs: tolerances.gap_abs,
        tol_gap_rel: tolerances.gap_rel,
        tol_feas: tolerances.feas,
        ..Default::default()
    };
    let cones: Vec<SupportedConeT<f64>> = problem.cones.iter().map(|c| c.clarabel()).collect();
    let (p, a) = (problem.p.csc(), problem.a.csc());
    let mut solver = match DefaultSolver::new(&p, &problem.q, &a, &problem.b, &cones, settings) {
        Ok(s) => s,
        Err(e) => {
            return ConicSolution {
                x: Vec::new(),
                z: Vec::new(),
                status: ConicStatus::Rejected(e.to_string()),
            };
        }
    };
    solver.solve();
    let status = match solver.solution.status {
        SolverStatus::Solved => ConicStatus::Solved,
        SolverStatus::AlmostSolved => ConicStatus::AlmostSolved,
        other => ConicStatus::Unsolved(other),
    };
    ConicSolution {
        x: std::mem::take(&mut solver.solution.x),
        z: std::mem::take(&mut solver.solution.z),
        status,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½‖x‖² − x₀ − 3x₁` s.t. `x₀ + x₁ = 1` (zero cone) and `x ≥ 0`: `x = (0, 1)`, `x₀ ≥ 0`
    /// active with multiplier 1.
    #[test]
    fn a_small_qp_is_solved() {
        let mut p = Sparse::new(2, 2);
        p.put(0, 0, 1.0);
        p.put(1, 1, 1.0);
        let mut a = Sparse::new(3, 2);
        a.put(0, 0, 1.0);
        a.put(0, 1, 1.0);
        a.put(1, 0, -1.0);
        a.put(2, 1, -1.0);
        let problem = ConicProblem {
            p,
            q: vec![-1.0, -3.0],
            a,
            b: vec![1.0, 0.0, 0.0],
            cones: vec![Cone::Zero(1), Cone::Nonnegative(2)],
        };
        let s = solve_conic(&problem, Tolerances::default());
        assert_eq!(s.status, ConicStatus::Solved);
        assert!(
            s.x[0].abs() < 1e-6 && (s.x[1] - 1.0).abs() < 1e-6,
            "{:?}",
            s.x
        );
        assert_eq!(s.z.len(), 3);
    }

    /// `max x₀` s.t. `‖(x₀, x₁)‖ ≤ 1`: `x = (1, 0)`.
    #[test]
    fn a_small_socp_is_solved_and_bad_data_is_a_status() {
        let mut a = Sparse::new(3, 2);
        a.put(1, 0, -1.0);
        a.put(2, 1, -1.0);
        let mut problem = ConicProblem {
            p: Sparse::new(2, 2),
            q: vec![-1.0, 0.0],
            a,
            b: vec![1.0, 0.0, 0.0],
            cones: vec![Cone::SecondOrder(3)],
        };
        let s = solve_conic(&problem, Tolerances::default());
        assert!(s.status.failure().is_none(), "{:?}", s.status);
        assert!(
            (s.x[0] - 1.0).abs() < 1e-6 && s.x[1].abs() < 1e-6,
            "{:?}",
            s.x
        );
        problem.b.pop();
        let s = solve_conic(&problem, Tolerances::default());
        assert!(
            matches!(s.status, ConicStatus::Rejected(_)),
            "{:?}",
            s.status
        );
        assert!(s.status.failure().unwrap().starts_with("clarabel setup: "));
    }
}
