//! comply: compliance-map synthesis for force-controlled robotic assembly.
//!
//! The pipeline (DESIGN §1) flows one way through plain data:
//! [`task`] → [`sample`] (per sample: pose and direction → sweep → touch → [`contact`] state) →
//! [`sample::StateHistogram`] → [`report`].

pub mod contact;
pub mod geometry;
pub mod gpu;
pub mod map;
pub mod math;
pub mod merge;
pub mod output;
pub mod random;
pub mod report;
pub mod sample;
pub mod sim;
pub mod solve;
pub mod task;
