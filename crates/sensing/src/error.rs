//! The error of the sensing crate: where in which file what is wrong (`FILE:LINE: FIELD: MESSAGE`).

use std::path::{Path, PathBuf};

/// What went wrong, for callers that branch on it (the message says it for humans).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be opened or read.
    Io,
    /// The first line is not a `semskill-demo` version 1 header.
    NotAHeader,
    /// The line is not JSON (or not UTF-8, too long, blank before the end, not an object).
    MalformedJson,
    /// A required field is absent.
    MissingField,
    /// A field has the wrong JSON type or array length.
    WrongType,
    /// A number is NaN or infinite.
    NonFinite,
    /// A quaternion's norm differs from 1 by more than [`crate::reader::QUATERNION_NORM_TOLERANCE`].
    QuaternionNorm,
    /// A value of the right type that is not allowed (empty id, non-positive size, unknown event).
    InvalidValue,
    /// `t` is smaller than in the previous frame.
    TimeBackwards,
    /// An object's class is not declared in the header, or it changed between frames.
    UndeclaredClass,
    /// An id is used twice (objects in a frame, spots, gripper).
    DuplicateId,
    /// `start` inside a skill, `stop` or `waypoint` outside one.
    EventOutOfPlace,
    /// A scene that does not have exactly one frame, or has an event.
    NotAScene,
}

/// An error of reading a recording: the file, the 1-based line, the field path and a message.
///
/// Display is `FILE:LINE: FIELD: MESSAGE`, e.g.
/// `demo.jsonl:7: objects[1].pose.q: quaternion norm 1.2 differs from 1 by more than 1e-3`.
/// Errors of the file itself (cannot open, read failure) have no field (`FILE:LINE: MESSAGE`)
/// and, for open, no line (`FILE: MESSAGE`).
#[derive(Debug, thiserror::Error)]
#[error("{location}: {message}", location = self.location())]
pub struct Error {
    path: PathBuf,
    line: Option<usize>,
    field: Option<String>,
    kind: ErrorKind,
    message: String,
    #[source]
    source: Option<std::io::Error>,
}

impl Error {
    pub(crate) fn at(
        path: &Path,
        line: usize,
        field: impl Into<String>,
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        Error {
            path: path.to_path_buf(),
            line: Some(line),
            field: Some(field.into()),
            kind,
            message: message.into(),
            source: None,
        }
    }

    pub(crate) fn io(path: &Path, line: Option<usize>, what: &str, source: std::io::Error) -> Self {
        Error {
            path: path.to_path_buf(),
            line,
            field: None,
            kind: ErrorKind::Io,
            message: format!("{what}: {source}"),
            source: Some(source),
        }
    }

    /// The file (or the name given to `from_reader`).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The 1-based line, absent when the file could not be opened.
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    /// The field path within the line, such as `objects[1].pose.q`; `json` for a line that is
    /// not JSON; absent for IO errors.
    pub fn field(&self) -> Option<&str> {
        self.field.as_deref()
    }

    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// `FILE`, `FILE:LINE` or `FILE:LINE: FIELD`: everything before the message.
    fn location(&self) -> String {
        let mut out = self.path.display().to_string();
        if let Some(line) = self.line {
            out.push_str(&format!(":{line}"));
        }
        if let Some(field) = &self.field {
            out.push_str(": ");
            out.push_str(field);
        }
        out
    }

    /// The message alone, without file, line and field.
    pub fn message(&self) -> &str {
        &self.message
    }
}
