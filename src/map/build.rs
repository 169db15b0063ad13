//! Building the compliance map from the states' sensed-wrench clouds (docs/design.md §8).
//!
//! Each state brings the scaled contact wrenches `ŵ_c` of its representative samples. A sensed
//! wrench `ŵ_s = ŵ_c + e` of that state lies within the sensor radius `ε` of the state's set of
//! possible `ŵ_c`. The representatives sample that set; the largest distance from a
//! representative to its nearest fellow (the state's *cloud gap* `γ`, zero for a single point)
//! estimates how far the set reaches beyond them. Representatives closer than
//! [`MapSettings::merge`] to one already kept add nothing and are merged. So each point explains
//! the sensed wrenches within its state's **reach** `ε + γ + merge`, and is listed in every grid
//! cell its reach touches.
//!
//! A cell that points of states with different commands reach is **ambiguous**. The overlapping
//! states are resolved together: by a joint SOCP over all their motion constraints when one twist
//! satisfies them all (`t* > margin`), else by the majority, flagged: the state with the most
//! samples and, added greedily by descending count, every other overlapping state that one joint
//! twist can still serve with it (with nobody to add, the majority's own command). The overlap
//! lists, for each pair of states whose regions meet, the cells both reach and the ambiguous ones
//! among them.

use super::grid::{CellKey, Grid};
use super::table::{Cell, ComplianceMap, MapBody, MapMeta, MapState, Resolution, ResolutionMethod};
use crate::contact::StateId;
use crate::solve::{Command, MotionConstraints, Scale, solve_motion};
use nalgebra::Vector6;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// One state's input to the map.
#[derive(Clone, Debug, PartialEq)]
pub struct StateCloud {
    /// The state's report id; [`build_map`] takes the clouds in id order (`clouds[i].id == i`).
    pub id: StateId,
    /// Its contact labels as the report writes them (`face / vertex`, `edge x edge`).
    pub contacts: Vec<String>,
    /// Its contact form, e.g. `(S,E)` ([`crate::contact::form`]).
    pub form: String,
    /// Samples that reached it: the majority's measure, and a query candidate's prior weight.
    pub count: u64,
    /// Whether it is the goal state.
    pub goal: bool,
    /// Its command from the solve stage: what a query in its region returns where no state
    /// with another command meets it.
    pub command: Command,
    /// The motion constraints the command satisfies, for the joint SOCP where its region
    /// overlaps another's; `None` for an unrecoverable state.
    pub constraints: Option<MotionConstraints>,
    /// Representative contact wrenches `ŵ_c`, scaled.
    pub points: Vec<Vector6<f64>>,
    /// The state's frictionless wrench cone at a few of its representatives' poses (at most
    /// [`super::MAX_CONES`]), each as its generators: every contact's scaled wrench direction
    /// `ĥ_i / ‖ĥ_i‖` there (docs/design.md §8). A sensed wrench no point explains is tested
    /// against them; none for a state with no pose (one the rollouts discovered), which is known
    /// by its points alone.
    pub cones: Vec<Vec<Vector6<f64>>>,
}

/// Map-building settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapSettings {
    /// Cell side (scaled N; `comply build` defaults it to `uncertainty.force`).
    pub cell: f64,
    /// Feasibility margin of the joint SOCP (default `solve::DEFAULT_MARGIN`).
    pub margin: f64,
    /// The most `(cell, representative)` listings the map may hold (default
    /// [`MAX_LISTINGS`]): in six dimensions a reach of one cell touches about 400 cells, so a task
    /// with tens of thousands of representatives needs a coarser grid.
    pub max_listings: u64,
    /// When `cell` would need more listings: double it until they fit (`true`, the default), or
    /// fail with [`MapTooLarge`].
    pub coarsen: bool,
}

/// Default [`MapSettings::max_listings`]: 2²², about 17 MB of point indices.
pub const MAX_LISTINGS: u64 = 1 << 22;

impl MapSettings {
    /// `cell` and `margin`, with the default budget and coarsening.
    pub fn new(cell: f64, margin: f64) -> Self {
        MapSettings {
            cell,
            margin,
            max_listings: MAX_LISTINGS,
            coarsen: true,
        }
    }
}

