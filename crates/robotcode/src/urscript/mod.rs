//! The URScript backend (Universal Robots): the same IR as DRL, in metres and rotation vectors.
//!
//! A script holds the gripper helpers and one `def … end` per skill. A frame-relative waypoint
//! becomes `movel(pose_trans(frame, p[...]), a=…, v=…)` (URScript has no user-coordinate call:
//! the frame is the parameter's pose); world waypoints are base poses (the cell's base is the
//! world). The gripper is one digital output, or two for a bistable valve: a tool output
//! (`set_tool_digital_out`, 0 or 1) or a cabinet output (`set_standard_digital_out`, 0…7);
//! the configuration numbers outputs from 1, the script from 0. Blocks end with `end`,
//! indented by 2 spaces as PolyScope does.
//!
//! Moves come from [`SkillProgram::steps_with_transit`] with the configured transit height, as
//! in DRL. A task program is one `def semskill_task(): … end` holding the helpers, the skills
//! and the calls (then the park move after each call, if set), followed by the call that runs
//! it.

pub mod interp;

use std::fmt::Write as _;

use geom::{ur_from_pose, Pose};

use crate::drl::TaskHeader;
use crate::gripper::{OutputBanks, Valve};
use crate::ir::{GripperCommand, ProgramFrame, SkillProgram, Step, TaskCall};
use crate::target::{RobotConfig, Target};
use crate::Error;

/// Names that are fine as safe identifiers but not in URScript: its keywords and the built-ins
/// the generated script or a reader might confuse (`p` would read as a pose literal).
pub const RESERVED: &[&str] = &[
    "and",
    "break",
    "continue",
    "def",
    "elif",
    "else",
    "end",
    "enter_critical",
    "exit_critical",
    "false",
    "global",
    "halt",
    "if",
    "kill",
    "local",
    "movec",
    "movej",
    "movel",
    "movep",
    "not",
    "or",
    "p",
    "pose_trans",
    "return",
    "run",
    "set_standard_digital_out",
    "set_tool_digital_out",
    "sleep",
    "sync",
    "thread",
    "true",
    "while",
    "xor",
];

/// True when `name` must be renamed in URScript.
pub fn is_reserved(name: &str) -> bool {
    RESERVED.contains(&name)
}

/// URScript's outputs, 1-based as configured: tool outputs 0…1 and standard outputs 0…7 in
/// the script.
pub const BANKS: OutputBanks = OutputBanks {
    language: "URScript",
    tool: 1..=2,
    tool_name: "URScript tool outputs (set_tool_digital_out 0..1, configured from 1)",
    cabinet: 1..=8,
    cabinet_name: "URScript standard outputs (set_standard_digital_out 0..7, configured from 1)",
};

/// Decimals of emitted numbers: 1e-6 m and 1e-6 rad (≈ 6e-5°).
pub const DECIMALS: usize = 6;

/// A number with [`DECIMALS`] fixed decimals, never `-0.000000`.
pub(crate) fn format_number(value: f64) -> Option<String> {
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
    // Names arrive sanitised; this refuses what sanitising would have changed.
    if Target::Urscript.sanitise(name, context)? != name {
        return Err(Error::Identifier {
            context: context.to_string(),
            name: name.to_string(),
            reason: "it is a URScript keyword or built-in".to_string(),
        });
    }
    Ok(())
}

fn level(on: bool) -> &'static str {
    if on {
        "True"
    } else {
        "False"
    }
}

