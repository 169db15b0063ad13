//! The compliance map (docs/design.md §8) and its query.
//!
//! The map is a hash table from grid cells of the scaled wrench space to the representative
//! contact wrenches `ŵ_c` that can explain a sensed wrench in the cell: every point whose
//! *reach* — the sensor radius plus its state's cloud gap (see [`super::build`]) — touches the
//! cell's box. So a query needs one lookup to find every candidate within reach, and scans only
//! those. Only when nothing is within reach does it widen the search to the `3⁶` neighbouring
//! cells and return the nearest point listed there, marked as outside; a k-d tree of the points
//! with their reaches ([`super::kdtree`], rebuilt on load, not stored) finds it.

use super::grid::{CellKey, Grid};
use super::kdtree::{Block, KdTree};
use crate::contact::StateId;
use crate::math::{Twist, Wrench};
use crate::solve::{Command, MotionConstraints, Scale};
use nalgebra::Vector6;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// A state as the map knows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapState {
    /// The report id.
    pub id: StateId,
    /// Contact labels as the report writes them (`face / vertex`, `edge x edge`).
    pub contacts: Vec<String>,
    /// The contact form, e.g. `(S,E)`.
    pub form: String,
    /// Samples that reached the state: its prior weight among a hit's candidates (counted as at
    /// least 1).
    pub count: u64,
    /// Whether it is the goal state.
    pub goal: bool,
    /// Points of this state within `reach` (scaled N) of a sensed wrench explain it: the sensor
    /// radius plus the state's cloud gap.
    pub reach: f64,
    /// What the controller does in this state: the twist a hit on one of its points returns,
    /// unless the hit is ambiguous.
    pub command: Command,
    /// What the command satisfies; for `Hold`, the goal's maintained contacts. None for
    /// `Unrecoverable`.
    pub constraints: Option<MotionConstraints>,
    /// States with equal commands share a class; only different classes conflict.
    pub class: u32,
    /// The state's frictionless wrench cone at a few representative poses, each by its unit
    /// generators, scaled `[f; m/L]` ([`super::StateCloud::cones`]); none for a state known by
    /// its points alone.
    pub cones: Vec<Vec<[f64; 6]>>,
}

impl MapState {
    /// The state's key, as its report entry gives it ([`crate::contact::state_key`]).
    pub fn key(&self) -> String {
        crate::contact::state_key(&self.contacts)
    }
}

/// One cell: a range of [`MapBody::cell_points`] and, when states with different commands reach
/// it, the resolution to use where they conflict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The cell's integer coordinates in the map's grid; [`MapBody::cells`] is sorted by it.
    pub key: CellKey,
    /// The first of its entries in [`MapBody::cell_points`].
    pub start: u32,
    /// How many entries: the points whose reach touches the cell.
    pub len: u32,
    /// Index into [`MapBody::resolutions`]; `Some` exactly when the cell is ambiguous.
    pub resolution: Option<u32>,
}

/// How an overlap of states with different commands is resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ResolutionMethod {
    /// One twist satisfies every overlapping state's motion constraints (a joint SOCP).
    Joint,
    /// No joint twist for all: the state with the most samples, with the overlapping states one
    /// joint twist can serve along with it (see `Resolution::served`).
    Majority,
    /// A wrench the states' wrench cones explain, not their points: the command of the state of
    /// the smallest cone (by dimension) among those whose cones hold it
    /// ([`ComplianceMap::cone_hit_scaled`]).
    /// Never stored in a map; only a hit has it.
    Simplest,
}

/// The command for a set of overlapping states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Resolution {
    /// The overlapping states (ids, ascending).
    pub states: Vec<StateId>,
    /// How `velocity` was chosen.
    pub method: ResolutionMethod,
    /// The majority state (for `Majority`), or the state with the most samples (for `Joint`).
    pub state: StateId,
    /// The twist (`‖S v‖ = 1`) for the states in `served`; none if the majority state is
    /// unrecoverable.
    pub velocity: Option<[f64; 6]>,
    /// The SOCP's `t*` jointly over all `states` (also when it fails to exceed the margin);
    /// none when no SOCP was needed to see that no joint twist exists: a state has no
    /// constraints (it is unrecoverable) or two states ask opposite things of one contact.
    pub joint_margin: Option<f64>,
    /// The states whose motion constraints `velocity` satisfies: all of them for `Joint`.
    pub served: Vec<StateId>,
}

