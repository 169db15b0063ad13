//! Whitney's (1982) jamming condition for a peg in two-point contact with friction, against the
//! quasi-static simulator's settle with Anitescu's cone (`src/sim/physics.rs`).
//!
//! # The statics (2-D, the x–z plane)
//!
//! A peg of half-width r in a slot of half-width R > r, tilted by a small θ with its top toward
//! −x, its tip (the centre of its bottom face) a depth ≈ l below the slot's mouth z = 0. Contact
//! 1: the mouth's left edge (−R, 0) on the peg's left side at height l above the tip; contact 2:
//! the peg's bottom right corner on the right wall x = R. Geometry: 2R = 2r cos θ + l sin θ.
//!
//! Applied to the peg, about its tip: a lateral force F_x (+x, pushing the tip into the right
//! wall), an insertion force F_z (pushing down, −z) and a moment M, counter-clockwise positive as
//! seen with x to the right and z up — the sense that tips the top further toward −x, i.e. M is a
//! moment about −y, `M = −τ_y`. The walls push back with normal forces N1 (at contact 1, +x) and
//! N2 (at contact 2, −x); sliding down, friction on the peg points up at both, μ N1 and μ N2.
//! To first order in θ:
//!
//! - x: F_x + N1 − N2 = 0;
//! - moment about the tip (contact 1 at (−r, l), contact 2 at (r, 0)):
//!   M − N1 (l + μ r) + μ r N2 = 0;
//!
//! so N1 = (M + μ r F_x)/l and N2 = F_x + N1, and sliding down needs F_z ≥ μ (N1 + N2). The peg
//! jams when μ (N1 + N2) ≥ F_z, i.e. with λ = l/(2 μ r), when
//!
//! `M/(r F_z) + μ (1 + λ) F_x/F_z ≥ λ`,
//!
//! a straight line in Whitney's normalised coordinates (F_x/F_z, M/(r F_z)) through
//! (0, λ) and (λ/(μ(1 + λ)), 0): with no lateral force the peg jams once M/(r F_z) reaches λ,
//! without a moment once F_x/F_z reaches λ/(μ(1 + λ)). This is the form the test uses, with the
//! signs above. It is the jamming line of Whitney's diagram for this side of the hole (the other
//! tilt is its mirror image, F_x and M negated); the published figure itself could not be
//! retrieved here, so the signs are this derivation's, stated above, not copied from it. The
//! jamming boundary for given F_x and M is `F_z* = μ (2 (M + μ r F_x)/l + F_x)`.
//!
//! The same balance without the small-tilt approximation (the contact-1 normal is the peg's
//! tilted face normal, its friction along the tilted face, the contacts at their exact places)
//! is [`tilted_boundary`]; at the test's tilt of 0.005–0.01 rad it is 0.6–2.5 % above Whitney's
//! line, which is the size of the terms Whitney drops (θ/μ times the share of N1).
//!
//! # The simulation
//!
//! A 20 × 10 × 60 mm box peg (x × y × z), its reference point at its tip, in a slot of two box
//! walls 20.1 mm apart (0.05 mm clearance a side) with no floor. Three-dimensional, but planar:
//! the walls are longer in y than the peg, so contact 1 is two edge–edge contacts (the mouth's
//! edge across the peg's vertical edges) and contact 2 two vertex–face contacts. The peg starts
//! in exact two-point contact at depth l. Each period the commanded pose is the last pose
//! displaced by `K⁻¹ W` (W the wanted wrench about the tip, world axes: [F_x, 0, −F_z, 0, −M,
//! 0] N and N·m), so that at the last pose the spring pushes with exactly W — a force
//! controller, however far the part has gone. The settle's step limit is δ = 0.1 mm a period.
//! The peg is *jammed* when it moves less than δ/10 in 20 periods; otherwise it slid. The
//! boundary F_z is bisected for three (μ, l, F_x, M) and compared with Whitney's line within
//! 5 %, and with the tilted statics within 0.5 %; either side of it the behaviour must be
//! clear-cut (3 % below: still to 10⁻⁹ m; 3 % above: many δ down).
//!
//! The threshold is exact in the relaxed model, not by luck: at zero motion the settle's cone
//! constraints meet at their apex, and zero motion is optimal iff the spring's wrench lies in
//! the sum of the contacts' friction cones — Coulomb's sticking condition, which is the region
//! Whitney's line bounds. What the relaxation changes is the sliding: each period's slip s opens
//! both contacts by μ s, so in a slot the peg must turn toward upright by ≈ 2μ s/l a period and
//! slides as if the clearance were c − 2μ s; once 2μ s reaches the clearance c it floats
//! centred, its contact forces acting across a gap of c/2 from both walls, and cannot slide
//! faster than s = c/(2μ) a period. [`sliding_opens_both_contacts_by_mu_times_the_slip`]
//! measures that.

