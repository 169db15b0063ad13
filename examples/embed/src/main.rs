//! From a task file to a map query and a 100-trial campaign through the library's façade alone.
//! Run from the repository's root: `cargo run --release -p comply-embed-example`.

fn main() -> Result<(), comply::Error> {
    let task = comply::Task::load("tasks/block_tracking.toml")?;
    let built = comply::build(&task, &comply::BuildOptions::default())?;
    let path = std::env::temp_dir().join("block_tracking.cmap");
    built.map.write(&path)?;
    let map = comply::Map::read(&path)?;
    let hit = map.query(&[0.0, 0.0, 9.32, 0.0, 0.126, 0.0]).expect("a line contact");
    println!("state {} ({:?}): twist {:?}", hit.state, hit.candidates.as_slice(), hit.twist);
    let options = comply::SimOptions { trials: 100, ..Default::default() };
    let sim = comply::simulate(&task, Some(&map), &options)?;
    println!("{:.1} % of {} trials succeeded", 100.0 * sim.success_rate, sim.trials);
    Ok(())
}
