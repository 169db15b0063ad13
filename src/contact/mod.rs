//! Elementary contacts (`SV`, `EE`), the principal contacts they group into, and contact states
//! (docs/design.md §4).

mod classify;
mod evaluate;
mod form;
mod id;
mod key;
mod label;
mod principal;
mod state;

pub use classify::{Classifier, Contact, PARALLEL_EDGES};
pub(crate) use evaluate::closest_points;
pub use evaluate::evaluate;
pub use form::form;
pub use id::{ContactId, ContactKind, ELEMENT_BITS, PrincipalKind};
pub use key::state_key;
pub use label::{ContactLabel, LabelledContactError, parse_contact_label};
pub use principal::{
    Expansion, MAX_POINTS, MEMBER_FRACTION, elementary, elementary_of, elementary_toward, part_of,
    points_of, reduce, reduce_contacts,
};
pub use state::{ContactState, MAX_CONTACTS, StateId};