use comply::math::{Pose, Vec3, pose_from};
use comply::sim::{ContactModel, Settled, StepLimit, Stiffness, displaced, displacement, settle};
use comply::task::Task;
use nalgebra::Vector6;

/// The peg's half-width r (m, along x).
const R_PEG: f64 = 0.010;
/// The peg's half-thickness (m, along y).
const W_PEG: f64 = 0.005;
/// The peg's length (m, along its axis).
const H_PEG: f64 = 0.060;
/// The slot's half-width R (m): 0.05 mm of clearance a side.
const R_SLOT: f64 = 0.01005;
/// The contact tolerance δ (m): reach 4δ, penetration below δ/10.
const DELTA: f64 = 1e-4;
/// Periods a jammed peg must stay put for.
const PERIODS: usize = 20;

/// The peg, its reference point at its tip, and the slot: two 30 × 80 × 40 mm walls whose inner
/// faces are x = ±R and whose tops are z = 0; nothing below.
fn slot() -> Task {
    let text = format!(
        r#"
name = "whitney"
[moving]
name = "peg"
shape = {{ box = [{w}, {t}, {h}] }}
pose = {{ position = [0.0, 0.0, 0.05] }}
reference = [0.0, 0.0, {tip}]
[[fixed]]
name = "slot"
pieces = [
  {{ name = "left", shape = {{ box = [0.03, 0.08, 0.04] }}, pose = {{ position = [{left}, 0.0, -0.02] }} }},
  {{ name = "right", shape = {{ box = [0.03, 0.08, 0.04] }}, pose = {{ position = [{right}, 0.0, -0.02] }} }},
]
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.02
[uncertainty]
position = 0.0
orientation = 0.0
velocity = 0.0
force = 0.0
[contact]
tolerance = {DELTA}
applied_force = 1.0
length_scale = 0.02
"#,
        w = 2.0 * R_PEG,
        t = 2.0 * W_PEG,
        h = H_PEG,
        tip = -H_PEG / 2.0,
        left = -R_SLOT - 0.015,
        right = R_SLOT + 0.015,
    );
    Task::from_toml(&text, ".").expect("a valid task")
}

/// The tilt θ (rad) of two-point contact at depth l (m): the root of 2R = 2r cos θ + l sin θ.
fn tilt(l: f64) -> f64 {
    let mut th = 2.0 * (R_SLOT - R_PEG) / l;
    for _ in 0..50 {
        let f = 2.0 * R_PEG * th.cos() + l * th.sin() - 2.0 * R_SLOT;
        th -= f / (l * th.cos() - 2.0 * R_PEG * th.sin());
    }
    th
}

/// The tip (x, z) of two-point contact at depth l: the bottom right corner on x = R, the left
/// side through the mouth's edge (−R, 0) at l above the tip.
fn tip(l: f64) -> (f64, f64) {
    let th = tilt(l);
    (R_SLOT - R_PEG * th.cos(), R_PEG * th.sin() - l * th.cos())
}

/// The peg's pose in two-point contact at depth l: the tip, turned by θ about −y.
fn two_point(l: f64) -> Pose {
    let (x, z) = tip(l);
    pose_from(Vec3::new(x, 0.0, z), Vec3::new(0.0, -tilt(l), 0.0))
}

/// Whitney's small-tilt boundary: the insertion force F_z (N) below which the peg jams, for
/// friction μ, depth l (m), lateral force F_x (N) and moment M (N·m, about −y at the tip).
fn whitney_boundary(mu: f64, l: f64, fx: f64, m: f64) -> f64 {
    let n1 = (m + mu * R_PEG * fx) / l;
    let n2 = fx + n1;
    assert!(n1 > 0.0 && n2 > 0.0, "both contacts push: N1 {n1}, N2 {n2}");
    mu * (n1 + n2)
}

