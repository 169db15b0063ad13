//! Query latency of the compliance map: p50/p99 of single queries on maps of about 10³, 10⁵
//! and 10⁶ entries (synthetic: random state clouds in the scaled wrench space) and on the real
//! `block_tracking` map, for wrenches inside a state's region (one cell lookup) and for wrenches
//! outside every region (the 3⁶-cell neighbourhood search). Then criterion's mean per query.
//!
//! `cargo bench --bench map` prints the percentile table first.

use comply::contact::StateId;
use comply::map::{ComplianceMap, MapMeta, MapSettings, StateCloud, build_map};
use comply::solve::{Command, MotionConstraints, Role, Row};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector6;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// xorshift64*.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss6(&mut self) -> Vector6<f64> {
        Vector6::from_fn(|_, _| {
            let (u, v) = (self.next().max(1e-300), self.next());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        })
    }
    /// Uniform in the 6-ball of `radius`.
    fn ball6(&mut self, radius: f64) -> Vector6<f64> {
        let g = self.gauss6();
        g / g.norm() * radius * self.next().powf(1.0 / 6.0)
    }
}

const SENSOR: f64 = 0.5;

/// A map of `states` states with `per_state` points each, clouds of spread 0.2 scattered in a
/// box of side `side` (scaled N), sensor radius and cell 0.5.
fn synthetic(states: usize, per_state: usize, side: f64, seed: u64) -> ComplianceMap {
    let mut rng = Rng(seed);
    let clouds = (0..states)
        .map(|s| {
            let centre = Vector6::from_fn(|_, _| rng.next() * side);
            let d = rng.gauss6().normalize();
            StateCloud {
                id: StateId::from_index(s),
                contacts: vec![format!("c{s}")],
                form: "(S,V)".into(),
                count: 1 + (rng.next() * 1000.0) as u64,
                goal: s == 0,
                command: Command::Transition {
                    next: StateId(0),
                    velocity: d.into(),
                    margin: 0.5,
                },
                constraints: Some(MotionConstraints {
                    rows: vec![Row {
                        role: Role::Lose,
                        contact: Some(s as u32),
                        h: d.into(),
                    }],
                }),
                points: (0..per_state).map(|_| centre + rng.ball6(0.2)).collect(),
                cones: Vec::new(),
            }
        })
        .collect();
    let meta = MapMeta {
        task: "synthetic".into(),
        task_fingerprint: "synthetic".into(),
        seed: 0,
        samples: 0,
        keep: per_state as u64,
        length_scale: 0.05,
        sensor_radius: SENSOR,
        built_by: "bench".into(),
    };
    build_map(
        meta,
        clouds,
        &MapSettings {
            max_listings: u64::MAX,
            ..MapSettings::new(0.5, 1e-6)
        },
    )
    .expect("no budget")
    .0
}

/// A synthetic map with about `target` entries: one state costs about 1300 cells, less where
/// clouds overlap.
fn sized(target: usize) -> ComplianceMap {
    let states = target.div_ceil(1300).max(1);
    // Spread the clouds so that few overlap: the box grows with the number of states.
    let side = 3.0 * (states as f64).powf(1.0 / 6.0) + 2.0;
    synthetic(states, 16, side, 0x5eed ^ target as u64)
}

fn real() -> ComplianceMap {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tasks/block_tracking.toml");
    let task = comply::Task::load(path).expect("shipped tasks are valid");
    let sampling = comply::SampleOptions {
        samples: Some(100_000),
        backend: comply::Backend::Cpu,
        ..Default::default()
    };
    let options = comply::BuildOptions {
        margin: 1e-6,
        sampling,
        ..Default::default()
    };
    comply::build(&task, &options)
        .expect("block_tracking builds")
        .map
}

/// Sensed wrenches inside the map's regions: a representative plus a sensor error.
fn inside_queries(map: &ComplianceMap, n: usize, rng: &mut Rng) -> Vec<Vector6<f64>> {
    let points = &map.body().points;
    (0..n)
        .map(|_| {
            let p = Vector6::from(points[(rng.next() * points.len() as f64) as usize]);
            p + rng.ball6(SENSOR)
        })
        .collect()
}

