//! Prove a map in closed loop: `cargo run --release --example campaign [TASK] [TRIALS]` builds the
//! task's map and runs the same trials (the same starts and sensor noise) with the map and with
//! the baseline — the nominal motion under the same force regulation.

use comply::{BuildOptions, SimOptions, Task};

fn main() -> Result<(), comply::Error> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or("tasks/block_tracking.toml".into());
    let trials: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);

    let task = Task::load(&path)?;
    let built = comply::build(&task, &BuildOptions::default())?;
    let options = SimOptions {
        trials,
        ..Default::default()
    };
    for (name, map) in [("map", Some(&built.map)), ("baseline", None)] {
        let r = comply::simulate(&task, map, &options)?;
        let failures: Vec<String> = r
            .failures
            .iter()
            .filter(|(_, n)| **n > 0)
            .map(|(why, n)| format!("{why} {n}"))
            .collect();
        println!(
            "{:<8} {:>5.1} % of {} trials succeeded; median time to goal {}; failures: {}",
            name,
            100.0 * r.success_rate,
            r.trials,
            r.time_to_goal_s
                .median
                .map_or("–".into(), |t| format!("{t:.2} s")),
            if failures.is_empty() {
                "none".to_string()
            } else {
                failures.join(", ")
            }
        );
    }
    Ok(())
}
