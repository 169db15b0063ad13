//! `shape = { box = [x, y, z] }` and `shape = { mesh = "parts/peg.stl", units = "mm" }`: the
//! convex pieces a shape table makes (docs/design.md §3, §10).
//!
//! A mesh path is relative to the task file's folder; `units` is `"m"` (the default) or `"mm"`.
//! A mesh is repaired as it is read (near-duplicate vertices, T-junctions, degenerate triangles),
//! with a note saying what was repaired.
//! The moving part is the mesh's convex hull (with a warning when the mesh is not convex). A
//! fixed part's mesh that is convex is one piece; one that is not is one piece too, its own
//! surface as it is (blind holes, slots and chamfers kept: `mesh::surface`), unless the shape
//! says `decompose = "vhacd"`: then VHACD makes pieces `part.hull0`, `part.hull1`, … with a
//! warning stating the volume error, refused (once `contact.tolerance` is read) when they reach
//! more than δ outside the mesh. A piece in `pieces = [...]` must be convex.

use super::file::{S, ShapeFile};
use super::fingerprint;
use super::validate::{Checker, Decomposed, MAX_MAGNITUDE, R};
use crate::geometry::mesh::{self, CONVEX_TOLERANCE, MeshFormat, TriangleMesh};
use crate::geometry::{ConvexMesh, Polyhedron, Primitive, box_polyhedron};

