//! The sweep to the first touch in closed form (docs/design.md §5): the exact time of impact of
//! the translating convex moving part against each convex fixed piece, and each triangle of a
//! fixed surface, by the separating-axis theorem in interval form — the algorithm of
//! shaders/sweep.wgsl, in f64. Along `x(s) = x₀ + s·d` the projections of the two shapes on an
//! axis overlap for `s` in one interval; the shapes overlap exactly where every candidate axis's
//! interval does (the moving part's face normals, the piece's, and the cross products of an edge
//! direction of each), so the first touch is the latest interval start.
//!
//! parry's time of impact ([`super::Sweeper`]) answers the same question by GJK and is kept as
//! the reference: `tests/sat_sweep.rs` checks the two against each other on every shipped task.

use super::sweep::SweepOutcome;
use crate::geometry::{Aabb, Polyhedron, Scene};
use crate::math::{Pose, Pt3, Vec3};
use nalgebra::Matrix3;

/// Below this `|axis · d|` an axis's projections do not move along the sweep: they either
/// overlap for every `s` or for none.
const STILL: f64 = 1e-12;

/// Cross products of edge directions shorter than this are no axis (nearly parallel edges, whose
/// separation the face normals already decide).
const PARALLEL: f64 = 1e-9;

/// A plane of a convex shape's face with the shape's extent along its normal: the shape spans
/// `[support, offset]` along `normal`.
#[derive(Clone, Copy, Debug)]
struct Slab {
    normal: Vec3,
    support: f64,
    offset: f64,
}

/// The slabs of a convex shape's faces, one per axis: a face opposite one already taken (a box's
/// `−x` after its `+x`) bounds the same interval on the same axis and is left out.
fn slabs(p: &Polyhedron) -> Vec<Slab> {
    let mut out: Vec<Slab> = Vec::with_capacity(p.faces.len());
    for f in &p.faces {
        if out.iter().any(|s| s.normal.dot(&f.normal) < -1.0 + 1e-12) {
            continue;
        }
        out.push(Slab {
            normal: f.normal,
            support: p
                .vertices
                .iter()
                .map(|v| f.normal.dot(&v.coords))
                .fold(f64::INFINITY, f64::min),
            offset: f.offset,
        });
    }
    out
}

/// One triangle of a fixed surface: corners, its plane as a slab of no thickness, unit side
/// directions, bounds.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    corners: [Vec3; 3],
    plane: Slab,
    sides: [Vec3; 3],
    bounds: Aabb,
}

/// A rectangular box as the sweep projects it in closed form: its centre, three orthonormal face
/// normals and the half extents along them (m). Its extent along a unit axis `a` is
/// `c·a ± Σ hᵢ |a·nᵢ|`, three products where projecting the corners takes eight.
#[derive(Clone, Copy, Debug)]
struct BoxForm {
    centre: Vec3,
    normals: [Vec3; 3],
    half: [f64; 3],
}

impl BoxForm {
    /// The box form of a convex shape whose slabs are three mutually orthogonal pairs of faces
    /// and whose corners are the box's eight; `None` for any other shape.
    fn of(vertices: &[Vec3], slabs: &[Slab]) -> Option<BoxForm> {
        let [a, b, c] = slabs else { return None };
        let orthogonal = |x: &Slab, y: &Slab| x.normal.dot(&y.normal).abs() < 1e-12;
        if vertices.len() != 8 || !orthogonal(a, b) || !orthogonal(b, c) || !orthogonal(a, c) {
            return None;
        }
        let normals = [a.normal, b.normal, c.normal];
        let half = [a, b, c].map(|s| (s.offset - s.support) / 2.0);
        let centre = normals
            .iter()
            .zip([a, b, c])
            .map(|(n, s)| n * ((s.offset + s.support) / 2.0))
            .sum::<Vec3>();
        Some(BoxForm {
            centre,
            normals,
            half,
        })
    }

    /// The box's extent along the unit `axis`.
    fn project(&self, axis: &Vec3) -> (f64, f64) {
        let mid = self.centre.dot(axis);
        let r: f64 = (0..3)
            .map(|i| self.half[i] * self.normals[i].dot(axis).abs())
            .sum();
        (mid - r, mid + r)
    }
}

/// The extent along `axis` of a convex shape of `vertices`, in closed form when it is a box.
fn project_shape(vertices: &[Vec3], boxed: &Option<BoxForm>, axis: &Vec3) -> (f64, f64) {
    match boxed {
        Some(b) => b.project(axis),
        None => project_points(vertices, axis),
    }
}

