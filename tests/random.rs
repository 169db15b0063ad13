//! The distributions of docs/design.md §5, tested statistically (Kolmogorov–Smirnov against their exact
//! CDFs), and the reproducibility of every draw.

use comply::math::Vec3;
use comply::random::{ball3, ball6, cap, unit, words};
use comply::sample::{draw_sample, sensor_error};
use comply::task::parse;
use std::path::Path;

const N: u64 = 200_000;
/// The KS statistic's critical value at significance 0.001 is 1.95/√n.
fn ks_limit(n: usize) -> f64 {
    1.95 / (n as f64).sqrt()
}

/// The KS statistic of samples against a CDF.
fn ks(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max((f - (i + 1) as f64 / n).abs())
        })
        .fold(0.0, f64::max)
}

fn assert_uniform(name: &str, xs: Vec<f64>, lo: f64, hi: f64) {
    let n = xs.len();
    assert!(
        xs.iter().all(|&x| (lo..=hi).contains(&x)),
        "{name}: out of [{lo}, {hi}]"
    );
    let d = ks(xs, |x| (x - lo) / (hi - lo));
    assert!(
        d < ks_limit(n),
        "{name}: KS statistic {d:.5} ≥ {:.5}",
        ks_limit(n)
    );
}

#[test]
fn the_unit_uniform_is_uniform() {
    assert_uniform(
        "unit",
        (0..N).map(|i| unit(words(1, i, 0)[3])).collect(),
        0.0,
        1.0,
    );
}

#[test]
fn the_ball_radius_cdf_is_r_cubed_and_directions_are_uniform() {
    let r = 0.002;
    let points: Vec<Vec3> = (0..N).map(|i| ball3(words(5, i, 0), r)).collect();
    assert_uniform(
        "(|p|/r)³",
        points.iter().map(|p| (p.norm() / r).powi(3)).collect(),
        0.0,
        1.0,
    );
    for k in 0..3 {
        // The coordinate of a uniform direction is uniform in [−1, 1] (Archimedes).
        let c: Vec<f64> = points
            .iter()
            .filter(|p| p.norm() > 0.0)
            .map(|p| p[k] / p.norm())
            .collect();
        assert_uniform("direction coordinate", c, -1.0, 1.0);
    }
}

#[test]
fn the_cap_has_cos_theta_uniform_and_azimuth_uniform() {
    let axis = Vec3::new(0.2, -0.3, -1.0).normalize();
    for alpha in [0.05, 0.7, std::f64::consts::FRAC_PI_2] {
        let d: Vec<Vec3> = (0..N).map(|i| cap(words(9, i, 2), &axis, alpha)).collect();
        assert!(d.iter().all(|v| (v.norm() - 1.0).abs() < 1e-12));
        let cos: Vec<f64> = d.iter().map(|v| v.dot(&axis).min(1.0)).collect();
        assert_uniform("cos θ", cos, alpha.cos() - 1e-12, 1.0);
        let (b1, b2) = comply::random::orthonormal_basis(&axis);
        let phi: Vec<f64> = d
            .iter()
            .filter(|v| v.dot(&axis) < 1.0 - 1e-9)
            .map(|v| v.dot(&b2).atan2(v.dot(&b1)))
            .collect();
        assert_uniform("azimuth", phi, -std::f64::consts::PI, std::f64::consts::PI);
    }
}

#[test]
fn the_six_ball_radius_cdf_is_r_to_the_sixth_and_it_is_isotropic() {
    let r = 0.5;
    let e: Vec<_> = (0..N)
        .map(|i| ball6(words(3, i, 3), words(3, i, 4), r))
        .collect();
    assert_uniform(
        "(|e|/r)⁶",
        e.iter().map(|x| (x.norm() / r).powi(6)).collect(),
        0.0,
        1.0 + 1e-12,
    );
    // Each coordinate of a uniform 6-ball point has CDF with density ∝ (1 − x²)^{5/2} on [−1, 1]:
    // check symmetry and the second moment, 1/(6 + 2) = 1/8 of r².
    for k in 0..6 {
        let mean = e.iter().map(|x| x[k]).sum::<f64>() / N as f64;
        let m2 = e.iter().map(|x| (x[k] / r).powi(2)).sum::<f64>() / N as f64;
        assert!(
            mean.abs() < 5.0 * r * (1.0 / 8.0 / N as f64).sqrt(),
            "coordinate {k}: mean {mean}"
        );
        assert!((m2 - 0.125).abs() < 0.003, "coordinate {k}: E[x²] = {m2}");
    }
}

fn tracking_task() -> comply::task::Task {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/block_tracking.toml");
    comply::task::load(Path::new(path)).unwrap()
}

#[test]
fn sample_draws_follow_the_task_uncertainty() {
    let task = tracking_task();
    let u = task.uncertainty.clone();
    let n = 50_000u64;
    let mut dp = Vec::new();
    let mut angle = Vec::new();
    let mut cos = Vec::new();
    for i in 0..n {
        let d = draw_sample(&task, task.sampling.seed, i);
        dp.push(
            ((d.start.translation.vector - task.scene.moving.pose.translation.vector).norm()
                / u.position)
                .powi(3),
        );
        let err = d.start.rotation * task.scene.moving.pose.rotation.inverse();
        angle.push((err.angle() / u.orientation).powi(3));
        cos.push(d.direction.dot(&task.motion.direction).min(1.0));
    }
    assert_uniform("position error (|δp|/r)³", dp, 0.0, 1.0 + 1e-9);
    assert_uniform("rotation error (|ω|/r)³", angle, 0.0, 1.0 + 1e-9);
    assert_uniform("direction cos θ", cos, u.velocity.cos() - 1e-12, 1.0);
}

#[test]
fn draws_are_reproducible_from_seed_and_index() {
    let task = tracking_task();
    for i in [0, 1, 12_345, u32::MAX as u64 + 7, u64::MAX] {
        assert_eq!(
            draw_sample(&task, task.sampling.seed, i),
            draw_sample(&task, task.sampling.seed, i)
        );
        assert_eq!(sensor_error(&task, i), sensor_error(&task, i));
    }
    assert_ne!(
        draw_sample(&task, task.sampling.seed, 1),
        draw_sample(&task, task.sampling.seed, 2)
    );
    let mut other = task.clone();
    other.sampling.seed += 1;
    assert_ne!(
        draw_sample(&task, task.sampling.seed, 1),
        draw_sample(&other, other.sampling.seed, 1)
    );
    // Indices that differ only above bit 32 are different samples.
    assert_ne!(
        draw_sample(&task, task.sampling.seed, 5),
        draw_sample(&task, task.sampling.seed, 5 + (1 << 32))
    );
    let t2 = parse(
        Path::new("same.toml"),
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tasks/block_tracking.toml"
        ))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(
        draw_sample(&task, task.sampling.seed, 99),
        draw_sample(&t2, t2.sampling.seed, 99)
    );
}
