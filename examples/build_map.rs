//! Build a compliance map from a task file and write it: `cargo run --release --example
//! build_map [TASK] [OUT.cmap]` (default: the block-tracking task, `block_tracking.cmap`).
//!
//! Prints what a user checks first: how the samples split into contact states, each state's
//! command, and what the build noted or warns about.

use comply::{BuildOptions, Progress, SampleOptions, Task};

fn main() -> Result<(), comply::Error> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or("tasks/block_tracking.toml".into());
    let out = args.next().unwrap_or("block_tracking.cmap".into());

    let task = Task::load(&path)?;
    let progress = Progress::new(|what, done, total| {
        if done == total {
            eprintln!("{what}: {done} of {total}");
        }
    });
    let options = BuildOptions {
        sampling: SampleOptions {
            progress,
            ..Default::default()
        },
        ..Default::default()
    };
    let built = comply::build(&task, &options)?;
    for line in built.notes.iter().chain(&built.warnings) {
        eprintln!("{line}");
    }
    let r = &built.report;
    println!(
        "{}: {} samples on {}, {} states, map of {} entries",
        r.task,
        r.samples,
        r.backend,
        r.states.len(),
        built.map.entries()
    );
    for s in r.states.iter().take(10) {
        println!(
            "state {:>3} {:>8} samples {:<6} {:<13} {}",
            s.id,
            s.count,
            s.form,
            s.command.as_deref().unwrap_or(""),
            if s.goal { "(goal)" } else { "" }
        );
    }
    built.map.write(&out)?;
    println!("map: {out}");
    Ok(())
}
