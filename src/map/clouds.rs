//! The map's input from the solve stage: each solved state's labels, command, constraints and
//! the scaled contact wrenches of its representatives.

use super::build::StateCloud;
use super::table::MapMeta;
use crate::contact::{ContactLabel, form};
use crate::solve::Synthesis;
use crate::task::Task;

/// One cloud per solved state, in id order.
pub fn state_clouds(task: &Task, synthesis: &Synthesis) -> Vec<StateCloud> {
    synthesis
        .states
        .iter()
        .map(|s| StateCloud {
            id: s.id,
            contacts: s
                .state
                .ids()
                .map(|c| ContactLabel::of(&task.scene, c).to_string())
                .collect(),
            form: form(&task.scene, &s.state),
            count: s.count,
            goal: s.goal,
            command: s.command.clone(),
            constraints: s.constraints.clone(),
            points: s.signatures.iter().map(|g| g.force.wrench).collect(),
        })
        .collect()
}

impl MapMeta {
    /// The provenance of a map of `task` built from `samples` samples.
    pub fn of(task: &Task, samples: u64) -> Self {
        MapMeta {
            task: task.name.clone(),
            task_fingerprint: task.fingerprint.clone(),
            seed: task.sampling.seed,
            samples,
            keep: task.sampling.keep as u64,
            length_scale: task.contact.length_scale,
            sensor_radius: task.uncertainty.force,
            built_by: format!("comply {}", env!("CARGO_PKG_VERSION")),
        }
    }
}
