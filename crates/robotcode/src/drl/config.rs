//! Site configuration of the DRL backend: speeds, accelerations, transit height and the
//! gripper's wiring (the type every backend shares, [`crate::GripperWiring`]).
//!
//! Defaults are the paper's cell: a Camozzi pneumatic parallel gripper behind a monostable
//! valve on flange (tool) digital output 1, output ON closes, 0.5 s settle time, moderate
//! collaborative speeds. They live once, in `config/drl.toml` (the `[drl]` section of
//! `semskill config`, embedded here): serde fills a key a file leaves out from it. Every field
//! may be overridden from TOML; unknown fields are refused.

use diag::{Defaults, FieldError};
use serde::{Deserialize, Serialize};

use crate::gripper::{GripperWiring, OutputBanks};
use crate::limits::{describe, describe_m, Reach, RobotModel};
use crate::Error;

/// Largest accepted angle of the park pose, degrees: posx angles lie within ±360°.
pub const MAX_PARK_ANGLE_DEG: f64 = 360.0;

/// Largest accepted distance of the robot base from the world origin, mm: a cell is a few
/// metres across, and a bound keeps absurd numbers out of every later computation.
pub const MAX_BASE_OFFSET_MM: f64 = 100_000.0;

/// The `[drl]` section of the configuration file with its defaults (embedded; `semskill
/// config` prints it).
pub const DRL_TOML: &str = include_str!("../../config/drl.toml");

static DRL: Defaults<DrlConfig> = Defaults::new("robotcode/config/drl.toml", || {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Section {
        drl: DrlConfig,
    }
    toml::from_str::<Section>(DRL_TOML)
        .unwrap_or_else(|e| panic!("the embedded robotcode/config/drl.toml does not parse: {e}"))
        .drl
});

/// One serde default function per key: the embedded file's value, asked for only when a file
/// leaves the key out.
macro_rules! defaults_from_file {
    ($($name:ident: $ty:ty = $($path:ident).+;)*) => {
        $(
            pub(crate) fn $name() -> $ty {
                DRL.get(stringify!($($path).+)).$($path).+.clone()
            }
        )*
    };
}

mod default {
    use super::DRL;
    defaults_from_file! {
        linear_speed_mm_s: f64 = linear_speed_mm_s;
        angular_speed_deg_s: f64 = angular_speed_deg_s;
        linear_accel_mm_s2: f64 = linear_accel_mm_s2;
        angular_accel_deg_s2: f64 = angular_accel_deg_s2;
        transit_height_mm: f64 = transit_height_mm;
        robot: String = robot;
        robot_base_mm: [f64; 3] = robot_base_mm;
    }
}

/// The serde defaults of [`GripperWiring`]'s fields: the `[drl.gripper]` section, every
/// language's default wiring.
pub(crate) mod gripper_default {
    use super::DRL;
    use crate::Valve;
    defaults_from_file! {
        tool_output: bool = gripper.tool_output;
        output: u8 = gripper.output;
        close_when_on: bool = gripper.close_when_on;
        valve: Valve = gripper.valve;
        open_output: u8 = gripper.open_output;
        pulse_s: f64 = gripper.pulse_s;
        settle_s: f64 = gripper.settle_s;
    }
}

/// Flange (tool) digital outputs of a Doosan arm: 1…6.
pub const TOOL_OUTPUTS: std::ops::RangeInclusive<u8> = 1..=6;
/// Control-box digital outputs of a Doosan controller: 1…16.
pub const BOX_OUTPUTS: std::ops::RangeInclusive<u8> = 1..=16;

/// A Doosan controller's outputs.
pub const DRL_BANKS: OutputBanks = OutputBanks {
    language: "DRL",
    tool: TOOL_OUTPUTS,
    tool_name: "flange (tool) outputs",
    cabinet: BOX_OUTPUTS,
    cabinet_name: "control-box outputs",
};

