//! Force signatures (docs/design.md §6): each state's representative samples regenerated from their
//! indices, the force QP at each one's touch pose, and the pose the state's motions are solved
//! at.

use super::force::{
    ContactFrame, ForceMethod, ForceSolution, ForceSolver, ForceStatus, friction_generators,
    solve_force, solve_force_friction,
};
use super::scale::Scale;
use super::synthesis::{SolveCounts, StateInput};
use crate::contact::{Classifier, ContactState, elementary, evaluate, reduce_contacts};
use crate::math::{Pose, Pt3, Vec3, force_wrench, tangents};
use crate::sample::{CpuSampler, SampleDraw, SweepOutcome, draw_sample, sensor_error};
use crate::task::Task;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Where a state's representative pose (the pose its `h` vectors are evaluated at) came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PoseSource {
    /// The touch pose of this representative sample (the smallest index that regenerates into
    /// the state).
    Representative(u64),
    /// No sample reached the state (a goal with count 0): the touch pose of the nominal approach
    /// (nominal start pose along `motion.direction`).
    NominalTouch,
    /// Not even the nominal approach touches: the nominal start pose.
    Nominal,
}

/// One representative sample's force signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    /// The sample's index in the run (its draws are `words(seed, index, k)`, docs/design.md §5).
    pub index: u64,
    /// The force QP at the sample's touch pose, scaled space.
    pub force: ForceSolution,
    /// The sample's sensor error `e` (scaled, from `sensor_error`).
    pub sensor: Vector6<f64>,
    /// The generators of the state's wrench cone at the sample's touch pose, scaled
    /// ([`contact_columns`]): each contact's wrench `ĥ_i`, the force QP's columns; with
    /// friction, the edges of each contact's friction pyramid.
    pub columns: Vec<Vector6<f64>>,
}

impl Signature {
    /// The sensed wrench `ŵ_s = ŵ_c + e`, scaled.
    pub fn sensed(&self) -> Vector6<f64> {
        self.force.wrench + self.sensor
    }
}