/// The definitions of the gripper helpers and every skill, indented by `indent`.
fn write_definitions(
    out: &mut String,
    skills: &[SkillProgram],
    config: &RobotConfig,
    indent: &str,
) -> Result<(), Error> {
    let g = &config.gripper;
    let set = if g.tool_output {
        "set_tool_digital_out"
    } else {
        "set_standard_digital_out"
    };
    let settle = format_number(g.settle_s).unwrap_or_default();
    let speed = format_number(config.linear_speed_mm_s / 1000.0).unwrap_or_default();
    let accel = format_number(config.linear_accel_mm_s2 / 1000.0).unwrap_or_default();
    let (active, inactive) = (level(g.close_when_on), level(!g.close_when_on));
    let close_out = u32::from(g.output) - 1;
    let open_out = u32::from(g.open_output).saturating_sub(1);
    for (name, closes) in [
        ("semskill_gripper_open", false),
        ("semskill_gripper_close", true),
    ] {
        let _ = writeln!(out, "{indent}def {name}():");
        match g.valve {
            Valve::Monostable => {
                let _ = writeln!(
                    out,
                    "{indent}  {set}({close_out}, {})",
                    if closes { active } else { inactive }
                );
            }
            Valve::Bistable => {
                let (coil, other) = if closes {
                    (close_out, open_out)
                } else {
                    (open_out, close_out)
                };
                let pulse = format_number(g.pulse_s).unwrap_or_default();
                let _ = writeln!(out, "{indent}  {set}({other}, {inactive})");
                let _ = writeln!(out, "{indent}  {set}({coil}, {active})");
                let _ = writeln!(out, "{indent}  sleep({pulse})");
                let _ = writeln!(out, "{indent}  {set}({coil}, {inactive})");
            }
        }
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
        let steps = skill.steps_with_transit(config.transit_height_m());
        if steps.is_empty() {
            let _ = writeln!(out, "{indent}  sync()");
        }
        for step in steps {
            match step {
                Step::Move(pose) => {
                    let literal = crate::emit::waypoint_literal(skill, &pose, pose_literal)?;
                    let target = match skill.frame {
                        ProgramFrame::World => literal,
                        ProgramFrame::Param(index) => {
                            format!("pose_trans({}, {literal})", skill.params[index])
                        }
                    };
                    let _ = writeln!(out, "{indent}  movel({target}, a={accel}, v={speed})");
                }
                Step::Gripper(GripperCommand::Open) => {
                    let _ = writeln!(out, "{indent}  semskill_gripper_open()");
                }
                Step::Gripper(GripperCommand::Close) => {
                    let _ = writeln!(out, "{indent}  semskill_gripper_close()");
                }
            }
        }
        let _ = writeln!(out, "{indent}end");
        out.push('\n');
    }
    Ok(())
}

fn describe_gripper(config: &RobotConfig) -> String {
    let g = &config.gripper;
    let bank = if g.tool_output { "tool" } else { "standard" };
    let settle = format_number(g.settle_s).unwrap_or_default();
    crate::emit::describe_gripper(
        config,
        crate::emit::GripperWords {
            valve_output: format!("{bank} digital output {} (0-based)", g.output - 1),
            close_coil: format!("{bank} digital output {}", g.output - 1),
            open_coil: format!("{} (0-based)", g.open_output.saturating_sub(1)),
            closing_level: level(g.close_when_on).to_string(),
            pulse_s: format_number(g.pulse_s).unwrap_or_default(),
            settle_s: settle,
        },
    )
}

fn header(out: &mut String, config: &RobotConfig, skills: &[SkillProgram]) {
    out.push_str("# URScript generated by semskill from kinaesthetic demonstrations.\n");
    out.push_str("# Do not edit: re-run `semskill learn --target urscript` to regenerate.\n");
    out.push_str(
        "# Units: poses p[x, y, z, rx, ry, rz] in m and a rotation vector in rad (base = world);\n\
         #   speeds m/s, accelerations m/s^2, times s.\n",
    );
    out.push_str(
        "# Each skill takes, in parameter order, the world pose of the node bound to each\n\
         #   parameter. Set the TCP to the gripper's before running.\n",
    );
    let _ = writeln!(out, "# Gripper: {}.", describe_gripper(config));
    if config.transit_height_mm > 0.0 {
        let _ = writeln!(
            out,
            "# Transit: each skill first moves to its first waypoint raised to z >= {} m in the\n\
             #   skill's frame (same x, y, orientation), and ends at its last waypoint raised the\n\
             #   same way, so consecutive skills travel above the cell.",
            format_number(config.transit_height_m()).unwrap_or_default()
        );
    } else {
        let _ = writeln!(out, "# {}", crate::emit::TRANSIT_NONE);
    }
    let _ = writeln!(out, "# Skills: {}", crate::emit::skill_signatures(skills));
    out.push('\n');
}

