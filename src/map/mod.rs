//! The compliance map (docs/design.md §8): sensed-wrench cells in a hash table, each pointing at the
//! states that explain it and their commands; built from the solved states, queried in
//! microseconds, stored as a `.cmap` file.

mod build;
mod clouds;
mod file;
mod grid;
mod kdtree;
mod table;

pub use build::{
    MAX_LISTINGS, MapSettings, MapTooLarge, Overlap, OverlapPair, StateCloud, build_map,
    merge_tolerance,
};
pub use clouds::{MAX_CONES, state_clouds, state_cones};
pub use file::{
    FORMAT_VERSION, MAGIC, MapFileError, MapProblem, decode, encode, read_map, write_map,
};
pub use grid::{CellKey, Grid};
pub use table::{
    Candidate, Candidates, Cell, ComplianceMap, Hit, MAX_CANDIDATES, MapBody, MapMeta, MapState,
    Resolution, ResolutionMethod,
};
