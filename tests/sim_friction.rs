//! Coulomb friction in the quasi-static contact physics (docs/design.md §15) against the answers
//! of statics: a box on a plane sticks while the spring's tangential pull is below μ f_n and
//! slides at the commanded rate above it; a box pushed into a wall at an angle sticks inside the
//! friction cone and slides along the wall outside it; and μ → 0 is the frictionless settle.

use comply::math::{Pose, Vec3, pose_from};
use comply::sim::{ContactModel, Settled, StepLimit, Stiffness, settle};
use comply::task::Task;
use nalgebra::Vector6;

mod common;
use common::{DELTA, cube_on_plane as plane, cube_task as task};

/// 2 000 N/m: 1 mm of spring is 2 N.
const K: f64 = 2000.0;

fn stiffness() -> Stiffness {
    Stiffness(Vector6::new(K, K, K, 20.0, 20.0, 20.0))
}

/// The 50 mm cube's centre when it rests on the slab of [`plane`].
const REST: f64 = 0.025;

/// Settles the part period after period, each linearised at (and slipping from) the last
/// period's pose, under the commanded poses of `commands`; the settled periods.
fn run(t: &Task, mu: f64, start: Pose, commands: impl Iterator<Item = Pose>) -> Vec<Settled> {
    let model = ContactModel::of(DELTA, mu);
    let mut pose = start;
    commands
        .map(|c| {
            let s = settle(&t.scene, &c, &pose, &stiffness(), &model, StepLimit::NONE)
                .expect("the part settles");
            assert!(
                s.penetration < DELTA / 10.0,
                "penetration {}",
                s.penetration
            );
            pose = s.pose;
            s
        })
        .collect()
}

fn x(s: &Settled) -> f64 {
    s.pose.translation.vector.x
}

#[test]
fn a_box_on_a_plane_sticks_below_the_friction_cone_and_slides_above_it() {
    let t = plane();
    let mu = 0.5;
    let start = pose_from(Vec3::new(0.0, 0.0, REST), Vec3::zeros());
    // Pressed 1 mm (f_n = 2 N), pulled sideways by the spring: the cone holds μ f_n = 1 N.
    let pulled = |offset: f64| pose_from(Vec3::new(offset, 0.0, REST - 0.001), Vec3::zeros());
    // 0.8 N of pull, 100 periods: the box stays.
    let held = run(&t, mu, start, std::iter::repeat_n(pulled(0.0004), 100));
    let last = held.last().unwrap();
    assert!(x(last).abs() < DELTA / 10.0, "moved {} m", x(last));
    // The friction force balances the pull: 0.8 N against +x, inside the cone.
    let (fx, fz) = (last.wrench[0], last.wrench[2]);
    assert!(
        (fx + 0.8).abs() < 0.02 && (fz - 2.0).abs() < 0.02,
        "wrench {:?}",
        last.wrench
    );
    let tangential: f64 = last.friction.iter().map(|f| f.norm()).sum();
    let normal: f64 = last.contacts.iter().map(|(_, f)| f).sum();
    assert!(tangential <= mu * normal + 1e-6);
    // 2 N of pull: the box slides until the pull is the cone's 1 N, 0.5 mm short of the command.
    let slid = run(&t, mu, start, std::iter::repeat_n(pulled(0.001), 100));
    let moved = x(slid.last().unwrap());
    assert!((moved - 0.0005).abs() < 2e-5, "slid {moved} m, not 0.5 mm");
    // Frictionless, the same pull takes it all the way.
    let free = run(&t, 0.0, start, std::iter::repeat_n(pulled(0.001), 3));
    assert!((x(free.last().unwrap()) - 0.001).abs() < 1e-6);
}

#[test]
fn a_box_dragged_over_a_plane_follows_the_command_at_its_rate() {
    let t = plane();
    let mu = 0.3;
    let (v, period) = (0.01, 0.028);
    let start = pose_from(Vec3::new(0.0, 0.0, REST), Vec3::zeros());
    let commands = (1..=120).map(|k| {
        pose_from(
            Vec3::new(v * period * k as f64, 0.0, REST - 0.001),
            Vec3::zeros(),
        )
    });
    let s = run(&t, mu, start, commands);
    // Past breakaway (μ f_n / K ≈ 0.3 mm of lag) every period moves v T = 0.28 mm.
    for w in s[60..].windows(2) {
        let step = x(&w[1]) - x(&w[0]);
        assert!(
            (step - v * period).abs() < 0.01 * v * period,
            "a period moved {step} m"
        );
    }
    // Anitescu's relaxation lifts a sliding contact by μ times its slip per period: 84 µm here,
    // below δ (docs/design.md §15), where the exact Coulomb law would leave it on the plane. The
    // lift compresses the spring that much more, and the friction force is μ times that push.
    let last = s.last().unwrap();
    let lift = last.pose.translation.vector.z - REST;
    let expected = mu * v * period;
    assert!(
        (lift - expected).abs() < 0.05 * expected,
        "lifted {lift} m while sliding, expected {expected} m"
    );
    let f_n = last.wrench[2];
    assert!((f_n - K * (0.001 + lift)).abs() < 1e-3, "f_n = {f_n} N");
    let lag = v * period * 120.0 - x(last);
    assert!(
        (lag - mu * f_n / K).abs() < 0.01 * mu * f_n / K,
        "lag {lag} m"
    );
    assert!(
        (last.wrench[0] + mu * f_n).abs() < 1e-3,
        "{:?}",
        last.wrench
    );
}

