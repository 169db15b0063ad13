//! Closed-loop verification (docs/design.md §9): a quasi-static, frictionless stiffness-controlled
//! simulator of the moving part among the fixed pieces.

mod baseline;
mod campaign;
mod physics;
mod policy;
mod trial;

pub use baseline::{Baseline, SpiralSearch, TiltInsertion};
pub use campaign::{FORMAT, LISTED_FAILURES, Quantiles, SimReport, run_campaign};
pub use physics::{Settled, SimError, StepLimit, Stiffness, displaced, displacement, settle};
pub use policy::MapPolicy;
pub use trial::{
    Answer, Failure, MotionCommand, Nominal, Observation, Policy, TraceRow, TrialResult, run_trial,
};
