//! From plans to motion: skills as robot programs, plans bound to perceived poses, execution
//! on a driver with effect checks, the simulated study, and teaching in the simulated cell.

pub mod error;
pub mod explain;
pub mod library_files;
pub mod program;
pub mod robot_config;

pub use error::Error;
pub use library_files::{library_files, library_files_with, LibraryFiles};
pub use program::{bind_plan, bind_plan_predicting, skill_program, skill_programs};
pub mod report;
pub mod run;
pub mod study;
pub mod teach;

pub use run::{execute_plan, execute_plan_observed, Execution, Outcome, RunEvent, RunOptions};
pub use study::{run_study, StudyConfig, StudyOutput};
