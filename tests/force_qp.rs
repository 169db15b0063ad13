//! The force-projection QP (docs/design.md §6) against answers worked by hand, and the NNLS fast path
//! against clarabel — by residual and wrench, never by `x`.

mod common;

use common::{A, L, cube_on_plane};
use comply::contact::{Classifier, Contact};
use comply::math::{Pose, Pt3, Vec3, Wrench};
use comply::math::{force_wrench, tangents};
use comply::solve::{
    ContactFrame, ForceMethod, ForceSolution, ForceSolver, ForceStatus, Scale, applied_wrench,
    friction_generators, solve_force, solve_force_clarabel, solve_force_friction,
};
use nalgebra::{Translation3, UnitQuaternion, Vector6};

/// The cube at rotation `r`, lowered until its lowest vertex is at z = 0.
fn resting(r: UnitQuaternion<f64>) -> Pose {
    let low = (0..8)
        .map(|i| {
            let c = |b: usize| if i >> b & 1 == 1 { A / 2.0 } else { -A / 2.0 };
            (r * Vec3::new(c(0), c(1), c(2))).z
        })
        .fold(f64::INFINITY, f64::min);
    Pose::from_parts(Translation3::new(0.0, 0.0, -low), r)
}

/// The classified contacts at `pose` and their scaled columns `ĥ`.
fn columns(pose: &Pose) -> (Vec<Contact>, Vec<Vector6<f64>>) {
    let task = cube_on_plane();
    let mut c = Classifier::new(&task.scene, task.contact.tolerance);
    let contacts = c.classify(pose).to_vec();
    let reference = Pt3::from(pose.translation.vector);
    let scale = Scale::new(L);
    let cols = contacts
        .iter()
        .map(|k| scale.wrench(&k.h(&reference)))
        .collect();
    (contacts, cols)
}

fn both(cols: &[Vector6<f64>], applied: &Vector6<f64>) -> [ForceSolution; 2] {
    let nnls = solve_force(cols, applied, ForceMethod::CheckedNnls);
    let clarabel = solve_force(cols, applied, ForceMethod::Clarabel);
    assert_eq!(
        nnls.solver,
        ForceSolver::Nnls,
        "the fast path's certificate holds"
    );
    assert_eq!(clarabel.solver, ForceSolver::Clarabel);
    for s in [&nnls, &clarabel] {
        assert_eq!(s.status, ForceStatus::Solved);
    }
    [nnls, clarabel]
}

#[test]
fn a_cube_flat_on_a_plane_pushed_straight_down_is_balanced() {
    let pose = resting(UnitQuaternion::identity());
    let (contacts, cols) = columns(&pose);
    assert_eq!(contacts.len(), 4, "the bottom face's four vertices");
    let task = cube_on_plane();
    let we = applied_wrench(&task, &-Vec3::z());
    for s in both(&cols, &we) {
        let wc = Scale::new(L).unscale_wrench(&s.wrench);
        assert!(
            (wc - Wrench::new(0.0, 0.0, 10.0, 0.0, 0.0, 0.0)).norm() < 1e-7,
            "w_c = −w_e: {wc:?}"
        );
        assert!(s.residual.norm() < 1e-7, "no residual: {:?}", s.residual);
        assert!(s.x.iter().all(|&x| x >= 0.0));
        assert!((s.x.iter().sum::<f64>() - 10.0).abs() < 1e-7);
    }
}

#[test]
fn pushed_down_and_sideways_the_frictionless_residual_is_the_tangential_part() {
    let pose = resting(UnitQuaternion::identity());
    let (_, cols) = columns(&pose);
    let task = cube_on_plane();
    let d = Vec3::new(0.3, -0.2, -1.0).normalize();
    let we = applied_wrench(&task, &d);
    for s in both(&cols, &we) {
        let tangential = Vector6::new(10.0 * d.x, 10.0 * d.y, 0.0, 0.0, 0.0, 0.0);
        assert!(
            (s.residual - tangential).norm() < 1e-7,
            "residual {:?} is the tangential push {:?}",
            s.residual,
            tangential
        );
        let wc = Scale::new(L).unscale_wrench(&s.wrench);
        assert!((wc - Wrench::new(0.0, 0.0, -10.0 * d.z, 0.0, 0.0, 0.0)).norm() < 1e-7);
    }
}

/// The scaled wrench frames `[ĥ_n, ĥ_t₁, ĥ_t₂]` of the contacts at `pose`.
fn frames(pose: &Pose) -> Vec<ContactFrame> {
    let (contacts, _) = columns(pose);
    let reference = Pt3::from(pose.translation.vector);
    let scale = Scale::new(L);
    contacts
        .iter()
        .map(|c| {
            let (t1, t2) = tangents(&c.normal);
            [c.normal, t1, t2].map(|d| scale.wrench(&force_wrench(&c.point, &d, &reference)))
        })
        .collect()
}

