//! The URScript backend (Universal Robots): the same IR as DRL, in metres and rotation vectors.
//!
//! A frame-relative waypoint becomes `movel(pose_trans(frame, p[...]), a=…, v=…)` (URScript has
//! no user-coordinate call: the frame is just the parameter's pose variable); world waypoints
//! are base poses (the cell's base is the world). The gripper is one digital output: a tool
//! output (`set_tool_digital_out`, 0-based: 0 or 1) or a cabinet output
//! (`set_standard_digital_out`, 0…7). URScript blocks end with `end`; indentation is cosmetic
//! but emitted consistently (2 spaces, as PolyScope does).
//!
//! Moves come from [`SkillProgram::steps_with_transit`] with [`UrConfig::transit_height_m`], as
//! in DRL: each skill starts at its first waypoint raised to the transit height in the skill's
//! frame and ends at its last waypoint raised the same way; the header comment states it.

use std::fmt::Write as _;

use geom::{ur_from_pose, Pose};
use serde::{Deserialize, Serialize};

use crate::ident::check_emittable_name;
use crate::ir::{GripperCommand, ProgramFrame, SkillProgram, Step, TaskCall};
use crate::Error;

/// Names that are fine in DRL but not in URScript (`p` would read as a pose literal prefix).
pub const URSCRIPT_RESERVED: &[&str] =
    &["halt", "kill", "local", "p", "run", "sync", "thread", "xor"];

/// Decimals of emitted numbers: 1e-6 m and 1e-6 rad (≈ 6e-5°).
pub const DECIMALS: usize = 6;

/// Site configuration of the URScript backend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UrConfig {
    /// Tool speed of `movel`, m/s (> 0). Default 0.1.
    pub speed_m_s: f64,
    /// Tool acceleration of `movel`, m/s² (> 0). Default 0.2.
    pub accel_m_s2: f64,
    /// True: tool output (`set_tool_digital_out`, 0…1); false: cabinet output
    /// (`set_standard_digital_out`, 0…7). Default true.
    pub tool_output: bool,
    /// 0-based output index. Default 0.
    pub output: u8,
    /// True when True (on) closes the gripper. Default true.
    pub close_when_on: bool,
    /// Time for the jaws to move after switching, s (≥ 0). Default 0.5.
    pub settle_s: f64,
    /// Transit height, m (finite, ≥ 0; 0 disables): each skill starts and ends with a move to
    /// its first / last waypoint raised along the skill frame's z axis to at least this height.
    /// Default 0.25.
    pub transit_height_m: f64,
}

impl Default for UrConfig {
    fn default() -> Self {
        UrConfig {
            speed_m_s: 0.1,
            accel_m_s2: 0.2,
            tool_output: true,
            output: 0,
            close_when_on: true,
            settle_s: 0.5,
            transit_height_m: 0.25,
        }
    }
}

fn config_error(field: &str, message: String) -> Error {
    Error::Config(diag::FieldError::new(field, message))
}

impl UrConfig {
    /// Checks speeds, the output index and the settle time, naming the field on error.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.transit_height_m.is_finite() && self.transit_height_m >= 0.0) {
            return Err(config_error(
                "transit_height_m",
                format!(
                    "must be a finite number >= 0 (0 disables), got {}",
                    self.transit_height_m
                ),
            ));
        }
        for (field, value) in [
            ("speed_m_s", self.speed_m_s),
            ("accel_m_s2", self.accel_m_s2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(config_error(
                    field,
                    format!("must be a finite number > 0, got {value}"),
                ));
            }
        }
        let max = if self.tool_output { 1 } else { 7 };
        if self.output > max {
            return Err(config_error(
                "output",
                format!(
                    "{} outputs are numbered 0..={max} (0-based), got {}",
                    if self.tool_output { "tool" } else { "standard" },
                    self.output
                ),
            ));
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return Err(config_error(
                "settle_s",
                format!("must be a finite number >= 0, got {}", self.settle_s),
            ));
        }
        Ok(())
    }
}

/// A number with [`DECIMALS`] fixed decimals, never `-0.000000`.
fn format_number(value: f64) -> Option<String> {
    if !value.is_finite() {
        return None;
    }
    let text = format!("{value:.DECIMALS$}");
    if text.starts_with('-') && text[1..].bytes().all(|b| b == b'0' || b == b'.') {
        Some(text[1..].to_string())
    } else {
        Some(text)
    }
}

/// `p[x, y, z, rx, ry, rz]` of a pose (metres, rotation vector in radians).
pub fn pose_literal(pose: &Pose) -> Option<String> {
    let mut parts = Vec::with_capacity(6);
    for value in ur_from_pose(pose) {
        parts.push(format_number(value)?);
    }
    Some(format!("p[{}]", parts.join(", ")))
}

fn check_name(name: &str, context: &str) -> Result<(), Error> {
    check_emittable_name(name, context)?;
    if URSCRIPT_RESERVED.contains(&name) {
        return Err(Error::Identifier {
            context: context.to_string(),
            name: name.to_string(),
            reason: "it is a URScript keyword or would read as a pose literal".to_string(),
        });
    }
    Ok(())
}

