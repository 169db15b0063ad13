//! `[goal]`: the goal contact state, by its elementary contacts' labels, and the direction to
//! track there.

use super::Goal;
use super::file::GoalFile;
use super::validate::{Checker, R};
use crate::contact::{ContactState, MAX_CONTACTS, parse_contact_label};
use crate::geometry::Scene;

impl Checker<'_> {
    /// `[goal]`: one to [`MAX_CONTACTS`] contact labels of `scene`, and an optional unit
    /// `track` direction.
    pub(super) fn goal(&self, g: &GoalFile, scene: &Scene) -> R<Goal> {
        let list = g.contacts.get_ref();
        if list.is_empty() {
            return self.err(
                g.contacts.span(),
                "goal.contacts",
                "must list at least one contact",
            );
        }
        let too_many = || {
            self.err(
                g.contacts.span(),
                "goal.contacts",
                format!("at most {MAX_CONTACTS} contacts"),
            )
        };
        if list.len() > MAX_CONTACTS {
            return too_many();
        }
        let mut ids = Vec::new();
        for (i, label) in list.iter().enumerate() {
            match parse_contact_label(scene, label.get_ref()) {
                Ok(id) => ids.push(id),
                Err(e) => {
                    return self.err(label.span(), &format!("goal.contacts[{i}]"), e.to_string());
                }
            }
        }
        let track = g
            .track
            .as_ref()
            .map(|t| self.unit_vector(t, "goal.track"))
            .transpose()?;
        let Some(state) = ContactState::from_ids(ids) else {
            return too_many();
        };
        Ok(Goal {
            labels: list.iter().map(|l| l.get_ref().clone()).collect(),
            state,
            track,
        })
    }
}
