//! What a DRL program drives: the seam between the DRL interpreter and a robot or simulator.

use geom::Pose;

/// A robot as the DRL interpreter sees it. The simulator and any test recorder implement it.
///
/// All poses are `world_from_tcp` in metres/quaternions: the interpreter resolves user
/// coordinates, units and ZYZ angles before calling. Speeds are already validated non-zero.
pub trait Controller {
    /// A straight TCP line to `world_from_tcp` at `speed_m_per_s` / `angular_speed_rad_per_s`
    /// (the slower of the two governs) with accelerations `accel_m_per_s2`.
    /// An unreachable target is an error with a message, as on the controller.
    fn move_linear(
        &mut self,
        world_from_tcp: &Pose,
        speed_m_per_s: f64,
        angular_speed_rad_per_s: f64,
        accel_m_per_s2: f64,
    ) -> Result<(), String>;

    /// `set_tool_digital_output(index, on)` (flange outputs 1…6) or
    /// `set_digital_output(index, on)` (control box outputs 1…16) when `tool` is false.
    fn set_digital_output(&mut self, tool: bool, index: u8, on: bool) -> Result<(), String>;

    /// `wait(seconds)`: time passes, the world goes on (cubes settle).
    fn wait(&mut self, seconds: f64) -> Result<(), String>;
}

/// One command a [`RecordingController`] received.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerEvent {
    /// `move_linear`.
    Move {
        /// Target TCP pose in the world.
        world_from_tcp: Pose,
        /// Linear speed, m/s.
        speed_m_per_s: f64,
        /// Angular speed, rad/s.
        angular_speed_rad_per_s: f64,
        /// Linear acceleration, m/s².
        accel_m_per_s2: f64,
    },
    /// `set_digital_output`.
    Output {
        /// Flange (true) or control box (false).
        tool: bool,
        /// 1-based output index.
        index: u8,
        /// New level.
        on: bool,
    },
    /// `wait`, seconds.
    Wait(f64),
}

/// A controller that accepts everything and records it: for tests and dry runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingController {
    /// Commands in the order received.
    pub events: Vec<ControllerEvent>,
}

impl RecordingController {
    /// The targets of the recorded moves, in order.
    pub fn move_targets(&self) -> Vec<Pose> {
        self.events
            .iter()
            .filter_map(|e| match e {
                ControllerEvent::Move { world_from_tcp, .. } => Some(*world_from_tcp),
                _ => None,
            })
            .collect()
    }
}

impl Controller for RecordingController {
    fn move_linear(
        &mut self,
        world_from_tcp: &Pose,
        speed_m_per_s: f64,
        angular_speed_rad_per_s: f64,
        accel_m_per_s2: f64,
    ) -> Result<(), String> {
        self.events.push(ControllerEvent::Move {
            world_from_tcp: *world_from_tcp,
            speed_m_per_s,
            angular_speed_rad_per_s,
            accel_m_per_s2,
        });
        Ok(())
    }

    fn set_digital_output(&mut self, tool: bool, index: u8, on: bool) -> Result<(), String> {
        self.events
            .push(ControllerEvent::Output { tool, index, on });
        Ok(())
    }

    fn wait(&mut self, seconds: f64) -> Result<(), String> {
        self.events.push(ControllerEvent::Wait(seconds));
        Ok(())
    }
}