/// The definitions of the gripper helpers and every skill, indented by `indent`.
fn write_definitions(
    out: &mut String,
    skills: &[SkillProgram],
    config: &UrConfig,
    indent: &str,
) -> Result<(), Error> {
    let set = if config.tool_output {
        "set_tool_digital_out"
    } else {
        "set_standard_digital_out"
    };
    let settle = format_number(config.settle_s).unwrap_or_default();
    let speed = format_number(config.speed_m_s).unwrap_or_default();
    let accel = format_number(config.accel_m_s2).unwrap_or_default();
    for (name, closes) in [("gripper_open", false), ("gripper_close", true)] {
        let level = if closes == config.close_when_on {
            "True"
        } else {
            "False"
        };
        let _ = writeln!(out, "{indent}def {name}():");
        let _ = writeln!(out, "{indent}  {set}({}, {level})", config.output);
        let _ = writeln!(out, "{indent}  sleep({settle})");
        let _ = writeln!(out, "{indent}end");
        out.push('\n');
    }
    for skill in skills {
        let frame_text = match skill.frame {
            ProgramFrame::World => "the world (base) frame".to_string(),
            ProgramFrame::Param(index) => {
                format!("the frame of parameter `{}`", skill.params[index])
            }
        };
        let _ = writeln!(
            out,
            "{indent}# skill {}: {} waypoint(s) in {frame_text}",
            skill.name,
            skill.waypoints.len()
        );
        let _ = writeln!(
            out,
            "{indent}def {}({}):",
            skill.name,
            skill.params.join(", ")
        );
        let steps = skill.steps_with_transit(config.transit_height_m);
        if steps.is_empty() {
            let _ = writeln!(out, "{indent}  sync()");
        }
        for step in steps {
            match step {
                Step::Move(pose) => {
                    let literal = pose_literal(&pose).ok_or_else(|| Error::Skill {
                        skill: skill.name.clone(),
                        message: "a waypoint is not a finite pose".to_string(),
                    })?;
                    let target = match skill.frame {
                        ProgramFrame::World => literal,
                        ProgramFrame::Param(index) => {
                            format!("pose_trans({}, {literal})", skill.params[index])
                        }
                    };
                    let _ = writeln!(out, "{indent}  movel({target}, a={accel}, v={speed})");
                }
                Step::Gripper(GripperCommand::Open) => {
                    let _ = writeln!(out, "{indent}  gripper_open()");
                }
                Step::Gripper(GripperCommand::Close) => {
                    let _ = writeln!(out, "{indent}  gripper_close()");
                }
            }
        }
        let _ = writeln!(out, "{indent}end");
        out.push('\n');
    }
    Ok(())
}

fn header(out: &mut String, config: &UrConfig) {
    out.push_str("# URScript generated by semskill from kinaesthetic demonstrations.\n");
    out.push_str(
        "# Units: poses p[x, y, z, rx, ry, rz] in m and a rotation vector in rad (base = world);\n\
         #   speeds m/s, accelerations m/s^2, times s.\n",
    );
    out.push_str(
        "# Each skill takes, in parameter order, the pose of the node bound to each parameter.\n",
    );
    let _ = writeln!(
        out,
        "# Gripper: {} digital output {} (0-based), {} closes; settle {} s.",
        if config.tool_output {
            "tool"
        } else {
            "standard"
        },
        config.output,
        if config.close_when_on {
            "True"
        } else {
            "False"
        },
        format_number(config.settle_s).unwrap_or_default()
    );
    if config.transit_height_m > 0.0 {
        let _ = writeln!(
            out,
            "# Transit: each skill first moves to its first waypoint raised to z >= {} m in the\n\
             #   skill's frame (same x, y, orientation), and ends at its last waypoint raised the\n\
             #   same way, so consecutive skills travel above the cell.",
            format_number(config.transit_height_m).unwrap_or_default()
        );
    } else {
        out.push_str("# Transit: none (transit_height_m = 0): skills join in straight lines.\n");
    }
    out.push('\n');
}

/// The gripper helpers and one `def … end` per skill, for inclusion in a URScript program.
pub fn emit_module(skills: &[SkillProgram], config: &UrConfig) -> Result<String, Error> {
    config.validate()?;
    crate::ir::validate_skills(skills, check_name, pose_literal)?;
    let mut out = String::new();
    header(&mut out, config);
    write_definitions(&mut out, skills, config, "")?;
    while out.ends_with("\n\n") {
        out.pop();
    }
    Ok(out)
}

