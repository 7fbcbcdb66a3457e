//! What a DRL program drives: the seam between the DRL interpreter and a robot or simulator.

use geom::Pose;
use std::fmt;

/// A robot as the DRL interpreter sees it. The simulator and any test recorder implement it.
///
/// All poses are `world_from_tcp` in metres/quaternions: the interpreter resolves user
/// coordinates, units and ZYZ angles before calling. Speeds are already validated non-zero.
pub trait Controller {
    /// A straight TCP line to `world_from_tcp` at `speed_m_per_s` / `angular_speed_rad_per_s`
    /// (the slower of the two governs) with accelerations `accel_m_per_s2`.
    /// An unreachable target, a collision or a bad motion parameter is refused as a real
    /// controller would report it ([`ControllerError`]).
    fn move_linear(
        &mut self,
        world_from_tcp: &Pose,
        speed_m_per_s: f64,
        angular_speed_rad_per_s: f64,
        accel_m_per_s2: f64,
    ) -> Result<(), ControllerError>;

    /// `set_tool_digital_output(index, on)` (flange outputs 1…6) or
    /// `set_digital_output(index, on)` (control box outputs 1…16) when `tool` is false.
    fn set_digital_output(
        &mut self,
        tool: bool,
        index: u8,
        on: bool,
    ) -> Result<(), ControllerError>;

    /// `wait(seconds)`: time passes, the world goes on (cubes settle).
    fn wait(&mut self, seconds: f64) -> Result<(), ControllerError>;
}

/// Why a controller refused or stopped a command: what a Doosan controller reports as an alarm,
/// typed so that callers can tell a stop in the world (a collision) from a program's mistake
/// (a bad speed). Positions are `world_from_tcp` translations in metres; `Display` speaks the
/// controller's millimetres, as its teach pendant would.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerError {
    /// A linear speed that is not a positive number, m/s.
    InvalidLinearSpeed(f64),
    /// An angular speed that is not a positive number, rad/s.
    InvalidAngularSpeed(f64),
    /// An acceleration that is negative or not a number, m/s².
    InvalidAcceleration(f64),
    /// A `movel` target with a NaN or infinite coordinate.
    NonFiniteTarget,
    /// A target farther from the robot's base than the arm reaches.
    OutOfReach {
        /// The target position in the world, metres.
        world_from_tcp_m: [f64; 3],
        /// Its distance from the base, metres.
        distance_m: f64,
        /// The robot model (e.g. "M0609").
        model: String,
        /// The model's reach, metres.
        reach_m: f64,
    },
    /// A target below the table surface.
    BelowTable {
        /// The target position in the world, metres.
        world_from_tcp_m: [f64; 3],
        /// Height of the table surface, metres.
        surface_z_m: f64,
    },
    /// Collision detection stopped the arm mid-move.
    ProtectiveStop {
        /// Where the TCP stopped, metres.
        world_from_tcp_m: [f64; 3],
        /// What the gripper hit (object ids, "table").
        hit: Vec<String>,
    },
    /// A digital output index the controller does not have.
    NoSuchOutput {
        /// Flange (true) or control box (false).
        tool: bool,
        /// The 1-based index asked for.
        index: u8,
        /// The highest index of that bank.
        max: u8,
    },
    /// A `wait` that is negative or not a number, seconds.
    InvalidWait(f64),
    /// Anything else a controller reports, in its own words (a driver's link error, an alarm
    /// this enum does not model).
    Other(String),
}

fn mm(position_m: &[f64; 3]) -> (f64, f64, f64) {
    (
        position_m[0] * 1000.0,
        position_m[1] * 1000.0,
        position_m[2] * 1000.0,
    )
}

