//! Task files (docs/design.md §10): parsed with serde + toml, validated once at load into a [`Task`]
//! that the rest of the pipeline trusts.

mod error;
mod file;
mod fingerprint;
mod goal;
mod parts;
mod settings;
mod shape;
mod validate;

pub use error::{TaskError, show_number};
pub use fingerprint::digest;
pub use settings::{
    DEFAULT_ROLLOUT_STATES, MAX_FRICTION, MAX_ROLLOUT_STATES, MAX_ROLLOUTS, friction_in_range,
};
pub use validate::{error_at_key, load, parse};

use crate::contact::{ContactId, ContactState};
use crate::geometry::Scene;
use crate::math::Vec3;
use std::path::{Path, PathBuf};

/// A validated task.
#[derive(Clone, Debug)]
pub struct Task {
    /// The task's `name`, trimmed; maps and reports carry it.
    pub name: String,
    /// The moving part (local frame, nominal pose `moving.pose`) and every fixed piece (world
    /// frame), with their features and labels (docs/design.md §3).
    pub scene: Scene,
    /// The `[motion]` table: the nominal approach.
    pub motion: Approach,
    /// The `[uncertainty]` table: the bounds samples are drawn within.
    pub uncertainty: Uncertainty,
    /// The `[contact]` table: tolerance δ, applied force `f_a`, length scale `L`.
    pub contact: ContactSettings,
    /// The `[goal]` table; `None` when absent (then `build` and `simulate` refuse the task).
    pub goal: Option<Goal>,
    /// The `[sampling]` table, defaults filled in.
    pub sampling: Sampling,
    /// The `[sim]` table, defaults filled in.
    pub sim: SimSettings,
    /// The `[build]` table, defaults filled in.
    pub build: BuildSettings,
    /// A digest of everything that decides what the samples become, the mesh files' bytes
    /// included, but not the name, the sample count or the seed: shards of one task share it.
    pub fingerprint: String,
    /// Things the user should be told that do not stop the task (a non-convex moving mesh, the
    /// volume error of a decomposition), one sentence each.
    pub warnings: Vec<String>,
    /// Things the user is told that need no action (what the repair of a mesh file changed:
    /// `` `parts/tray.obj`: split 18 triangles at T-junctions ``), one clause each.
    pub notes: Vec<String>,
    /// The task file it was read from (for text, `base_dir/<task text>`): errors found later,
    /// by sampling or solving, name it.
    pub file: PathBuf,
    /// The task file's text, so that those errors can name the key's line.
    pub text: String,
}

impl Task {
    /// Reads and validates the task file at `path`; mesh paths are relative to its folder.
    ///
    /// ```
    /// let task = comply::Task::load("tasks/block_tracking.toml")?;
    /// assert_eq!(task.name, "block-tracking");
    /// # Ok::<(), comply::Error>(())
    /// ```
    pub fn load(path: impl AsRef<Path>) -> crate::Result<Task> {
        Ok(load(path.as_ref())?)
    }

    /// Validates task-file text; mesh paths are relative to `base_dir`. Errors name the text as
    /// `base_dir/<task text>` with the line and key.
    ///
    /// ```
    /// let text = std::fs::read_to_string("tasks/cube_on_plane.toml").unwrap();
    /// let task = comply::Task::from_toml(&text, "tasks")?;
    /// assert_eq!(task.name, "cube-on-plane");
    /// # Ok::<(), comply::Error>(())
    /// ```
    pub fn from_toml(text: &str, base_dir: impl AsRef<Path>) -> crate::Result<Task> {
        Ok(parse(&base_dir.as_ref().join(INLINE_NAME), text)?)
    }

    /// A [`TaskError`] at `key` (e.g. `motion.travel`, `goal.contacts`) of this task's file, for
    /// a problem that only sampling or solving shows.
    pub fn error_at(&self, key: &str, message: String) -> TaskError {
        error_at_key(&self.file, &self.text, key, message)
    }
}

/// The file name errors give task text that came from no file.
const INLINE_NAME: &str = "<task text>";

/// What a simulated trial must do to succeed (`sim.goal`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalCondition {
    /// Reach the goal state, then hold it while moving along `goal.track` until contact is lost
    /// past the edge of the goal's face (default when `goal.track` is given).
    Track,
    /// Reach the goal state (default otherwise).
    Insert,
}