/// A complete program to send to the controller: one `def semskill_task(): … end` holding the
/// helpers, the skills and the plan's calls, then the call that runs it.
pub fn emit_task_program(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &UrConfig,
) -> Result<String, Error> {
    config.validate()?;
    crate::ir::validate_skills(skills, check_name, pose_literal)?;
    let mut out = String::new();
    header(&mut out, config);
    out.push_str("def semskill_task():\n");
    write_definitions(&mut out, skills, config, "  ")?;
    let _ = writeln!(out, "  # Task program: {} call(s).", calls.len());
    for (index, call) in calls.iter().enumerate() {
        let (skill, args) = crate::ir::call_arguments(skills, index, call, pose_literal)?;
        let _ = writeln!(out, "  {}({})", skill.name, args.join(", "));
    }
    out.push_str("end\n\nsemskill_task()\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::ProgramWaypoint;
    use geom::{pose_from_posx, pose_from_ur, rotation_angle_between, translation_distance};

    fn skill(frame: ProgramFrame, waypoints: Vec<ProgramWaypoint>) -> SkillProgram {
        SkillProgram {
            name: "stack".into(),
            params: vec!["g".into(), "c".into(), "s".into()],
            frame,
            gripper_closed_at_start: true,
            waypoints,
        }
    }

    /// The six numbers of every `p[...]` in `text`, in order.
    fn pose_literals(text: &str) -> Vec<[f64; 6]> {
        let mut out = Vec::new();
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n");
        for piece in code.split("p[").skip(1) {
            let Some(end) = piece.find(']') else { continue };
            let numbers: Vec<f64> = piece[..end]
                .split(',')
                .map(|n| n.trim().parse().expect("number"))
                .collect();
            out.push(numbers.try_into().expect("six numbers"));
        }
        out
    }

    #[test]
    fn config_is_validated() {
        UrConfig::default().validate().unwrap();
        let bad = UrConfig {
            output: 2,
            ..UrConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("0..=1"));
        let box_output = UrConfig {
            output: 7,
            tool_output: false,
            ..UrConfig::default()
        };
        box_output.validate().unwrap();
        let slow = UrConfig {
            speed_m_s: 0.0,
            ..UrConfig::default()
        };
        assert!(slow.validate().is_err());
        for bad in [-0.1, f64::NAN] {
            let low = UrConfig {
                transit_height_m: bad,
                ..UrConfig::default()
            };
            assert!(low
                .validate()
                .unwrap_err()
                .to_string()
                .contains("transit_height_m"));
        }
    }

    #[test]
    fn refuses_urscript_keywords() {
        let mut bad = skill(ProgramFrame::World, vec![]);
        bad.params[1] = "p".into();
        assert!(emit_module(&[bad], &UrConfig::default()).is_err());
    }

    #[test]
    fn replay_through_pose_trans_reproduces_the_demonstration() {
        let world_from_frame = pose_from_posx([500.0, 150.0, 25.0, 37.0, 0.0, 0.0]);
        let demonstrated = [
            pose_from_posx([500.0, 150.0, 225.0, 0.0, 180.0, 12.0]),
            pose_from_posx([501.0, 149.0, 100.0, 0.0, 180.0, -170.0]),
            pose_from_posx([420.0, 100.0, 300.0, 10.0, 135.0, 20.0]),
        ];
        let waypoints = demonstrated
            .iter()
            .enumerate()
            .map(|(i, w)| ProgramWaypoint {
                frame_from_tcp: world_from_frame.inverse() * w,
                closed: i == 0,
            })
            .collect();
        let program = emit_task_program(
            &[skill(ProgramFrame::Param(2), waypoints)],
            &[TaskCall {
                skill: "stack".into(),
                args: vec![Pose::identity(), Pose::identity(), world_from_frame],
            }],
            &UrConfig::default(),
        )
        .unwrap();
        let literals = pose_literals(&program);
        // Transit, three relative waypoints, transit in the def, then the three call arguments.
        assert_eq!(literals.len(), 8);
        let frame = pose_from_ur(literals[7]);
        for (literal, expected) in literals[1..4].iter().zip(&demonstrated) {
            let target = frame * pose_from_ur(*literal);
            assert!(translation_distance(&target, expected) < 0.01e-3);
            assert!(rotation_angle_between(&target, expected) < 0.01f64.to_radians());
        }
        // The transit poses are the first and last waypoints at z = 0.25 m in the frame: the
        // first is lifted (200 mm above the frame), the last (275 mm) already high enough.
        for (literal, waypoint) in [
            (literals[0], &demonstrated[0]),
            (literals[4], &demonstrated[2]),
        ] {
            let frame_from_waypoint = world_from_frame.inverse() * waypoint;
            let expected = crate::ir::raised_to_transit(&frame_from_waypoint, 0.25);
            let raised = pose_from_ur(literal);
            assert!(translation_distance(&raised, &expected) < 1e-6);
            assert!(rotation_angle_between(&raised, &expected) < 1e-5);
        }
        assert!((pose_from_ur(literals[0]).translation.vector.z - 0.25).abs() < 1e-6);
        assert!(program.contains("movel(pose_trans(s, p["));
        assert!(program.contains("set_tool_digital_out(0, False)"));
        assert!(program.ends_with("end\n\nsemskill_task()\n"));
        assert!(program.is_ascii());
    }
}
