//! The scaled spaces of docs/design.md §2, where forces and moments, linear and angular velocities are
//! compared in one unit.
//!
//! With the length scale `L` (task `contact.length_scale`, m):
//! - a wrench `w = [f; m]` (N, N·m) is compared as `ŵ = [f; m/L]` (N): then
//!   `wᵀ D⁻¹ w = ‖ŵ‖²` with `D = diag(1,1,1,L²,L²,L²)`, the metric of the force QP (§6), and the
//!   sensor ball of radius `uncertainty.force` is a ball in `ŵ`;
//! - a twist `v = [v; ω]` (m/s, rad/s) is compared as `v̂ = S v = [v; Lω]` (m/s), the norm of the
//!   transition SOCP (§7);
//! - a contact's `h = [n; ρ × n]` scales as a wrench, `ĥ = [n; (ρ × n)/L]`, and then
//!   `hᵀv = ĥᵀv̂`: power is the same in both spaces, so constraints can be written in either.

use crate::math::{Twist, Wrench};
use nalgebra::Vector6;

/// Converts between world wrenches/twists and their scaled forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// The length scale `L` (m), positive.
    pub length: f64,
}

impl Scale {
    /// The scale of length `L` (m, `contact.length_scale`).
    ///
    /// # Panics
    /// When `length` is not positive and finite (a validated task's always is).
    pub fn new(length: f64) -> Self {
        assert!(
            length > 0.0 && length.is_finite(),
            "the length scale must be positive"
        );
        Scale { length }
    }

    /// `[f; m] → [f; m/L]`.
    pub fn wrench(&self, w: &Wrench) -> Vector6<f64> {
        let mut s = *w;
        s.fixed_rows_mut::<3>(3).unscale_mut(self.length);
        s
    }

    /// `[f; m/L] → [f; m]`.
    pub fn unscale_wrench(&self, s: &Vector6<f64>) -> Wrench {
        let mut w = *s;
        w.fixed_rows_mut::<3>(3).scale_mut(self.length);
        w
    }

    /// `[v; ω] → [v; Lω]`.
    pub fn twist(&self, v: &Twist) -> Vector6<f64> {
        let mut s = *v;
        s.fixed_rows_mut::<3>(3).scale_mut(self.length);
        s
    }

    /// `[v; Lω] → [v; ω]`.
    pub fn unscale_twist(&self, s: &Vector6<f64>) -> Twist {
        let mut v = *s;
        v.fixed_rows_mut::<3>(3).unscale_mut(self.length);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_is_the_same_in_both_spaces() {
        let s = Scale::new(0.05);
        let h = Wrench::new(0.0, 0.0, 1.0, 0.01, -0.02, 0.0);
        let v = Twist::new(0.1, -0.2, 0.3, 1.0, 2.0, -3.0);
        assert!((h.dot(&v) - s.wrench(&h).dot(&s.twist(&v))).abs() < 1e-15);
        assert!((s.unscale_wrench(&s.wrench(&h)) - h).norm() < 1e-15);
        assert!((s.unscale_twist(&s.twist(&v)) - v).norm() < 1e-15);
    }
}
