//! `[moving]` and `[[fixed]]`: the parts of a task file, validated into a [`Scene`].
//!
//! Part names are unique across the scene; a fixed part has exactly one of `shape` (one convex
//! piece, or the pieces `part.hull0`, `part.hull1`, … of a decomposed mesh) and `pieces` (named
//! convex pieces `part.piece`, posed in the part's frame); at most [`Scene::MAX_PIECES`] pieces
//! in all.

use super::file::{FixedFile, PartFile, PieceFile, S, ShapeFile, TaskFile};
use super::shape::Role;
use super::validate::{Checker, R};
use crate::geometry::{ConvexMesh, FixedPiece, MovingPart, Primitive, Scene};
use crate::math::{Pose, Vec3};
use nalgebra::{Translation3, UnitQuaternion};
use std::collections::HashSet;

impl Checker<'_> {
    /// The scene: the moving part and every fixed part's pieces.
    pub(super) fn scene(&self, f: &TaskFile) -> R<Scene> {
        let moving = self.moving(&f.moving)?;
        if f.fixed.get_ref().is_empty() {
            return self.err(f.fixed.span(), "fixed", "at least one fixed part is needed");
        }
        let mut names = HashSet::from([moving.name.clone()]);
        let mut pieces = Vec::new();
        for (i, part) in f.fixed.get_ref().iter().enumerate() {
            let made = self.fixed_part(part, &format!("fixed[{i}]"), &mut names, pieces.len())?;
            pieces.extend(made);
        }
        if pieces.len() > Scene::MAX_PIECES {
            return self.err(
                f.fixed.span(),
                "fixed",
                format!(
                    "{} convex pieces; at most {} are supported",
                    pieces.len(),
                    Scene::MAX_PIECES
                ),
            );
        }
        crate::geometry::mark_hidden_faces(&mut pieces);
        Ok(Scene { moving, pieces })
    }

    /// `[moving]`: one convex piece (a mesh's convex hull) at its start pose, its local origin
    /// moved to `reference` (in the shape's own frame, m) when the task gives one.
    fn moving(&self, m: &PartFile) -> R<MovingPart> {
        let name = self.name(&m.name, "moving.name")?;
        #[allow(
            clippy::expect_used,
            reason = "shape() with a budget of one piece returns exactly one convex piece or an error"
        )]
        let (primitive, shape) = self
            .shape(&m.shape, "moving.shape", Role::Moving(&name), 1)?
            .pieces
            .pop()
            .expect("a moving shape is one convex piece");
        let written = self.pose(&m.pose, "moving.pose")?;
        let Some(r) = &m.reference else {
            return Ok(MovingPart {
                name,
                primitive,
                shape,
                pose: written,
                reference: Vec3::zeros(),
            });
        };
        let reference = self.vector(r, "moving.reference")?;
        // The shape moved so that `reference` is its origin: a box stays its labelled
        // polyhedron but is no longer centred, so it is swept as a convex mesh.
        let back = Pose::from_parts((-reference).into(), UnitQuaternion::identity());
        let shape = shape.transformed(&back);
        let primitive = match primitive {
            Primitive::Box(_) | Primitive::Convex(_) => Primitive::Convex(ConvexMesh::of(&shape)),
            other => other,
        };
        Ok(MovingPart {
            name,
            primitive,
            shape,
            pose: written * Translation3::from(reference),
            reference,
        })
    }

    /// The fixed part at `key` (`fixed[i]`), whose name must not be in `names` (it is added);
    /// `placed` pieces come before it.
    fn fixed_part(
        &self,
        part: &FixedFile,
        key: &str,
        names: &mut HashSet<String>,
        placed: usize,
    ) -> R<Vec<FixedPiece>> {
        let part_name = self.name(&part.name, &format!("{key}.name"))?;
        if !names.insert(part_name.clone()) {
            return self.err(
                part.name.span(),
                &format!("{key}.name"),
                format!("the part name `{part_name}` is used twice"),
            );
        }
        let part_pose = self.pose(&part.pose, &format!("{key}.pose"))?;
        match (&part.shape, &part.pieces) {
            (Some(s), None) => {
                let budget = Scene::MAX_PIECES.saturating_sub(placed);
                self.shaped_part(s, key, &part_name, part_pose, budget)
            }
            (None, Some(list)) => self.listed_pieces(list, key, &part_name, part_pose),
            _ => self.err(
                part.name.span(),
                key,
                format!("fixed part `{part_name}` needs exactly one of `shape` and `pieces`"),
            ),
        }
    }

    /// A fixed part's `shape`: one piece named after the part, or a decomposed mesh's pieces
    /// `part.hull0`, `part.hull1`, … (at most `budget`).
    fn shaped_part(
        &self,
        s: &S<ShapeFile>,
        key: &str,
        part_name: &str,
        part_pose: Pose,
        budget: usize,
    ) -> R<Vec<FixedPiece>> {
        let made = self.shape(s, &format!("{key}.shape"), Role::Fixed(part_name), budget)?;
        if !made.decomposed {
            #[allow(
                clippy::expect_used,
                reason = "a shape that is not decomposed is one piece"
            )]
            let (primitive, local) = made.pieces.into_iter().next().expect("one");
            return Ok(vec![FixedPiece::new(
                part_name.to_string(),
                primitive,
                &local,
                part_pose,
            )]);
        }
        Ok(made
            .pieces
            .into_iter()
            .enumerate()
            .map(|(j, (primitive, local))| {
                FixedPiece::new(format!("{part_name}.hull{j}"), primitive, &local, part_pose)
            })
            .collect())
    }

    /// A fixed part's `pieces`: at least one, with names unique within the part, each convex and
    /// posed in the part's frame.
    fn listed_pieces(
        &self,
        list: &S<Vec<PieceFile>>,
        key: &str,
        part_name: &str,
        part_pose: Pose,
    ) -> R<Vec<FixedPiece>> {
        if list.get_ref().is_empty() {
            return self.err(
                list.span(),
                &format!("{key}.pieces"),
                "must list at least one piece",
            );
        }
        let mut piece_names = HashSet::new();
        let mut pieces = Vec::new();
        for (j, piece) in list.get_ref().iter().enumerate() {
            let pkey = format!("{key}.pieces[{j}]");
            let piece_name = self.name(&piece.name, &format!("{pkey}.name"))?;
            if !piece_names.insert(piece_name.clone()) {
                return self.err(
                    piece.name.span(),
                    &format!("{pkey}.name"),
                    format!("the piece name `{piece_name}` is used twice in `{part_name}`"),
                );
            }
            #[allow(
                clippy::expect_used,
                reason = "shape() with a budget of one piece returns exactly one convex piece or an error"
            )]
            let (primitive, local) = self
                .shape(&piece.shape, &format!("{pkey}.shape"), Role::Piece, 1)?
                .pieces
                .pop()
                .expect("a piece's shape is one convex piece");
            let pose = part_pose * self.pose(&piece.pose, &format!("{pkey}.pose"))?;
            pieces.push(FixedPiece::new(
                format!("{part_name}.{piece_name}"),
                primitive,
                &local,
                pose,
            ));
        }
        Ok(pieces)
    }
}
