//! Contact states: canonical sets of principal contacts, and the ids a run numbers them by.

use super::id::ContactId;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The most principal contacts a state holds; a pose with more is an overflow (docs/design.md §4).
pub const MAX_CONTACTS: usize = 16;

/// A contact state: a sorted, deduplicated set of at most [`MAX_CONTACTS`] contact ids.
/// `Copy` and fixed-size so that recording one allocates nothing. Unused slots are zero, so the
/// derived `Eq`, `Hash` and `Ord` see only the set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ContactState {
    len: u8,
    ids: [u32; MAX_CONTACTS],
}

impl ContactState {
    /// No contact: free space.
    pub const EMPTY: ContactState = ContactState {
        len: 0,
        ids: [0; MAX_CONTACTS],
    };

    /// The canonical state of a set of contacts; `None` if more than [`MAX_CONTACTS`] distinct.
    pub fn from_ids(ids: impl IntoIterator<Item = ContactId>) -> Option<Self> {
        let mut s = Self::EMPTY;
        for id in ids {
            if !s.insert(id) {
                return None;
            }
        }
        Some(s)
    }

    /// Inserts in sorted position; returns `false` (and changes nothing) when full.
    pub fn insert(&mut self, id: ContactId) -> bool {
        let n = self.len as usize;
        let at = match self.ids[..n].binary_search(&id.0) {
            Ok(_) => return true,
            Err(at) => at,
        };
        if n == MAX_CONTACTS {
            return false;
        }
        self.ids.copy_within(at..n, at + 1);
        self.ids[at] = id.0;
        self.len += 1;
        true
    }

    /// The number of principal contacts, at most [`MAX_CONTACTS`].
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether the state holds no contact (free space).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The contacts in canonical order: ascending [`ContactId`], so by kind, then fixed piece,
    /// fixed feature and moving feature.
    pub fn ids(&self) -> impl ExactSizeIterator<Item = ContactId> + '_ {
        self.ids[..self.len as usize].iter().map(|&i| ContactId(i))
    }

    /// Whether contact `id` is one of the state's.
    pub fn contains(&self, id: ContactId) -> bool {
        self.ids[..self.len as usize].binary_search(&id.0).is_ok()
    }

    /// The fixed features the state touches, by kind: each contact with its moving feature
    /// numbered 0, duplicates merged. The rollouts' coarser state (docs/design.md §7): a peg
    /// resting on a wall's top is one such state wherever along the wall, and whichever of its
    /// vertices are within δ.
    pub fn fixed_features(&self) -> ContactState {
        let mut s = Self::EMPTY;
        for id in self.ids() {
            // Never full: it holds at most as many ids as `self`.
            // The kind, piece and fixed field (with its dimension: a fixed edge under a moving
            // face is not the fixed vertex of the same number).
            s.insert(ContactId(id.0 & !0xfff));
        }
        s
    }
}

/// A contact state's id in a run: its position in the report's state list (by descending count,
/// the goal last when no sample reached it), and the same number in the solve stage, the map
/// and the simulator. A state id is a `u32` on disk — serialised as the bare number, so reports
/// and `.cmap` files read the same as with a plain integer — and a type of its own in the code,
/// so that it cannot be mixed up with the map's other `u32`s (point, cell, class and resolution
/// indices).
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct StateId(pub u32);

impl StateId {
    /// The state at position `index` of the state list.
    ///
    /// # Panics
    /// When `index` does not fit a `u32` (no run has 2³² states).
    #[allow(
        clippy::expect_used,
        reason = "states are distinct touches of at most 2^64 samples kept in memory; 2^32 of them is out of reach"
    )]
    pub fn from_index(index: usize) -> Self {
        StateId(u32::try_from(index).expect("a state id fits in a u32"))
    }

    /// The state's position in the state list (and in every list indexed like it).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl From<u32> for StateId {
    fn from(id: u32) -> Self {
        StateId(id)
    }
}

impl From<StateId> for u32 {
    fn from(id: StateId) -> Self {
        id.0
    }
}

/// The bare number, with the formatter's width and alignment (`{:>4}` pads it like an integer).
impl fmt::Display for StateId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

/// The bare number too, so that lists of ids read `[0, 3]` in messages (`comply inspect` prints
/// a resolution's states with `{:?}`), as they did when ids were plain integers.
impl fmt::Debug for StateId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&self.0, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactKind;

    #[test]
    fn states_are_canonical_sets() {
        let a = ContactId::new(ContactKind::EdgeEdge, 0, 3, 4);
        let b = ContactId::new(ContactKind::FixedFaceMovingVertex, 1, 2, 5);
        let s1 = ContactState::from_ids([a, b, a]).unwrap();
        let s2 = ContactState::from_ids([b, a]).unwrap();
        assert_eq!(s1, s2);
        assert_eq!(s1.len(), 2);
        assert_eq!(s1.ids().collect::<Vec<_>>(), vec![b, a]);
    }

    #[test]
    fn more_than_sixteen_contacts_do_not_fit() {
        let ids = (0..17).map(|i| ContactId::new(ContactKind::EdgeEdge, 0, i, 0));
        assert!(ContactState::from_ids(ids.clone().take(16)).is_some());
        assert!(ContactState::from_ids(ids).is_none());
    }

    #[test]
    fn a_state_id_reads_and_writes_as_its_number() {
        let id = StateId(300);
        assert_eq!(serde_json::to_string(&id).unwrap(), "300");
        assert_eq!(serde_json::from_str::<StateId>("300").unwrap(), id);
        assert_eq!(
            postcard::to_allocvec(&id).unwrap(),
            postcard::to_allocvec(&300u32).unwrap()
        );
        assert_eq!(
            postcard::to_allocvec(&Some(vec![id])).unwrap(),
            postcard::to_allocvec(&Some(vec![300usize])).unwrap()
        );
        assert_eq!(format!("[{id:>5}]"), "[  300]");
        assert_eq!(format!("{:?}", vec![StateId(0), id]), "[0, 300]");
        assert_eq!(StateId::from_index(7).index(), 7);
    }
}
