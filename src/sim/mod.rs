//! Closed-loop verification (DESIGN §9): a quasi-static, frictionless stiffness-controlled
//! simulator of the moving part among the fixed pieces.

mod physics;

pub use physics::{Settled, SimError, Stiffness, displaced, displacement, settle};
