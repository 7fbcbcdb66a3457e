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
        /// The step as written: `(stack gripper_ cube_yellow cube_red)`.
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
    /// The teach session refused an action (a button out of turn, a move the robot cannot
    /// make), or could not write its recording (named).
    #[error("{0}")]
    Teach(String),
    /// A recording that does not read: `FILE:LINE: field: message`.
    #[error("{0}")]
    Recording(sensing::Error),
    /// The simulated robot refused to wait (idle) for `seconds`.
    #[error("simulator refused wait({seconds}): {error}")]
    SimulatorWait {
        seconds: f64,
        error: robotcode::ControllerError,
    },
    /// Binding one plan step gave no call or several: a bug of the binder.
    #[error("step {step}: binding lost the call")]
    BindingLost { step: usize },
    /// A plan step whose skill the library lacks (it was bound before: a bug).
    #[error("step {step}: no skill `{action}`")]
    UnknownSkill { step: usize, action: String },
    /// A skill atom that cannot be grounded with the step's arguments.
    #[error("skill `{skill}`: {message}")]
    Grounding { skill: String, message: String },
    /// A skill whose frame names a parameter it does not have.
    #[error("skill `{skill}`: frame parameter `{parameter}` is not one of its parameters")]
    FrameParameter { skill: String, parameter: String },
    /// A study teacher whose recording yields no skill.
    #[error("teacher #{teacher}: no skill learned from {frames} frames")]
    NoSkillLearned { teacher: u32, frames: usize },
    /// The planner's plan for a study run did not validate: a bug of the planner.
    #[error("internal: teacher #{teacher} problem {problem}: {reason}")]
    PlanRejected {
        teacher: u32,
        problem: String,
        reason: String,
    },
    /// A study run planned but not executed: a bug of the study.
    #[error("internal: teacher #{teacher} problem {problem}: an execution is missing")]
    ExecutionMissing { teacher: u32, problem: String },
    /// The study's teacher count is not 1..=N, N the teachers of its set
    /// (`StudyConfig::validate`); `has` says so: `the study has eight teachers`.
    #[error("--teachers: {teachers} is not in 1..={available} ({has})")]
    StudyTeachers {
        teachers: usize,
        available: usize,
        has: &'static str,
    },
    /// A study cell the teachers cannot be cast in (`StudyConfig::validate`); `cell` names it.
    // The simulator's error is shown, not chained as `source` (it would print twice).
    #[error("{cell}: {}", cell_problem(.error))]
    StudyCell { cell: String, error: sim::Error },
    /// A study whose generated code would not drive the cell's gripper valve
    /// (`StudyConfig::validate`).
    #[error("{cell}: field gripper.wiring: the cell's valve is {cell_valve}, the configuration's [drl.gripper] drives {drives}: the generated code would not operate this cell's gripper (make them equal)")]
    StudyWiring {
        cell: String,
        cell_valve: String,
        drives: String,
    },
    /// An executed run's frames could not be written as a recording (into memory: a bug).
    #[error("internal: teacher #{teacher} problem {problem}: the run's recording: {message}")]
    RunRecording {
        teacher: u32,
        problem: String,
        message: String,
    },
}

/// A cell's problem after its name: `field F: message` for an invalid field.
fn cell_problem(error: &sim::Error) -> String {
    match error {
        sim::Error::Invalid { field, message, .. } => format!("field {field}: {message}"),
        other => other.to_string(),
    }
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
