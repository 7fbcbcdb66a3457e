//! The exec crate's error type, with the plan step or skill it concerns.

/// What went wrong while turning a plan into motion.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A plan step that names an unknown skill, has the wrong arity or an unknown object.
    #[error("plan step {step} `{action}`: {message}")]
    Binding {
        step: usize,
        action: String,
        message: String,
    },
    /// The robot-code backend refused something.
    #[error(transparent)]
    RobotCode(#[from] robotcode::Error),
    /// Anything else, with its context.
    #[error("{0}")]
    Other(String),
}
