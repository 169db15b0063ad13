//! Closed-loop verification (DESIGN §9): a quasi-static, frictionless stiffness-controlled
//! simulator of the moving part among the fixed pieces.

mod campaign;
mod physics;
mod trial;

pub use campaign::{FORMAT, Quantiles, SimReport, run_campaign};
pub use physics::{Settled, SimError, Stiffness, displaced, displacement, settle};
pub use trial::{Answer, Failure, Nominal, Policy, TraceRow, TrialResult, run_trial};
