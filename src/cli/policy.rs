//! Loading a compliance map as the simulator's policy.

use super::BadInput;
use comply::map::read_map;
use comply::sim::{MapPolicy, Policy};
use comply::task::Task;
use std::path::Path;

/// Reads a map and checks it was built for `task`.
pub fn load(path: &Path, task: &Task) -> anyhow::Result<Box<dyn Policy>> {
    let map = read_map(path)?;
    let meta = &map.body().meta;
    if meta.task != task.name {
        return Err(BadInput(format!(
            "`{}` was built for task `{}`, not `{}`",
            path.display(),
            meta.task,
            task.name
        ))
        .into());
    }
    Ok(Box::new(MapPolicy::new(map, task)))
}