/// Motion and gripper settings the DRL backend writes into the module preamble and helpers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrlConfig {
    /// Linear TCP speed of `movel`, mm/s (`set_velx` first argument). Default 100.
    #[serde(default = "default::linear_speed_mm_s")]
    pub linear_speed_mm_s: f64,
    /// Angular TCP speed, deg/s (`set_velx` second argument). Default 30.
    #[serde(default = "default::angular_speed_deg_s")]
    pub angular_speed_deg_s: f64,
    /// Linear TCP acceleration, mm/s² (`set_accx` first argument). Default 200.
    #[serde(default = "default::linear_accel_mm_s2")]
    pub linear_accel_mm_s2: f64,
    /// Angular TCP acceleration, deg/s² (`set_accx` second argument). Default 60.
    #[serde(default = "default::angular_accel_deg_s2")]
    pub angular_accel_deg_s2: f64,
    /// Transit height, mm (finite, ≥ 0; 0 disables). Each skill starts with a move to its
    /// first waypoint and ends with a move to its last waypoint, both raised along the skill
    /// frame's z axis to at least this height (same x, y and orientation), so that a task
    /// program's consecutive skills travel above the cell (e.g. a two-cube stack) instead of
    /// in a straight line at the demonstrated approach height. Default 250.
    #[serde(default = "default::transit_height_mm")]
    pub transit_height_mm: f64,
    /// How the gripper's valve is wired.
    #[serde(default)]
    pub gripper: GripperWiring,
    /// A camera-clear pose, posx in the world (base) frame, mm and degrees (Doosan ZYZ). When
    /// set, a task program moves the arm there after every call, so that re-perception
    /// between skills sees the cell rather than the gripper hovering over the cube it just
    /// placed. Default: none.
    // Unset unless a file sets it: the embedded file only shows an example, commented out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub park: Option<[f64; 6]>,
    /// The robot model whose limits apply (docs/robot-limits.md): speeds and accelerations
    /// above must stay within them, and every pose of a skill or task program within its
    /// reach. Default `doosan-m0609`, the paper's arm (and the only model known).
    #[serde(default = "default::robot")]
    pub robot: String,
    /// Position of the robot base in the world frame, mm: the centre of the reach sphere.
    /// Default the world origin (the paper's cell puts the base there).
    #[serde(default = "default::robot_base_mm")]
    pub robot_base_mm: [f64; 3],
}

impl Default for DrlConfig {
    /// The embedded `config/drl.toml`.
    fn default() -> Self {
        DRL.get("drl").clone()
    }
}

impl Default for GripperWiring {
    /// The embedded `config/drl.toml`'s `[drl.gripper]`: the paper's cell, in every language.
    fn default() -> Self {
        DRL.get("gripper").gripper.clone()
    }
}

fn config_error(field: &str, message: String) -> Error {
    Error::Config(FieldError::new(field, message))
}

fn positive(field: &str, value: f64, unit: &str) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(config_error(
            field,
            format!("must be a finite number > 0 {unit}, got {value}"),
        ))
    }
}

/// A positive value that must not exceed the model's bound (`source`: datasheet or chosen).
fn within(
    field: &str,
    value: f64,
    unit: &str,
    bound: f64,
    what: &str,
    model: &RobotModel,
) -> Result<(), Error> {
    positive(field, value, unit)?;
    if value > bound {
        return Err(config_error(
            field,
            format!(
                "{} {unit} is beyond the {}'s {what} of {} {unit} (docs/robot-limits.md)",
                describe(value),
                model.name,
                describe(bound)
            ),
        ));
    }
    Ok(())
}

