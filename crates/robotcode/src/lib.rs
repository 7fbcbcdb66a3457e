//! Robot programs: a small IR (bind frame, linear move, gripper), the Doosan DRL backend,
//! and a strict interpreter of the DRL subset the backend emits.

pub mod controller;

pub use controller::Controller;
