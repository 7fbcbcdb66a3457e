//! The one error type of the semantic-network crate: configuration problems with their place.

/// What can go wrong in this crate. The network update itself never fails: bad observations
/// (non-finite poses, ids that clash with the gripper or a spot) are skipped and counted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A configuration section that does not parse or does not make sense, displayed
    /// `SOURCE:LINE: FIELD: MESSAGE` (the line left out when the field is not in the text).
    #[error("{0}")]
    Config(#[from] diag::FieldError),
}