/// Where the map came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapMeta {
    /// The task's name.
    pub task: String,
    /// The task's fingerprint (`Task::fingerprint`): a map is matched to its task by it.
    pub task_fingerprint: String,
    /// The seed of the sampling run the map was built from (`sampling.seed`).
    pub seed: u32,
    /// The number of samples in that run.
    pub samples: u64,
    /// Representatives kept per state (`sampling.keep`).
    pub keep: u64,
    /// `L` (m).
    pub length_scale: f64,
    /// `uncertainty.force`: the sensor ball's radius (scaled N).
    pub sensor_radius: f64,
    /// `comply` version that built it.
    pub built_by: String,
}

/// Everything a `.cmap` file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapBody {
    /// Where the map came from.
    pub meta: MapMeta,
    /// Cell side (scaled N).
    pub cell: f64,
    /// By id.
    pub states: Vec<MapState>,
    /// Representative contact wrenches `ŵ_c`, scaled `[f; m/L]`.
    pub points: Vec<[f64; 6]>,
    /// The state of each point.
    pub point_states: Vec<StateId>,
    /// Sorted by key.
    pub cells: Vec<Cell>,
    /// Point indices of all cells, cell by cell.
    pub cell_points: Vec<u32>,
    /// One per distinct set of states that meet with different commands in some cell;
    /// [`Cell::resolution`] indexes it.
    pub resolutions: Vec<Resolution>,
}

/// A point as the query reads it: coordinates, state, class and reach side by side.
#[derive(Clone, Copy, Debug)]
struct Point {
    w: Vector6<f64>,
    state: StateId,
    class: u32,
    reach: f64,
}

/// A map ready to query: the body, its hash index, and for the wrench that no state explains, a
/// k-d tree of every point with its reach.
#[derive(Clone, Debug)]
pub struct ComplianceMap {
    body: MapBody,
    grid: Grid,
    scale: Scale,
    index: FxHashMap<CellKey, u32>,
    points: Vec<Point>,
    /// The points with their reaches, for the nearest point outside every reach.
    tree: KdTree,
    /// Every state's wrench cones, state by state.
    cones: Vec<Cone>,
}

/// A state's wrench cone as the query tests it: its unit generators and a circular cone around
/// them, `{w : angle(w, axis) ≤ θ}`, whose distance to a wrench bounds the polyhedral cone's
/// from below at the cost of a dot product.
#[derive(Clone, Debug)]
struct Cone {
    state: StateId,
    generators: Vec<Vector6<f64>>,
    /// The dimension of the wrenches the generators span (singular values above `1e-6` of the
    /// largest): the cone's size, by which nested cones are told apart.
    rank: usize,
    /// The generators' normalised sum.
    axis: Vector6<f64>,
    /// The largest angle from `axis` to a generator (rad); `None` when the generators do not all
    /// lie within 90° of it (opposed contacts), so that the circular cone bounds nothing.
    half_angle: Option<f64>,
}

impl Cone {
    fn new(state: StateId, generators: &[[f64; 6]]) -> Self {
        let generators: Vec<Vector6<f64>> = generators.iter().map(|g| Vector6::from(*g)).collect();
        let sum: Vector6<f64> = generators.iter().sum();
        let axis = sum.try_normalize(1e-12).unwrap_or_else(Vector6::zeros);
        let half_angle = if axis == Vector6::zeros() {
            None
        } else {
            let worst = generators
                .iter()
                .map(|g| (g.dot(&axis) / g.norm()).clamp(-1.0, 1.0).acos())
                .fold(0.0, f64::max);
            (worst < std::f64::consts::FRAC_PI_2 - 1e-6).then_some(worst)
        };
        let rank = if generators.is_empty() {
            0
        } else {
            let m = nalgebra::DMatrix::from_fn(6, generators.len(), |i, j| generators[j][i]);
            let s = m.singular_values();
            let top = s.max();
            s.iter().filter(|&&x| x > 1e-6 * top).count()
        };
        Cone {
            state,
            generators,
            rank,
            axis,
            half_angle,
        }
    }