/// A wall whose face is x = 0, the cube on its +x side.
fn wall() -> Task {
    task(
        r#"[[fixed]]
name = "wall"
shape = { box = [0.02, 1.0, 1.0] }
pose = { position = [-0.01, 0.0, 0.0] }"#,
    )
}

/// The cube against [`wall`] commanded at speed `v` into it at `angle` (rad) from its normal,
/// toward +z: its z after `periods`.
fn pushed_into_the_wall(mu: f64, angle: f64, periods: usize) -> Vec<Settled> {
    let t = wall();
    let (v, period) = (0.01, 0.028);
    let start = pose_from(Vec3::new(REST, 0.0, 0.1), Vec3::zeros());
    let dir = Vec3::new(-angle.cos(), 0.0, angle.sin());
    let commands = (1..=periods).map(|k| {
        pose_from(
            start.translation.vector + dir * (v * period * k as f64),
            Vec3::zeros(),
        )
    });
    run(&t, mu, start, commands)
}

#[test]
fn a_box_pushed_into_a_wall_sticks_inside_the_friction_cone_and_slides_outside() {
    let mu: f64 = 0.4;
    let (v, period) = (0.01, 0.028);
    // Inside the cone (tan θ = 0.8 μ): the spring winds up, the box does not move.
    let inside = pushed_into_the_wall(mu, (0.8 * mu).atan(), 40);
    let z0 = 0.1;
    let last = inside.last().unwrap();
    assert!(
        (last.pose.translation.vector.z - z0).abs() < DELTA / 10.0,
        "slid {} m inside the cone",
        last.pose.translation.vector.z - z0
    );
    assert!((last.pose.translation.vector.x - REST).abs() < DELTA / 10.0);
    assert!(
        last.wrench[0] > 5.0,
        "the wall pushes back {:?}",
        last.wrench
    );
    // Outside (tan θ = 2 μ): the box slides up the wall, at v (sin θ − μ cos θ) once the
    // spring's pull sits on the cone's edge, keeping to the wall's face.
    let angle = (2.0 * mu).atan();
    let outside = pushed_into_the_wall(mu, angle, 80);
    let rate = v * period * (angle.sin() - mu * angle.cos());
    for w in outside[40..].windows(2) {
        let step = w[1].pose.translation.vector.z - w[0].pose.translation.vector.z;
        assert!(
            (step - rate).abs() < 0.03 * rate,
            "a period slid {step} m, not {rate}"
        );
    }
    let last = outside.last().unwrap();
    let off = last.pose.translation.vector.x - REST;
    assert!(
        off > -DELTA / 10.0 && off < DELTA,
        "left the wall by {off} m"
    );
    assert!(
        (-last.wrench[2] / last.wrench[0] - mu).abs() < 0.01,
        "{:?}",
        last.wrench
    );
}

#[test]
fn vanishing_friction_is_the_frictionless_settle() {
    // The cone of μ = 10⁻⁹ is the frictionless QP's constraint, to the solver's tolerance.
    let t = plane();
    let start = pose_from(Vec3::new(0.0, 0.0, REST), Vec3::zeros());
    let commands = || {
        (1..=30).map(|k| {
            let k = k as f64;
            pose_from(
                Vec3::new(0.0003 * k, -0.0001 * k, REST - 0.001),
                Vec3::new(0.002, 0.001 * k.sin(), 0.0),
            )
        })
    };
    let frictionless = run(&t, 0.0, start, commands());
    let tiny = run(&t, 1e-9, start, commands());
    for (a, b) in frictionless.iter().zip(&tiny) {
        assert!((a.displacement - b.displacement).norm() < 1e-8);
        assert!((a.wrench - b.wrench).norm() < 1e-4);
        assert!(a.friction.iter().all(|f| *f == Vec3::zeros()));
    }
}
