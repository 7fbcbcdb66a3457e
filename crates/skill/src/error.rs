//! The one error type of the skill crate, with the context a user needs to find the cause.

/// Where in the input a problem was found: recording, line and demonstration (skill) index.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Context {
    pub recording: String,
    /// 1-based line of the recording, when known.
    pub line: Option<usize>,
    /// 0-based index of the demonstration within its recording, when known.
    pub skill: Option<usize>,
}

impl std::fmt::Display for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}",
            if self.recording.is_empty() {
                "<input>"
            } else {
                &self.recording
            }
        )?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(skill) = self.skill {
            write!(f, ": skill {skill}")?;
        }
        Ok(())
    }
}

/// Everything that can go wrong between frames and a PDDL domain.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The teacher's buttons are out of order (the reader normally catches this first).
    #[error("{context}: event: {message}")]
    Segmentation { context: Context, message: String },
    /// A triplet mentions a node that neither snapshot knows (no class, no pose).
    #[error("{context}: node `{node}` appears in a triplet but not among the network's nodes")]
    UnknownNode { context: Context, node: String },
    /// The frame decision tree needs a node's pose that the snapshot lacks.
    #[error("{context}: frame: node `{node}` has no pose at the {at} of the demonstration")]
    MissingPose {
        context: Context,
        node: String,
        at: &'static str,
    },
    /// Two different ids map to the same safe identifier.
    #[error("{what} `{first}` and `{second}` both map to the identifier `{identifier}`; rename one of them")]
    IdentifierCollision {
        what: &'static str,
        first: String,
        second: String,
        identifier: String,
    },
    /// A name that cannot be used in generated text.
    #[error("{what} `{name}` is not a safe identifier ([a-z][a-z0-9_]*)")]
    UnsafeName { what: &'static str, name: String },
    /// A skill library that cannot be read.
    #[error("skills.json: {message}")]
    Library { message: String },
    /// A skill library that is well-formed JSON but inconsistent.
    #[error("skills.json: skill `{skill}`: {message}")]
    InvalidSkill { skill: String, message: String },
    /// A problem that the domain cannot express.
    #[error("problem: {message}")]
    Problem { message: String },
    /// The semantic network refused a frame.
    #[error("{context}: network: {message}")]
    Network { context: Context, message: String },
}
