//! `comply features TASK [--json]`: every vertex, edge and face of the task's parts by the label
//! contacts and `[goal] contacts` use, with where it is.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct FeaturesArgs {
    /// The task file (TOML).
    task: PathBuf,
    /// Print JSON: an array of `{"label", "part", "feature", "kind", "moving", "centroid",
    /// "normal", "size", "world_centroid", "world_normal"}` (metres; see `comply::BoundaryFeature`).
    #[arg(long)]
    json: bool,
}

fn show(v: &[f64; 3]) -> String {
    format!("({:+.4}, {:+.4}, {:+.4})", v[0], v[1], v[2])
}

pub fn run(args: FeaturesArgs) -> anyhow::Result<ExitCode> {
    let task = super::load_task(&args.task)?;
    let list = comply::features(&task);
    if args.json {
        super::answer(&serde_json::to_string(&list)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    say!(
        "{}: {} boundary features; centroids and normals in each part's frame (m), size = the largest distance between two of a feature's points (m)",
        task.name,
        list.len()
    );
    say!(
        "  {:<28} {:<6} {:<30} {:<26} {:>8}",
        "label",
        "kind",
        "centroid",
        "normal",
        "size"
    );
    for f in &list {
        say!(
            "  {:<28} {:<6} {:<30} {:<26} {:>8.4}",
            f.label,
            f.kind,
            show(&f.centroid),
            f.normal.map_or("-".to_string(), |n| show(&n)),
            f.size
        );
    }
    Ok(ExitCode::SUCCESS)
}
