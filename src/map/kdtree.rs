//! A k-d tree over the map's representative wrenches (scaled N) for the query of last resort
//! ([`super::ComplianceMap::nearest_hit_scaled_among`]): the nearest point to a wrench among
//! those whose reach touches the wrench's `3⁶`-cell block. Each node keeps its points' bounding
//! box and their largest reach, so a subtree is skipped when its box is no nearer than the best
//! point found, or farther from the block than any of its points reaches. The coarse-cell scan
//! it replaced visited every point in up to `2⁶` blocks of `2R + 1` cells a side, which on
//! peg_in_hole's map (cells of 2 N, reaches of a few N) was nearly every point, 22 times a
//! control period.

use nalgebra::Vector6;

/// Points per leaf.
const LEAF: usize = 16;

/// No child.
const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 6],
    hi: [f64; 6],
    /// The largest reach of its points (scaled N).
    reach: f64,
    /// Its points: `order[start..end]`.
    start: u32,
    end: u32,
    /// Children (both [`NONE`] for a leaf).
    left: u32,
    right: u32,
}

/// The tree: nodes, the root first, and the points in leaf order (their wrenches and reaches
/// copied there, so that a leaf's points are contiguous).
#[derive(Clone, Debug, Default)]
pub(super) struct KdTree {
    nodes: Vec<Node>,
    /// The point index (the caller's) at each leaf position.
    order: Vec<u32>,
    w: Vec<Vector6<f64>>,
    reach: Vec<f64>,
}

/// A box `[lo, hi]` in scaled wrench space.
#[derive(Clone, Copy, Debug)]
pub(super) struct Block {
    pub lo: [f64; 6],
    pub hi: [f64; 6],
}

/// Squared distance from `w` to `[lo, hi]`.
fn to_box(w: &Vector6<f64>, lo: &[f64; 6], hi: &[f64; 6]) -> f64 {
    (0..6)
        .map(|k| {
            let g = (lo[k] - w[k]).max(w[k] - hi[k]).max(0.0);
            g * g
        })
        .sum()
}

/// Squared distance between two boxes.
fn box_to_box(a: &Block, lo: &[f64; 6], hi: &[f64; 6]) -> f64 {
    (0..6)
        .map(|k| {
            let g = (a.lo[k] - hi[k]).max(lo[k] - a.hi[k]).max(0.0);
            g * g
        })
        .sum()
}

impl KdTree {
    /// The tree of points `w` with reaches `reach` (both by point index).
    pub fn new(w: &[Vector6<f64>], reach: &[f64]) -> Self {
        let mut tree = KdTree {
            nodes: Vec::with_capacity(2 * w.len() / LEAF + 1),
            order: (0..w.len() as u32).collect(),
            w: Vec::new(),
            reach: Vec::new(),
        };
        if !w.is_empty() {
            tree.split(w, reach, 0, w.len());
        }
        tree.w = tree.order.iter().map(|&i| w[i as usize]).collect();
        tree.reach = tree.order.iter().map(|&i| reach[i as usize]).collect();
        tree
    }