/// The fixed pieces as the sweep takes them, in world coordinates.
#[derive(Clone, Debug)]
enum Shape {
    Convex {
        vertices: Vec<Vec3>,
        slabs: Vec<Slab>,
        directions: Vec<Vec3>,
        boxed: Option<BoxForm>,
    },
    Surface(Bvh),
}

/// A bounding-volume hierarchy over a surface's triangles: nodes in depth-first order, each
/// either a leaf holding a range of `triangles` or an inner node whose right child is at `skip`.
#[derive(Clone, Debug)]
struct Bvh {
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Whether it holds triangles `[first, end)`; an inner node's left child follows it and its
    /// right child is node `first`.
    leaf: bool,
    first: u32,
    end: u32,
}

/// Triangles per leaf.
const LEAF: usize = 4;

impl Bvh {
    fn new(mut triangles: Vec<Triangle>) -> Self {
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF + 1);
        let n = triangles.len();
        Self::split(&mut triangles, 0, n, &mut nodes);
        Bvh { triangles, nodes }
    }

    /// Appends the subtree of `t[lo..hi]` (sorted in place) to `nodes`.
    fn split(t: &mut [Triangle], lo: usize, hi: usize, nodes: &mut Vec<Node>) {
        let bounds = t[lo..hi]
            .iter()
            .fold(Aabb::empty(), |b, x| b.union(&x.bounds));
        let at = nodes.len();
        if hi - lo <= LEAF {
            nodes.push(Node {
                bounds,
                leaf: true,
                first: lo as u32,
                end: hi as u32,
            });
            return;
        }
        nodes.push(Node {
            bounds,
            leaf: false,
            first: 0,
            end: 0,
        });
        let extent = bounds.max - bounds.min;
        let axis = (0..3).fold(0, |a, k| if extent[k] > extent[a] { k } else { a });
        let centre = |x: &Triangle| x.bounds.min[axis] + x.bounds.max[axis];
        t[lo..hi].sort_by(|a, b| centre(a).total_cmp(&centre(b)));
        let mid = (lo + hi) / 2;
        Self::split(t, lo, mid, nodes);
        nodes[at].first = nodes.len() as u32;
        Self::split(t, mid, hi, nodes);
    }
}

/// The moving part in its local frame, as the sweep projects it.
#[derive(Clone, Debug)]
struct Moving {
    vertices: Vec<Vec3>,
    slabs: Vec<Slab>,
    directions: Vec<Vec3>,
    /// The local bounding box's centre and half extents (m).
    centre: Vec3,
    half: Vec3,
    /// Its closed form when the part is a box (local frame).
    boxed: Option<BoxForm>,
}

/// The moving part's edge directions in world axes that a sweep keeps on the stack; a part with
/// more turns them into a vector.
const STACK_DIRECTIONS: usize = 32;

/// The moving part placed at a sweep's start: rotation and position.
struct Placed<'m> {
    moving: &'m Moving,
    rotation: Matrix3<f64>,
    position: Vec3,
    /// The moving part's edge directions in world axes: the first `count` of `stack`, or `heap`
    /// for a part with more than [`STACK_DIRECTIONS`].
    stack: [Vec3; STACK_DIRECTIONS],
    count: usize,
    heap: Vec<Vec3>,
}

impl<'m> Placed<'m> {
    fn new(moving: &'m Moving, start: &Pose) -> Self {
        let rotation = *start.rotation.to_rotation_matrix().matrix();
        let mut stack = [Vec3::zeros(); STACK_DIRECTIONS];
        let n = moving.directions.len();
        let heap = if n <= STACK_DIRECTIONS {
            for (slot, d) in stack.iter_mut().zip(&moving.directions) {
                *slot = rotation * d;
            }
            Vec::new()
        } else {
            moving.directions.iter().map(|d| rotation * d).collect()
        };
        Placed {
            moving,
            rotation,
            position: start.translation.vector,
            stack,
            count: n,
            heap,
        }
    }

    fn directions(&self) -> &[Vec3] {
        if self.heap.is_empty() {
            &self.stack[..self.count]
        } else {
            &self.heap
        }
    }
}