/// Sensed wrenches just outside every region: a representative pushed 0.55–0.95 away, kept only
/// when the map says so.
fn outside_queries(map: &ComplianceMap, n: usize, rng: &mut Rng) -> Vec<Vector6<f64>> {
    let points = &map.body().points;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = Vector6::from(points[(rng.next() * points.len() as f64) as usize]);
        let d = rng.gauss6().normalize();
        let q = p + d * (0.55 + 0.4 * rng.next()) * (1.0 + map.body().states[0].reach - SENSOR);
        if map.query_scaled(&q).is_some_and(|h| !h.inside) {
            out.push(q);
        }
    }
    out
}

/// p50 and p99 of single-query latency (ns), the clock's own cost subtracted.
fn percentiles(map: &ComplianceMap, queries: &[Vector6<f64>]) -> (f64, f64) {
    let mut clock: Vec<u64> = (0..10_000)
        .map(|_| {
            let t = Instant::now();
            black_box(());
            t.elapsed().as_nanos() as u64
        })
        .collect();
    clock.sort_unstable();
    let overhead = clock[clock.len() / 2] as f64;
    for q in queries.iter().take(1000) {
        black_box(map.query_scaled(q));
    }
    let mut ns: Vec<u64> = queries
        .iter()
        .map(|q| {
            let t = Instant::now();
            black_box(map.query_scaled(black_box(q)));
            t.elapsed().as_nanos() as u64
        })
        .collect();
    ns.sort_unstable();
    let at = |p: f64| (ns[((ns.len() - 1) as f64 * p) as usize] as f64 - overhead).max(0.0);
    (at(0.50), at(0.99))
}

fn maps() -> Vec<(String, ComplianceMap)> {
    let mut v: Vec<(String, ComplianceMap)> = [1_000usize, 100_000, 1_000_000]
        .into_iter()
        .map(|t| {
            let m = sized(t);
            (format!("synthetic ~{t:.0e}"), m)
        })
        .collect();
    v.push(("block_tracking 1e5 samples".into(), real()));
    v
}

fn query_latency(c: &mut Criterion) {
    let maps = maps();
    let mut rng = Rng(0xbeef);
    println!(
        "\n{:<28} {:>9} {:>7} {:>9}  {:>10} {:>10}  {:>10} {:>10}",
        "map", "entries", "states", "ambig.", "in p50 ns", "in p99 ns", "out p50 ns", "out p99 ns"
    );
    let mut sets = Vec::new();
    for (name, map) in &maps {
        let inside = inside_queries(map, 200_000, &mut rng);
        let outside = outside_queries(map, 20_000, &mut rng);
        let (i50, i99) = percentiles(map, &inside);
        let (o50, o99) = percentiles(map, &outside);
        println!(
            "{:<28} {:>9} {:>7} {:>9}  {:>10.0} {:>10.0}  {:>10.0} {:>10.0}",
            name,
            map.entries(),
            map.body().states.len(),
            map.ambiguous_entries(),
            i50,
            i99,
            o50,
            o99
        );
        sets.push((inside, outside));
    }
    println!();
    let mut group = c.benchmark_group("map_query");
    group.measurement_time(std::time::Duration::from_secs(2));
    group.warm_up_time(std::time::Duration::from_millis(500));
    for ((name, map), (inside, outside)) in maps.iter().zip(&sets) {
        let label = name.replace(' ', "_");
        let mut k = 0;
        group.bench_function(format!("{label}/inside"), |b| {
            b.iter(|| {
                k = (k + 1) % inside.len();
                black_box(map.query_scaled(&inside[k]))
            })
        });
        group.bench_function(format!("{label}/outside"), |b| {
            b.iter(|| {
                k = (k + 1) % outside.len();
                black_box(map.query_scaled(&outside[k]))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, query_latency);
criterion_main!(benches);