/// The closed-loop simulation's settings (`[sim]`, every key optional).
#[derive(Clone, Debug, PartialEq)]
pub struct SimSettings {
    /// The control period `T` (s) (default: 0.028, the paper's).
    pub period: f64,
    /// The commanded speed `‖S v‖` along the map's twist (m/s) (default: 0.01).
    pub speed: f64,
    /// The reference contact force along the approach (N) (default: `contact.applied_force`).
    pub f_ref: f64,
    /// The force-regulation gain (m/s per N) (default: 0.0005).
    pub k_f: f64,
    /// The controller's diagonal stiffness: N/m for x, y, z, then N·m/rad about x, y, z
    /// (default: `[2000, 2000, 2000, 20, 20, 20]`).
    pub stiffness: [f64; 6],
    /// A sensed force above this fails the trial (N) (default: 5 × `f_ref`).
    pub max_force: f64,
    /// The longest a trial may take (s) (default: 20).
    pub time_limit: f64,
    /// What a trial must do to succeed (default: `Track` when `goal.track` is given, else
    /// `Insert`); `"track"` needs `goal.track`.
    pub goal: GoalCondition,
    /// The spiral-search baseline's parameters (`spiral_pitch`, `spiral_speed`, `drop`).
    pub spiral: SpiralSettings,
    /// The tilt-insertion baseline's tilt (rad) (`tilt_angle`, default 0.087 = 5°, at most π/4);
    /// it shares `drop` with the spiral search.
    pub tilt_angle: f64,
}

/// The spiral search an industrial cell runs instead of a map (`simulate --baseline spiral`):
/// press along the approach at `f_ref`, move along an Archimedean spiral in the plane across the
/// approach, and push home at `f_ref` once the part has dropped by `drop`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpiralSettings {
    /// The spiral's radial step per turn (m) (default: 0.0005). At most the hole's diametral
    /// clearance, or the spiral can step over the hole.
    pub pitch: f64,
    /// The speed along the spiral (m/s) (default: 0.005).
    pub speed: f64,
    /// How far along the approach the part must sink below where the search began before it
    /// is pushed home (m) (default: 0.001).
    pub drop: f64,
}

impl Default for SpiralSettings {
    fn default() -> Self {
        SpiralSettings {
            pitch: 0.0005,
            speed: 0.005,
            drop: 0.001,
        }
    }
}

/// The nominal approach of the moving part (`[motion]`): the free motion that ends in the first
/// touch, as opposed to the commanded motions in contact ([`crate::sim::MotionCommand`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Approach {
    /// Unit approach direction `d₀`, world axes.
    pub direction: Vec3,
    /// The farthest the sweep goes (m).
    pub travel: f64,
}

/// Uncertainty bounds (docs/design.md §5); zero means none.
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertainty {
    /// Radius of the position-error ball (m).
    pub position: f64,
    /// Radius of the rotation-vector ball (rad).
    pub orientation: f64,
    /// Half-angle of the commanded-direction cap (rad).
    pub velocity: f64,
    /// Radius of the sensor-error 6-ball, scaled wrench units (`[f; m/L]`, N).
    pub force: f64,
}

/// Contact settings (`[contact]`, every key but `friction` required).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSettings {
    /// The contact tolerance δ (m).
    pub tolerance: f64,
    /// The force the robot applies along the commanded direction (N).
    pub applied_force: f64,
    /// The length scale `L` (m) balancing forces and moments, linear and angular velocities.
    pub length_scale: f64,
    /// The Coulomb friction coefficient μ at every elementary contact (`contact.friction`,
    /// default 0: frictionless); docs/design.md §15.
    pub friction: f64,
    /// The crease angle (rad; `contact.crease_angle` in degrees, default 20°): mesh facets that
    /// meet at a smaller dihedral angle are one curved surface (docs/design.md §3).
    pub crease_angle: f64,
}

/// The goal contact state and what to do there.
#[derive(Clone, Debug)]
pub struct Goal {
    /// The labels of the goal state's principal contacts: those written in the task
    /// (`goal.contacts`), elementary ones grouped, or the contacts at `goal.pose`.
    pub labels: Vec<String>,
    /// The set of those contacts as ids: the state a sample must classify into to be the goal.
    pub state: ContactState,
    /// Unit direction to track while holding the goal state, if any.
    pub track: Option<Vec3>,
}

impl Goal {
    /// The goal's elementary contact ids, ascending.
    pub fn ids(&self) -> impl Iterator<Item = ContactId> + '_ {
        self.state.ids()
    }
}

/// Map-building settings (`[build]`, every key optional).
#[derive(Clone, Debug, PartialEq)]
pub struct BuildSettings {
    /// Closed-loop rollouts per state and candidate action (docs/design.md §7); 0, the default,
    /// plans by the first-order transition graph alone.
    pub rollouts: usize,
    /// The most model states the rollouts explore, most visited first (docs/design.md §7;
    /// default [`DEFAULT_ROLLOUT_STATES`]); a state met but not explored takes the action of the
    /// explored one most like it.
    pub rollout_states: usize,
}

impl Default for BuildSettings {
    fn default() -> Self {
        BuildSettings {
            rollouts: 0,
            rollout_states: DEFAULT_ROLLOUT_STATES,
        }
    }
}

/// Sampling settings (`[sampling]`, every key optional).
#[derive(Clone, Debug, PartialEq)]
pub struct Sampling {
    /// Number of samples (default: 100 000).
    pub samples: u64,
    /// The seed of the counter-based generator (default: 0).
    pub seed: u32,
    /// Representative samples kept per state, the smallest indices (default: 64).
    pub keep: usize,
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling {
            samples: 100_000,
            seed: 0,
            keep: 64,
        }
    }
}