impl Placed<'_> {
    /// The moving part's extent along a world axis.
    fn project(&self, axis: &Vec3) -> (f64, f64) {
        let local = self.rotation.tr_mul(axis);
        let shift = axis.dot(&self.position);
        let (lo, hi) = project_shape(&self.moving.vertices, &self.moving.boxed, &local);
        (lo + shift, hi + shift)
    }

    /// World bounds: the local bounding box turned by the rotation (exact for a box,
    /// conservative otherwise), as the GPU twin takes them.
    fn bounds(&self) -> Aabb {
        let c = self.rotation * self.moving.centre + self.position;
        let h = self.rotation.abs() * self.moving.half;
        Aabb {
            min: Pt3::from(c - h),
            max: Pt3::from(c + h),
        }
    }
}

fn project_points(points: &[Vec3], axis: &Vec3) -> (f64, f64) {
    points
        .iter()
        .map(|v| axis.dot(v))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// Narrows `iv`, the interval of `s` where the sweep may overlap, by one unit axis along which
/// the moving part spans `a` and the piece `b` at `s = 0`, the moving part moving by `ad` per
/// unit of `s`; false when the projections never overlap.
fn clip(a: (f64, f64), b: (f64, f64), ad: f64, iv: &mut (f64, f64)) -> bool {
    if ad.abs() < STILL {
        return a.0 <= b.1 && a.1 >= b.0;
    }
    // One division: the sweep runs fifteen of these per piece and sample.
    let inv = 1.0 / ad;
    let (mut t0, mut t1) = ((b.0 - a.1) * inv, (b.1 - a.0) * inv);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    iv.0 = iv.0.max(t0);
    iv.1 = iv.1.min(t1);
    iv.0 <= iv.1
}

/// [`clip`], and false as soon as the interval starts after `limit` (m): past the travel, or
/// past an earlier touch, no later axis can bring it back.
fn clip_before(a: (f64, f64), b: (f64, f64), ad: f64, iv: &mut (f64, f64), limit: f64) -> bool {
    clip(a, b, ad, iv) && iv.0 <= limit
}

/// The outcome of one shape's interval: `None` for no touch within `limit`, `Some(s)` for the
/// first touch, `Some(s ≤ 0)` for an overlap at the start.
fn finish(iv: (f64, f64), limit: f64) -> Option<f64> {
    (iv.1 >= 0.0 && iv.0 <= limit).then_some(iv.0)
}

/// Sweeps a scene's moving part along a direction by separating axes; built once per scene.
#[derive(Clone, Debug)]
pub struct SatSweeper {
    moving: Moving,
    pieces: Vec<(Shape, Aabb)>,
    travel: f64,
}

impl SatSweeper {
    /// `travel`: the longest sweep (m).
    pub fn new(scene: &Scene, travel: f64) -> Self {
        let m = &scene.moving.shape;
        let bounds = Aabb::from_points(&m.vertices);
        let vertices: Vec<Vec3> = m.vertices.iter().map(|v| v.coords).collect();
        let own = slabs(m);
        let moving = Moving {
            boxed: BoxForm::of(&vertices, &own),
            vertices,
            slabs: own,
            directions: m.edge_directions(),
            centre: (bounds.min.coords + bounds.max.coords) / 2.0,
            half: (bounds.max - bounds.min) / 2.0,
        };
        let pieces = scene
            .pieces
            .iter()
            .map(|piece| {
                let w = &piece.world;
                let shape = if piece.primitive.is_surface() {
                    let triangles = w
                        .faces
                        .iter()
                        .flat_map(|f| f.cells.iter())
                        .map(|c| {
                            let corners = c.map(|p| p.coords);
                            let [a, b, c3] = corners;
                            let normal = (b - a).cross(&(c3 - a)).normalize();
                            let level = normal.dot(&a);
                            Triangle {
                                corners,
                                plane: Slab {
                                    normal,
                                    support: level,
                                    offset: level,
                                },
                                sides: [b - a, c3 - b, a - c3].map(|e| e.normalize()),
                                bounds: Aabb::from_points(c),
                            }
                        })
                        .collect();
                    Shape::Surface(Bvh::new(triangles))
                } else {
                    let vertices: Vec<Vec3> = w.vertices.iter().map(|v| v.coords).collect();
                    let slabs = slabs(w);
                    Shape::Convex {
                        boxed: BoxForm::of(&vertices, &slabs),
                        vertices,
                        slabs,
                        directions: w.edge_directions(),
                    }
                };
                (shape, piece.aabb)
            })
            .collect();
        SatSweeper {
            moving,
            pieces,
            travel,
        }
    }

    /// Sweeps from `start` along the unit `direction`; the earliest touch over all pieces wins,
    /// and an overlap at the start with any piece is [`SweepOutcome::StartOverlap`].
    pub fn sweep(&self, start: &Pose, direction: &Vec3) -> SweepOutcome {
        let placed = Placed::new(&self.moving, start);
        let at_start = placed.bounds();
        let shift = direction * self.travel;
        let swept = at_start.union(&Aabb {
            min: at_start.min + shift,
            max: at_start.max + shift,
        });
        let mut best: Option<(f64, usize)> = None;
        for (i, (shape, bounds)) in self.pieces.iter().enumerate() {
            if !swept.overlaps(bounds, 1e-9) {
                continue;
            }
            let limit = best.map_or(self.travel, |(s, _)| s);
            let hit = match shape {
                Shape::Convex {
                    vertices,
                    slabs,
                    directions,
                    boxed,
                } => convex(
                    &placed,
                    direction,
                    (vertices, boxed),
                    slabs,
                    directions,
                    limit,
                ),
                Shape::Surface(bvh) => surface(&placed, direction, bvh, &at_start, limit),
            };
            match hit {
                Some(s) if s <= 0.0 => return SweepOutcome::StartOverlap,
                Some(s) if best.is_none_or(|(b, _)| s < b) => best = Some((s, i)),
                _ => {}
            }
        }
        match best {
            Some((s, piece)) => SweepOutcome::Touch { s, piece },
            None => SweepOutcome::Missed,
        }
    }
}

/// Against a convex piece or triangle (its vertices, face slabs and edge directions, world): the
/// first touch up to `limit` (m).
fn convex(
    m: &Placed,
    d: &Vec3,
    (vertices, boxed): (&[Vec3], &Option<BoxForm>),
    slabs: &[Slab],
    directions: &[Vec3],
    limit: f64,
) -> Option<f64> {
    let mut iv = (f64::NEG_INFINITY, f64::INFINITY);
    for slab in &m.moving.slabs {
        let axis = m.rotation * slab.normal;
        let shift = axis.dot(&m.position);
        let a = (slab.support + shift, slab.offset + shift);
        if !clip_before(
            a,
            project_shape(vertices, boxed, &axis),
            axis.dot(d),
            &mut iv,
            limit,
        ) {
            return None;
        }
    }
    for slab in slabs {
        let b = (slab.support, slab.offset);
        if !clip_before(
            m.project(&slab.normal),
            b,
            slab.normal.dot(d),
            &mut iv,
            limit,
        ) {
            return None;
        }
    }
    for e2 in directions {
        for e1 in m.directions() {
            let c = e1.cross(e2);
            let len = c.norm();
            if len > PARALLEL {
                let axis = c * (1.0 / len);
                let b = project_shape(vertices, boxed, &axis);
                if !clip_before(m.project(&axis), b, axis.dot(d), &mut iv, limit) {
                    return None;
                }
            }
        }
    }
    finish(iv, limit)
}

/// When (m along the sweep) the moving part's start bounds `start`, swept along `d`, first meet
/// `b`, if they do before `limit`.
fn entry(start: &Aabb, d: &Vec3, b: &Aabb, limit: f64) -> Option<f64> {
    let mut iv = (f64::NEG_INFINITY, f64::INFINITY);
    let meets = (0..3).all(|k| {
        clip_before(
            (start.min[k] - 1e-9, start.max[k] + 1e-9),
            (b.min[k], b.max[k]),
            d[k],
            &mut iv,
            limit,
        )
    });
    (meets && iv.1 >= 0.0).then_some(iv.0)
}

/// Against a fixed surface: the earliest touch over its triangles up to `limit` (m); an overlap
/// at the start with any of them ends the search. The hierarchy is walked nearer child first,
/// and a node or triangle whose bounds the swept start bounds meet only after the earliest touch
/// found so far is skipped.
fn surface(m: &Placed, d: &Vec3, bvh: &Bvh, start: &Aabb, limit: f64) -> Option<f64> {
    let mut best: Option<f64> = None;
    // One deferred child per level: median splits make a tree at most ⌈log₂ n⌉ ≤ 32 deep for
    // u32-indexed triangles, so the stack cannot fill.
    let mut stack: [(usize, f64); 64] = [(0, 0.0); 64];
    let mut depth = 0;
    let mut next = entry(start, d, &bvh.nodes[0].bounds, limit).map(|t| (0usize, t));
    loop {
        let bound = best.unwrap_or(limit);
        if let Some((node, t)) = next.take()
            && t <= bound
        {
            let n = bvh.nodes[node];
            if n.leaf {
                for tri in &bvh.triangles[n.first as usize..n.end as usize] {
                    let bound = best.unwrap_or(limit);
                    if entry(start, d, &tri.bounds, bound).is_none() {
                        continue;
                    }
                    match triangle(m, d, tri, bound) {
                        Some(s) if s <= 0.0 => return Some(s),
                        Some(s) => best = Some(s),
                        None => {}
                    }
                }
            } else {
                let (left, right) = (node + 1, n.first as usize);
                let a = entry(start, d, &bvh.nodes[left].bounds, bound).map(|t| (left, t));
                let b = entry(start, d, &bvh.nodes[right].bounds, bound).map(|t| (right, t));
                let (near, far) = match (a, b) {
                    (Some(x), Some(y)) if y.1 < x.1 => (Some(y), Some(x)),
                    (x, y) => (x.or(y), x.and(y)),
                };
                if let Some(f) = far {
                    stack[depth] = f;
                    depth += 1;
                }
                next = near;
                continue;
            }
        }
        if depth == 0 {
            return best;
        }
        depth -= 1;
        next = Some(stack[depth]);
    }
}

/// Against one triangle, up to `limit` (m): a convex shape whose one slab is its plane and whose
/// edge directions are its sides.
fn triangle(m: &Placed, d: &Vec3, t: &Triangle, limit: f64) -> Option<f64> {
    convex(m, d, (&t.corners, &None), &[t.plane], &t.sides, limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bvh_visits_every_triangle_a_query_box_reaches() {
        let triangles: Vec<Triangle> = (0..37)
            .map(|i| {
                let x = i as f64;
                let corners = [
                    Vec3::new(x, 0.0, 0.0),
                    Vec3::new(x + 0.5, 0.0, 0.0),
                    Vec3::new(x, 0.5, 0.0),
                ];
                Triangle {
                    corners,
                    plane: Slab {
                        normal: Vec3::z(),
                        support: 0.0,
                        offset: 0.0,
                    },
                    sides: [Vec3::x(), Vec3::x(), Vec3::x()],
                    bounds: Aabb::from_points(&corners.map(Pt3::from)),
                }
            })
            .collect();
        let bvh = Bvh::new(triangles);
        // Every leaf range together is every triangle once.
        let mut seen: Vec<u32> = bvh
            .nodes
            .iter()
            .filter(|n| n.leaf)
            .flat_map(|n| n.first..n.end)
            .collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..37).collect::<Vec<_>>());
    }

    #[test]
    fn a_box_projects_in_closed_form_as_its_corners_do() {
        let pose = crate::math::pose_from(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.3, -0.7, 0.2));
        let b = crate::geometry::box_polyhedron([0.03, 0.05, 0.11])
            .unwrap()
            .transformed(&pose);
        let vertices: Vec<Vec3> = b.vertices.iter().map(|v| v.coords).collect();
        let form = BoxForm::of(&vertices, &slabs(&b)).expect("a box has a box form");
        for k in 0..50 {
            let t = k as f64 * 0.37;
            let axis = Vec3::new(t.sin(), (1.3 * t).cos(), (0.7 * t).sin() + 0.1).normalize();
            let (a, c) = (form.project(&axis), project_points(&vertices, &axis));
            assert!(
                (a.0 - c.0).abs() < 1e-15 && (a.1 - c.1).abs() < 1e-15,
                "{a:?} {c:?}"
            );
        }
        // A wedge is no box.
        let wedge = crate::geometry::Polyhedron::from_faces(
            vec![
                Pt3::new(0.0, 0.0, 0.0),
                Pt3::new(1.0, 0.0, 0.0),
                Pt3::new(0.0, 1.0, 0.0),
                Pt3::new(0.0, 0.0, 1.0),
            ],
            vec![vec![0, 2, 1], vec![0, 1, 3], vec![0, 3, 2], vec![1, 2, 3]],
            (0..4).map(|i| format!("v{i}")).collect(),
            (0..4).map(|i| format!("f{i}")).collect(),
            |e| format!("e{}{}", e[0], e[1]),
        )
        .unwrap();
        let v: Vec<Vec3> = wedge.vertices.iter().map(|v| v.coords).collect();
        assert!(BoxForm::of(&v, &slabs(&wedge)).is_none());
    }
}
