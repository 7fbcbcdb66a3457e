//! The one error type of the robotcode crate: backend, configuration and interpreter errors.

/// Everything that can go wrong when generating or interpreting a robot program.
///
/// Interpreter errors carry the 1-based line and column of the offending construct and
/// display as `LINE:COL: message`, the form a user jumps to in an editor.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A name that would reach generated code is not a safe identifier.
    #[error("{context}: {name:?} is not a safe identifier: {reason}")]
    Identifier {
        /// Where the name was used (e.g. "skill name", "parameter 2 of skill `pick`").
        context: String,
        /// The offending name (shown escaped).
        name: String,
        /// Why it is refused.
        reason: String,
    },
    /// A configuration value is out of range; the field is dotted within the section
    /// (`gripper.output`), placed in a file by whoever read it.
    #[error("configuration: {0}")]
    Config(diag::FieldError),
    /// A skill cannot be emitted (bad frame index, non-finite pose, duplicate name...).
    #[error("skill `{skill}`: {message}")]
    Skill {
        /// The skill's name (already checked or shown escaped).
        skill: String,
        /// What is wrong.
        message: String,
    },
    /// A call of a task program cannot be emitted.
    #[error("task call {index} (`{skill}`): {message}")]
    Call {
        /// 0-based index of the call in the plan.
        index: usize,
        /// The called skill's name (shown as given).
        skill: String,
        /// What is wrong.
        message: String,
    },
    /// A pose the declared robot cannot reach (crate::limits).
    #[error("{context}: {message}")]
    Limit {
        /// What the pose belongs to, e.g. "plan step 3 (`stack`)".
        context: String,
        /// What is wrong, with the distance and the reach.
        message: String,
    },
    /// The interpreter met a construct outside the emitted DRL subset.
    #[error("{line}:{col}: unsupported {construct}")]
    Unsupported {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// The construct, named (e.g. "import statement", "attribute access `.`").
        construct: String,
    },
    /// The program is not well-formed even within the subset.
    #[error("{line}:{col}: syntax error: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// The program is well-formed but fails while running, as it would on the controller.
    #[error("{line}:{col}: {message}")]
    Runtime {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong (e.g. "Invalid value: vel 0.0").
        message: String,
    },
    /// The controller refused a command (unreachable target...).
    #[error("{line}:{col}: controller: {error}")]
    Controller {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What the controller reported.
        error: crate::ControllerError,
    },
}

/// The interpreter's error: the crate's [`Error`] (its `Unsupported`, `Syntax`, `Runtime` and
/// `Controller` variants), named for readability at call sites.
pub type InterpError = Error;

impl Error {
    /// Line and column of an interpreter error, if it has one.
    pub fn location(&self) -> Option<(usize, usize)> {
        match self {
            Error::Unsupported { line, col, .. }
            | Error::Syntax { line, col, .. }
            | Error::Runtime { line, col, .. }
            | Error::Controller { line, col, .. } => Some((*line, *col)),
            _ => None,
        }
    }
}
