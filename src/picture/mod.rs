//! Pictures of the geometry (docs/design.md §12, "Pictures"): contact states drawn on the parts, and a
//! trial's motion as an animation. Everything is drawn with plotters into bytes, so the command
//! line writes them atomically and the bindings hand them back.
//!
//! The view is one fixed oblique orthographic camera whose picture's up is against the approach
//! ([`view::Camera::oblique`]); parts are shaded polygons in painter's order, and principal
//! contacts are drawn over them ([`sketch`]).

mod animation;
pub mod render;
pub mod sketch;
mod states;
pub mod view;

pub use animation::{MAX_BYTES, MAX_FRAMES, trial_animation};
pub use render::{
    AnimationFormat, DrawResult, Figure, Format, check_animation_extension, check_extension,
    render, render_frames,
};
pub use states::{StatePicture, state_grid, state_of_report, touch_of_sample};
