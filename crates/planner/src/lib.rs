//! An embedded classical planner: grounding by reachability, heuristic search, plan validation.
//!
//! Pipeline (as in Fast Downward): the caller parses PDDL (`pddl` crate) → `ground` normalises
//! and grounds by relaxed reachability into a dense STRIPS `task::Task` → `search` runs an engine
//! chosen by name with heuristics from `heuristic` → the plan is post-processed and returned as
//! a `plan::Plan`. Search never sees PDDL.

pub mod error;
pub mod explain;
pub mod ground;
pub mod heuristic;
pub mod plan;
pub mod postprocess;
pub mod search;
pub mod solve;
pub mod state;
pub mod succgen;
pub mod task;
pub mod validate;

pub use error::Error;
pub use ground::{ground, Explanation, Grounded};
pub use search::{Deadline, Limit, Outcome, SearchLimits, SearchStats};
pub use solve::{
    solve, solve_by, Engine, Improvement, Options, Phase, Planner, Solution, Status, Timings,
};
