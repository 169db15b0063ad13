//! Contact states: canonical sets of elementary contacts.

use super::id::ContactId;

/// The most elementary contacts a state holds; a pose with more is an overflow (DESIGN §4).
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

    /// The number of elementary contacts, at most [`MAX_CONTACTS`].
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
}
