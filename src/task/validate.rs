//! Loading and validating a task file into a [`Task`]: the entry points, errors placed at
//! their key, and the [`Checker`] with its checks of single values. Each table has its own file:
//! `parts.rs` (`[moving]`, `[[fixed]]`), `shape.rs` (shape tables), `goal.rs` (`[goal]`) and
//! `settings.rs` (`[motion]`, `[uncertainty]`, `[contact]`, `[sampling]`, `[sim]`).

use super::error::{TaskError, enclosing_table, show_number};
use super::file::{PoseFile, S, TaskFile};
use super::fingerprint;
use super::{BuildSettings, Sampling, Task};
use crate::math::{Pose, Vec3, pose_from};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

/// The largest magnitude a coordinate, size, rotation-vector component or travel may have (m or
/// rad): a million. Beyond it a sum of squares overflows long before f64 does, and no assembly
/// task is a thousand kilometres across, so a larger number is a mistake to name, not to compute
/// with (a direction of norm 1e308 became 0/0 and was blamed on the travel).
pub(super) const MAX_MAGNITUDE: f64 = 1e6;

/// The longest default `sim.time_limit` (s): ten minutes of simulated time, 21 429 periods of
/// 28 ms. A task that needs more (a very slow `sim.speed`) is warned about and must say so.
const MAX_DEFAULT_TIME_LIMIT: f64 = 600.0;

/// The longest the first press may wait for the moment to settle (s): the simulator's allowance
/// for the press in [`covering_time`].
const PRESS_ALLOWANCE: f64 = 8.0;

/// The time a trial needs to cover the task (docs/design.md §9): three times the commanded
/// travel at `sim.speed` — the approach's `motion.travel`, plus for a tracking goal the distance
/// along `goal.track` from the moving part's nominal reference point to the farthest corner of
/// the goal's faces — plus the press.
fn covering_time(
    scene: &crate::geometry::Scene,
    motion: &super::Approach,
    goal: Option<&super::Goal>,
    sim: &super::SimSettings,
) -> f64 {
    let reference = scene.moving.pose.translation.vector;
    let track = goal
        .and_then(|g| g.track.map(|u| (g, u)))
        .map(|(g, u)| {
            g.ids()
                .filter(|id| id.kind() == crate::contact::ContactKind::FixedFaceMovingVertex)
                .flat_map(|id| {
                    let piece = scene.polyhedron(crate::geometry::Side::Fixed(id.piece()));
                    let face = &piece.faces[id.fixed_feature().index];
                    face.vertices
                        .iter()
                        .map(|&v| u.dot(&(piece.vertices[v].coords - reference)))
                        .collect::<Vec<_>>()
                })
                .fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    3.0 * (motion.travel + track) / sim.speed + PRESS_ALLOWANCE
}

/// Reads and validates the task file at `path`.
pub fn load(path: &Path) -> Result<Task, TaskError> {
    let whole = |message: String| TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        key: String::new(),
        message,
    };
    let bytes = crate::input::read_bounded(path, crate::input::MAX_TASK_BYTES, "a task file")
        .map_err(|e| whole(format!("cannot read the task file: {e}")))?;
    let source = String::from_utf8(bytes)
        .map_err(|e| whole(format!("the task file is not UTF-8 text ({e})")))?;
    parse(path, &source)
}

/// Validates task-file text; `path` names it in errors.
pub fn parse(path: &Path, source: &str) -> Result<Task, TaskError> {
    let file: TaskFile = toml::from_str(source).map_err(|e| syntax_error(path, source, e))?;
    let checker = Checker {
        path,
        source,
        warnings: Default::default(),
        notes: Default::default(),
        mesh_digests: Default::default(),
        decompositions: Default::default(),
    };
    let mut task = checker.task(&file)?;
    task.fingerprint = fingerprint::of(&file, &checker.mesh_digests.borrow());
    task.warnings = checker.warnings.into_inner();
    task.notes = checker.notes.into_inner();
    Ok(task)
}

/// A [`TaskError`] at `key` of the task text `source` read from `path`, for problems found after
/// validation (by sampling or solving). Keys with a known place: `motion.travel`,
/// `motion.direction`, `moving.pose`, `goal.contacts`; others name the file alone.
pub fn error_at_key(path: &Path, source: &str, key: &str, message: String) -> TaskError {
    let whole = TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        key: key.to_string(),
        message: message.clone(),
    };
    let Ok(f) = toml::from_str::<TaskFile>(source) else {
        return whole;
    };
    let span = match key {
        "motion.travel" => Some(f.motion.travel.span()),
        "motion.direction" => Some(f.motion.direction.span()),
        "moving.pose" => f
            .moving
            .pose
            .position
            .as_ref()
            .or(f.moving.pose.rotation.as_ref())
            .map(|p| p.span())
            .or(Some(f.moving.name.span())),
        "goal.contacts" => f.goal.as_ref().and_then(|g| {
            g.contacts
                .as_ref()
                .map(|c| c.span())
                .or(g.pose.as_ref().map(|p| p.span()))
        }),
        _ => None,
    };
    match span {
        Some(s) => TaskError::at(path, source, Some(s), key, message),
        None => whole,
    }
}

