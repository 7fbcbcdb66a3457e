//! From plans to motion: skills as robot programs, plans bound to perceived poses, execution
//! on a driver with effect checks, and the simulated study.

pub mod error;
pub mod program;

pub use error::Error;
pub use program::{bind_plan, bind_plan_predicting, skill_program, skill_programs};
