//! Robot programs: a small IR (frame, linear moves, gripper), the Doosan DRL backend,
//! a strict interpreter of the DRL subset the backend emits, and a URScript backend.
//!
//! Poses are metres and quaternions everywhere except at a backend's edge, where they become
//! the robot language's units (DRL: mm and degrees, ZYZ; URScript: m and rotation vectors).

pub mod controller;
pub mod drl;
pub mod error;
pub mod ident;
pub mod ir;
pub mod limits;
pub mod urscript;

pub use controller::{Controller, ControllerError, ControllerEvent, RecordingController};
pub use drl::interp::RunStats;
pub use drl::DrlConfig;
pub use error::{Error, InterpError};
pub use ident::is_emittable_name;
pub use ir::{ProgramFrame, ProgramWaypoint, SkillProgram, TaskCall};