/// What a shape is for: it decides what a non-convex mesh becomes.
#[derive(Clone, Copy)]
pub(super) enum Role<'a> {
    /// The moving part, by name: a mesh becomes its convex hull.
    Moving(&'a str),
    /// A fixed part's `shape`, by part name: a non-convex mesh is decomposed.
    Fixed(&'a str),
    /// One of a fixed part's `pieces`: a mesh must be convex.
    Piece,
}

/// The pieces of a shape, in its local frame: convex, or one mesh's own surface.
pub(super) struct Made {
    pub pieces: Vec<(Primitive, Polyhedron)>,
    /// Whether the pieces are a decomposition of one non-convex mesh.
    pub decomposed: bool,
}

/// A mesh larger than this (m) without `units` is probably in millimetres: a warning says so.
const LARGE: f64 = 5.0;

fn percent(x: f64) -> String {
    format!("{:.2} %", 100.0 * x)
}

impl Checker<'_> {
    /// The pieces of the shape table at `key`; a decomposition makes at most `budget` pieces.
    pub(super) fn shape(&self, s: &S<ShapeFile>, key: &str, role: Role, budget: usize) -> R<Made> {
        let shape = s.get_ref();
        match (&shape.box_, &shape.mesh) {
            (Some(b), Some(_)) => self.err(
                b.span(),
                key,
                "give either `box` or `mesh`, not both",
            ),
            (Some(b), None) => {
                if let Some(d) = &shape.decompose {
                    return self.err(
                        d.span(),
                        &format!("{key}.decompose"),
                        "`decompose` applies to a fixed part's `mesh` only (a box is convex)",
                    );
                }
                if let Some(units) = &shape.units {
                    return self.err(
                        units.span(),
                        &format!("{key}.units"),
                        "`units` applies to `mesh` shapes only (a box's sizes are in m)",
                    );
                }
                let mut size = [0.0; 3];
                for (k, c) in b.get_ref().iter().enumerate() {
                    size[k] =
                        self.number(c, &format!("{key}.box[{k}]"), 0.0, true, MAX_MAGNITUDE)?;
                }
                match box_polyhedron(size) {
                    Ok(p) => Ok(Made {
                        pieces: vec![(Primitive::Box(size), p)],
                        decomposed: false,
                    }),
                    Err(e) => self.err(b.span(), &format!("{key}.box"), e.to_string()),
                }
            }
            (None, Some(m)) => self.mesh(shape, m, key, role, budget),
            (None, None) => self.err(
                s.span(),
                key,
                "missing key `box` (full side lengths [x, y, z] in m) or `mesh` (an STL or OBJ file)",
            ),
        }
    }

    fn mesh(
        &self,
        shape: &ShapeFile,
        m: &S<String>,
        key: &str,
        role: Role,
        budget: usize,
    ) -> R<Made> {
        let mkey = format!("{key}.mesh");
        let divisor = match shape.units.as_ref().map(|u| (u, u.get_ref().as_str())) {
            None | Some((_, "m")) => 1.0,
            Some((_, "mm")) => 1000.0,
            Some((u, other)) => {
                return self.err(
                    u.span(),
                    &format!("{key}.units"),
                    format!("must be \"m\" or \"mm\", got \"{other}\""),
                );
            }
        };
        let written = m.get_ref().trim();
        let path = self
            .path
            .parent()
            .map_or_else(|| written.into(), |d| d.join(written));
        let shown = path.display();
        let Some(format) = MeshFormat::of(&path) else {
            return self.err(
                m.span(),
                &mkey,
                format!(
                    "`{written}`: the mesh format is chosen by the extension, `.stl` or `.obj`"
                ),
            );
        };
        let bytes = match crate::input::read_bounded(&path, crate::input::MAX_MESH_BYTES, "a mesh")
        {
            Ok(b) => b,
            Err(e) => return self.err(m.span(), &mkey, format!("cannot read `{shown}`: {e}")),
        };
        self.mesh_digests
            .borrow_mut()
            .insert(key.to_string(), fingerprint::digest(&bytes));
        let fail = |e: mesh::MeshError| self.err(m.span(), &mkey, format!("`{shown}`: {e}"));
        let (file_mesh, repair) = match mesh::read_mesh(&bytes, format) {
            Ok(x) => x,
            Err(e) => return fail(e),
        };
        if !repair.is_none() {
            self.notes.borrow_mut().push(format!("`{shown}`: {repair}"));
        }
        let mesh: TriangleMesh = file_mesh.scaled_down(divisor);
        let size = mesh.extent();
        if shape.units.is_none() && size > LARGE {
            self.warnings.borrow_mut().push(format!(
                "the mesh `{shown}` at `{mkey}` is {size} m across in metres, the default unit; if the file is in millimetres, add `units = \"mm\"`"
            ));
        }
        let hull = match mesh::convex_hull(&mesh.vertices) {
            Ok(h) => h,
            Err(e) => return fail(e),
        };
        let (hull_volume, mesh_volume) = (hull.volume(), mesh.volume());
        let excess = (hull_volume - mesh_volume) / hull_volume;
        let convex = excess <= CONVEX_TOLERANCE;
        let vhacd = match (&shape.decompose, role) {
            (None, _) => false,
            (Some(d), Role::Fixed(_)) if d.get_ref() == "vhacd" => true,
            (Some(d), Role::Fixed(_)) => {
                return self.err(
                    d.span(),
                    &format!("{key}.decompose"),
                    format!(
                        "must be \"vhacd\" (or left out, to use the mesh as it is), got \"{}\"",
                        d.get_ref()
                    ),
                );
            }
            (Some(d), _) => {
                return self.err(
                    d.span(),
                    &format!("{key}.decompose"),
                    "`decompose` applies to a fixed part's `shape` only (the moving part is its convex hull; a piece must be convex)",
                );
            }
        };
        let pieces = match role {
            Role::Moving(name) => {
                if !convex {
                    self.warnings.borrow_mut().push(format!(
                        "moving part `{name}`: the mesh `{shown}` is not convex; comply uses its convex hull, {} larger in volume",
                        percent(excess)
                    ));
                }
                vec![hull]
            }
            Role::Piece if !convex => {
                return self.err(
                    m.span(),
                    &mkey,
                    format!(
                        "`{shown}` is not convex (its convex hull is {} larger in volume): a piece must be convex; give the whole part as `shape = {{ mesh = ... }}` to use the mesh as its own surface",
                        percent(excess)
                    ),
                );
            }
            Role::Piece => vec![hull],
            Role::Fixed(_) if convex => vec![hull],
            Role::Fixed(_) if !vhacd => {
                let local = match mesh::surface(&mesh) {
                    Ok(p) => p,
                    Err(e) => return fail(e),
                };
                let primitive = Primitive::Surface(mesh);
                if primitive.collision_shape().is_none() {
                    return self.err(
                        m.span(),
                        &mkey,
                        format!("`{shown}`: parry cannot make a triangle mesh of it"),
                    );
                }
                return Ok(Made {
                    pieces: vec![(primitive, local)],
                    decomposed: false,
                });
            }
            Role::Fixed(name) => {
                let d = match mesh::decompose(&mesh, budget) {
                    Ok(d) => d,
                    Err(e) => return fail(e),
                };
                if let Some(how) = &shape.decompose {
                    self.decompositions.borrow_mut().push(Decomposed {
                        span: how.span(),
                        key: format!("{key}.decompose"),
                        part: name.to_string(),
                        overshoot: d.overshoot,
                    });
                }
                let n = d.pieces.len();
                let names = if n == 1 {
                    format!("1 convex piece `{name}.hull0`")
                } else {
                    format!("{n} convex pieces `{name}.hull0` … `{name}.hull{}`", n - 1)
                };
                self.warnings.borrow_mut().push(format!(
                    "fixed part `{name}`: the mesh `{shown}` is not convex; decomposed (VHACD) into {names} with a volume error of {:+.2} % (pieces {:.4e} m³, mesh {:.4e} m³), reaching up to {:.2} mm outside it",
                    100.0 * d.volume_error(),
                    d.pieces_volume,
                    d.mesh_volume,
                    1000.0 * d.overshoot
                ));
                return self.convex_pieces(d.pieces, m, &mkey, true);
            }
        };
        self.convex_pieces(pieces, m, &mkey, false)
    }

    /// Pairs each polyhedron with its collision shape, checking that parry takes it.
    fn convex_pieces(
        &self,
        polys: Vec<Polyhedron>,
        m: &S<String>,
        mkey: &str,
        decomposed: bool,
    ) -> R<Made> {
        let mut pieces = Vec::with_capacity(polys.len());
        for p in polys {
            let primitive = Primitive::Convex(ConvexMesh::of(&p));
            if primitive.collision_shape().is_none() {
                return self.err(
                    m.span(),
                    mkey,
                    "parry cannot make a collision shape of this mesh's convex hull (it is nearly flat or degenerate)",
                );
            }
            pieces.push((primitive, p));
        }
        Ok(Made { pieces, decomposed })
    }
}
