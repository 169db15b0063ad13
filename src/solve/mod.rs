//! Solving what the samples found (docs/design.md §6, §7): each state's force signature, the motion
//! SOCPs, the transition graph and every state's corrective command.

pub(crate) mod conic;
mod dot;
mod force;
mod graph;
mod nnls;
mod scale;
mod synthesis;
mod transition;

pub use dot::{DotNode, to_dot};
pub use force::{
    ForceMethod, ForceSolution, ForceSolver, ForceStatus, solve_force, solve_force_clarabel,
};
pub use graph::{Arc, Route, TransitionGraph};
pub use nnls::{kkt_certified, nnls, nnls_dense};
pub use scale::Scale;
pub use synthesis::{
    COMPLETE_GRAPH_NODES, Command, PoseSource, Signature, SolveCounts, SolveSettings, SolveTiming,
    StateInput, StateSolution, Synthesis, applied_wrench, synthesise,
};
pub use transition::{
    ConstraintCheck, DEFAULT_MARGIN, MotionConstraints, MotionSolution, MotionStatus, Role, Row,
    infeasibility_certificate, solve_motion, solve_motion_clarabel,
};
