//! Closed-loop verification (docs/design.md §9): a quasi-static stiffness-controlled simulator of
//! the moving part among the fixed pieces, frictionless or with Coulomb friction (§15).

mod baseline;
mod campaign;
mod controller;
mod monitor;
mod physics;
mod plan;
mod policy;
mod rollout;
mod trial;

pub use baseline::{Baseline, SpiralSearch, TiltInsertion};
pub use campaign::{FORMAT, LISTED_FAILURES, Quantiles, SimReport, run_campaign};
pub use controller::{ControlLaw, Controller, PRESS_SETTLE, Phase, RAMP, Sensing};
pub use physics::{
    ContactModel, Settled, SimError, StepLimit, Stiffness, displaced, displacement, settle,
};
pub use plan::{
    DISCOUNT, Discovered, JammedAction, MIN_SUCCESS, Planned, ROUNDS, RolloutSummary,
    StateRollouts, plan_by_rollouts,
};
pub use policy::{LEVEL, Leveling, MapPolicy, RolloutDrive, TILT, tilt_limited, yielding};
pub use rollout::{Action, Exploration, OBSERVED_PER_STATE, PERSIST, RolloutSettings, explore};
pub use trial::{
    Answer, Failure, MotionCommand, Nominal, Observation, Policy, Stepper, TraceRow, Trial,
    TrialResult, jam_time, jammed, run_trial,
};
