//! The one error type of the PDDL crate: a message with the file, line and column it concerns.

/// A parse or semantic error, displayed as `FILE:LINE:COL: message`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{col}: {message}")]
pub struct Error {
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, counted in characters.
    pub col: usize,
    pub message: String,
}

impl Error {
    /// Builds an error at byte offset `at` of `text`.
    pub(crate) fn at(file: &str, text: &str, at: usize, message: impl Into<String>) -> Error {
        let at = at.min(text.len());
        let before = text.as_bytes().get(..at).unwrap_or(&[]);
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        // Columns count characters, so a non-ASCII name earlier on the line doesn't skew them.
        let col = text
            .get(line_start..at)
            .map_or(at - line_start, |s| s.chars().count())
            + 1;
        Error {
            file: file.to_string(),
            line,
            col,
            message: message.into(),
        }
    }

    /// The requirement named by an `unsupported requirement :X` error, if this is one.
    pub fn unsupported_requirement(&self) -> Option<&str> {
        let rest = self.message.strip_prefix("unsupported requirement :")?;
        Some(rest.split_whitespace().next().unwrap_or(rest))
    }
}
