//! comply: compliance-map synthesis for force-controlled robotic assembly.
//!
//! A robot assembly step is a sequence of contact states between two parts. From a task — the
//! parts, their nominal poses and approach, and the bounds of position, orientation, direction
//! and force-sensor error — comply samples millions of uncertain approaches, classifies each
//! first touch into a contact state, solves every state's force signature and corrective motion,
//! and builds a **compliance map**: sensed wrench in, corrective twist out. A closed-loop
//! simulator checks that the map makes the task succeed.
//!
//! The pipeline (docs/design.md §1) flows one way through plain data, and the façade below runs
//! it in a few calls:
//!
//! ```no_run
//! let task = comply::Task::load("tasks/block_tracking.toml")?;
//! let built = comply::build(&task, &comply::BuildOptions::default())?;
//! built.map.write("block_tracking.cmap")?;
//! let map = comply::Map::read("block_tracking.cmap")?;
//! let hit = map.query(&[0.0, 0.0, 9.32, 0.0, 0.126, 0.0]);
//! let sim = comply::simulate(&task, Some(&map), &comply::SimOptions { trials: 100, ..Default::default() })?;
//! println!("{:?} → {:.1} % success", hit.map(|h| h.twist), 100.0 * sim.success_rate);
//! # Ok::<(), comply::Error>(())
//! ```
//!
//! The stages are modules of their own: [`task`] → [`mod@sample`] (CPU, or [`gpu`]) →
//! [`contact`] states → [`solve`] → [`map`] → [`sim`], with [`report`] and [`merge`] for the
//! JSON reports; [`features()`] lists the parts' feature labels that contacts are named by.

#![warn(missing_docs)]
// A panic in the library is a crash of the caller's program (a Python kernel, a controller): every
// `unwrap` and `expect` outside tests is either an error returned or an invariant stated where it
// is allowed (clippy.toml lets tests unwrap).
#![deny(clippy::unwrap_used, clippy::expect_used)]

pub mod contact;
mod error;
mod features;
pub mod geometry;
pub mod gpu;
pub mod input;
pub mod map;
pub mod math;
pub mod merge;
pub mod output;
pub mod picture;
mod pipeline;
pub mod random;
pub mod report;
pub mod sample;
pub mod sim;
pub mod solve;
pub mod task;

/// The version of this comply library, e.g. `0.1.0` (what a map's `built_by` names).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub use error::{Error, Result};
pub use features::{BoundaryFeature, features};
pub use map::{ComplianceMap as Map, Hit};
pub use pipeline::{
    BuildOptions, Built, Merged, Progress, SampleOptions, Sampled, SimOptions, build, build_from,
    merge_reports, sample, sample_with, simulate, simulate_trial,
};
pub use report::Report;
pub use sample::{Backend, SampleOutcome, Sampler};
pub use sim::SimReport;
pub use task::Task;
