//! Elementary contacts (`SV`, `EE`) and contact states (docs/design.md §4).

mod classify;
mod evaluate;
mod form;
mod id;
mod key;
mod label;
mod state;

pub use classify::{Classifier, Contact, PARALLEL_EDGES};
pub use evaluate::evaluate;
pub use form::form;
pub use id::{ContactId, ContactKind};
pub use key::state_key;
pub use label::{ContactLabel, LabelledContactError, parse_contact_label};
pub use state::{ContactState, MAX_CONTACTS, StateId};