    /// A lower bound on the distance from `q` to the cone: its distance to the circular cone
    /// around the generators (0 without one).
    fn distance_bound(&self, q: &Vector6<f64>) -> f64 {
        let Some(theta) = self.half_angle else {
            return 0.0;
        };
        let norm = q.norm();
        if norm == 0.0 {
            return 0.0;
        }
        let phi = (self.axis.dot(q) / norm).clamp(-1.0, 1.0).acos();
        let beyond = phi - theta;
        if beyond <= 0.0 {
            0.0
        } else if beyond >= std::f64::consts::FRAC_PI_2 {
            norm
        } else {
            norm * beyond.sin()
        }
    }

    /// The cone's point nearest `q` (nonnegative least squares, allocating nothing), with its
    /// distance; `None` for a state with no cone or a solve that did not finish.
    fn nearest(&self, q: &Vector6<f64>) -> Option<(Vector6<f64>, f64)> {
        if self.generators.is_empty() {
            return None;
        }
        crate::solve::nearest_in_cone(&self.generators, q)
    }
}

/// The answer to a query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The state whose region holds the wrench nearest; for an ambiguous wrench resolved by the
    /// majority, the majority state.
    pub state: StateId,
    /// The corrective twist `[v; ω]` (m/s, rad/s, world axes, about the reference point),
    /// `‖S v‖ = 1`; zero for `Hold`, none for an unrecoverable state.
    pub twist: Option<Twist>,
    /// Scaled distance (N) from the sensed wrench to the nearest representative contact wrench of
    /// `state`.
    pub distance: f64,
    /// That nearest representative contact wrench `[f; m]` (N, N·m, world axes about the
    /// reference point; a point of `state`'s cloud): the wrench the map expects to sense here at
    /// the applied force, without noise.
    pub signature: Wrench,
    /// Whether that point is within its state's reach: the wrench is explained by the state.
    /// When false, the answer is the nearest point in the neighbourhood: an extrapolation.
    pub inside: bool,
    /// States with different commands all explain the wrench; the velocity is their resolution.
    pub ambiguous: bool,
    /// How an ambiguous wrench's twist was chosen; `None` when only one command explains it.
    pub resolution: Option<ResolutionMethod>,
    /// Every state whose region holds the wrench, weighted by its sample count (the prior):
    /// the most likely first. Outside every region, the one nearest state with weight 1.
    pub candidates: Candidates,
    /// The state of the nearest point, whatever the resolution: the state the wrench is most
    /// like (`state` itself unless a majority resolved an ambiguity). For a hit by the wrench
    /// cones, the state chosen.
    pub nearest: StateId,
    /// Whether the wrench was explained by a state's wrench cone rather than by one of its
    /// points ([`ComplianceMap::cone_hit_scaled`]); `signature` is then the cone's point nearest
    /// the wrench.
    pub cone: bool,
}

/// The most candidate states a [`Hit`] lists.
pub const MAX_CANDIDATES: usize = 8;

/// A hit's candidate states, most likely first: inline, so that a query allocates nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Candidates {
    len: u8,
    items: [Candidate; MAX_CANDIDATES],
}

/// A state that can explain a sensed wrench, with its weight.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Candidate {
    /// The state's id.
    pub state: StateId,
    /// Its share of the candidates' sample counts, in `(0, 1]`; the weights of all candidates
    /// of a hit sum to 1 (to rounding) when no more than [`MAX_CANDIDATES`] explain it.
    pub weight: f64,
}

/// The distinct states met while scanning a cell, with their sample counts: at most
/// `4 × MAX_CANDIDATES` of them, inline.
struct Found {
    n: usize,
    states: [(StateId, u64); MAX_CANDIDATES * 4],
    /// The state of the previous call: a cell lists its points state by state, so a repeat is
    /// the common case and needs no search — also once the list is full, when a state that is
    /// not listed would otherwise be searched for at each of its points.
    previous: StateId,
}