#[test]
fn with_friction_a_push_inside_the_cone_is_balanced_and_one_outside_slides_on_its_edge() {
    let pose = resting(UnitQuaternion::identity());
    let f = frames(&pose);
    assert_eq!(f.len(), 4);
    let task = cube_on_plane();
    let mu: f64 = 0.4;
    for tan in [0.5 * mu, 0.9 * mu, 1.5 * mu, 3.0 * mu] {
        // Pushed down at θ off the normal, toward (0.6, 0.8) in the plane.
        let (c, s) = (
            1.0 / (1.0 + tan * tan).sqrt(),
            tan / (1.0 + tan * tan).sqrt(),
        );
        let across = Vec3::new(0.6, 0.8, 0.0);
        let d = across * s - Vec3::z() * c;
        let we = applied_wrench(&task, &d);
        let sol = solve_force_friction(&f, &we, mu);
        assert_eq!(sol.status, ForceStatus::Solved);
        let wc = Scale::new(L).unscale_wrench(&sol.wrench);
        let friction = Vec3::new(wc[0], wc[1], 0.0);
        if tan <= mu {
            assert!(
                sol.residual.norm() < 1e-6,
                "tan θ = {tan} sticks: {:?}",
                sol.residual
            );
            assert!((wc[2] - 10.0 * c).abs() < 1e-6, "f_n = {}", wc[2]);
            assert!((friction + across * 10.0 * s).norm() < 1e-6);
        } else {
            // The projection of −w_e on the cone: its edge, f_n = f_a (cos θ + μ sin θ)/(1 + μ²)
            // (more than Coulomb's f_a cos θ, the least-squares split of docs/design.md §15),
            // the friction μ f_n against the push across; the rest is unbalanced.
            let normal = 10.0 * (c + mu * s) / (1.0 + mu * mu);
            assert!(
                (wc[2] - normal).abs() < 1e-6,
                "tan θ = {tan}: f_n = {}",
                wc[2]
            );
            assert!(
                (friction + across * mu * normal).norm() < 1e-6,
                "{friction:?}"
            );
            assert!((sol.residual - (we + sol.wrench)).norm() < 1e-12);
            assert!(sol.residual.norm() > 1e-3);
        }
        assert!(wc.fixed_rows::<3>(3).norm() < 1e-6, "no moment: {wc:?}");
        // The pyramid of each cone, solved as the frictionless QP, is an inner approximation:
        // it balances no more than the cone and no less than no friction.
        let pyramid = solve_force(&friction_generators(&f, mu), &we, ForceMethod::Clarabel);
        let cols = friction_generators(&f, 0.0);
        let frictionless = solve_force(&cols, &we, ForceMethod::Clarabel);
        let (r_cone, r_pyr, r_free) = (
            sol.residual.norm(),
            pyramid.residual.norm(),
            frictionless.residual.norm(),
        );
        assert!(
            r_cone <= r_pyr + 1e-7 && r_pyr <= r_free + 1e-7,
            "{r_cone} {r_pyr} {r_free}"
        );
    }
}

#[test]
fn without_friction_the_cone_program_is_the_force_qp() {
    for r in [
        UnitQuaternion::identity(),
        UnitQuaternion::from_scaled_axis(Vec3::new(0.0, 0.3, 0.0)),
        UnitQuaternion::from_scaled_axis(Vec3::new(0.2, 0.3, 0.1)),
    ] {
        let pose = resting(r);
        let f = frames(&pose);
        let (_, cols) = columns(&pose);
        let task = cube_on_plane();
        let we = applied_wrench(&task, &Vec3::new(0.3, -0.2, -1.0).normalize());
        let qp = solve_force(&cols, &we, ForceMethod::Clarabel);
        let socp = solve_force_friction(&f, &we, 0.0);
        assert!((qp.residual - socp.residual).norm() < 1e-6);
        assert!((qp.wrench - socp.wrench).norm() < 1e-6);
    }
    // Non-finite friction is a failed solve, not a panic.
    let pose = resting(UnitQuaternion::identity());
    let we = applied_wrench(&cube_on_plane(), &-Vec3::z());
    let bad = solve_force_friction(&frames(&pose), &we, f64::NAN);
    assert!(!bad.status.is_usable());
}

