//! Loading and validating a task file into a [`Task`].

use super::error::{TaskError, enclosing_table};
use super::file::*;
use super::fingerprint;
use super::shape::Role;
use super::{
    Approach, ContactSettings, Goal, GoalCondition, Sampling, SimSettings, Task, Uncertainty,
};
use crate::contact::{ContactState, MAX_CONTACTS, parse_contact_label};
use crate::geometry::{FixedPiece, MovingPart, Scene};
use crate::math::{Pose, Vec3, pose_from};
use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Reads and validates the task file at `path`.
pub fn load(path: &Path) -> Result<Task, TaskError> {
    let source = std::fs::read_to_string(path).map_err(|e| TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        key: String::new(),
        message: format!("cannot read the task file: {e}"),
    })?;
    parse(path, &source)
}

/// Validates task-file text; `path` names it in errors.
pub fn parse(path: &Path, source: &str) -> Result<Task, TaskError> {
    let file: TaskFile = toml::from_str(source).map_err(|e| syntax_error(path, source, e))?;
    let checker = Checker {
        path,
        source,
        warnings: Default::default(),
        mesh_digests: Default::default(),
    };
    let mut task = checker.task(&file)?;
    task.fingerprint = fingerprint::of(&file, &checker.mesh_digests.borrow());
    task.warnings = checker.warnings.into_inner();
    Ok(task)
}

/// A [`TaskError`] at `key` of the task file at `path`, for problems found after validation (by
/// sampling or solving). Keys with a known place: `motion.travel`, `motion.direction`,
/// `moving.pose`, `goal.contacts`; others, and a file that no longer parses, name the file alone.
pub fn error_at_key(path: &Path, key: &str, message: String) -> TaskError {
    let whole = TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        key: key.to_string(),
        message: message.clone(),
    };
    let Ok(source) = std::fs::read_to_string(path) else {
        return whole;
    };
    let Ok(f) = toml::from_str::<TaskFile>(&source) else {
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
        "goal.contacts" => f.goal.as_ref().map(|g| g.contacts.span()),
        _ => None,
    };
    match span {
        Some(s) => TaskError::at(path, &source, Some(s), key, message),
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

pub(super) struct Checker<'a> {
    pub(super) path: &'a Path,
    pub(super) source: &'a str,
    /// Things the user should know that do not stop the task (a non-convex moving mesh, a
    /// decomposition's volume error).
    pub(super) warnings: RefCell<Vec<String>>,
    /// FNV-1a digests of the mesh files read, by shape key (`moving.shape`, `fixed[0].shape`).
    pub(super) mesh_digests: RefCell<HashMap<String, u64>>,
}

pub(super) type R<T> = Result<T, TaskError>;

