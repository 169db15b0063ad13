//! The task file as written: serde structs that reject unknown keys and keep the byte span of
//! every value that validation may complain about.

use serde::Deserialize;
use toml::Spanned;

pub type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    pub name: S<String>,
    pub moving: PartFile,
    pub fixed: S<Vec<FixedFile>>,
    pub motion: MotionFile,
    pub uncertainty: UncertaintyFile,
    pub contact: ContactFile,
    pub goal: Option<GoalFile>,
    pub sampling: Option<SamplingFile>,
    pub sim: Option<SimFile>,
    pub build: Option<BuildFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartFile {
    pub name: S<String>,
    pub shape: S<ShapeFile>,
    pub pose: PoseFile,
    pub reference: Option<S<[S<f64>; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedFile {
    pub name: S<String>,
    pub shape: Option<S<ShapeFile>>,
    pub pieces: Option<S<Vec<PieceFile>>>,
    #[serde(default)]
    pub pose: PoseFile,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PieceFile {
    pub name: S<String>,
    pub shape: S<ShapeFile>,
    #[serde(default)]
    pub pose: PoseFile,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeFile {
    #[serde(rename = "box")]
    pub box_: Option<S<[S<f64>; 3]>>,
    pub mesh: Option<S<String>>,
    pub units: Option<S<String>>,
    pub decompose: Option<S<String>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseFile {
    pub position: Option<S<[S<f64>; 3]>>,
    pub rotation: Option<S<[S<f64>; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionFile {
    pub direction: S<[S<f64>; 3]>,
    pub travel: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyFile {
    pub position: S<f64>,
    pub orientation: S<f64>,
    pub velocity: S<f64>,
    pub force: S<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactFile {
    pub tolerance: S<f64>,
    pub applied_force: S<f64>,
    pub length_scale: S<f64>,
    pub friction: Option<S<f64>>,
    pub crease_angle: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalFile {
    pub contacts: Option<S<Vec<S<String>>>>,
    pub pose: Option<S<PoseFile>>,
    pub track: Option<S<[S<f64>; 3]>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SimFile {
    pub period: Option<S<f64>>,
    pub speed: Option<S<f64>>,
    pub f_ref: Option<S<f64>>,
    pub k_f: Option<S<f64>>,
    pub stiffness: Option<S<[S<f64>; 6]>>,
    pub max_force: Option<S<f64>>,
    pub time_limit: Option<S<f64>>,
    pub goal: Option<S<String>>,
    pub spiral_pitch: Option<S<f64>>,
    pub spiral_speed: Option<S<f64>>,
    pub drop: Option<S<f64>>,
    pub tilt_angle: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildFile {
    pub rollouts: Option<S<Integer>>,
    pub rollout_states: Option<S<Integer>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingFile {
    pub samples: Option<S<Integer>>,
    pub seed: Option<S<Integer>>,
    pub keep: Option<S<Integer>>,
}

/// An integer key as written: a float is kept so that its error can say "must be an integer"
/// with the number shown briefly, rather than serde's type error with all its digits.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
pub enum Integer {
    Int(i64),
    Float(f64),
}