/// The same balance at the exact tilted pose: contact 1's force along the peg face's normal
/// (cos θ, sin θ) plus μ along the face (−sin θ, cos θ), at the mouth's edge; contact 2's along
/// (−1, μ) at the corner. x and moment balance give N1, N2 (N); the boundary is their vertical
/// force.
fn tilted_boundary(mu: f64, l: f64, fx: f64, m: f64) -> (f64, f64, f64) {
    let th = tilt(l);
    let (tx, tz) = tip(l);
    let f1 = (th.cos() - mu * th.sin(), th.sin() + mu * th.cos());
    let f2 = (-1.0, mu);
    let (r1, r2) = ((-R_SLOT - tx, -tz), (R_PEG * th.cos(), R_PEG * th.sin()));
    // The counter-clockwise moment x f_z − z f_x.
    let ccw = |r: (f64, f64), f: (f64, f64)| r.0 * f.1 - r.1 * f.0;
    let (a11, a12, b1) = (f1.0, f2.0, -fx);
    let (a21, a22, b2) = (ccw(r1, f1), ccw(r2, f2), -m);
    let det = a11 * a22 - a12 * a21;
    let n1 = (b1 * a22 - a12 * b2) / det;
    let n2 = (a11 * b2 - a21 * b1) / det;
    (n1 * f1.1 + n2 * f2.1, n1, n2)
}

/// Soft: 10 N/m and 0.2 N·m/rad.
fn stiffness() -> Stiffness {
    Stiffness(Vector6::new(10.0, 10.0, 10.0, 0.2, 0.2, 0.2))
}

/// Settles the peg from two-point contact at depth l for `periods` periods under the wrench
/// (F_x, F_z, M) about its tip, re-commanded from each period's pose; the settled periods.
fn push(t: &Task, mu: f64, l: f64, (fx, fz, m): (f64, f64, f64), periods: usize) -> Vec<Settled> {
    let k = stiffness();
    let wrench = Vector6::new(fx, 0.0, -fz, 0.0, -m, 0.0);
    let offset = k.0.map(|x| 1.0 / x).component_mul(&wrench);
    let model = ContactModel::of(DELTA, mu);
    let limit = StepLimit {
        translation: DELTA,
        rotation: 0.01,
    };
    let mut pose = two_point(l);
    (0..periods)
        .map(|_| {
            let commanded = displaced(&pose, &offset);
            let s = settle(&t.scene, &commanded, &pose, &k, &model, limit).expect("settles");
            assert!(!s.held && s.penetration < DELTA / 10.0, "{s:?}");
            pose = s.pose;
            s
        })
        .collect()
}

/// How far the tip went (m) in [`PERIODS`] periods.
fn moved(t: &Task, mu: f64, l: f64, load: (f64, f64, f64)) -> f64 {
    let s = push(t, mu, l, load, PERIODS);
    let start = two_point(l).translation.vector;
    (s.last().unwrap().pose.translation.vector - start).norm()
}

