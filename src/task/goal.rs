//! `[goal]`: the goal contact state, by its contacts' labels (elementary ones are grouped into
//! principal contacts as a pose's are) or by the moving part's
//! assembled pose, and the direction to track there.

use super::Goal;
use super::file::{GoalFile, PoseFile, S};
use super::validate::{Checker, R};
use crate::contact::{
    Classifier, ContactLabel, ContactState, MAX_CONTACTS, parse_contact_label, reduce,
    reduce_contacts,
};
use crate::geometry::Scene;

/// The labels of a state's principal contacts, in the state's order.
fn principal_labels(scene: &Scene, state: &ContactState) -> Vec<String> {
    state
        .ids()
        .map(|id| ContactLabel::of(scene, id).to_string())
        .collect()
}

impl Checker<'_> {
    /// `[goal]`: the goal state, by one to [`MAX_CONTACTS`] contact labels of `scene`
    /// (`contacts`) or as the contacts (within δ = `tolerance`) of the moving part at the
    /// assembled `pose`, and an optional unit `track` direction.
    pub(super) fn goal(&self, g: &GoalFile, scene: &Scene, tolerance: f64) -> R<Goal> {
        let (labels, state) = match (&g.contacts, &g.pose) {
            (Some(list), None) => self.goal_by_labels(list, scene, tolerance)?,
            (None, Some(pose)) => self.goal_by_pose(pose, scene, tolerance)?,
            (Some(list), Some(_)) => {
                return self.err(
                    list.span(),
                    "goal.contacts",
                    "give the goal by `contacts` or by `pose`, not both",
                );
            }
            (None, None) => {
                return Err(super::TaskError::at(
                    self.path,
                    self.source,
                    None,
                    "goal",
                    "needs `contacts` (the goal's contact labels) or `pose` (the moving part's pose once assembled)".into(),
                ));
            }
        };
        let track = g
            .track
            .as_ref()
            .map(|t| self.unit_vector(t, "goal.track"))
            .transpose()?;
        Ok(Goal {
            labels,
            state,
            track,
        })
    }

    fn goal_by_labels(
        &self,
        list: &S<Vec<S<String>>>,
        scene: &Scene,
        tolerance: f64,
    ) -> R<(Vec<String>, ContactState)> {
        let too_many = || {
            self.err(
                list.span(),
                "goal.contacts",
                format!("at most {MAX_CONTACTS} contacts"),
            )
        };
        if list.get_ref().is_empty() {
            return self.err(
                list.span(),
                "goal.contacts",
                "must list at least one contact",
            );
        }
        if list.get_ref().len() > MAX_CONTACTS {
            return too_many();
        }
        let mut ids = Vec::new();
        for (i, label) in list.get_ref().iter().enumerate() {
            match parse_contact_label(scene, label.get_ref()) {
                Ok(id) => ids.push(id),
                Err(e) => {
                    return self.err(label.span(), &format!("goal.contacts[{i}]"), e.to_string());
                }
            }
        }
        let Some(state) = reduce(scene, tolerance, ids) else {
            return too_many();
        };
        Ok((principal_labels(scene, &state), state))
    }

    /// The state the moving part is in at `pose`, classified as every sample's first touch is.
    fn goal_by_pose(
        &self,
        pose: &S<PoseFile>,
        scene: &Scene,
        tolerance: f64,
    ) -> R<(Vec<String>, ContactState)> {
        let at = self.pose(pose.get_ref(), "goal.pose")?
            * nalgebra::Translation3::from(scene.moving.reference);
        let mut classifier = Classifier::new(scene, tolerance);
        let contacts = classifier.classify(&at);
        if contacts.is_empty() {
            return self.err(
                pose.span(),
                "goal.pose",
                format!(
                    "at this pose the moving part touches nothing within contact.tolerance ({} m): it is not the assembled pose",
                    super::show_number(tolerance)
                ),
            );
        }
        let Some(state) = reduce_contacts(scene, tolerance, contacts) else {
            return self.err(
                pose.span(),
                "goal.pose",
                format!(
                    "at this pose the moving part touches through more than the {MAX_CONTACTS} principal contacts a state holds"
                ),
            );
        };
        Ok((principal_labels(scene, &state), state))
    }
}