impl DrlConfig {
    /// The declared robot's limits, if its model is known (always after [`Self::validate`]).
    pub fn model(&self) -> Option<&'static RobotModel> {
        crate::limits::model(&self.robot)
    }

    /// The declared robot's reach about its base (the M0609's when the model is unknown;
    /// [`Self::validate`] refuses unknown models).
    pub fn reach(&self) -> Reach {
        Reach {
            model: self.model().unwrap_or(&crate::limits::DOOSAN_M0609),
            world_base_m: self.robot_base_mm.map(|v| v / 1000.0),
        }
    }

    /// The transit height in metres, as the IR takes it.
    pub fn transit_height_m(&self) -> f64 {
        self.transit_height_mm / 1000.0
    }

    /// Checks every value against what a Doosan controller accepts and the declared robot can
    /// do, naming the field on error (another language's ranges: `Target::validate`).
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_motion()?;
        self.gripper.validate_within(&DRL_BANKS)
    }

    /// [`Self::validate`] without the gripper's output numbering, which is each language's
    /// own (`crate::Target::validate` checks it).
    pub fn validate_motion(&self) -> Result<(), Error> {
        let model = self.model().ok_or_else(|| {
            config_error(
                "robot",
                format!(
                    "unknown robot model `{}`; known: {}",
                    self.robot,
                    crate::limits::MODELS
                        .iter()
                        .map(|m| m.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        if self
            .robot_base_mm
            .iter()
            .any(|v| !(v.is_finite() && v.abs() <= MAX_BASE_OFFSET_MM))
        {
            return Err(config_error(
                "robot_base_mm",
                format!(
                    "must be three finite numbers within ±{MAX_BASE_OFFSET_MM} mm, got {:?}",
                    self.robot_base_mm
                ),
            ));
        }
        within(
            "linear_speed_mm_s",
            self.linear_speed_mm_s,
            "mm/s",
            model.max_tcp_speed_mm_s,
            "maximum TCP speed",
            model,
        )?;
        within(
            "angular_speed_deg_s",
            self.angular_speed_deg_s,
            "deg/s",
            model.max_angular_speed_deg_s,
            "angular TCP speed bound",
            model,
        )?;
        within(
            "linear_accel_mm_s2",
            self.linear_accel_mm_s2,
            "mm/s^2",
            model.max_tcp_accel_mm_s2,
            "TCP acceleration bound",
            model,
        )?;
        within(
            "angular_accel_deg_s2",
            self.angular_accel_deg_s2,
            "deg/s^2",
            model.max_angular_accel_deg_s2,
            "angular TCP acceleration bound",
            model,
        )?;
        if !(self.transit_height_mm.is_finite() && self.transit_height_mm >= 0.0) {
            return Err(config_error(
                "transit_height_mm",
                format!(
                    "must be a finite number >= 0 mm (0 disables), got {}",
                    self.transit_height_mm
                ),
            ));
        }
        // Skill frames (spots, objects) sit on the table, so a transit pose is at least the
        // transit height above the table; the precise check per pose is at learn and program
        // time (crate::limits).
        let reach = self.reach();
        let lowest_transit_m = self.transit_height_m() - reach.world_base_m[2];
        if lowest_transit_m > model.reach_m {
            return Err(config_error(
                "transit_height_mm",
                format!(
                    "a transit pose {} above the table is out of reach: the {} reaches {} \
                     from its base at {} mm height",
                    describe_m(self.transit_height_m()),
                    model.name,
                    describe_m(model.reach_m),
                    describe(self.robot_base_mm[2])
                ),
            ));
        }
        if let Some(park) = &self.park {
            if park.iter().any(|v| !v.is_finite()) {
                return Err(config_error(
                    "park",
                    format!("must be six finite numbers (x, y, z mm; a, b, c deg), got {park:?}"),
                ));
            }
            if park[3..].iter().any(|a| a.abs() > MAX_PARK_ANGLE_DEG) {
                return Err(config_error(
                    "park",
                    format!(
                        "the angles a, b, c must lie within ±{MAX_PARK_ANGLE_DEG} deg, got {}, {}, {}",
                        describe(park[3]),
                        describe(park[4]),
                        describe(park[5])
                    ),
                ));
            }
            let distance = reach.distance_m([park[0], park[1], park[2]].map(|v| v / 1000.0));
            if distance > model.reach_m {
                return Err(config_error(
                    "park",
                    format!(
                        "the park pose is {} from the robot base, beyond the {}'s reach of {}",
                        describe_m(distance),
                        model.name,
                        describe_m(model.reach_m)
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
