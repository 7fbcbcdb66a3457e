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
    // The wrapped errors are shown in the message and deliberately not chained as `source`:
    // `{:#}` would print them twice.
    #[error("simulator: {0}")]
    Sim(sim::Error),
    /// The planner refused a domain or problem (bad input to it, never "no plan").
    #[error("planner: {0}")]
    Planner(planner::Error),
    /// A generated PDDL text did not read back.
    #[error("PDDL: {0}")]
    Pddl(pddl::Error),
    /// The DRL interpreter refused a program semskill generated: always a bug of semskill.
    #[error("internal: the DRL interpreter refused the program of {context}: {error}")]
    Interpreter {
        context: String,
        error: robotcode::Error,
    },
    /// A plan step whose precondition does not hold where the plan reaches it (its
    /// arguments have the wrong types, or an atom it needs is not true in the scene after
    /// the steps before it).
    #[error("step {step} (line {line}) {action}: {reason}")]
    PlanNotExecutable {
        /// 1-based.
        step: usize,
        line: usize,
        /// The step as written: `(stack gripper cube_yellow cube_red)`.
        action: String,
        reason: String,
    },
    /// Every step applies but the goal does not hold after the last one.
    #[error("after the last step: {reason}")]
    GoalNotReached { reason: String },
    /// A plan that does not fit the task at all (unknown action or object, wrong arity).
    #[error("{0}")]
    PlanMismatch(planner::validate::ValidateError),
    /// A robot configuration (recorded in skills.json, or given) that cannot be used.
    #[error("{field}: {message}")]
    RobotConfig { field: String, message: String },
    /// A configuration file that sets robot-side fields otherwise than the skills record.
    #[error(
        "{}",
        .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ")
    )]
    ConfigContradictsRecord(Vec<crate::robot_config::Difference>),
    /// Anything else, with its context.
    #[error("{0}")]
    Other(String),
}

impl From<sim::Error> for Error {
    fn from(e: sim::Error) -> Error {
        Error::Sim(e)
    }
}

impl From<planner::Error> for Error {
    fn from(e: planner::Error) -> Error {
        Error::Planner(e)
    }
}

impl From<pddl::Error> for Error {
    fn from(e: pddl::Error) -> Error {
        Error::Pddl(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapped_error_is_shown_once_in_the_full_chain() {
        // The binary prints `{:#}`: the message and then every `source` in turn.
        let e = Error::from(sim::Error::Physics("objects still moving".into()));
        let mut chain = e.to_string();
        let mut next = std::error::Error::source(&e);
        while let Some(s) = next {
            chain += &format!(": {s}");
            next = s.source();
        }
        assert_eq!(chain, "simulator: physics: objects still moving");
    }
}