    /// Builds the node of `order[start..end]`, returns its index.
    fn split(&mut self, w: &[Vector6<f64>], reach: &[f64], start: usize, end: usize) -> u32 {
        let mut lo = [f64::INFINITY; 6];
        let mut hi = [f64::NEG_INFINITY; 6];
        let mut most = 0.0f64;
        for &i in &self.order[start..end] {
            let p = &w[i as usize];
            for k in 0..6 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            most = most.max(reach[i as usize]);
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            reach: most,
            start: start as u32,
            end: end as u32,
            left: NONE,
            right: NONE,
        });
        if end - start > LEAF {
            let axis = (0..6)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = start + (end - start) / 2;
            self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                w[a as usize][axis]
                    .total_cmp(&w[b as usize][axis])
                    .then(a.cmp(&b))
            });
            let left = self.split(w, reach, start, mid);
            let right = self.split(w, reach, mid, end);
            let node = &mut self.nodes[id as usize];
            node.left = left;
            node.right = right;
        }
        id
    }

    /// The point nearest `q` (Euclidean) among those whose reach touches `block` (the squared
    /// distance from the point to the block at most its reach squared) and that `accept` takes:
    /// its distance and index. Of points at one distance, the smallest index.
    pub fn nearest(
        &self,
        q: &Vector6<f64>,
        block: &Block,
        accept: &dyn Fn(u32) -> bool,
    ) -> Option<(f64, u32)> {
        if self.nodes.is_empty() {
            return None;
        }
        // (squared distance, index)
        let mut best = (f64::INFINITY, u32::MAX);
        // A fixed stack, so that the query allocates nothing (the C API's promise): depth-first,
        // each level leaves at most one sibling pending, and a median split's depth is at most
        // ⌈log₂(n / LEAF)⌉ + 1, under 30 for any u32 count.
        let mut stack = [(0.0f64, 0u32); 64];
        let mut pending = 1;
        while pending > 0 {
            pending -= 1;
            let (bound, id) = stack[pending];
            let node = &self.nodes[id as usize];
            if bound > best.0 || box_to_box(block, &node.lo, &node.hi) > node.reach * node.reach {
                continue;
            }
            if node.left == NONE {
                for at in node.start as usize..node.end as usize {
                    let (p, i) = (&self.w[at], self.order[at]);
                    let d = (p - q).norm_squared();
                    if d > best.0 || (d == best.0 && i > best.1) {
                        continue;
                    }
                    let r = self.reach[at];
                    if to_box(p, &block.lo, &block.hi) > r * r || !accept(i) {
                        continue;
                    }
                    best = (d, i);
                }
                continue;
            }
            let (a, b) = (node.left, node.right);
            let da = to_box(q, &self.nodes[a as usize].lo, &self.nodes[a as usize].hi);
            let db = to_box(q, &self.nodes[b as usize].lo, &self.nodes[b as usize].hi);
            // The nearer child is searched first: pushed last.
            let (near, far) = if da <= db {
                ((da, a), (db, b))
            } else {
                ((db, b), (da, a))
            };
            stack[pending] = far;
            stack[pending + 1] = near;
            pending += 2;
        }
        (best.1 != u32::MAX).then(|| (best.0.sqrt(), best.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::random::test_uniform as uniform;

    #[test]
    fn the_tree_finds_what_a_scan_of_every_point_finds() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let n = 3_000;
        let w: Vec<Vector6<f64>> = (0..n)
            .map(|_| Vector6::from_fn(|_, _| 10.0 * uniform(&mut s)))
            .collect();
        let reach: Vec<f64> = (0..n).map(|_| 3.0 + 2.0 * uniform(&mut s)).collect();
        let tree = KdTree::new(&w, &reach);
        for trial in 0..500 {
            let q = Vector6::from_fn(|_, _| 14.0 * uniform(&mut s));
            let block = Block {
                lo: std::array::from_fn(|k| q[k] - 1.5),
                hi: std::array::from_fn(|k| q[k] + 2.5),
            };
            let odd = trial % 3 == 0;
            let accept = |i: u32| !odd || i % 2 == 1;
            let scan = (0..n as u32)
                .filter(|&i| {
                    to_box(&w[i as usize], &block.lo, &block.hi) <= reach[i as usize].powi(2)
                        && accept(i)
                })
                .map(|i| ((w[i as usize] - q).norm(), i))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            assert_eq!(tree.nearest(&q, &block, &accept), scan, "trial {trial}");
        }
        assert_eq!(
            KdTree::new(&[], &[]).nearest(
                &Vector6::zeros(),
                &Block {
                    lo: [0.0; 6],
                    hi: [1.0; 6]
                },
                &|_| true
            ),
            None
        );
    }
}
