//! Query a map the way a force controller does, once per control period, and time it:
//! `cargo run --release --example query_loop MAP.cmap [N]`.
//!
//! The wrenches are the map's own representative contact wrenches plus an error within the
//! sensor ball, so they land in a state's region; the latency percentiles are of single queries on one thread.

use comply::Map;
use std::time::Instant;

fn main() -> Result<(), comply::Error> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or("block_tracking.cmap".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let map = Map::read(&path)?;

    // Wrenches near the map's points, as a sensor reads them: each point (scaled `[f; m/L]`)
    // moved by a deterministic error within the sensor ball, then unscaled to `[f; m]`.
    let scale = map.scale();
    let points = &map.body().points;
    let radius = map.body().meta.sensor_radius / 6f64.sqrt();
    let mut state = 0x9e37_79b9_u32;
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (2.0 * (state as f64 / u32::MAX as f64) - 1.0) * radius
    };
    let wrenches: Vec<[f64; 6]> = (0..n)
        .map(|i| {
            let p = nalgebra::Vector6::from(points[i % points.len()]);
            let sensed = p + nalgebra::Vector6::from_fn(|_, _| noise());
            scale.unscale_wrench(&sensed).into()
        })
        .collect();

    let mut latencies = Vec::with_capacity(n);
    let mut answered = 0;
    for w in &wrenches {
        let t = Instant::now();
        let hit = std::hint::black_box(map.query(w));
        latencies.push(t.elapsed().as_nanos() as u64);
        answered += usize::from(hit.is_some_and(|h| h.twist.is_some()));
    }
    latencies.sort_unstable();
    let q = |f: f64| latencies[((latencies.len() - 1) as f64 * f) as usize] as f64 / 1e3;
    println!(
        "{n} queries of {} ({} entries): {answered} with a twist (the rest: unrecoverable states); latency p50 {:.2} µs, p99 {:.2} µs, max {:.2} µs",
        path,
        map.entries(),
        q(0.5),
        q(0.99),
        q(1.0)
    );
    Ok(())
}