/// A TOML or schema error from the parser, with serde's "field" said as "key".
fn syntax_error(path: &Path, source: &str, e: toml::de::Error) -> TaskError {
    let message = e
        .message()
        .replace("unknown field", "unknown key")
        .replace("missing field", "missing key")
        .trim()
        .to_string();
    let start = e.span().map(|s| s.start);
    let table = start.and_then(|s| enclosing_table(source, s));
    let names_key = message.starts_with("unknown key") || message.starts_with("missing key");
    let key = start.filter(|_| !names_key).and_then(|s| key_at(source, s));
    match (key, table) {
        (Some(k), Some(t)) if !t.is_empty() => {
            TaskError::at(path, source, e.span(), &format!("{t}.{k}"), message)
        }
        (Some(k), _) => TaskError::at(path, source, e.span(), &k, message),
        (None, Some(t)) if !t.is_empty() => {
            TaskError::at(path, source, e.span(), "", format!("in [{t}]: {message}"))
        }
        (None, _) => TaskError::at(path, source, e.span(), "", message),
    }
}

/// The key whose value holds byte `offset`: the nearest `key =` before it on its line, or the
/// line's first key when `offset` is at the line's start (a duplicate key).
fn key_at(source: &str, offset: usize) -> Option<String> {
    let offset = offset.min(source.len());
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = source[offset..]
        .find('\n')
        .map_or(source.len(), |i| offset + i);
    let before = &source[line_start..offset];
    let head = if before.trim().is_empty() {
        &source[line_start..line_end]
    } else {
        before
    };
    let eq = if before.trim().is_empty() {
        head.find('=')?
    } else {
        head.rfind('=')?
    };
    let key: String = head[..eq]
        .trim_end()
        .chars()
        .rev()
        .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '"'))
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    let key = key.trim_matches('"').to_string();
    (!key.is_empty() && !key.starts_with('[')).then_some(key)
}

/// Validates one task file's text: each table's checks are its methods (one file per table), and
/// every error points at the value's span in `source`.
pub(super) struct Checker<'a> {
    pub(super) path: &'a Path,
    pub(super) source: &'a str,
    /// Things the user should know that do not stop the task (a non-convex moving mesh, a
    /// decomposition's volume error).
    pub(super) warnings: RefCell<Vec<String>>,
    /// What the user is told that needs no action (what a mesh's repair changed).
    pub(super) notes: RefCell<Vec<String>>,
    /// FNV-1a digests of the mesh files read, by shape key (`moving.shape`, `fixed[0].shape`).
    pub(super) mesh_digests: RefCell<HashMap<String, u64>>,
    /// Each `decompose = "vhacd"` asked for, checked against `contact.tolerance` once that is
    /// read.
    pub(super) decompositions: RefCell<Vec<Decomposed>>,
}

/// A `decompose = "vhacd"` that made pieces.
pub(super) struct Decomposed {
    /// Where the value is written, and its key (`fixed[0].shape.decompose`).
    pub span: std::ops::Range<usize>,
    pub key: String,
    /// The fixed part's name.
    pub part: String,
    /// How far (m) the pieces reach outside the mesh (`Decomposition::overshoot`).
    pub overshoot: f64,
}

pub(super) type R<T> = Result<T, TaskError>;

