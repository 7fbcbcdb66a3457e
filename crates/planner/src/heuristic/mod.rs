//! Heuristics as plug-ins: each estimates goal distance from a packed state.
//!
//! `ff` (relaxed plan, with preferred operators), `add`, `max` (admissible), `lmcut`
//! (admissible, LM-cut) and `blind` (admissible). All treat operators as unit cost.
//! The path-dependent landmark count h_LM (`LandmarkCount`) is driven by the search directly,
//! since its value depends on the path to a state, not on the state alone.

mod landmarks;
mod lmcut;
mod relaxed;

pub use landmarks::{LandmarkCount, Landmarks};
pub use lmcut::LmCut;
pub use relaxed::{Blind, RelaxedHeuristic, RelaxedKind};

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

/// Heuristic names accepted by `by_name`.
pub const NAMES: &[&str] = &["ff", "add", "hmax", "lmcut", "blind"];

/// Builds a heuristic for `task` by name.
pub fn by_name<'t>(name: &str, task: &'t Task) -> Option<Box<dyn Heuristic + 't>> {
    Some(match name {
        "ff" => Box::new(RelaxedHeuristic::new(task, RelaxedKind::Ff)),
        "add" => Box::new(RelaxedHeuristic::new(task, RelaxedKind::Add)),
        "hmax" => Box::new(RelaxedHeuristic::new(task, RelaxedKind::Max)),
        "lmcut" => Box::new(LmCut::new(task)),
        "blind" => Box::new(Blind::new(task)),
        _ => return None,
    })
}