#[test]
fn a_single_vertex_pushed_off_axis_balances_the_normal_direction_only() {
    // Tilted about (1, −1, 0): vertex −x−y−z alone is lowest.
    let r = UnitQuaternion::from_scaled_axis(Vec3::new(1.0, -1.0, 0.0).normalize() * 0.2);
    let pose = resting(r);
    let (contacts, cols) = columns(&pose);
    assert_eq!(contacts.len(), 1, "one vertex touches");
    let task = cube_on_plane();
    let d = Vec3::new(0.2, 0.1, -1.0).normalize();
    let we = applied_wrench(&task, &d);
    // By hand: n = z, ρ = vertex − centre, ĥ = [n; (ρ × n)/L]. The applied force acts at the
    // reference point, so ĥᵀŵ_e = f_a (n · d), and x* = −f_a (n · d) / ‖ĥ‖².
    let rho = contacts[0].point - Pt3::from(pose.translation.vector);
    let m = rho.cross(&Vec3::z()) / L;
    let h2 = 1.0 + m.norm_squared();
    let x = -10.0 * d.z / h2;
    for s in both(&cols, &we) {
        assert!(
            (s.x[0] - x).abs() < 1e-7,
            "x* = {} by hand, {} solved",
            x,
            s.x[0]
        );
        let expected = cols[0] * x;
        assert!((s.wrench - expected).norm() < 1e-7);
        // The unbalanced part has no component along the contact (D⁻¹-orthogonal to h).
        assert!(s.residual.dot(&cols[0]).abs() < 1e-7);
    }
    // Pulled away, a frictionless contact carries nothing.
    let away = applied_wrench(&task, &Vec3::new(0.1, 0.0, 1.0).normalize());
    for s in both(&cols, &away) {
        assert!(s.x[0].abs() < 1e-9 && s.wrench.norm() < 1e-7);
        assert!((s.residual - away).norm() < 1e-7);
    }
}

/// xorshift64*: deterministic test data.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn signed(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
    fn unit(&mut self) -> Vec3 {
        Vec3::new(self.signed(), self.signed(), self.signed()).normalize()
    }
}

/// A random contact column `ĥ` at a point within the cube.
fn column(rng: &mut Rng, n: &Vec3) -> Vector6<f64> {
    let rho = Vec3::new(rng.signed(), rng.signed(), rng.signed()) * (A / 2.0);
    let m = rho.cross(n) / L;
    Vector6::new(n.x, n.y, n.z, m.x, m.y, m.z)
}

#[test]
fn nnls_agrees_with_clarabel_by_residual_and_wrench_also_when_w_is_rank_deficient() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut rank_deficient = 0;
    let mut fallbacks = 0;
    let trials = 300;
    for trial in 0..trials {
        let k = 1 + (rng.next() * 12.0) as usize;
        let mut cols: Vec<Vector6<f64>> = Vec::new();
        match trial % 3 {
            // General contacts.
            0 => (0..k).for_each(|_| {
                let n = rng.unit();
                cols.push(column(&mut rng, &n));
            }),
            // A face: up to 8 coplanar contacts with one normal — rank 3 at most.
            1 => {
                let n = rng.unit();
                (0..k.min(8)).for_each(|_| cols.push(column(&mut rng, &n)));
            }
            // Duplicated and dependent columns.
            _ => {
                (0..k.div_ceil(2)).for_each(|_| {
                    let n = rng.unit();
                    cols.push(column(&mut rng, &n));
                });
                let c0 = cols[0];
                let c1 = cols[cols.len() - 1];
                cols.push(c0);
                cols.push(c0 * 0.5 + c1 * 0.5);
            }
        }
        let rank = nalgebra::DMatrix::from_fn(6, cols.len(), |i, j| cols[j][i]).rank(1e-9);
        if rank < cols.len() {
            rank_deficient += 1;
        }
        let d = rng.unit();
        let we = Vector6::new(10.0 * d.x, 10.0 * d.y, 10.0 * d.z, 0.0, 0.0, 0.0);
        let fast = solve_force(&cols, &we, ForceMethod::CheckedNnls);
        let reference = solve_force_clarabel(&cols, &we);
        assert!(
            reference.status.is_usable(),
            "trial {trial}: {:?}",
            reference.status
        );
        if fast.solver == ForceSolver::Clarabel {
            fallbacks += 1;
        }
        let scale = we.norm();
        assert!(
            (fast.residual - reference.residual).norm() < 1e-6 * scale,
            "trial {trial}: residuals {:?} vs {:?}",
            fast.residual,
            reference.residual
        );
        assert!(
            (fast.wrench - reference.wrench).norm() < 1e-6 * scale,
            "trial {trial}: wrenches differ"
        );
        // Both are optimal: the residual is no longer than clarabel's, to round-off.
        assert!(fast.residual.norm() <= reference.residual.norm() + 1e-7 * scale);
    }
    assert!(
        rank_deficient > trials / 2,
        "the test covers rank-deficient W"
    );
    assert!(
        fallbacks * 100 < trials,
        "the fast path is certified in almost every case ({fallbacks} fallbacks)"
    );
}

#[test]
fn a_solve_that_cannot_work_is_a_status_not_a_panic() {
    let cols = vec![Vector6::new(0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0)];
    let we = Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0);
    for method in [ForceMethod::CheckedNnls, ForceMethod::Clarabel] {
        let s = solve_force(&cols, &we, method);
        assert!(matches!(s.status, ForceStatus::Failed(_)), "{:?}", s.status);
    }
    // No contacts: nothing balances the push.
    for method in [ForceMethod::CheckedNnls, ForceMethod::Clarabel] {
        let s = solve_force(&[], &we, method);
        assert!(s.status.is_usable() && (s.residual - we).norm() == 0.0);
    }
}
