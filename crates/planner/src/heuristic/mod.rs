//! Heuristics as plug-ins: each estimates goal distance from a packed state.
//!
//! `ff` (relaxed plan, with preferred operators), `add`, `max` (admissible), `lmcut`
//! (admissible, LM-cut) and `blind` (admissible). All treat operators as unit cost.
//! The path-dependent landmark count h_LM (`LandmarkCount`) is driven by the search directly,
//! since its value depends on the path to a state, not on the state alone. `HeuristicKind`
//! names the plug-ins and builds them.

mod landmarks;
mod lmcut;
mod relaxed;

pub use landmarks::{LandmarkCount, Landmarks};
pub use lmcut::LmCut;
pub use relaxed::{Blind, RelaxedHeuristic, RelaxedKind};

use std::fmt;
use std::str::FromStr;

use crate::error::Error;
use crate::task::{OpId, Task};

/// A state evaluator. `None` means the state is a proven dead end.
pub trait Heuristic {
    fn name(&self) -> &'static str;
    /// Whether the estimate never exceeds the true goal distance.
    fn admissible(&self) -> bool;
    /// Estimates the goal distance of `state`; when `preferred` is given, fills it with the
    /// operators this heuristic recommends (applicable in `state`), ascending.
    fn evaluate(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> Option<u32>;
}

/// The built-in state heuristics, as configurations name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum HeuristicKind {
    /// `ff`: h_FF, the relaxed plan's length, with preferred operators.
    Ff,
    /// `add`: h_add.
    Add,
    /// `hmax`: h_max over the operators' costs (admissible).
    Max,
    /// `lmcut`: LM-cut (admissible).
    LmCut,
    /// `blind`: 0 off the goal, 1 elsewhere (admissible).
    Blind,
}

impl HeuristicKind {
    /// Every kind, in the order of `NAMES`.
    pub const ALL: [HeuristicKind; 5] = [
        HeuristicKind::Ff,
        HeuristicKind::Add,
        HeuristicKind::Max,
        HeuristicKind::LmCut,
        HeuristicKind::Blind,
    ];

    /// The one name table: configuration names, `FromStr` and `Heuristic::name` agree with it.
    pub const fn name(self) -> &'static str {
        match self {
            HeuristicKind::Ff => "ff",
            HeuristicKind::Add => "add",
            HeuristicKind::Max => "hmax",
            HeuristicKind::LmCut => "lmcut",
            HeuristicKind::Blind => "blind",
        }
    }

    /// Builds this heuristic for `task`.
    pub fn build<'t>(self, task: &'t Task) -> Box<dyn Heuristic + 't> {
        match self {
            HeuristicKind::Ff => Box::new(RelaxedHeuristic::new(task, RelaxedKind::Ff)),
            HeuristicKind::Add => Box::new(RelaxedHeuristic::new(task, RelaxedKind::Add)),
            HeuristicKind::Max => Box::new(RelaxedHeuristic::with_operator_costs(
                task,
                RelaxedKind::Max,
            )),
            HeuristicKind::LmCut => Box::new(LmCut::new(task)),
            HeuristicKind::Blind => Box::new(Blind::new(task)),
        }
    }
}

impl fmt::Display for HeuristicKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for HeuristicKind {
    type Err = Error;

    fn from_str(name: &str) -> Result<HeuristicKind, Error> {
        HeuristicKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownHeuristic(name.to_string(), NAMES.join(", ")))
    }
}

/// Heuristic names accepted by `HeuristicKind::from_str`.
pub const NAMES: [&str; 5] = {
    let mut names = [""; 5];
    let mut i = 0;
    while i < HeuristicKind::ALL.len() {
        names[i] = HeuristicKind::ALL[i].name();
        i += 1;
    }
    names
};

#[cfg(test)]
mod tests {
    use super::*;

    const SUSSMAN: &str = include_str!("../../tests/fixtures/blocks-problem.pddl");
    const BLOCKS: &str = include_str!("../../tests/fixtures/blocks-domain.pddl");

    #[test]
    fn names_round_trip_and_name_what_they_build() {
        let domain = pddl::parse_domain(BLOCKS, "blocks-domain.pddl").unwrap();
        let problem =
            pddl::parse_problem_for_domain(SUSSMAN, "blocks-problem.pddl", &domain).unwrap();
        let Ok(crate::Grounded::Task(task)) = crate::ground(&domain, &problem) else {
            panic!("Sussman's anomaly grounds")
        };
        assert_eq!(NAMES, ["ff", "add", "hmax", "lmcut", "blind"]);
        for kind in HeuristicKind::ALL {
            assert_eq!(kind.name().parse::<HeuristicKind>(), Ok(kind));
            assert_eq!(kind.build(&task).name(), kind.name());
        }
        assert_eq!(
            "lm-cut".parse::<HeuristicKind>().unwrap_err().to_string(),
            "unknown heuristic `lm-cut` (known: ff, add, hmax, lmcut, blind)"
        );
    }
}