/// Representatives of one state closer than this to one already kept are merged (scaled N):
/// `cell / 50`. Distances are then exact to this much, and reaches grow by it.
pub fn merge_tolerance(cell: f64) -> f64 {
    cell / 50.0
}

/// A map that would not fit its budget of listings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "a map with cells of {cell} scaled N would list about {estimate:.3e} (cell, wrench) pairs, more than the {budget} allowed; choose a larger cell size or keep fewer representatives (`sampling.keep`)"
)]
pub struct MapTooLarge {
    /// The cell side tried last (scaled N): the one asked for, or its last doubling.
    pub cell: f64,
    /// The expected number of `(cell, representative)` listings with that cell.
    pub estimate: f64,
    /// The most listings allowed, [`MapSettings::max_listings`].
    pub budget: u64,
}

/// Volumes of the unit k-balls, k = 0 … 6.
const BALL_VOLUME: [f64; 7] = [
    1.0,
    2.0,
    std::f64::consts::PI,
    4.0 * std::f64::consts::PI / 3.0,
    std::f64::consts::PI * std::f64::consts::PI / 2.0,
    8.0 * std::f64::consts::PI * std::f64::consts::PI / 15.0,
    std::f64::consts::PI * std::f64::consts::PI * std::f64::consts::PI / 6.0,
];

/// The expected number of grid cells of side `cell` that a 6-ball of radius `r` touches, by
/// Steiner's formula for the volume of a cell grown by the ball: `Σ_k C(6,k) V_k (r/cell)^k`.
fn cells_touched(r: f64, cell: f64) -> f64 {
    const BINOMIAL: [f64; 7] = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0];
    let x = r / cell;
    (0..7)
        .map(|k| BINOMIAL[k] * BALL_VOLUME[k] * x.powi(k as i32))
        .sum()
}

/// The points of a cloud with near-duplicates (closer than `tolerance` to a kept one) dropped,
/// in order.
fn merged(points: &[Vector6<f64>], tolerance: f64) -> Vec<Vector6<f64>> {
    let mut kept: Vec<Vector6<f64>> = Vec::with_capacity(points.len());
    for p in points {
        if kept.iter().all(|k| (k - p).norm() >= tolerance) {
            kept.push(*p);
        }
    }
    kept
}

/// Pairwise overlap of the states' regions, as a sparse symmetric matrix: only the pairs that
/// share a cell are listed. (A dense `n × n` pair of `u64` matrices was 338 MB at the 4 594
/// states, discovered ones included, of a 10⁵-sample `peg_in_hole` build; it is counted in one
/// `u32` triangle, 84 MB there, and listed sparsely, 75 MB for its 4.67·10⁶ overlapping pairs.)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Overlap {
    /// State ids: the indices `a`, `b` of `pairs` are positions in this list.
    pub states: Vec<StateId>,
    /// Every pair `a ≤ b` whose regions share at least one cell, sorted by `(a, b)`; `a == b`
    /// counts a state's own cells. (A report written with the dense matrices reads as none.)
    #[serde(default)]
    pub pairs: Vec<OverlapPair>,
}

/// The overlap of two states' regions ([`Overlap::pairs`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct OverlapPair {
    /// The first state's position in [`Overlap::states`] (`a ≤ b`).
    pub a: u32,
    /// The second state's position.
    pub b: u32,
    /// Cells reached by both (by `a` alone when `a == b`).
    pub cells: u32,
    /// Of those, cells where states with different commands meet.
    pub ambiguous: u32,
}

impl Overlap {
    fn pair(&self, i: usize, j: usize) -> Option<&OverlapPair> {
        let (a, b) = (i.min(j) as u32, i.max(j) as u32);
        self.pairs
            .binary_search_by(|p| (p.a, p.b).cmp(&(a, b)))
            .ok()
            .map(|k| &self.pairs[k])
    }

    /// Cells reached by both the states at positions `i` and `j` (by `i` alone when `i == j`).
    pub fn cells(&self, i: usize, j: usize) -> u32 {
        self.pair(i, j).map_or(0, |p| p.cells)
    }

    /// Of [`Overlap::cells`]`(i, j)`, the cells where states with different commands meet.
    pub fn ambiguous(&self, i: usize, j: usize) -> u32 {
        self.pair(i, j).map_or(0, |p| p.ambiguous)
    }
}