impl Checker<'_> {
    /// The error `message` at `key`, whose value spans `span`.
    pub(super) fn err<T>(
        &self,
        span: std::ops::Range<usize>,
        key: &str,
        message: impl Into<String>,
    ) -> R<T> {
        Err(TaskError::at(
            self.path,
            self.source,
            Some(span),
            key,
            message.into(),
        ))
    }

    /// A finite number in `[lo, hi]`, or above `lo` strictly when `open` is set.
    pub(super) fn number(&self, v: &S<f64>, key: &str, lo: f64, open: bool, hi: f64) -> R<f64> {
        let x = *v.get_ref();
        if !x.is_finite() {
            return self.err(
                v.span(),
                key,
                format!("must be a finite number, got {}", show_number(x)),
            );
        }
        let low_ok = if open { x > lo } else { x >= lo };
        if !low_ok || x > hi {
            let low = if open { ">" } else { "≥" };
            let range = if hi.is_finite() {
                format!(
                    "must be {low} {} and ≤ {}",
                    show_number(lo),
                    show_number(hi)
                )
            } else {
                format!("must be {low} {}", show_number(lo))
            };
            return self.err(v.span(), key, format!("{range}, got {}", show_number(x)));
        }
        Ok(x)
    }

    pub(super) fn vector(&self, v: &S<[S<f64>; 3]>, key: &str) -> R<Vec3> {
        let mut out = Vec3::zeros();
        for (k, c) in v.get_ref().iter().enumerate() {
            out[k] = self.number(
                c,
                &format!("{key}[{k}]"),
                -MAX_MAGNITUDE,
                false,
                MAX_MAGNITUDE,
            )?;
        }
        Ok(out)
    }

    pub(super) fn unit_vector(&self, v: &S<[S<f64>; 3]>, key: &str) -> R<Vec3> {
        let x = self.vector(v, key)?;
        if x.norm() <= 1e-12 {
            return self.err(v.span(), key, "must be a nonzero direction");
        }
        Ok(x.normalize())
    }

    pub(super) fn name(&self, v: &S<String>, key: &str) -> R<String> {
        let n = v.get_ref().trim();
        if n.is_empty() || n.contains([':', '/', ' ']) || n.contains('.') {
            return self.err(
                v.span(),
                key,
                format!("`{n}` must be a non-empty name without `:`, `/`, `.` or spaces"),
            );
        }
        Ok(n.to_string())
    }

    pub(super) fn pose(&self, p: &PoseFile, key: &str) -> R<Pose> {
        let position = match &p.position {
            Some(v) => self.vector(v, &format!("{key}.position"))?,
            None => Vec3::zeros(),
        };
        let rotation = match &p.rotation {
            Some(v) => self.vector(v, &format!("{key}.rotation"))?,
            None => Vec3::zeros(),
        };
        Ok(pose_from(position, rotation))
    }

    /// The task: its name, then each table in file order (the first problem found is the one
    /// reported).
    fn task(&self, f: &TaskFile) -> R<Task> {
        let name = f.name.get_ref().trim().to_string();
        if name.is_empty() {
            return self.err(f.name.span(), "name", "must not be empty");
        }
        let mut scene = self.scene(f)?;
        let motion = self.approach(&f.motion)?;
        let uncertainty = self.uncertainty(&f.uncertainty)?;
        let contact = self.contact(&f.contact)?;
        if let Err(e) = scene.find_curved(contact.crease_angle) {
            return self.err(
                f.contact.tolerance.span(),
                "contact",
                format!("the parts' curved surfaces and edge chains do not fit: {e}"),
            );
        }
        for Decomposed {
            span,
            key,
            part,
            overshoot,
        } in self.decompositions.borrow().iter()
        {
            if *overshoot > contact.tolerance {
                return self.err(
                    span.clone(),
                    key,
                    format!(
                        "VHACD's pieces of `{part}` reach {} mm outside its mesh, more than `contact.tolerance` ({} mm): contacts would be found where the part is not; leave `decompose` out to use the mesh as it is",
                        show_number((overshoot * 1e5).round() / 100.0),
                        show_number(contact.tolerance * 1000.0)
                    ),
                );
            }
        }
        let goal = f
            .goal
            .as_ref()
            .map(|g| self.goal(g, &scene, contact.tolerance))
            .transpose()?;
        let sampling = match &f.sampling {
            None => Sampling::default(),
            Some(s) => self.sampling(s)?,
        };
        let build = match &f.build {
            None => BuildSettings::default(),
            Some(b) => self.build(b)?,
        };
        let mut sim = self.sim(f.sim.as_ref(), &contact, goal.as_ref())?;
        let needed = covering_time(&scene, &motion, goal.as_ref(), &sim);
        match f.sim.as_ref().and_then(|s| s.time_limit.as_ref()) {
            None if needed > MAX_DEFAULT_TIME_LIMIT => {
                sim.time_limit = sim.time_limit.max(MAX_DEFAULT_TIME_LIMIT);
                self.warnings.borrow_mut().push(format!(
                    "the task's approach and tracking take {} s at `sim.speed` (three times the \
                     travel, plus the press), more than the {} s a default time limit may be: \
                     trials stop at {} s unless `sim.time_limit` says otherwise",
                    show_number((needed * 10.0).round() / 10.0),
                    show_number(MAX_DEFAULT_TIME_LIMIT),
                    show_number(sim.time_limit)
                ));
            }
            None => sim.time_limit = sim.time_limit.max(needed),
            Some(_) if sim.time_limit < needed => self.warnings.borrow_mut().push(format!(
                "`sim.time_limit` = {} s cannot cover the task: its approach and tracking take {} s \
                 at `sim.speed` (three times the travel, plus the press); trials may time out",
                show_number(sim.time_limit),
                show_number((needed * 10.0).round() / 10.0)
            )),
            Some(_) => {}
        }
        Ok(Task {
            name,
            scene,
            motion,
            uncertainty,
            contact,
            goal,
            sampling,
            sim,
            build,
            fingerprint: String::new(),
            warnings: Vec::new(),
            notes: Vec::new(),
            file: self.path.to_path_buf(),
            text: self.source.to_string(),
        })
    }
}
