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
    /// Learning a skill from a demonstration failed.
    #[error(transparent)]
    Skill(#[from] skill::Error),
    /// The simulator refused something (cell, arrangement, teacher).
    #[error("simulator: {0}")]
    Sim(#[from] sim::Error),
    /// The planner refused a domain or problem (bad input to it, never "no plan").
    #[error("planner: {0}")]
    Planner(#[from] planner::Error),
    /// A generated PDDL text did not read back.
    #[error("PDDL: {0}")]
    Pddl(#[from] pddl::Error),
    /// The DRL interpreter refused a program semskill generated: always a bug of semskill.
    #[error("internal: the DRL interpreter refused the program of {context}: {source}")]
    Interpreter {
        context: String,
        source: robotcode::Error,
    },
    /// Anything else, with its context.
    #[error("{0}")]
    Other(String),
}
