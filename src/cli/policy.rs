//! The compliance map as the simulator's policy.

use super::BadInput;
use comply::map::{ComplianceMap, read_map};
use comply::math::Wrench;
use comply::sim::{Answer, Policy};
use comply::task::Task;
use std::path::Path;

/// A map queried with the sensed wrench: the nearest entry's twist, `Unrecoverable` for a state
/// with no path to the goal, nothing for a wrench no entry's neighbourhood reaches.
pub struct MapPolicy(ComplianceMap);

impl Policy for MapPolicy {
    fn answer(&self, sensed: &Wrench) -> Option<Answer> {
        let hit = self.0.query(sensed)?;
        Some(match hit.velocity {
            Some(v) => Answer::Move(v),
            None => Answer::Unrecoverable,
        })
    }
}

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
    Ok(Box::new(MapPolicy(map)))
}
