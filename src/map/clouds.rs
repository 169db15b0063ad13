//! The map's input from the solve stage: each solved state's labels, command, constraints, the
//! scaled contact wrenches of its representatives, and points of its wrench cone.

use super::build::StateCloud;
use super::table::MapMeta;
use crate::contact::{ContactLabel, StateId, form};
use crate::sim::Discovered;
use crate::solve::{StateSolution, Synthesis};
use crate::task::Task;
use nalgebra::Vector6;

/// The most wrench-cone points a state adds to its cloud.
pub const MAX_CONE_POINTS: usize = 48;

/// Points of the state's wrench cone (docs/design.md §8) at its representative pose, cut where
/// the push-back along `−d₀` is the applied force `f_a`, scaled `[f; m/L]`: each generator
/// alone carrying it (the cut cone's vertices: a contact's normal, or with friction each edge
/// of its friction pyramid), each pair sharing it equally, and all sharing it (at most
/// [`MAX_CONE_POINTS`]). A stiffness-controlled part's contact wrench moves
/// across this set — a peg flat on a face whose spring is wound up presses on one edge — while
/// the representatives' signatures are only its no-moment points. Contacts that take no
/// push-back add no vertex.
pub fn cone_points(
    task: &Task,
    state: &StateSolution,
    scale: crate::solve::Scale,
) -> Vec<Vector6<f64>> {
    let d0 = task.motion.direction;
    let f_a = task.contact.applied_force;
    // The scaled space keeps forces as they are, so the push-back of a scaled generator is its
    // unscaled one's.
    let vertices: Vec<Vector6<f64>> =
        crate::solve::contact_columns(task, &state.state, &state.pose, scale)
            .into_iter()
            .filter_map(|h| {
                let push = -d0.dot(&h.fixed_rows::<3>(0));
                (push > 1e-9).then(|| h * (f_a / push))
            })
            .collect();
    let mut out = vertices.clone();
    'pairs: for i in 0..vertices.len() {
        for j in i + 1..vertices.len() {
            if out.len() + 1 >= MAX_CONE_POINTS {
                break 'pairs;
            }
            out.push((vertices[i] + vertices[j]) / 2.0);
        }
    }
    if vertices.len() > 2 {
        out.push(vertices.iter().sum::<Vector6<f64>>() / vertices.len() as f64);
    }
    out.truncate(MAX_CONE_POINTS);
    out
}

/// The most poses at which [`state_cones`] gives a state's wrench cone.
pub const MAX_CONES: usize = 8;

/// The state's wrench cone at up to [`MAX_CONES`] of its representatives' touch poses, each by
/// its unit generators: every elementary contact's wrench `h_i = [n_i; r_i × n_i]` about the
/// reference point (with friction, the edges of its friction pyramid), scaled `[f; m/L]` and
/// normalised. Every contact wrench the state can
/// carry at that pose, at any share of the load among its contacts, is a nonnegative
/// combination of them. The cone moves with the pose (a peg tilted on an edge has the edge
/// nearer its axis), so the poses are spread: the representatives whose signatures lie
/// farthest from those already chosen, starting from the first. A state with no signature has
/// its cone at its one pose.
pub fn state_cones(
    task: &Task,
    state: &StateSolution,
    scale: crate::solve::Scale,
) -> Vec<Vec<Vector6<f64>>> {
    let unit = |columns: &[Vector6<f64>]| -> Vec<Vector6<f64>> {
        columns
            .iter()
            .filter_map(|h| {
                let n = h.norm();
                (n > 0.0 && n.is_finite()).then(|| h / n)
            })
            .collect()
    };
    let signatures = &state.signatures;
    if signatures.is_empty() {
        let columns = crate::solve::contact_columns(task, &state.state, &state.pose, scale);
        return vec![unit(&columns)];
    }
    let mut chosen = vec![0usize];
    let mut gap: Vec<f64> = signatures
        .iter()
        .map(|s| (s.force.wrench - signatures[0].force.wrench).norm())
        .collect();
    while chosen.len() < MAX_CONES.min(signatures.len()) {
        let (far, d) = gap
            .iter()
            .enumerate()
            .fold((0, -1.0), |b, (i, &d)| if d > b.1 { (i, d) } else { b });
        if d <= 0.0 {
            break;
        }
        chosen.push(far);
        for (g, s) in gap.iter_mut().zip(signatures) {
            *g = g.min((s.force.wrench - signatures[far].force.wrench).norm());
        }
    }
    chosen
        .into_iter()
        .map(|i| unit(&signatures[i].columns))
        .collect()
}

/// One cloud per solved state, in id order, then one per state the rollouts discovered (ids
/// after the report's). A map planned by `rollouts` adds each solved state's `cone_points` to its
/// points and keeps no cones; any other keeps each state's `state_cones` for the query's cone
/// test (docs/design.md §8). Rollout maps do without the test because their rollouts learned
/// what each identified state does under the cone points' identification, and the test, measured
/// on peg_in_hole at 5 000 samples (`--rollouts 4`, 200 trials, seed 101), lost trials
/// (87.0 % against 92.5 %) and made the trials ten times slower (54 s against 5 s of wall time).
pub fn state_clouds(
    task: &Task,
    synthesis: &Synthesis,
    discovered: &[Discovered],
    rollouts: bool,
) -> Vec<StateCloud> {
    let labels = |s: &crate::contact::ContactState| -> Vec<String> {
        s.ids()
            .map(|c| ContactLabel::of(&task.scene, c).to_string())
            .collect()
    };
    let first = synthesis.states.len();
    let found = discovered.iter().enumerate().map(|(k, d)| StateCloud {
        id: StateId::from_index(first + k),
        contacts: labels(&d.state),
        form: form(&task.scene, &d.state),
        count: 0,
        goal: false,
        command: d.command.clone(),
        constraints: None,
        points: d.points.clone(),
        cones: Vec::new(),
    });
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
            points: s
                .signatures
                .iter()
                .map(|g| g.force.wrench)
                .chain(if rollouts {
                    cone_points(task, s, synthesis.scale)
                } else {
                    Vec::new()
                })
                .collect(),
            cones: if rollouts {
                Vec::new()
            } else {
                state_cones(task, s, synthesis.scale)
            },
        })
        .chain(found)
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
