//! The Doosan DRL backend: one complete, runnable module per skill library, and task programs.
//!
//! Shape of a module (docs/robot-conventions.md §3.8, docs/method.md §9):
//! header comment → `set_velx`/`set_accx` preamble (a `movel` without speed fails on the
//! controller) → gripper helpers from [`DrlConfig`] → one user coordinate allocated once at
//! module level (only when a skill needs one) → one `def` per skill. A skill in a parameter's
//! frame re-targets that single user coordinate with `overwrite_user_cart_coord` on each call,
//! so ids never leak however often a plan calls it.
//!
//! Each skill's moves come from [`SkillProgram::steps_with_transit`] with
//! [`DrlConfig::transit_height_mm`]: a move to the first waypoint raised to the transit height
//! in the skill's frame, the demonstrated waypoints and gripper commands, a move to the last
//! waypoint raised the same way. Consecutive skills thus meet above the cell; the module's
//! header comment states the height.

pub mod config;
pub mod interp;

use std::fmt::Write as _;

use geom::Pose;

pub use config::{DrlConfig, DRL_BANKS};

use crate::ident::check_emittable_name;
use crate::ir::{GripperCommand, ProgramFrame, SkillProgram, Step, TaskCall};
use crate::{Error, Valve};
use geom::posx_from_pose;

/// Module-level variable holding the one user coordinate id (upper case: cannot collide with
/// a safe identifier).
pub const USER_COORD_VAR: &str = "SEMSKILL_UC";

/// Decimals of every emitted number: 1e-4 mm and 1e-4° (≈ 2e-6 rad), far below the 0.01 mm /
/// 0.01° replay tolerance.
pub const DECIMALS: usize = 4;