/// The most a cloud gap may widen a state's reach: half the sensor radius (or, without sensor
/// noise, half a cell). A state with a few scattered representatives says little about the
/// wrenches between them, and an unbounded reach would make a point touch exponentially many
/// cells.
fn gap_cap(meta: &MapMeta, cell: f64) -> f64 {
    if meta.sensor_radius > 0.0 {
        meta.sensor_radius / 2.0
    } else {
        cell / 2.0
    }
}

/// The largest nearest-neighbour distance within a cloud (0 for fewer than two points).
fn cloud_gap(points: &[Vector6<f64>]) -> f64 {
    let mut gap = 0.0f64;
    for (i, a) in points.iter().enumerate() {
        let nearest = points
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, b)| (a - b).norm())
            .fold(f64::INFINITY, f64::min);
        if nearest.is_finite() {
            gap = gap.max(nearest);
        }
    }
    gap
}

fn resolve(states: &[StateId], clouds: &[StateCloud], scale: Scale, margin: f64) -> Resolution {
    let count = |s: StateId| clouds[s.index()].count;
    // By descending count, ties by id: the first is the majority.
    let mut by_count = states.to_vec();
    by_count.sort_by(|&a, &b| count(b).cmp(&count(a)).then(a.cmp(&b)));
    let majority = by_count[0];
    let constraints = |s: StateId| clouds[s.index()].constraints.as_ref();
    // `None`: a state without constraints (unrecoverable); `Some(None)`: opposite roles for one
    // contact, infeasible without a solve.
    let joint = |set: &[StateId]| -> Option<Option<crate::solve::MotionSolution>> {
        let parts: Option<Vec<&MotionConstraints>> = set.iter().map(|&s| constraints(s)).collect();
        parts.map(|p| MotionConstraints::joint(p).map(|c| solve_motion(&c, scale, margin)))
    };
    let all = joint(&by_count);
    if let Some(Some(j)) = all
        .as_ref()
        .filter(|j| j.as_ref().is_some_and(|j| j.is_feasible()))
    {
        return Resolution {
            states: states.to_vec(),
            method: ResolutionMethod::Joint,
            state: majority,
            velocity: Some(j.twist.into()),
            joint_margin: Some(j.margin),
            served: states.to_vec(),
        };
    }
    // The majority's coalition: add states by descending count while one twist still serves
    // them all; with nobody to add, the majority's own command.
    let mut served = vec![majority];
    let mut velocity = clouds[majority.index()].command.velocity().map(Into::into);
    if constraints(majority).is_some() {
        for &s in &by_count[1..] {
            served.push(s);
            match joint(&served).flatten().filter(|j| j.is_feasible()) {
                Some(j) => velocity = Some(j.twist.into()),
                None => {
                    served.pop();
                }
            }
        }
    }
    served.sort_unstable();
    Resolution {
        states: states.to_vec(),
        method: ResolutionMethod::Majority,
        state: majority,
        velocity,
        joint_margin: all.flatten().map(|j| j.margin),
        served,
    }
}

