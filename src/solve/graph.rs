//! The transition graph (docs/design.md §7): nodes are the observed states and the goal, an arc is a
//! feasible transition. Each state's next state is the first step of a shortest feasible path to
//! the goal — fewest arcs, then the largest *bottleneck* margin (the smallest margin along the
//! path, so that the chosen route is the most robust of the shortest ones; bottlenecks within
//! [`ROUTE_TIE`] of each other tie), then the smaller id.
//! States with no path are unrecoverable.
//!
//! The graph holds the transitions that were solved: every ordered pair for small graphs, else
//! (see `search::layered`) each state's transitions into the layer of states one arc closer
//! to the goal — all that shortest routes can use.

use crate::contact::StateId;
use crate::math::Twist;
use std::collections::VecDeque;

/// Bottlenecks within this fraction of the widest tie, and the smaller target id takes the
/// route: a solver's rounding (clarabel's margins carry relative errors of up to a few 10⁻⁷)
/// must not choose between routes that are equally robust. Symmetric parts make such ties
/// common: a box peg's four rims give arcs of one margin to the letter.
pub const ROUTE_TIE: f64 = 1e-5;

/// A feasible transition `from → to`. Its rows are not kept (a large graph has hundreds of
/// thousands of arcs, a few hundred bytes of rows each): [`MotionConstraints::transition`] at
/// the source's representative pose gives them again, as the synthesis does for each route's
/// first arc.
///
/// [`MotionConstraints::transition`]: super::transition::MotionConstraints::transition
#[derive(Clone, Debug, PartialEq)]
pub struct Arc {
    /// The source state (report id); its representative pose is where the rows were evaluated.
    pub from: StateId,
    /// The target state (report id).
    pub to: StateId,
    /// The SOCP's `t*` (m/s for a unit `‖S v‖`).
    pub margin: f64,
    /// The transition's twist, `‖S v‖ = 1`.
    pub twist: Twist,
}

/// The graph over `nodes` nodes, node `i` the state of id `i`, with the goal at `goal`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionGraph {
    /// Number of nodes: every state of the report, the goal included.
    pub nodes: usize,
    /// The goal state's id; it has no outgoing arcs.
    pub goal: StateId,
    /// The feasible transitions among those solved, in the order they were solved (by source,
    /// then target; layer by layer for large graphs).
    pub arcs: Vec<Arc>,
}

/// A state's way to the goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Route {
    /// The next state.
    pub next: StateId,
    /// Index in [`TransitionGraph::arcs`] of the arc to `next`.
    pub arc: usize,
    /// Arcs to the goal along the route.
    pub hops: usize,
    /// The smallest margin along the route.
    pub bottleneck: f64,
}

impl TransitionGraph {
    /// Each node's route to the goal, by node: `None` for the goal itself and for unrecoverable
    /// nodes.
    pub fn routes(&self) -> Vec<Option<Route>> {
        let goal = self.goal.index();
        let mut into: Vec<Vec<usize>> = vec![Vec::new(); self.nodes];
        for (k, a) in self.arcs.iter().enumerate() {
            into[a.to.index()].push(k);
        }
        // Hops to the goal, breadth first over reversed arcs.
        let mut hops = vec![usize::MAX; self.nodes];
        hops[goal] = 0;
        let mut queue = VecDeque::from([goal]);
        let mut order = Vec::with_capacity(self.nodes);
        while let Some(j) = queue.pop_front() {
            order.push(j);
            for &k in &into[j] {
                let i = self.arcs[k].from.index();
                if hops[i] == usize::MAX {
                    hops[i] = hops[j] + 1;
                    queue.push_back(i);
                }
            }
        }
        // In order of hops, each node's best arc one hop closer: its bottleneck is final by then.
        let mut out: Vec<Vec<usize>> = vec![Vec::new(); self.nodes];
        for (k, a) in self.arcs.iter().enumerate() {
            out[a.from.index()].push(k);
        }
        let mut bottleneck = vec![f64::NEG_INFINITY; self.nodes];
        bottleneck[goal] = f64::INFINITY;
        let mut routes: Vec<Option<Route>> = vec![None; self.nodes];
        for &i in order.iter().skip(1) {
            let closer: Vec<(usize, StateId, f64)> = out[i]
                .iter()
                .map(|&k| (k, &self.arcs[k]))
                .filter(|(_, a)| hops[a.to.index()] + 1 == hops[i])
                .map(|(k, a)| (k, a.to, a.margin.min(bottleneck[a.to.index()])))
                .collect();
            let widest = closer.iter().map(|c| c.2).fold(f64::NEG_INFINITY, f64::max);
            #[allow(
                clippy::expect_used,
                reason = "breadth-first hops: a node at hop h > 0 was reached by an arc from a node at hop h − 1"
            )]
            let best = closer
                .into_iter()
                .filter(|c| c.2 >= widest - ROUTE_TIE * widest.abs())
                .min_by_key(|c| c.1)
                .expect("a node reached by the search has an arc one hop closer");
            bottleneck[i] = best.2;
            routes[i] = Some(Route {
                next: best.1,
                arc: best.0,
                hops: hops[i],
                bottleneck: best.2,
            });
        }
        routes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(from: usize, to: usize, margin: f64) -> Arc {
        Arc {
            from: StateId::from_index(from),
            to: StateId::from_index(to),
            margin,
            twist: Twist::zeros(),
        }
    }

    #[test]
    fn fewest_arcs_first_then_the_widest_bottleneck() {
        // 0 → 3 directly (thin), 0 → 1 → 3 and 0 → 2 → 3 (wide): the direct arc wins on hops.
        // 4 → 1 → 3 (bottleneck 0.5) beats 4 → 2 → 3 (bottleneck 0.2). 5 is unrecoverable.
        let g = TransitionGraph {
            nodes: 6,
            goal: StateId(3),
            arcs: vec![
                arc(0, 3, 0.01),
                arc(0, 1, 0.9),
                arc(1, 3, 0.5),
                arc(0, 2, 0.9),
                arc(2, 3, 0.9),
                arc(4, 1, 0.8),
                arc(4, 2, 0.2),
                arc(3, 5, 0.9),
            ],
        };
        let r = g.routes();
        assert_eq!(r[0].map(|r| (r.next, r.hops)), Some((StateId(3), 1)));
        assert_eq!(
            r[4].map(|r| (r.next, r.hops, r.bottleneck)),
            Some((StateId(1), 2, 0.5))
        );
        assert_eq!(r[2].map(|r| r.next), Some(StateId(3)));
        assert!(r[3].is_none(), "the goal has no next state");
        assert!(r[5].is_none(), "5 has no way to the goal");
    }

    #[test]
    fn bottlenecks_that_differ_by_rounding_tie_to_the_smaller_target() {
        // 0 → 2 → 1 and 0 → 3 → 1: equal in exact arithmetic, one solver's rounding apart. The
        // smaller target wins whichever rounding is larger; a real difference still decides.
        let tied = |a: f64, b: f64| TransitionGraph {
            nodes: 4,
            goal: StateId(1),
            arcs: vec![arc(0, 3, 0.7), arc(0, 2, 0.7), arc(2, 1, a), arc(3, 1, b)],
        };
        let eps = 0.5 * 3e-7;
        for (a, b) in [(0.5, 0.5 + eps), (0.5 + eps, 0.5)] {
            assert_eq!(tied(a, b).routes()[0].map(|r| r.next), Some(StateId(2)));
        }
        assert_eq!(
            tied(0.5, 0.51).routes()[0].map(|r| r.next),
            Some(StateId(3))
        );
    }
}
