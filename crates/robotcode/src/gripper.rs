//! The gripper's wiring, one type for all four backends: which digital output(s) drive the
//! valve, polarity, valve type and timing, and its check against the outputs a language can
//! address ([`OutputBanks`]).
//!
//! Outputs are numbered from 1 here; each backend writes its own instruction and numbering
//! (URScript counts from 0). The defaults, the paper's cell, are every language's: the
//! `[drl.gripper]` section of the embedded `config/drl.toml` (`drl::config`), from which serde
//! fills a key a file leaves out.

use diag::FieldError;
use serde::{Deserialize, Serialize};

// The serde defaults of the fields below: the embedded file's values.
use crate::drl::config::gripper_default as default;
use crate::limits::describe;
use crate::Error;

/// Longest accepted gripper settle or pulse time, s: a valve switching takes well under a
/// second, and a bound keeps absurd numbers out of the generated waits.
pub const MAX_GRIPPER_TIME_S: f64 = 60.0;

/// The digital outputs a robot language can address, numbered from 1 in the configuration
/// (each backend writes its own numbering: URScript counts from 0).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputBanks {
    /// The language, for messages (`URScript`).
    pub language: &'static str,
    /// Flange (tool) outputs, 1-based; empty when the language has none.
    pub tool: std::ops::RangeInclusive<u8>,
    /// What the flange outputs are called in messages.
    pub tool_name: &'static str,
    /// Control-box (cabinet) outputs, 1-based.
    pub cabinet: std::ops::RangeInclusive<u8>,
    /// What the cabinet outputs are called in messages.
    pub cabinet_name: &'static str,
}

impl OutputBanks {
    /// The bank `tool_output` selects: its indices and what it is called.
    fn bank(&self, tool_output: bool) -> (&std::ops::RangeInclusive<u8>, &'static str) {
        if tool_output {
            (&self.tool, self.tool_name)
        } else {
            (&self.cabinet, self.cabinet_name)
        }
    }
}

/// The solenoid valve in front of a pneumatic gripper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Valve {
    /// One coil, one output: the output level holds the gripper closed or open.
    Monostable,
    /// Two coils, two outputs: a pulse on `output` closes, a pulse on `open_output` opens.
    Bistable,
}

/// Gripper wiring: which digital output(s), polarity, valve type and settle time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperWiring {
    /// True: a flange (tool) output; false: a controller (control-box, cabinet) output. Each
    /// language writes its own instruction and accepts its own indices ([`OutputBanks`]; DRL:
    /// `set_tool_digital_output`, 1…6, or `set_digital_output`, 1…16). Default true.
    #[serde(default = "default::tool_output")]
    pub tool_output: bool,
    /// Output index: the valve's output (monostable) or the close coil's output (bistable).
    /// Default 1.
    #[serde(default = "default::output")]
    pub output: u8,
    /// Monostable: true when ON closes the gripper (false: ON opens). Bistable: true when the
    /// coils are pulsed active-high (ON, wait, OFF), false for active-low. Default true.
    #[serde(default = "default::close_when_on")]
    pub close_when_on: bool,
    /// Valve type. Default monostable.
    #[serde(default = "default::valve")]
    pub valve: Valve,
    /// Bistable only: output index of the open coil (must differ from `output`). Default 2.
    #[serde(default = "default::open_output")]
    pub open_output: u8,
    /// Bistable only: length of a coil pulse, s (> 0). Default 0.1.
    #[serde(default = "default::pulse_s")]
    pub pulse_s: f64,
    /// Time for the jaws to open or close after the valve switches, s (≥ 0). Default 0.5.
    #[serde(default = "default::settle_s")]
    pub settle_s: f64,
}

fn config_error(field: &str, message: String) -> Error {
    Error::Config(FieldError::new(field, message))
}

impl GripperWiring {
    /// The valid output indices of the configured bank in `banks` (one language's).
    pub fn output_range(&self, banks: &OutputBanks) -> std::ops::RangeInclusive<u8> {
        banks.bank(self.tool_output).0.clone()
    }

    fn check_index(&self, field: &str, index: u8, banks: &OutputBanks) -> Result<(), Error> {
        let (range, bank) = banks.bank(self.tool_output);
        if range.contains(&index) {
            Ok(())
        } else if range.is_empty() {
            Err(config_error(
                "gripper.tool_output",
                format!("{} has no {bank}: set tool_output = false", banks.language),
            ))
        } else {
            Err(config_error(
                &format!("gripper.{field}"),
                format!(
                    "{bank} are numbered {}..={}, got {index}",
                    range.start(),
                    range.end()
                ),
            ))
        }
    }

    /// Checks output indices against `banks` (one robot language's, e.g.
    /// [`crate::drl::DRL_BANKS`] or [`crate::Target::output_banks`]), pulse and settle times.
    pub fn validate_within(&self, banks: &OutputBanks) -> Result<(), Error> {
        self.check_index("output", self.output, banks)?;
        if !(self.settle_s.is_finite() && (0.0..=MAX_GRIPPER_TIME_S).contains(&self.settle_s)) {
            return Err(config_error(
                "gripper.settle_s",
                format!(
                    "must be a finite number between 0 and {MAX_GRIPPER_TIME_S} s, got {}",
                    describe(self.settle_s)
                ),
            ));
        }
        if self.valve == Valve::Bistable {
            self.check_index("open_output", self.open_output, banks)?;
            if self.open_output == self.output {
                return Err(config_error(
                    "gripper.open_output",
                    format!(
                        "a bistable valve needs two different outputs, both are {}",
                        self.output
                    ),
                ));
            }
            if !(self.pulse_s.is_finite() && self.pulse_s > 0.0) {
                return Err(config_error(
                    "gripper.pulse_s",
                    format!("must be a finite number > 0 s, got {}", self.pulse_s),
                ));
            }
            if self.pulse_s > MAX_GRIPPER_TIME_S {
                return Err(config_error(
                    "gripper.pulse_s",
                    format!(
                        "must be at most {MAX_GRIPPER_TIME_S} s, got {}",
                        describe(self.pulse_s)
                    ),
                ));
            }
        }
        Ok(())
    }
}