fn prepare(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &RobotConfig,
) -> Result<(Vec<SkillProgram>, Vec<TaskCall>), Error> {
    Target::Urscript.validate(config)?;
    let (skills, calls) = crate::target::sanitised(Target::Urscript, skills, calls)?;
    crate::ir::validate_skills(&skills, check_name, pose_literal)?;
    let reach = config.reach();
    for skill in &skills {
        crate::limits::check_skill_shape(skill, config.transit_height_m(), &reach)?;
    }
    Ok((skills, calls))
}

/// The gripper helpers and one `def … end` per skill, for inclusion in a URScript program.
pub fn emit_module(skills: &[SkillProgram], config: &RobotConfig) -> Result<String, Error> {
    let (skills, _) = prepare(skills, &[], config)?;
    let mut out = String::new();
    header(&mut out, config, &skills);
    write_definitions(&mut out, &skills, config, "")?;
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
    config: &RobotConfig,
    task_header: Option<&TaskHeader>,
) -> Result<String, Error> {
    let (skills, calls) = prepare(skills, calls, config)?;
    crate::limits::check_task(&skills, &calls, config.transit_height_m(), &config.reach())?;
    let mut out = String::new();
    if let Some(h) = task_header {
        crate::drl::write_task_header_as(&mut out, h, "#");
    }
    header(&mut out, config, &skills);
    out.push_str("def semskill_task():\n");
    write_definitions(&mut out, &skills, config, "  ")?;
    let park = crate::emit::park_literal(config, pose_literal)?;
    out.push_str(&crate::emit::task_intro(
        "  #",
        calls.len(),
        "pose",
        park.as_ref().map(|_| "park"),
    ));
    let speed = format_number(config.linear_speed_mm_s / 1000.0).unwrap_or_default();
    let accel = format_number(config.linear_accel_mm_s2 / 1000.0).unwrap_or_default();
    for (index, call) in calls.iter().enumerate() {
        let (skill, args) = crate::ir::call_arguments(&skills, index, call, pose_literal)?;
        let _ = writeln!(out, "  {}({})", skill.name, args.join(", "));
        if let Some(park) = &park {
            let _ = writeln!(out, "  movel({park}, a={accel}, v={speed})");
        }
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
    fn outputs_are_checked_in_urscript_numbering() {
        let mut config = RobotConfig::default();
        Target::Urscript.validate(&config).unwrap();
        config.gripper.output = 3;
        let err = Target::Urscript.validate(&config).unwrap_err().to_string();
        assert!(
            err.contains("gripper.output") && err.contains("1..=2"),
            "{err}"
        );
        config.gripper.tool_output = false;
        config.gripper.output = 8;
        Target::Urscript.validate(&config).unwrap();
        let text = emit_module(&[], &config).unwrap();
        assert!(text.contains("set_standard_digital_out(7, True)"), "{text}");
    }

    #[test]
    fn urscript_keywords_are_renamed() {
        let mut renamed = skill(ProgramFrame::Param(1), vec![]);
        renamed.params[1] = "p".into();
        let text = emit_module(&[renamed], &RobotConfig::default()).unwrap();
        assert!(text.contains("def stack(g, p_, s):"), "{text}");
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
                args: vec![
                    pose_from_posx([400.0, 0.0, 400.0, 0.0, 180.0, 0.0]),
                    pose_from_posx([400.0, 0.0, 400.0, 0.0, 180.0, 0.0]),
                    world_from_frame,
                ],
            }],
            &RobotConfig::default(),
            None,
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
        assert!((pose_from_ur(literals[0]).translation.vector.z - 0.25).abs() < 1e-6);
        assert!(program.contains("movel(pose_trans(s, p["));
        assert!(program.contains("set_tool_digital_out(0, False)"));
        assert!(program.ends_with("end\n\nsemskill_task()\n"));
        assert!(program.is_ascii());
    }
}
