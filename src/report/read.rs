//! Reading a report back: the format check, and a state's contacts turned back into the task's
//! contact ids for a build from a report.

use super::{FORMAT, Report, StateReport};
use crate::Error;
use crate::contact::{ContactState, parse_contact_label};
use crate::geometry::Scene;
use crate::solve::StateInput;
use std::path::Path;

impl Report {
    /// The report at `path`, refused unless it is `comply-report/2` JSON.
    pub fn read(path: &Path) -> crate::Result<Report> {
        let name = path.display();
        let bytes = crate::input::read_bounded(path, crate::input::MAX_REPORT_BYTES, "a report")
            .map_err(|e| Error::bad_input(format!("cannot read the report `{name}`: {e}")))?;
        Report::from_json(&bytes, &name.to_string())
    }

    /// A report from JSON bytes; `name` calls the bytes in errors.
    pub fn from_json(bytes: &[u8], name: &str) -> crate::Result<Report> {
        let value: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| {
            Error::bad_input(format!(
                "`{name}` is not a {FORMAT} report: it is not JSON ({e})"
            ))
        })?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some("comply-report/1") => {
                return Err(Error::bad_input(format!(
                    "`{name}` is a comply-report/1 report, whose states are sets of elementary contacts; this comply reads {FORMAT} (states of principal contacts): sample the task again"
                )));
            }
            Some(other) => {
                return Err(Error::bad_input(format!(
                    "`{name}` is a `{other}` file, not a {FORMAT} report (as sampling or building writes it)"
                )));
            }
            None => {
                return Err(Error::bad_input(format!(
                    "`{name}` is not a {FORMAT} report: it has no `format` key"
                )));
            }
        }
        let mut report: Report = serde_json::from_value(value)
            .map_err(|e| Error::bad_input(format!("`{name}` is a damaged {FORMAT} report: {e}")))?;
        for s in &mut report.states {
            let key = crate::contact::state_key(
                &s.contacts
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>(),
            );
            if s.key.is_empty() {
                s.key = key;
            } else if s.key != key {
                return Err(Error::bad_input(format!(
                    "`{name}` is a damaged {FORMAT} report: state {} has the key `{}`, but its contacts' key is `{key}`",
                    s.id, s.key
                )));
            }
        }
        Ok(report)
    }
}

impl StateReport {
    /// This state as the solve stage takes it, its contacts parsed against `scene`'s labels.
    pub fn to_input(&self, scene: &Scene) -> Result<StateInput, String> {
        if self.contacts.is_empty() {
            return Err(format!(
                "state {} lists no contacts, and a state is a touch: at least one",
                self.id
            ));
        }
        let mut ids = Vec::with_capacity(self.contacts.len());
        for c in &self.contacts {
            let text = c.to_string();
            ids.push(parse_contact_label(scene, &text).map_err(|e| {
                format!(
                    "state {}'s contact `{text}` is not one of the task's: {e}",
                    self.id
                )
            })?);
        }
        let state = ContactState::from_ids(ids)
            .ok_or_else(|| format!("state {} lists more contacts than a state holds", self.id))?;
        Ok(StateInput {
            id: self.id,
            state,
            count: self.count,
            representatives: self.representatives.clone(),
        })
    }
}