impl Checker<'_> {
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
            return self.err(v.span(), key, format!("must be a finite number, got {x}"));
        }
        let low_ok = if open { x > lo } else { x >= lo };
        if !low_ok || x > hi {
            let low = if open { ">" } else { "≥" };
            let range = if hi.is_finite() {
                format!("must be {low} {lo} and ≤ {hi}")
            } else {
                format!("must be {low} {lo}")
            };
            return self.err(v.span(), key, format!("{range}, got {x}"));
        }
        Ok(x)
    }

    fn vector(&self, v: &S<[S<f64>; 3]>, key: &str) -> R<Vec3> {
        let mut out = Vec3::zeros();
        for (k, c) in v.get_ref().iter().enumerate() {
            out[k] = self.number(
                c,
                &format!("{key}[{k}]"),
                f64::NEG_INFINITY,
                false,
                f64::INFINITY,
            )?;
        }
        Ok(out)
    }

    fn unit_vector(&self, v: &S<[S<f64>; 3]>, key: &str) -> R<Vec3> {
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

    fn pose(&self, p: &PoseFile, key: &str) -> R<Pose> {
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

    fn task(&self, f: &TaskFile) -> R<Task> {
        let name = f.name.get_ref().trim().to_string();
        if name.is_empty() {
            return self.err(f.name.span(), "name", "must not be empty");
        }
        let moving_name = self.name(&f.moving.name, "moving.name")?;
        let (primitive, shape) = self
            .shape(
                &f.moving.shape,
                "moving.shape",
                Role::Moving(&moving_name),
                1,
            )?
            .pieces
            .pop()
            .expect("a moving shape is one convex piece");
        let moving = MovingPart {
            name: moving_name.clone(),
            primitive,
            shape,
            pose: self.pose(&f.moving.pose, "moving.pose")?,
        };

        if f.fixed.get_ref().is_empty() {
            return self.err(f.fixed.span(), "fixed", "at least one fixed part is needed");
        }
        let mut names = HashSet::from([moving_name]);
        let mut pieces = Vec::new();
        for (i, part) in f.fixed.get_ref().iter().enumerate() {
            let key = format!("fixed[{i}]");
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
                    let budget = Scene::MAX_PIECES.saturating_sub(pieces.len());
                    let made =
                        self.shape(s, &format!("{key}.shape"), Role::Fixed(&part_name), budget)?;
                    if !made.decomposed {
                        let (primitive, local) = made.pieces.into_iter().next().expect("one");
                        pieces.push(FixedPiece::new(part_name, primitive, &local, part_pose));
                    } else {
                        // A decomposed mesh: pieces `part.hull0`, `part.hull1`, …
                        for (j, (primitive, local)) in made.pieces.into_iter().enumerate() {
                            pieces.push(FixedPiece::new(
                                format!("{part_name}.hull{j}"),
                                primitive,
                                &local,
                                part_pose,
                            ));
                        }
                    }
                }
                (None, Some(list)) => {
                    if list.get_ref().is_empty() {
                        return self.err(
                            list.span(),
                            &format!("{key}.pieces"),
                            "must list at least one piece",
                        );
                    }
                    let mut piece_names = HashSet::new();
                    for (j, piece) in list.get_ref().iter().enumerate() {
                        let pkey = format!("{key}.pieces[{j}]");
                        let piece_name = self.name(&piece.name, &format!("{pkey}.name"))?;
                        if !piece_names.insert(piece_name.clone()) {
                            return self.err(
                                piece.name.span(),
                                &format!("{pkey}.name"),
                                format!(
                                    "the piece name `{piece_name}` is used twice in `{part_name}`"
                                ),
                            );
                        }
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
                }
                _ => {
                    return self.err(
                        part.name.span(),
                        &key,
                        format!(
                            "fixed part `{part_name}` needs exactly one of `shape` and `pieces`"
                        ),
                    );
                }
            }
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
        let scene = Scene { moving, pieces };

        let motion = Approach {
            direction: self.unit_vector(&f.motion.direction, "motion.direction")?,
            travel: self.number(&f.motion.travel, "motion.travel", 0.0, true, f64::INFINITY)?,
        };
        let u = &f.uncertainty;
        let inf = f64::INFINITY;
        let uncertainty = Uncertainty {
            position: self.number(&u.position, "uncertainty.position", 0.0, false, inf)?,
            orientation: self.number(
                &u.orientation,
                "uncertainty.orientation",
                0.0,
                false,
                std::f64::consts::PI,
            )?,
            velocity: self.number(
                &u.velocity,
                "uncertainty.velocity",
                0.0,
                false,
                std::f64::consts::FRAC_PI_2,
            )?,
            force: self.number(&u.force, "uncertainty.force", 0.0, false, inf)?,
        };
        let c = &f.contact;
        let contact = ContactSettings {
            tolerance: self.number(&c.tolerance, "contact.tolerance", 0.0, true, inf)?,
            applied_force: self.number(
                &c.applied_force,
                "contact.applied_force",
                0.0,
                true,
                inf,
            )?,
            length_scale: self.number(&c.length_scale, "contact.length_scale", 0.0, true, inf)?,
        };
        let goal = f.goal.as_ref().map(|g| self.goal(g, &scene)).transpose()?;
        let sampling = match &f.sampling {
            None => Sampling::default(),
            Some(s) => self.sampling(s)?,
        };
        let sim = self.sim(f.sim.as_ref(), &contact, goal.as_ref())?;
        Ok(Task {
            name,
            scene,
            motion,
            uncertainty,
            contact,
            goal,
            sampling,
            sim,
            fingerprint: String::new(),
            warnings: Vec::new(),
        })
    }

    fn sim(
        &self,
        s: Option<&SimFile>,
        contact: &ContactSettings,
        goal: Option<&Goal>,
    ) -> R<SimSettings> {
        let inf = f64::INFINITY;
        let value = |v: &Option<S<f64>>, key: &str, default: f64, open: bool| -> R<f64> {
            match v {
                Some(x) => self.number(x, key, 0.0, open, inf),
                None => Ok(default),
            }
        };
        let none = SimFile {
            period: None,
            speed: None,
            f_ref: None,
            k_f: None,
            stiffness: None,
            max_force: None,
            time_limit: None,
            goal: None,
        };
        let s = s.unwrap_or(&none);
        let f_ref = value(&s.f_ref, "sim.f_ref", contact.applied_force, true)?;
        let mut stiffness = [2000.0, 2000.0, 2000.0, 20.0, 20.0, 20.0];
        if let Some(k) = &s.stiffness {
            for (i, c) in k.get_ref().iter().enumerate() {
                stiffness[i] = self.number(c, &format!("sim.stiffness[{i}]"), 0.0, true, inf)?;
            }
        }
        let tracks = goal.is_some_and(|g| g.track.is_some());
        let condition = match &s.goal {
            None if tracks => GoalCondition::Track,
            None => GoalCondition::Insert,
            Some(g) => match g.get_ref().as_str() {
                "track" if tracks => GoalCondition::Track,
                "track" => {
                    return self.err(
                        g.span(),
                        "sim.goal",
                        "`track` needs `goal.track`, the direction to track",
                    );
                }
                "insert" => GoalCondition::Insert,
                other => {
                    return self.err(
                        g.span(),
                        "sim.goal",
                        format!("must be `track` or `insert`, got `{other}`"),
                    );
                }
            },
        };
        Ok(SimSettings {
            period: value(&s.period, "sim.period", 0.028, true)?,
            speed: value(&s.speed, "sim.speed", 0.01, true)?,
            f_ref,
            k_f: value(&s.k_f, "sim.k_f", 0.0005, false)?,
            stiffness,
            max_force: value(&s.max_force, "sim.max_force", 5.0 * f_ref, true)?,
            time_limit: value(&s.time_limit, "sim.time_limit", 20.0, true)?,
            goal: condition,
        })
    }

    fn goal(&self, g: &GoalFile, scene: &Scene) -> R<Goal> {
        let list = g.contacts.get_ref();
        if list.is_empty() {
            return self.err(
                g.contacts.span(),
                "goal.contacts",
                "must list at least one contact",
            );
        }
        if list.len() > MAX_CONTACTS {
            return self.err(
                g.contacts.span(),
                "goal.contacts",
                format!("at most {MAX_CONTACTS} contacts"),
            );
        }
        let mut ids = Vec::new();
        for (i, label) in list.iter().enumerate() {
            match parse_contact_label(scene, label.get_ref()) {
                Ok(id) => ids.push(id),
                Err(e) => {
                    return self.err(label.span(), &format!("goal.contacts[{i}]"), e.to_string());
                }
            }
        }
        let track = g
            .track
            .as_ref()
            .map(|t| self.unit_vector(t, "goal.track"))
            .transpose()?;
        Ok(Goal {
            labels: list.iter().map(|l| l.get_ref().clone()).collect(),
            state: ContactState::from_ids(ids).expect("at most MAX_CONTACTS checked above"),
            track,
        })
    }

    fn sampling(&self, s: &SamplingFile) -> R<Sampling> {
        let d = Sampling::default();
        let int = |v: &Option<S<i64>>, key: &str, lo: i64, hi: i64, default: i64| -> R<i64> {
            match v {
                None => Ok(default),
                Some(x) if (lo..=hi).contains(x.get_ref()) => Ok(*x.get_ref()),
                Some(x) => self.err(
                    x.span(),
                    key,
                    format!("must be an integer in [{lo}, {hi}], got {}", x.get_ref()),
                ),
            }
        };
        Ok(Sampling {
            samples: int(
                &s.samples,
                "sampling.samples",
                1,
                i64::MAX,
                d.samples as i64,
            )? as u64,
            seed: int(&s.seed, "sampling.seed", 0, u32::MAX as i64, d.seed as i64)? as u32,
            keep: int(&s.keep, "sampling.keep", 1, 4096, d.keep as i64)? as usize,
        })
    }
}