/// A number with [`DECIMALS`] fixed decimals, never `-0.0000`; non-finite numbers are refused.
pub fn format_number(value: f64) -> Option<String> {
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

/// `posx(x, y, z, a, b, c)` of a pose (mm, deg, Doosan's ZYZ branch), or `None` if the pose
/// is not finite.
pub fn posx_literal(pose: &Pose) -> Option<String> {
    let values = posx_from_pose(pose);
    let mut parts = Vec::with_capacity(6);
    for value in values {
        parts.push(format_number(value)?);
    }
    Some(format!("posx({})", parts.join(", ")))
}

fn number(value: f64, field: &str) -> Result<String, Error> {
    format_number(value).ok_or_else(|| {
        Error::Config(diag::FieldError::new(
            field,
            format!("not a finite number: {value}"),
        ))
    })
}

fn gripper_description(config: &DrlConfig) -> String {
    let g = &config.gripper;
    let bank = if g.tool_output {
        "flange (tool) digital output"
    } else {
        "control-box digital output"
    };
    crate::emit::describe_gripper(
        config,
        crate::emit::GripperWords {
            valve_output: format!("{bank} {}", g.output),
            close_coil: format!("{bank} {}", g.output),
            open_coil: g.open_output.to_string(),
            closing_level: if g.close_when_on { "ON" } else { "OFF" }.to_string(),
            pulse_s: format_number(g.pulse_s).unwrap_or_default(),
            settle_s: format_number(g.settle_s).unwrap_or_default(),
        },
    )
}

fn write_gripper_helpers(out: &mut String, config: &DrlConfig) -> Result<(), Error> {
    let g = &config.gripper;
    let set = if g.tool_output {
        "set_tool_digital_output"
    } else {
        "set_digital_output"
    };
    let (active, inactive) = if g.close_when_on {
        ("ON", "OFF")
    } else {
        ("OFF", "ON")
    };
    let settle = number(g.settle_s, "gripper.settle_s")?;
    // Writing to a String cannot fail; the results are ignored on purpose.
    match g.valve {
        Valve::Monostable => {
            let _ = writeln!(out, "GRIPPER_OUT = {}", g.output);
            let _ = writeln!(out, "GRIPPER_SETTLE = {settle}");
            out.push('\n');
            for (name, level) in [("gripper_open", inactive), ("gripper_close", active)] {
                let _ = writeln!(out, "def {name}(g=None):");
                let _ = writeln!(out, "    {set}(GRIPPER_OUT, {level})");
                let _ = writeln!(out, "    wait(GRIPPER_SETTLE)");
                out.push('\n');
            }
        }
        Valve::Bistable => {
            let pulse = number(g.pulse_s, "gripper.pulse_s")?;
            let _ = writeln!(out, "GRIPPER_OUT_CLOSE = {}", g.output);
            let _ = writeln!(out, "GRIPPER_OUT_OPEN = {}", g.open_output);
            let _ = writeln!(out, "GRIPPER_PULSE = {pulse}");
            let _ = writeln!(out, "GRIPPER_SETTLE = {settle}");
            out.push('\n');
            for (name, coil, other) in [
                ("gripper_open", "GRIPPER_OUT_OPEN", "GRIPPER_OUT_CLOSE"),
                ("gripper_close", "GRIPPER_OUT_CLOSE", "GRIPPER_OUT_OPEN"),
            ] {
                let _ = writeln!(out, "def {name}(g=None):");
                let _ = writeln!(out, "    {set}({other}, {inactive})");
                let _ = writeln!(out, "    {set}({coil}, {active})");
                let _ = writeln!(out, "    wait(GRIPPER_PULSE)");
                let _ = writeln!(out, "    {set}({coil}, {inactive})");
                let _ = writeln!(out, "    wait(GRIPPER_SETTLE)");
                out.push('\n');
            }
        }
    }
    Ok(())
}

fn write_skill(out: &mut String, skill: &SkillProgram, transit_height_m: f64) -> Result<(), Error> {
    let frame_text = match skill.frame {
        ProgramFrame::World => "world frame (ref=DR_WORLD)".to_string(),
        ProgramFrame::Param(index) => format!(
            "frame of parameter `{}` (user coordinate {USER_COORD_VAR})",
            skill.params[index]
        ),
    };
    out.push_str(&crate::emit::skill_comment(
        "#",
        skill,
        &format!("the {frame_text}"),
    ));
    let _ = writeln!(out, "def {}({}):", skill.name, skill.params.join(", "));
    let reference = match skill.frame {
        ProgramFrame::World => "DR_WORLD",
        ProgramFrame::Param(index) => {
            let _ = writeln!(
                out,
                "    overwrite_user_cart_coord({USER_COORD_VAR}, {}, ref=DR_WORLD)",
                skill.params[index]
            );
            USER_COORD_VAR
        }
    };
    let steps = skill.steps_with_transit(transit_height_m);
    if steps.is_empty() && skill.frame == ProgramFrame::World {
        out.push_str("    pass\n");
    }
    for step in steps {
        match step {
            Step::Move(pose) => {
                let literal = crate::emit::waypoint_literal(skill, &pose, posx_literal)?;
                let _ = writeln!(out, "    movel({literal}, ref={reference})");
            }
            Step::Gripper(GripperCommand::Open) => out.push_str("    gripper_open()\n"),
            Step::Gripper(GripperCommand::Close) => out.push_str("    gripper_close()\n"),
        }
    }
    out.push('\n');
    Ok(())
}

/// One complete DRL module defining every skill (see the module documentation for its shape).
///
/// Refuses unsafe or duplicate names, a frame index outside the parameters, non-finite
/// poses and an invalid configuration. The output is deterministic, ASCII, LF line ends.
pub fn emit_module(skills: &[SkillProgram], config: &DrlConfig) -> Result<String, Error> {
    config.validate()?;
    crate::ir::validate_skills(skills, check_emittable_name, posx_literal)?;
    // Before any literal is formatted: absurd numbers never reach the text.
    let reach = config.reach();
    for skill in skills {
        crate::limits::check_skill_shape(skill, config.transit_height_m(), &reach)?;
    }
    let mut out = String::new();
    out.push_str("# Doosan DRL module generated by semskill from kinaesthetic demonstrations.\n");
    out.push_str("# Do not edit: re-run `semskill learn` to regenerate.\n");
    out.push_str(
        "# Units: posx(x, y, z, a, b, c) in mm and degrees, Euler ZYZ intrinsic\n\
         #   (R = Rz(a) Ry(b) Rz(c)); speeds mm/s and deg/s; accelerations mm/s^2 and deg/s^2;\n\
         #   times s.\n",
    );
    out.push_str(
        "# Each skill takes, in parameter order, the world posx (ref=DR_WORLD) of the node\n\
         #   bound to each parameter.\n",
    );
    let _ = writeln!(out, "# Gripper: {}.", gripper_description(config));
    if config.transit_height_mm > 0.0 {
        let _ = writeln!(
            out,
            "# Transit: each skill first moves to its first waypoint raised to z >= {} mm in the\n\
             #   skill's frame (same x, y, orientation), and ends at its last waypoint raised the\n\
             #   same way, so consecutive skills travel above the cell.",
            number(config.transit_height_mm, "transit_height_mm")?
        );
    } else {
        let _ = writeln!(out, "# {}", crate::emit::TRANSIT_NONE);
    }
    let _ = writeln!(out, "# Skills: {}", crate::emit::skill_signatures(skills));
    out.push('\n');
    out.push_str("# Motion preamble: the controller's default speed is 0 and movel would fail.\n");
    let _ = writeln!(
        out,
        "set_velx({}, {})",
        number(config.linear_speed_mm_s, "linear_speed_mm_s")?,
        number(config.angular_speed_deg_s, "angular_speed_deg_s")?
    );
    let _ = writeln!(
        out,
        "set_accx({}, {})",
        number(config.linear_accel_mm_s2, "linear_accel_mm_s2")?,
        number(config.angular_accel_deg_s2, "angular_accel_deg_s2")?
    );
    out.push('\n');
    out.push_str("# Gripper helpers (g, the gripper's pose, is accepted and unused).\n");
    write_gripper_helpers(&mut out, config)?;
    if skills
        .iter()
        .any(|s| matches!(s.frame, ProgramFrame::Param(_)))
    {
        out.push_str(
            "# One user coordinate for all skills: allocated once here, re-targeted by each call.\n",
        );
        let _ = writeln!(
            out,
            "{USER_COORD_VAR} = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)"
        );
        out.push('\n');
    }
    for skill in skills {
        write_skill(&mut out, skill, config.transit_height_mm / 1000.0)?;
    }
    // One trailing newline, not a blank line.
    while out.ends_with("\n\n") {
        out.pop();
    }
    Ok(out)
}

/// What a task program was made from, written as DRL comments at its top so that a program
/// found on a controller can be traced to its inputs. Only what the caller gives (content
/// checksums, file names): no time stamps, so the same inputs give the same program.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TaskHeader {
    /// The plan file's name.
    pub plan: String,
    /// What the plan was checked for before it became this program.
    pub check: String,
    /// The plan's steps as written (`(pick gripper_ cube_yellow spot_a)`), in order.
    pub steps: Vec<String>,
    /// The input files and their checksums.
    pub inputs: Vec<HeaderInput>,
    /// Where the motion and gripper configuration came from.
    pub configuration: String,
}