impl Default for Found {
    fn default() -> Self {
        Found {
            n: 0,
            states: [(StateId(u32::MAX), 0); MAX_CANDIDATES * 4],
            previous: StateId(u32::MAX),
        }
    }
}

impl Found {
    /// Notes `state` (its count from `count`, read once) unless it is already listed.
    fn add(&mut self, state: StateId, count: impl FnOnce() -> u64) {
        if state == self.previous {
            return;
        }
        self.previous = state;
        if self.states[..self.n].iter().any(|l| l.0 == state) {
            return;
        }
        if self.n < self.states.len() {
            self.states[self.n] = (state, count().max(1));
            self.n += 1;
        }
    }

    /// The states by descending count (ties by id), weighted by their share of the counts.
    fn candidates(mut self) -> Candidates {
        let found = &mut self.states[..self.n];
        found.sort_unstable_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let total: u64 = found.iter().map(|f| f.1).sum();
        let mut c = Candidates::default();
        for (slot, &(state, count)) in c.items.iter_mut().zip(found.iter()) {
            *slot = Candidate {
                state,
                weight: count as f64 / total as f64,
            };
            c.len += 1;
        }
        c
    }
}

impl Candidates {
    /// One candidate with weight 1.
    fn one(state: StateId) -> Self {
        let mut items = [Candidate::default(); MAX_CANDIDATES];
        items[0] = Candidate { state, weight: 1.0 };
        Candidates { len: 1, items }
    }

    /// The candidates, most likely first.
    pub fn as_slice(&self) -> &[Candidate] {
        &self.items[..self.len as usize]
    }

