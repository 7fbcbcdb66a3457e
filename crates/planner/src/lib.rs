//! An embedded classical planner: grounding by reachability, heuristic search, plan validation.

pub mod plan;
pub mod validate;