impl fmt::Display for ControllerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControllerError::InvalidLinearSpeed(v) => write!(
                f,
                "movel with linear speed {v} m/s: the speed must be positive"
            ),
            ControllerError::InvalidAngularSpeed(v) => write!(
                f,
                "movel with angular speed {v} rad/s: the speed must be positive"
            ),
            ControllerError::InvalidAcceleration(a) => {
                write!(f, "movel with acceleration {a} m/s²: must be ≥ 0")
            }
            ControllerError::NonFiniteTarget => write!(f, "movel target is not a finite pose"),
            ControllerError::OutOfReach {
                world_from_tcp_m,
                distance_m,
                model,
                reach_m,
            } => {
                let (x, y, z) = mm(world_from_tcp_m);
                write!(
                    f,
                    "movel target ({x:.1}, {y:.1}, {z:.1}) mm is out of reach: {:.0} mm from \
                     the base, the {model} reaches {:.0} mm",
                    distance_m * 1000.0,
                    reach_m * 1000.0
                )
            }
            ControllerError::BelowTable {
                world_from_tcp_m,
                surface_z_m,
            } => {
                let (x, y, z) = mm(world_from_tcp_m);
                write!(
                    f,
                    "movel target ({x:.1}, {y:.1}, {z:.1}) mm is below the table surface \
                     (z = {:.1} mm)",
                    surface_z_m * 1000.0
                )
            }
            ControllerError::ProtectiveStop {
                world_from_tcp_m,
                hit,
            } => {
                let (x, y, z) = mm(world_from_tcp_m);
                write!(
                    f,
                    "protective stop at ({x:.1}, {y:.1}, {z:.1}) mm: the gripper's fingers hit {}",
                    hit.join(", ")
                )
            }
            ControllerError::NoSuchOutput { tool, index, max } => {
                let kind = if *tool { "flange" } else { "control box" };
                write!(
                    f,
                    "digital output {index} does not exist: {kind} outputs are 1…{max}"
                )
            }
            ControllerError::InvalidWait(seconds) => {
                write!(f, "wait({seconds}): the time must be ≥ 0 seconds")
            }
            ControllerError::Other(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for ControllerError {}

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
    ) -> Result<(), ControllerError> {
        self.events.push(ControllerEvent::Move {
            world_from_tcp: *world_from_tcp,
            speed_m_per_s,
            angular_speed_rad_per_s,
            accel_m_per_s2,
        });
        Ok(())
    }

    fn set_digital_output(
        &mut self,
        tool: bool,
        index: u8,
        on: bool,
    ) -> Result<(), ControllerError> {
        self.events
            .push(ControllerEvent::Output { tool, index, on });
        Ok(())
    }

    fn wait(&mut self, seconds: f64) -> Result<(), ControllerError> {
        self.events.push(ControllerEvent::Wait(seconds));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The texts are what the study and `semskill run` print: they must not drift.
    #[test]
    fn controller_errors_read_as_the_controller_reports_them_in_millimetres() {
        let cases = [
            (
                ControllerError::OutOfReach {
                    world_from_tcp_m: [0.8, 0.5, 0.2],
                    distance_m: 0.964_365,
                    model: "doosan-m0609".into(),
                    reach_m: 0.9,
                },
                "movel target (800.0, 500.0, 200.0) mm is out of reach: 964 mm from the base, \
                 the doosan-m0609 reaches 900 mm",
            ),
            (
                ControllerError::BelowTable {
                    world_from_tcp_m: [0.45, 0.3, -0.01],
                    surface_z_m: 0.0,
                },
                "movel target (450.0, 300.0, -10.0) mm is below the table surface (z = 0.0 mm)",
            ),
            (
                ControllerError::ProtectiveStop {
                    world_from_tcp_m: [0.4, 0.0, 0.0255],
                    hit: vec!["cube_red".into(), "table".into()],
                },
                "protective stop at (400.0, 0.0, 25.5) mm: the gripper's fingers hit cube_red, table",
            ),
            (
                ControllerError::NoSuchOutput {
                    tool: false,
                    index: 17,
                    max: 16,
                },
                "digital output 17 does not exist: control box outputs are 1…16",
            ),
            (
                ControllerError::InvalidLinearSpeed(0.0),
                "movel with linear speed 0 m/s: the speed must be positive",
            ),
            (
                ControllerError::InvalidAngularSpeed(f64::NAN),
                "movel with angular speed NaN rad/s: the speed must be positive",
            ),
            (
                ControllerError::InvalidAcceleration(-1.0),
                "movel with acceleration -1 m/s²: must be ≥ 0",
            ),
            (
                ControllerError::InvalidWait(-0.5),
                "wait(-0.5): the time must be ≥ 0 seconds",
            ),
            (
                ControllerError::NonFiniteTarget,
                "movel target is not a finite pose",
            ),
            (
                ControllerError::Other("link lost".into()),
                "link lost",
            ),
        ];
        for (error, text) in cases {
            assert_eq!(error.to_string(), text, "{error:?}");
        }
    }
}
