//! The aggregate of a sampling run: distinct contact states with counts and representatives.

use crate::contact::ContactState;
use rustc_hash::FxHashMap;

/// One state's tally.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateStats {
    /// Samples that reached this state.
    pub count: u64,
    /// The smallest sample indices that reached this state, ascending, at most `keep`.
    pub representatives: Vec<u64>,
}

/// Counts per distinct contact state over a set of sample indices, plus the samples that made no
/// state. A pure function of the set of indices: merging histograms of disjoint index sets is
/// exact, associative and commutative, so thread count, batch size and sharding cannot change it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateHistogram {
    /// Representatives kept per state (`sampling.keep`).
    pub keep: usize,
    /// Samples recorded, of every outcome.
    pub samples: u64,
    /// Samples that touched nothing within `motion.travel`.
    pub missed: u64,
    /// Samples that overlapped a fixed part at their start pose.
    pub start_overlap: u64,
    /// Samples whose touch had more than `MAX_CONTACTS` principal contacts.
    pub overflow: u64,
    /// Every distinct state reached, with its tally (unordered: [`StateHistogram::sorted`] gives
    /// report order).
    pub states: FxHashMap<ContactState, StateStats>,
}

impl StateHistogram {
    /// An empty histogram that keeps `keep` representatives per state.
    pub fn new(keep: usize) -> Self {
        StateHistogram {
            keep,
            samples: 0,
            missed: 0,
            start_overlap: 0,
            overflow: 0,
            states: FxHashMap::default(),
        }
    }

    /// Sample `index` reached `state`: counted, and kept as a representative if it is among the
    /// `keep` smallest indices of the state so far.
    pub fn record_state(&mut self, state: ContactState, index: u64) {
        self.samples += 1;
        let keep = self.keep;
        let stats = self.states.entry(state).or_insert_with(|| StateStats {
            count: 0,
            representatives: Vec::with_capacity(keep.min(64)),
        });
        stats.count += 1;
        let reps = &mut stats.representatives;
        if reps.len() < keep && reps.last().is_none_or(|&l| l < index) {
            reps.push(index);
        } else if reps.last().is_some_and(|&l| index < l) {
            let at = reps.partition_point(|&r| r < index);
            reps.insert(at, index);
            reps.truncate(keep);
        }
    }

    /// A sample touched nothing.
    pub fn record_missed(&mut self) {
        self.samples += 1;
        self.missed += 1;
    }

    /// A sample overlapped a fixed part at its start.
    pub fn record_start_overlap(&mut self) {
        self.samples += 1;
        self.start_overlap += 1;
    }

    /// A sample touched with more principal contacts than a state holds.
    pub fn record_overflow(&mut self) {
        self.samples += 1;
        self.overflow += 1;
    }

    /// Adds a histogram of a disjoint set of sample indices.
    pub fn merge(&mut self, other: StateHistogram) {
        assert_eq!(
            self.keep, other.keep,
            "histograms keep different numbers of representatives"
        );
        self.samples += other.samples;
        self.missed += other.missed;
        self.start_overlap += other.start_overlap;
        self.overflow += other.overflow;
        for (state, theirs) in other.states {
            match self.states.get_mut(&state) {
                None => {
                    self.states.insert(state, theirs);
                }
                Some(ours) => {
                    ours.count += theirs.count;
                    ours.representatives =
                        merge_smallest(&ours.representatives, &theirs.representatives, self.keep);
                }
            }
        }
    }

    /// States in [`report_order`]: the order report ids follow.
    pub fn sorted(&self) -> Vec<(&ContactState, &StateStats)> {
        let mut v: Vec<_> = self.states.iter().collect();
        v.sort_by(|a, b| {
            report_order(
                (a.1.count, a.1.representatives.first().copied()),
                (b.1.count, b.1.representatives.first().copied()),
            )
            .then(a.0.cmp(b.0))
        });
        v
    }
}

/// The order of states in a report, from `(count, smallest representative)`: by descending count,
/// ties by the smallest sample index that reached the state. Representatives of different states
/// are different samples, so this orders any two reached states, and it needs nothing but what a
/// report holds: `comply merge` sorts merged shards exactly as one run does.
pub fn report_order(a: (u64, Option<u64>), b: (u64, Option<u64>)) -> std::cmp::Ordering {
    b.0.cmp(&a.0).then(a.1.cmp(&b.1))
}

/// The `keep` smallest of two ascending lists of distinct indices, ascending.
pub fn merge_smallest(a: &[u64], b: &[u64], keep: usize) -> Vec<u64> {
    let mut out = Vec::with_capacity(keep.min(a.len() + b.len()));
    let (mut i, mut j) = (0, 0);
    while out.len() < keep && (i < a.len() || j < b.len()) {
        if j == b.len() || (i < a.len() && a[i] < b[j]) {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactId, ContactKind};

    fn state(k: usize) -> ContactState {
        ContactState::from_ids([ContactId::new(ContactKind::FixedFaceMovingVertex, 0, 0, k)])
            .unwrap()
    }

    #[test]
    fn representatives_are_the_smallest_indices_whatever_the_order() {
        let mut a = StateHistogram::new(3);
        for i in [9, 2, 7, 5, 1, 8] {
            a.record_state(state(0), i);
        }
        assert_eq!(a.states[&state(0)].representatives, vec![1, 2, 5]);
        assert_eq!(a.states[&state(0)].count, 6);
    }

    #[test]
    fn merging_is_order_independent() {
        let parts: Vec<StateHistogram> = (0..3)
            .map(|p| {
                let mut h = StateHistogram::new(2);
                for i in (p * 10)..(p * 10 + 10) {
                    h.record_state(state((i % 3) as usize), i);
                }
                h.record_missed();
                h
            })
            .collect();
        let mut ab_c = parts[0].clone();
        ab_c.merge(parts[1].clone());
        ab_c.merge(parts[2].clone());
        let mut c_ba = parts[2].clone();
        c_ba.merge(parts[1].clone());
        c_ba.merge(parts[0].clone());
        assert_eq!(ab_c, c_ba);
        assert_eq!(ab_c.samples, 33);
        assert_eq!(ab_c.states[&state(0)].representatives, vec![0, 3]);
    }
}
