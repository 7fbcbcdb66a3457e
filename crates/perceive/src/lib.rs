//! A teaching run from a real cell (docs/perceive.md): per-image marker detections, the robot's
//! TCP log and the button presses, aligned by timestamp into a `semskill-demo` v1 recording.
//!
//! - [`inputs`]: the files of a run as text: the marker map (TOML), `times.csv` or the times
//!   in the images' names, the robot log and button log (JSON Lines), and detections in `semskill markers --json`'s shape.
//! - [`see`]: the markers of one image, through `vision`'s detector and pose at the map's
//!   printed sizes.
//! - [`align`]: the alignment: `world_from_camera` (given or from a world marker), objects from
//!   their markers, the gripper interpolated at each image's time (slerp), one frame per press,
//!   every gap and misalignment reported with its time.
//!
//! Invariant: no files, no clock; the binary reads the files and the images, this crate gets
//! their text and bytes and returns the recording.

pub mod align;
pub mod inputs;
pub mod see;

pub use align::{perceive, Options, Perceived};
pub use inputs::{
    parse_detections, parse_events, parse_robot_log, parse_times, times_from_names, ButtonPress,
    ImageTime, MarkerMap, RobotSample, SeenImage, SeenMarker,
};
pub use see::{see, see_image};

/// Everything that can be wrong with a run's inputs: located (`FILE:LINE: field: message`).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{0}")]
    Field(#[from] diag::FieldError),
    /// A camera file or an image that cannot be read.
    #[error("{0}")]
    Vision(#[from] vision::VisionError),
}

/// A located error in `source` at `line` (1-based).
pub(crate) fn at(
    source: &str,
    line: Option<usize>,
    field: &str,
    message: impl Into<String>,
) -> Error {
    Error::Field(diag::FieldError {
        source: Some(source.to_string()),
        line,
        field: field.to_string(),
        message: message.into(),
    })
}