/// One input file of a task program.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HeaderInput {
    /// What the file is (`Scene`, `Skills`).
    pub role: String,
    pub file: String,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
}

/// Text safe inside a one-line DRL comment: printable ASCII kept, anything else (a newline in
/// a file name would end the comment and start code) written as a `\u{…}` escape.
pub(crate) fn comment_text(text: &str) -> String {
    text.chars()
        .map(|c| {
            if (' '..='~').contains(&c) {
                c.to_string()
            } else {
                c.escape_unicode().to_string()
            }
        })
        .collect()
}

fn write_task_header(out: &mut String, header: &TaskHeader) {
    write_task_header_as(out, header, "#");
}

/// The task header as comments opened by `c` (`#`, `!`, `;`): each backend's own.
pub(crate) fn write_task_header_as(out: &mut String, header: &TaskHeader, c: &str) {
    let _ = writeln!(
        out,
        "{c} Task program generated by semskill from a checked plan; do not edit: re-run"
    );
    let _ = writeln!(out, "{c}   `semskill program` to regenerate.");
    let _ = writeln!(
        out,
        "{c} Plan: {}, {} step(s):",
        comment_text(&header.plan),
        header.steps.len()
    );
    for (index, step) in header.steps.iter().enumerate() {
        let _ = writeln!(out, "{c}   {:>2} {}", index + 1, comment_text(step));
    }
    let _ = writeln!(out, "{c} Checked: {}.", comment_text(&header.check));
    for input in &header.inputs {
        let _ = writeln!(
            out,
            "{c} {}: {}, sha256 {}",
            comment_text(&input.role),
            comment_text(&input.file),
            comment_text(&input.sha256)
        );
    }
    let _ = writeln!(
        out,
        "{c} Robot configuration: {}.",
        comment_text(&header.configuration)
    );
    out.push('\n');
}

/// The executable program of a plan: the module of `skills`, then one call per plan step
/// with the world posx of each bound node.
///
/// Refuses a call of an unknown skill, a wrong number of arguments, non-finite poses and any
/// move out of the declared robot's reach (crate::limits::check_task).
pub fn emit_task_program(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &DrlConfig,
) -> Result<String, Error> {
    task_program(skills, calls, config, None)
}

/// [`emit_task_program`] under a header that states what the program was made from: the
/// plan, step by step, what it was checked for, the input files' checksums and where the
/// configuration came from.
pub fn emit_task_program_with_header(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &DrlConfig,
    header: &TaskHeader,
) -> Result<String, Error> {
    task_program(skills, calls, config, Some(header))
}

fn task_program(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &DrlConfig,
    header: Option<&TaskHeader>,
) -> Result<String, Error> {
    let mut out = String::new();
    if let Some(header) = header {
        write_task_header(&mut out, header);
    }
    out.push_str(&emit_module(skills, config)?);
    crate::limits::check_task(skills, calls, config.transit_height_m(), &config.reach())?;
    let park = match &config.park {
        Some(p) => {
            let parts = p
                .iter()
                .map(|v| number(*v, "park"))
                .collect::<Result<Vec<_>, _>>()?;
            Some(format!("movel(posx({}), ref=DR_WORLD)", parts.join(", ")))
        }
        None => None,
    };
    let mut body = String::new();
    for (index, call) in calls.iter().enumerate() {
        let (skill, args) = crate::ir::call_arguments(skills, index, call, posx_literal)?;
        let _ = writeln!(body, "{}({})", skill.name, args.join(", "));
        if let Some(park) = &park {
            let _ = writeln!(body, "{park}");
        }
    }
    out.push('\n');
    out.push_str(&crate::emit::task_intro(
        "#",
        calls.len(),
        "posx",
        park.as_ref().map(|_| "[drl] park"),
    ));
    out.push_str(&body);
    Ok(out)
}

#[cfg(test)]
mod tests;