    /// How many states are listed.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether none is (never for a hit).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl ComplianceMap {
    /// Indexes a body. The body must be consistent ([`MapBody::check`]).
    pub fn new(body: MapBody) -> Self {
        let grid = Grid::new(body.cell);
        let scale = Scale::new(body.meta.length_scale);
        let index = body
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| (c.key, i as u32))
            .collect();
        let points: Vec<Point> = body
            .points
            .iter()
            .zip(&body.point_states)
            .map(|(w, &s)| {
                let st = &body.states[s.index()];
                Point {
                    w: Vector6::from(*w),
                    state: s,
                    class: st.class,
                    reach: st.reach,
                }
            })
            .collect();
        let tree = {
            let w: Vec<Vector6<f64>> = points.iter().map(|p| p.w).collect();
            let reach: Vec<f64> = points.iter().map(|p| p.reach).collect();
            KdTree::new(&w, &reach)
        };
        let cones = body
            .states
            .iter()
            .flat_map(|s| s.cones.iter().map(|g| Cone::new(s.id, g)))
            .collect();
        ComplianceMap {
            cones,
            body,
            grid,
            scale,
            index,
            points,
            tree,
        }
    }

    /// What the map holds, as its `.cmap` file stores it.
    pub fn body(&self) -> &MapBody {
        &self.body
    }

    /// The body, dropping the query index.
    pub fn into_body(self) -> MapBody {
        self.body
    }

    /// The scaling `[f; m] → [f; m/L]` of the map's wrench space, `L` its
    /// [`MapMeta::length_scale`].
    pub fn scale(&self) -> Scale {
        self.scale
    }

    /// State `id` (its report id). Panics if the map has no such state.
    pub fn state(&self, id: StateId) -> &MapState {
        &self.body.states[id.index()]
    }

    /// Entries: occupied cells.
    pub fn entries(&self) -> usize {
        self.body.cells.len()
    }

    /// Occupied cells where states with different commands meet: those with a [`Resolution`].
    pub fn ambiguous_entries(&self) -> usize {
        self.body
            .cells
            .iter()
            .filter(|c| c.resolution.is_some())
            .count()
    }

    fn candidates(&self, ci: u32) -> &[u32] {
        let c = &self.body.cells[ci as usize];
        &self.body.cell_points[c.start as usize..(c.start + c.len) as usize]
    }

    fn hit_of_state(&self, state: StateId, distance: f64, point: u32, inside: bool) -> Hit {
        Hit {
            state,
            twist: self.body.states[state.index()].command.velocity(),
            distance,
            signature: self.scale.unscale_wrench(&self.points[point as usize].w),
            inside,
            ambiguous: false,
            resolution: None,
            candidates: Candidates::one(state),
            nearest: state,
            cone: false,
        }
    }

    /// The command for sensed wrench `w = [f; m]` (N, N·m, world axes about the reference
    /// point) — a [`Wrench`] or `[f64; 6]`; `None` when no representative lies in the wrench's
    /// cell or its `3⁶ − 1` neighbours, nor reaches it. Allocates nothing.
    ///
    /// ```no_run
    /// let map = comply::Map::read("block_tracking.cmap")?;
    /// if let Some(hit) = map.query(&[0.0, 0.0, 9.32, 0.0, 0.126, 0.0]) {
    ///     println!("state {}: twist {:?}", hit.state, hit.twist);
    /// }
    /// # Ok::<(), comply::Error>(())
    /// ```
    pub fn query(&self, w: &(impl Into<Wrench> + Copy)) -> Option<Hit> {
        self.query_scaled(&self.scale.wrench(&(*w).into()))
    }

    /// [`ComplianceMap::query`] for a scaled wrench `[f; m/L]`: a point within its state's
    /// reach ([`ComplianceMap::point_hit_scaled`]); else a state whose wrench cone, widened by
    /// its reach, holds the wrench ([`ComplianceMap::cone_hit_scaled`]); else the nearest point
    /// in the neighbourhood, marked as outside ([`ComplianceMap::nearest_hit_scaled`]).
    pub fn query_scaled(&self, q: &Vector6<f64>) -> Option<Hit> {
        self.point_hit_scaled(q)
            .or_else(|| self.cone_hit_scaled(q))
            .or_else(|| self.nearest_hit_scaled(q))
    }

    /// The nearest point within its state's reach of scaled wrench `q`, with every state whose
    /// points reach it as candidates; `None` when no point reaches it. One hash lookup and a scan
    /// of the cell's list; allocates nothing.
    pub fn point_hit_scaled(&self, q: &Vector6<f64>) -> Option<Hit> {
        self.point_hit_scaled_among(q, &|_| true)
    }

    /// [`ComplianceMap::point_hit_scaled`] among the states `admit` accepts: the points of the
    /// others are passed over, as if the map had none of them (the controller's other
    /// observations rule those states out, [`crate::sim::MapPolicy::identify_at`]).
    pub fn point_hit_scaled_among(
        &self,
        q: &Vector6<f64>,
        admit: &dyn Fn(StateId) -> bool,
    ) -> Option<Hit> {
        let key = self.grid.key(q);
        if let Some(&ci) = self.index.get(&key) {
            // The cell lists every point whose reach touches it: all that can explain q.
            // (distance, state, class, point); no point yet while the point is `u32::MAX`.
            let mut best = (f64::INFINITY, StateId(u32::MAX), u32::MAX, u32::MAX);
            let mut other_class = false;
            let mut found = Found::default();
            for &p in self.candidates(ci) {
                let pt = &self.points[p as usize];
                // Most listed points are out of reach: the squared distance tells them without a
                // square root, with a margin far above rounding, so that exactly the points with
                // `d > reach` are passed over, as the test on `d` itself decides.
                let d2 = (pt.w - q).norm_squared();
                if d2 > pt.reach * pt.reach * (1.0 + 1e-12) {
                    continue;
                }
                let d = d2.sqrt();
                if d > pt.reach || !admit(pt.state) {
                    continue;
                }
                found.add(pt.state, || self.body.states[pt.state.index()].count);
                if best.3 != u32::MAX && pt.class != best.2 {
                    other_class = true;
                }
                if d < best.0 {
                    best = (d, pt.state, pt.class, p);
                }
            }
            if best.3 != u32::MAX {
                let cell = &self.body.cells[ci as usize];
                if let (true, Some(r)) = (other_class, cell.resolution) {
                    let r = &self.body.resolutions[r as usize];
                    return Some(Hit {
                        state: match r.method {
                            ResolutionMethod::Majority | ResolutionMethod::Simplest => r.state,
                            ResolutionMethod::Joint => best.1,
                        },
                        twist: r.velocity.map(Twist::from),
                        distance: best.0,
                        signature: self.scale.unscale_wrench(&self.points[best.3 as usize].w),
                        inside: true,
                        ambiguous: true,
                        resolution: Some(r.method),
                        candidates: found.candidates(),
                        nearest: best.1,
                        cone: false,
                    });
                }
                return Some(Hit {
                    candidates: found.candidates(),
                    ..self.hit_of_state(best.1, best.0, best.3, true)
                });
            }
        }
        None
    }

    /// A state whose frictionless wrench cone, widened by the state's reach, holds scaled wrench
    /// `q` (docs/design.md §8): of all that do, the one whose cone spans the fewest dimensions
    /// — the simplest explanation — then of the most samples (ties by the distance, then the id),
    /// with every such state as a candidate weighted by its sample count; `None` when no cone
    /// does. A cone point no farther from zero than the reach explains nothing: every cone holds
    /// the zero wrench, and so does free space.
    ///
    /// The smallest cone first because cones nest: a peg on one edge has a cone (two dimensions:
    /// the push and one moment) that is a face of the cone of the peg flat on that face (three),
    /// and a wrench near the smaller cone is far likelier from the edge state than from a flat
    /// peg whose far contacts happen to carry nothing. Choosing the flat state there would command
    /// it to tilt about the edge it already rests on, and tilt it further at every period. By
    /// dimension, not by contacts: the flat peg's four corners span no more than three of them,
    /// and its cone is the union of the cones of two three-corner states of equal dimension,
    /// which the flat state outnumbers.
    ///
    /// This finds what the points miss: a stiffness-controlled part's contact wrench moves over
    /// its state's whole cone as the load shifts among the contacts — a peg flat on a face whose
    /// spring is wound up presses on one edge — while the points are the cone's no-moment
    /// wrenches and a few more. Each state's circular bound passes over most cones at the cost of
    /// a dot product; the rest take a nonnegative least squares over at most `MAX_CONTACTS`
    /// generators, in fixed arrays: like the rest of the query, it allocates nothing. States with different commands among those that hold `q`
    /// make the hit ambiguous, resolved by the chosen state's command
    /// ([`ResolutionMethod::Simplest`]).
    pub fn cone_hit_scaled(&self, q: &Vector6<f64>) -> Option<Hit> {
        self.cone_hit_scaled_among(q, &|_| true)
    }

    /// [`ComplianceMap::cone_hit_scaled`] among the states `admit` accepts.
    pub fn cone_hit_scaled_among(
        &self,
        q: &Vector6<f64>,
        admit: &dyn Fn(StateId) -> bool,
    ) -> Option<Hit> {
        let mut found = Found::default();
        // (rank, count, distance, state, nearest cone point)
        let mut best: Option<(usize, u64, f64, StateId, Vector6<f64>)> = None;
        let mut classes = None;
        let mut mixed = false;
        for cone in &self.cones {
            let state = &self.body.states[cone.state.index()];
            if cone.generators.is_empty()
                || cone.distance_bound(q) > state.reach
                || !admit(cone.state)
            {
                continue;
            }
            let Some((p, d)) = cone.nearest(q) else {
                continue;
            };
            // Every cone holds the zero wrench; a cone point within the sensor's reach of zero is
            // no more a contact than free space is.
            if d > state.reach || p.norm() <= state.reach {
                continue;
            }
            let id = cone.state;
            let count = state.count.max(1);
            found.add(id, || count);
            mixed |= *classes.get_or_insert(state.class) != state.class;
            let n = cone.rank;
            let better = best.as_ref().is_none_or(|b| {
                (n, std::cmp::Reverse(count))
                    .cmp(&(b.0, std::cmp::Reverse(b.1)))
                    .then(d.total_cmp(&b.2))
                    .then(id.cmp(&b.3))
                    .is_lt()
            });
            if better {
                best = Some((n, count, d, id, p));
            }
        }
        let (_, _, distance, id, p) = best?;
        Some(Hit {
            state: id,
            twist: self.body.states[id.index()].command.velocity(),
            distance,
            signature: self.scale.unscale_wrench(&p),
            inside: true,
            ambiguous: mixed,
            resolution: mixed.then_some(ResolutionMethod::Simplest),
            candidates: found.candidates(),
            nearest: id,
            cone: true,
        })
    }

    /// The nearest of the points whose reach touches the `3⁶` cells around scaled wrench `q`'s
    /// (the points those cells list), found through the k-d tree, marked as outside: an
    /// extrapolation; `None` when no point reaches the neighbourhood.
    pub fn nearest_hit_scaled(&self, q: &Vector6<f64>) -> Option<Hit> {
        self.nearest_hit_scaled_among(q, &|_| true)
    }

    /// [`ComplianceMap::nearest_hit_scaled`] among the states `admit` accepts.
    pub fn nearest_hit_scaled_among(
        &self,
        q: &Vector6<f64>,
        admit: &dyn Fn(StateId) -> bool,
    ) -> Option<Hit> {
        let key = self.grid.key(q);
        let c = self.grid.cell;
        let block = Block {
            lo: std::array::from_fn(|k| (key[k] as f64 - 1.0) * c),
            hi: std::array::from_fn(|k| (key[k] as f64 + 2.0) * c),
        };
        let accept = |p: u32| admit(self.points[p as usize].state);
        let (d, p) = self.tree.nearest(q, &block, &accept)?;
        Some(self.hit_of_state(self.points[p as usize].state, d, p, false))
    }
}

