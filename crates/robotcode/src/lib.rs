//! Robot programs: a small IR (frame, linear moves, gripper), four backends behind one seam
//! ([`Target`]: Doosan DRL, Universal Robots URScript, ABB RAPID, KUKA KRL) and a strict
//! interpreter of exactly the subset each backend emits.
//!
//! Poses are metres and quaternions everywhere except at a backend's edge, where they become
//! the robot language's units (DRL: mm and degrees, ZYZ; URScript: m and rotation vectors;
//! RAPID: mm and quaternions, w first; KRL: mm and degrees, Z-Y'-X'').

pub mod controller;
pub mod drl;
mod emit;
pub mod error;
pub mod gripper;
pub mod ident;
pub mod ir;
pub mod krl;
mod lex;
pub mod limits;
pub mod rapid;
pub mod target;
pub mod urscript;

pub use controller::{Controller, ControllerError, ControllerEvent, RecordingController};
pub use drl::interp::RunStats;
pub use drl::{DrlConfig, HeaderInput, TaskHeader};
pub use error::{Error, InterpError};
pub use gripper::{GripperWiring, OutputBanks, Valve};
pub use ident::is_emittable_name;
pub use ir::{ProgramFrame, ProgramWaypoint, SkillProgram, TaskCall};
pub use target::{Code, CodeFile, RobotConfig, Target};
