//! The one error type of the semantic-network crate: configuration problems with their place.

/// What can go wrong in this crate. The network update itself never fails: bad observations
/// (non-finite poses, ids that clash with the gripper or a spot) are skipped and counted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A network configuration that does not parse or does not make sense.
    /// Displayed as `SOURCE:LINE: FIELD: MESSAGE` (the line is left out when unknown, e.g. for a
    /// value that came from the defaults).
    #[error("{source_name}:{}{field}: {message}", line.map(|l| format!("{l}: ")).unwrap_or_default())]
    Config {
        /// The file name (or another label) the text came from.
        source_name: String,
        /// 1-based line in that text, when known.
        line: Option<usize>,
        /// Dotted path of the field, e.g. `is_stacked_on.height_leave_m`; empty when the error
        /// is not about one field (a syntax error before any key).
        field: String,
        message: String,
    },
}