impl MapBody {
    /// Checks every index and size, so that a map read from a file cannot make a query panic.
    pub fn check(&self) -> Result<(), String> {
        let n = self.states.len();
        if !(self.cell > 0.0 && self.cell.is_finite()) {
            return Err(format!("cell size {} is not positive", self.cell));
        }
        if !(self.meta.length_scale > 0.0 && self.meta.length_scale.is_finite()) {
            return Err("the length scale is not positive".into());
        }
        for (i, s) in self.states.iter().enumerate() {
            if s.id.index() != i {
                return Err(format!("state {i} has id {}", s.id));
            }
            if s.command.next().is_some_and(|j| j.index() >= n) {
                return Err(format!("state {i}'s next state is out of range"));
            }
            if !s.reach.is_finite() || s.reach < 0.0 {
                return Err(format!("state {i}'s reach is not a distance"));
            }
            if s.cones.iter().flatten().flatten().any(|x| !x.is_finite()) {
                return Err(format!("state {i}'s wrench cone is not finite"));
            }
        }
        if self.point_states.len() != self.points.len() {
            return Err("points and their states differ in number".into());
        }
        if self.point_states.iter().any(|&s| s.index() >= n) {
            return Err("a point names no state".into());
        }
        if self
            .cell_points
            .iter()
            .any(|&p| p as usize >= self.points.len())
        {
            return Err("a cell names no point".into());
        }
        for (i, c) in self.cells.iter().enumerate() {
            let end = c.start as u64 + c.len as u64;
            if end > self.cell_points.len() as u64 {
                return Err(format!("cell {i} runs past the point list"));
            }
            if c.resolution
                .is_some_and(|r| r as usize >= self.resolutions.len())
            {
                return Err(format!("cell {i} names no resolution"));
            }
            if i > 0 && self.cells[i - 1].key >= c.key {
                return Err("cells are not sorted and distinct".into());
            }
        }
        for r in &self.resolutions {
            if r.state.index() >= n || r.states.iter().chain(&r.served).any(|&s| s.index() >= n) {
                return Err("a resolution names no state".into());
            }
            if r.method == ResolutionMethod::Simplest {
                return Err("a stored resolution is `simplest`, which only a query gives".into());
            }
        }
        Ok(())
    }
}
