//! Solving what the samples found (docs/design.md §6, §7): each state's force signature, the motion
//! SOCPs, the transition graph and every state's corrective command.

mod command;
pub(crate) mod conic;
mod dot;
mod force;
mod graph;
pub(crate) mod ldp;
mod nnls;
mod scale;
mod search;
mod signatures;
mod synthesis;
mod transition;
pub mod value;

pub use command::Command;
pub use dot::{DotNode, to_dot};
pub use force::{
    ContactFrame, ForceMethod, ForceSolution, ForceSolver, ForceStatus, friction_generators,
    solve_force, solve_force_clarabel, solve_force_friction,
};
pub use graph::{Arc, ROUTE_TIE, Route, TransitionGraph};
pub use nnls::{gram_nnls, kkt_certified, nearest_in_cone, nnls, nnls_dense};
pub use scale::Scale;
pub use search::COMPLETE_GRAPH_NODES;
pub use signatures::{PoseSource, Signature, applied_wrench, contact_columns, contact_frames};
pub use synthesis::{
    SolveCounts, SolveSettings, SolveTiming, StateInput, StateSolution, Synthesis, synthesise,
};
pub use transition::{
    ConstraintCheck, DEFAULT_MARGIN, MotionConstraints, MotionSolution, MotionStatus,
    NEAREST_TOLERANCE, Role, Row, infeasibility_certificate, nearest_point, solve_motion,
    solve_motion_clarabel,
};
