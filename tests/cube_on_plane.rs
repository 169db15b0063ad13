//! `cube_on_plane`: the fractions of vertex, edge and face states (`FV`, `FE`, `FF`) from the
//! sampler agree with an independent computation — a uniform random rotation vector by rejection
//! from a cube, with a generator of its own, and the cube's vertices within δ of the lowest one:
//! one, two, or three or four (one face state, docs/design.md §4).

use comply::contact::PrincipalKind;
use comply::sample::{CpuSampler, SampleRange};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// splitmix64: an independent generator.
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// How many of the cube's vertices lie within `delta` above the lowest one, after a rotation
/// uniform in the ball of rotation vectors of radius `radius`.
fn independent_fractions(n: usize, side: f64, radius: f64, delta: f64) -> [f64; 5] {
    let mut rng = SplitMix(0x5eed);
    let mut counts = [0usize; 5];
    for _ in 0..n {
        let w = loop {
            let v =
                Vector3::new(rng.next(), rng.next(), rng.next()).map(|x| (2.0 * x - 1.0) * radius);
            if v.norm() <= radius {
                break v;
            }
        };
        let r = UnitQuaternion::from_scaled_axis(w);
        let z: Vec<f64> = (0..8)
            .map(|i| {
                let c = |b: usize| {
                    if i >> b & 1 == 1 {
                        side / 2.0
                    } else {
                        -side / 2.0
                    }
                };
                (r * Vector3::new(c(0), c(1), c(2))).z
            })
            .collect();
        let low = z.iter().cloned().fold(f64::INFINITY, f64::min);
        counts[z.iter().filter(|&&zi| zi - low <= delta).count().min(4)] += 1;
    }
    counts.map(|c| c as f64 / n as f64)
}

#[test]
fn contact_counts_match_an_independent_computation() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tasks/cube_on_plane.toml");
    let task = comply::task::load(Path::new(path)).unwrap();
    let n = 200_000u64;
    let h = CpuSampler::new(&task).run(SampleRange::first(n), 1 << 16, |_| {});
    assert_eq!((h.missed, h.start_overlap, h.overflow), (0, 0, 0));
    // Principal contacts: one vertex (FV), an edge's two (FE), or a face's three or four (FF,
    // one state however many of its corners are within δ).
    let mut ours = [0.0; 4];
    for (state, stats) in &h.states {
        assert_eq!(
            state.len(),
            1,
            "the cube touches the plane through one principal contact"
        );
        let id = state.ids().next().unwrap();
        let k = match id.principal_kind() {
            PrincipalKind::FV => 1,
            PrincipalKind::FE => 2,
            PrincipalKind::FF => 3,
            other => panic!("a cube on a plane makes no {other:?} contact"),
        };
        ours[k] += stats.count as f64 / n as f64;
    }
    let m = 400_000;
    let side = 0.05;
    let theirs = independent_fractions(
        m,
        side,
        task.uncertainty.orientation,
        task.contact.tolerance,
    );
    let theirs = [theirs[0], theirs[1], theirs[2], theirs[3] + theirs[4]];
    println!("contacts: sampler {ours:?}\n          independent {theirs:?}");
    for k in 1..=3 {
        let p = theirs[k];
        let sigma = (p * (1.0 - p) * (1.0 / n as f64 + 1.0 / m as f64)).sqrt();
        assert!(p > 0.005, "{k} corners: too rare ({p}) to test anything");
        assert!(
            (ours[k] - p).abs() < 5.0 * sigma,
            "{k} corners: sampler {:.5}, independent {p:.5} (σ = {sigma:.5})",
            ours[k]
        );
    }
    assert_eq!(ours[0], 0.0);
}