/// The insertion force (N) at which the peg stops jamming, bisected to 0.02 % between 0.8 and
/// 1.25 times Whitney's.
fn simulated_boundary(t: &Task, mu: f64, l: f64, fx: f64, m: f64) -> f64 {
    let jammed = |fz: f64| moved(t, mu, l, (fx, fz, m)) < DELTA / 10.0;
    let w = whitney_boundary(mu, l, fx, m);
    let (mut lo, mut hi) = (0.8 * w, 1.25 * w);
    assert!(jammed(lo), "not jammed at 0.8 × Whitney's F_z");
    assert!(!jammed(hi), "jammed at 1.25 × Whitney's F_z");
    while hi - lo > 2e-4 * w {
        let mid = 0.5 * (lo + hi);
        if jammed(mid) { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn the_peg_jams_below_whitneys_two_point_line_and_slides_above_it() {
    let t = slot();
    // (μ, l (m), F_x (N), M (N·m)): a pure moment (on the line's M axis, M/(r F_z) = λ), a
    // pure lateral force (on its F_x axis), and both, the force against the moment, at another
    // friction and depth.
    let points = [
        (0.3, 0.010, 0.0, 0.01),
        (0.3, 0.010, 1.0, 0.0),
        (0.5, 0.020, -0.2, 0.01),
    ];
    for (mu, l, fx, m) in points {
        let lambda = l / (2.0 * mu * R_PEG);
        let whitney = whitney_boundary(mu, l, fx, m);
        // Whitney's line in its own coordinates.
        let line = m / (R_PEG * whitney) + mu * (1.0 + lambda) * fx / whitney;
        assert!((line - lambda).abs() < 1e-9, "{line} vs λ = {lambda}");
        let (tilted, n1, n2) = tilted_boundary(mu, l, fx, m);
        let simulated = simulated_boundary(&t, mu, l, fx, m);
        let error = simulated / whitney - 1.0;
        eprintln!(
            "μ {mu}, l {l} m, F_x {fx} N, M {m} N·m (λ {lambda:.3}, θ {:.4} rad): F_z* Whitney \
             {whitney:.4} N, tilted statics {tilted:.4} N, simulated {simulated:.4} N \
             ({:+.2} % from Whitney, {:+.2} % from the tilted statics)",
            tilt(l),
            100.0 * error,
            100.0 * (simulated / tilted - 1.0),
        );
        assert!(
            error.abs() < 0.05,
            "{:.2} % from Whitney's line",
            100.0 * error
        );
        assert!(
            (simulated / tilted - 1.0).abs() < 0.005,
            "{simulated} N vs the tilted statics' {tilted} N"
        );
        // Clear-cut either side: 3 % below it stays to solver noise, 3 % above it slides.
        let below = moved(&t, mu, l, (fx, 0.97 * simulated, m));
        let above = moved(&t, mu, l, (fx, 1.03 * simulated, m));
        assert!(
            below < 1e-7,
            "3 % below the boundary the peg moved {below} m"
        );
        assert!(
            above > 5.0 * DELTA,
            "3 % above the boundary the peg moved {above} m"
        );
        // Just inside, the walls carry Whitney's normal forces, each pushing the peg away
        // (contact 1 toward +x, contact 2 toward −x), within their friction cones.
        let jammed = push(&t, mu, l, (fx, 0.995 * simulated, m), 1);
        let s = &jammed[0];
        let side = |x: f64| -> f64 {
            s.contacts
                .iter()
                .filter(|(c, _)| c.point.x * x > 0.0)
                .map(|(c, f)| {
                    assert!(c.normal.x * x < -0.99, "contact {c:?} does not push inward");
                    f
                })
                .sum()
        };
        let (left, right) = (side(-1.0), side(1.0));
        assert!(
            (left / n1 - 1.0).abs() < 0.05 && (right / n2 - 1.0).abs() < 0.05,
            "N1 {left} N, N2 {right} N vs the statics' {n1} N, {n2} N"
        );
        for ((_, f), ft) in s.contacts.iter().zip(&s.friction) {
            assert!(ft.norm() <= mu * f * (1.0 + 1e-6) + 1e-9);
        }
    }
}

#[test]
fn sliding_opens_both_contacts_by_mu_times_the_slip() {
    // 10 % past the boundary of a pure moment: the peg slides at the step limit. Each period's
    // slip s opens contact 1 and contact 2 by μ s each (Anitescu), which the slot allows only by
    // turning the peg toward upright by ≈ 2μ s/l in the first period; then it slides with the
    // tilt of a clearance narrowed by 2μ s.
    let t = slot();
    let (mu, l, m) = (0.3, 0.010, 0.01);
    let (fz, _, _) = tilted_boundary(mu, l, 0.0, m);
    let s = push(&t, mu, l, (0.0, 1.1 * fz, m), 6);
    let first = displacement(&two_point(l), &s[0].pose);
    let slip = -first[2];
    let turned = -first[4];
    assert!(
        (turned + 2.0 * mu * slip / l).abs() < 0.1 * 2.0 * mu * slip / l,
        "slipped {slip} m, turned {turned} rad"
    );
    let last = s.last().unwrap();
    let step = s[4].pose.translation.vector.z - last.pose.translation.vector.z;
    assert!(
        (step - DELTA).abs() < 1e-3 * DELTA,
        "a period slid {step} m"
    );
    // The gaps the sliding contacts are left with add up to 2μ s.
    let gap = |x: f64| {
        last.contacts
            .iter()
            .filter(|(c, f)| c.point.x * x > 0.0 && *f > 0.1)
            .map(|(c, _)| c.gap)
            .fold(0.0, f64::max)
    };
    let opened = gap(-1.0) + gap(1.0);
    assert!(
        (opened - 2.0 * mu * step).abs() < 0.05 * 2.0 * mu * step,
        "opened {opened} m for a slip of {step} m"
    );
    let narrowed =
        (2.0 * (R_SLOT - R_PEG) - opened) / (l + (tip(l).1 - last.pose.translation.vector.z));
    let now = -last.pose.rotation.scaled_axis().y;
    assert!(
        (now / narrowed - 1.0).abs() < 0.1,
        "tilt {now} rad, narrowed-clearance tilt {narrowed}"
    );
}