/// Builds the map; `clouds[i].id` must be `i`. The cell actually used is the body's `cell`
/// (larger than `settings.cell` when it had to coarsen).
pub fn build_map(
    meta: MapMeta,
    clouds: Vec<StateCloud>,
    settings: &MapSettings,
) -> Result<(ComplianceMap, Overlap), MapTooLarge> {
    for (i, c) in clouds.iter().enumerate() {
        assert_eq!(c.id.index(), i, "clouds must be in id order");
    }
    let scale = Scale::new(meta.length_scale);
    let n = clouds.len();
    let classes: Vec<u32> = (0..n)
        .map(|i| {
            // The first cloud with this command: at the latest, cloud i itself.
            clouds[..i]
                .iter()
                .position(|c| c.command == clouds[i].command)
                .unwrap_or(i) as u32
        })
        .collect();
    let gaps: Vec<f64> = clouds.iter().map(|c| cloud_gap(&c.points)).collect();

    // The finest cell, from the one asked for, whose listings fit the budget.
    let mut cell = settings.cell;
    let (points, point_states, reaches) = loop {
        let merge = merge_tolerance(cell);
        let reaches: Vec<f64> = gaps
            .iter()
            .map(|g| meta.sensor_radius + g.min(gap_cap(&meta, cell)) + merge)
            .collect();
        let mut points = Vec::new();
        let mut point_states = Vec::new();
        for c in &clouds {
            for p in merged(&c.points, merge) {
                points.push(p);
                point_states.push(c.id);
            }
        }
        let estimate: f64 = point_states
            .iter()
            .map(|&s| cells_touched(reaches[s.index()], cell))
            .sum();
        if estimate <= settings.max_listings as f64 {
            break (points, point_states, reaches);
        }
        if !settings.coarsen || points.len() as u64 > settings.max_listings {
            return Err(MapTooLarge {
                cell,
                estimate,
                budget: settings.max_listings,
            });
        }
        cell *= 2.0;
    };
    let grid = Grid::new(cell);

    // (cell, point) for every cell a point's reach touches, grouped by cell.
    let mut pairs: Vec<(CellKey, u32)> = points
        .par_iter()
        .enumerate()
        .fold(Vec::new, |mut v, (i, p)| {
            grid.cells_within(p, reaches[point_states[i].index()], |k| {
                v.push((k, i as u32))
            });
            v
        })
        .reduce(Vec::new, |mut a, mut b| {
            a.append(&mut b);
            a
        });
    pairs.par_sort_unstable();

    let mut cells = Vec::new();
    let mut cell_points = Vec::with_capacity(pairs.len());
    let mut sets: FxHashMap<Vec<StateId>, u32> = FxHashMap::default();
    let mut set_list: Vec<Vec<StateId>> = Vec::new();
    // The upper triangle `a ≤ b` of the overlap counts, `(cells, ambiguous)` at `b(b+1)/2 + a`.
    let mut triangle = vec![(0u32, 0u32); n * (n + 1) / 2];
    let mut present: Vec<StateId> = Vec::new();
    for group in pairs.chunk_by(|a, b| a.0 == b.0) {
        let start = cell_points.len() as u32;
        present.clear();
        for &(_, p) in group {
            cell_points.push(p);
            present.push(point_states[p as usize]);
        }
        present.sort_unstable();
        present.dedup();
        let ambiguous = present
            .iter()
            .any(|&s| classes[s.index()] != classes[present[0].index()]);
        for (k, &a) in present.iter().enumerate() {
            for &b in &present[k..] {
                let e = &mut triangle[b.index() * (b.index() + 1) / 2 + a.index()];
                e.0 += 1;
                e.1 += u32::from(ambiguous);
            }
        }
        let resolution = ambiguous.then(|| {
            *sets.entry(present.clone()).or_insert_with(|| {
                set_list.push(present.clone());
                (set_list.len() - 1) as u32
            })
        });
        cells.push(Cell {
            key: group[0].0,
            start,
            len: group.len() as u32,
            resolution,
        });
    }
    let resolutions: Vec<Resolution> = set_list
        .par_iter()
        .map(|s| resolve(s, &clouds, scale, settings.margin))
        .collect();

    let states = clouds
        .into_iter()
        .enumerate()
        .map(|(i, c)| MapState {
            id: c.id,
            contacts: c.contacts,
            form: c.form,
            count: c.count,
            goal: c.goal,
            reach: reaches[i],
            command: c.command,
            constraints: c.constraints,
            class: classes[i],
            cones: c
                .cones
                .iter()
                .map(|k| k.iter().map(|g| (*g).into()).collect())
                .collect(),
        })
        .collect();
    let body = MapBody {
        meta,
        cell,
        states,
        points: points.iter().map(|p| (*p).into()).collect(),
        point_states,
        cells,
        cell_points,
        resolutions,
    };
    let mut pairs = Vec::new();
    for a in 0..n {
        for b in a..n {
            let (cells, ambiguous) = triangle[b * (b + 1) / 2 + a];
            if cells > 0 {
                pairs.push(OverlapPair {
                    a: a as u32,
                    b: b as u32,
                    cells,
                    ambiguous,
                });
            }
        }
    }
    drop(triangle);
    let overlap = Overlap {
        states: (0..n).map(StateId::from_index).collect(),
        pairs,
    };
    Ok((ComplianceMap::new(body), overlap))
}