/// The scaled applied wrench `ŵ_e = [f_a d; 0]` for commanded direction `d`.
pub fn applied_wrench(task: &Task, direction: &Vec3) -> Vector6<f64> {
    let f = direction * task.contact.applied_force;
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

/// The generators of `state`'s wrench cone with the moving part at `pose`, scaled, about the
/// reference point (the pose's origin): without friction the wrench `ĥ_i` of each elementary
/// contact that stands for its principal contacts ([`elementary`]), the force QP's columns;
/// with friction the edges of each one's friction pyramid ([`friction_generators`]).
pub fn contact_columns(
    task: &Task,
    state: &ContactState,
    pose: &Pose,
    scale: Scale,
) -> Vec<Vector6<f64>> {
    if task.contact.friction == 0.0 {
        let reference = Pt3::from(pose.translation.vector);
        return elementary(&task.scene, state, pose, task.contact.tolerance)
            .into_iter()
            .map(|id| scale.wrench(&evaluate(&task.scene, id, pose).h(&reference)))
            .collect();
    }
    friction_generators(
        &contact_frames(task, state, pose, scale),
        task.contact.friction,
    )
}

/// Each elementary contact's scaled wrench frame at `pose` (as [`contact_columns`]'s
/// contacts): the unit normal force's wrench `ĥ_n` and those of the two tangents
/// ([`crate::math::tangents`]).
pub fn contact_frames(
    task: &Task,
    state: &ContactState,
    pose: &Pose,
    scale: Scale,
) -> Vec<ContactFrame> {
    let reference = Pt3::from(pose.translation.vector);
    elementary(&task.scene, state, pose, task.contact.tolerance)
        .into_iter()
        .map(|id| {
            let c = evaluate(&task.scene, id, pose);
            let (t1, t2) = tangents(&c.normal);
            [c.normal, t1, t2].map(|d| scale.wrench(&force_wrench(&c.point, &d, &reference)))
        })
        .collect()
}

/// The force QP of one representative sample; `None` when it does not regenerate a touch.
/// `Some((pose, matches, signature))`.
fn signature(
    task: &Task,
    sampler: &CpuSampler,
    classifier: &mut Classifier,
    state: &ContactState,
    index: u64,
    method: ForceMethod,
    scale: Scale,
) -> Option<(Pose, bool, Signature)> {
    let draw = draw_sample(task, task.sampling.seed, index);
    let pose = sampler.touch_pose(&draw).ok()?;
    let matches = reduce_contacts(
        &task.scene,
        task.contact.tolerance,
        classifier.classify(&pose),
    )
    .is_some_and(|s| s == *state);
    let mu = task.contact.friction;
    let applied = applied_wrench(task, &draw.direction);
    let (columns, force) = if mu > 0.0 {
        let frames = contact_frames(task, state, &pose, scale);
        let force = solve_force_friction(&frames, &applied, mu);
        (friction_generators(&frames, mu), force)
    } else {
        let columns = contact_columns(task, state, &pose, scale);
        let force = solve_force(&columns, &applied, method);
        (columns, force)
    };
    Some((
        pose,
        matches,
        Signature {
            index,
            force,
            sensor: sensor_error(task, index),
            columns,
        },
    ))
}

/// The touch pose of the nominal approach, or the nominal pose.
fn nominal_pose(task: &Task, sampler: &CpuSampler) -> (Pose, PoseSource) {
    let start = task.scene.moving.pose;
    let draw = SampleDraw {
        start,
        direction: task.motion.direction,
    };
    match sampler.touch_pose(&draw) {
        Ok(p) => (p, PoseSource::NominalTouch),
        Err(SweepOutcome::Touch { .. }) => unreachable!("touch_pose returns touches as Ok"),
        Err(_) => (start, PoseSource::Nominal),
    }
}

/// What [`sign_state`] found for one state.
pub(super) struct Signed {
    /// The usable force signatures, by representative.
    pub(super) signatures: Vec<Signature>,
    pub(super) skipped: usize,
    pub(super) mismatched: usize,
    pub(super) failed: usize,
    /// The touch pose the state's motions are solved at, and the representative it is of.
    pub(super) pose: Option<(Pose, u64)>,
    pub(super) force_s: f64,
    /// The force-QP counts (`force_*`) of this state.
    pub(super) counts: SolveCounts,
}

/// One state's force signatures: the force QP of each representative that regenerates a touch,
/// and the state's pose — the touch pose of the first representative whose CPU classification
/// is the state, else of the first that touches at all (none when no representative touches).
pub(super) fn sign_state(
    task: &Task,
    sampler: &CpuSampler,
    input: &StateInput,
    method: ForceMethod,
    scale: Scale,
) -> Signed {
    let t = Instant::now();
    let mut classifier = sampler.classifier();
    let mut out = Signed {
        signatures: Vec::with_capacity(input.representatives.len()),
        skipped: 0,
        mismatched: 0,
        failed: 0,
        pose: None,
        force_s: 0.0,
        counts: SolveCounts::default(),
    };
    let mut fallback_pose = None;
    for &index in &input.representatives {
        let Some((pose, matches, sig)) = signature(
            task,
            sampler,
            &mut classifier,
            &input.state,
            index,
            method,
            scale,
        ) else {
            out.skipped += 1;
            continue;
        };
        if matches {
            out.pose = out.pose.or(Some((pose, index)));
        } else {
            out.mismatched += 1;
            fallback_pose = fallback_pose.or(Some((pose, index)));
        }
        out.counts.count_force(&sig.force);
        if sig.force.status.is_usable() {
            out.signatures.push(sig);
        } else {
            out.failed += 1;
        }
    }
    out.pose = out.pose.or(fallback_pose);
    out.force_s = t.elapsed().as_secs_f64();
    out
}

/// Each state's representative pose, where its `h` vectors are evaluated: the pose
/// [`sign_state`] found, else (no representative touched) the nominal approach's.
pub(super) fn representative_poses(
    task: &Task,
    sampler: &CpuSampler,
    signed: &[Signed],
) -> Vec<(Pose, PoseSource)> {
    let nominal = nominal_pose(task, sampler);
    signed
        .iter()
        .map(|s| match s.pose {
            Some((p, i)) => (p, PoseSource::Representative(i)),
            None => nominal,
        })
        .collect()
}

impl SolveCounts {
    /// Counts one force QP: by solver, and whether it was inaccurate or failed.
    fn count_force(&mut self, force: &ForceSolution) {
        match force.status {
            ForceStatus::Failed(_) => self.force_failed += 1,
            ForceStatus::Inaccurate => self.force_inaccurate += 1,
            ForceStatus::Solved => {}
        }
        match force.solver {
            ForceSolver::Nnls => self.force_nnls += 1,
            ForceSolver::Clarabel => self.force_clarabel += 1,
        }
    }

    /// Adds the force-QP counts of `other`.
    pub(super) fn add_forces(&mut self, other: &SolveCounts) {
        self.force_nnls += other.force_nnls;
        self.force_clarabel += other.force_clarabel;
        self.force_inaccurate += other.force_inaccurate;
        self.force_failed += other.force_failed;
    }
}
