//! The RAPID backend (ABB): one module per skill library, a `PROC` per skill.
//!
//! Each skill takes a `pose` per parameter (the world pose of the node bound to it). A skill in
//! a parameter's frame copies that pose into the module's one work object
//! (`semskill_wobj.uframe := frame`, as DRL re-targets its one user coordinate) and moves
//! `\WObj:=semskill_wobj`; a world-frame skill moves in `wobj0`. Targets are inline
//! `robtarget`s in mm with the orientation as a quaternion `[q1, q2, q3, q4]` = (w, x, y, z),
//! q1 ≥ 0, configuration checks off (`ConfL \Off`: the arm's configuration is the controller's
//! choice). Every `MoveL` runs at the module's `speeddata` with zone `fine` where the gripper
//! acts next and at a skill's end, `z10` elsewhere; `PathAccLim` sets the TCP acceleration. The
//! gripper is `SetDO` on signals the user maps to the valve's outputs (`semskill_do<n>` on
//! the cabinet, `semskill_tool_do<n>` on the flange) and `WaitTime`. The tool is the module's
//! `semskill_tool`, to be set to the gripper's TCP.
//!
//! Names follow RAPID's rules: at most 32 characters, reserved words and the built-ins used
//! here renamed (`Target::sanitise`), compared case-insensitively.

pub mod interp;

use std::fmt::Write as _;

use geom::{abb_from_pose, Pose};

use crate::drl::TaskHeader;
use crate::gripper::{OutputBanks, Valve};
use crate::ir::{GripperCommand, ProgramFrame, SkillProgram, Step, TaskCall};
use crate::target::{RobotConfig, Target};
use crate::Error;

/// RAPID's longest identifier.
pub const MAX_NAME_LEN: usize = 32;

/// Reserved words of RAPID and the data types, instructions and data the generated modules use
/// (lower case; RAPID compares names case-insensitively).
pub const RESERVED: &[&str] = &[
    "accset",
    "alias",
    "and",
    "backward",
    "bool",
    "case",
    "confdata",
    "confl",
    "connect",
    "const",
    "default",
    "div",
    "do",
    "else",
    "elseif",
    "endfor",
    "endfunc",
    "endif",
    "endmodule",
    "endproc",
    "endrecord",
    "endtest",
    "endtrap",
    "endwhile",
    "error",
    "exit",
    "extjoint",
    "false",
    "fine",
    "for",
    "from",
    "func",
    "goto",
    "if",
    "inout",
    "local",
    "main",
    "mod",
    "module",
    "movej",
    "movel",
    "noview",
    "nostepin",
    "not",
    "num",
    "off",
    "on",
    "or",
    "orient",
    "pathacclim",
    "pers",
    "pos",
    "pose",
    "proc",
    "raise",
    "readonly",
    "record",
    "retry",
    "return",
    "robtarget",
    "setdo",
    "speeddata",
    "step",
    "string",
    "sysmodule",
    "test",
    "then",
    "to",
    "tool0",
    "tooldata",
    "trap",
    "true",
    "trynext",
    "undo",
    "var",
    "viewonly",
    "waittime",
    "while",
    "with",
    "wobj0",
    "wobjdata",
    "xor",
    "z10",
    "zonedata",
];

/// True when `name` must be renamed in RAPID.
pub fn is_reserved(name: &str) -> bool {
    crate::ident::is_reserved_ignoring_case(RESERVED, name)
}

/// RAPID's outputs: signals the user defines, `semskill_tool_do1`…`16` and
/// `semskill_do1`…`16`.
pub const BANKS: OutputBanks = OutputBanks {
    language: "RAPID",
    tool: 1..=16,
    tool_name: "RAPID flange signals (semskill_tool_do1..16)",
    cabinet: 1..=16,
    cabinet_name: "RAPID cabinet signals (semskill_do1..16)",
};

/// Decimals of positions (mm) and speeds.
pub const DECIMALS: usize = 4;
/// Decimals of quaternion components: 1e-6 is about 1e-4°.
pub const QUATERNION_DECIMALS: usize = 6;

/// The module name of a skill library and of a task program.
pub const SKILLS_MODULE: &str = "semskill_skills";
/// See [`SKILLS_MODULE`].
pub const TASK_MODULE: &str = "semskill_task";

fn fixed(value: f64, decimals: usize) -> Option<String> {
    if !value.is_finite() {
        return None;
    }
    let text = format!("{value:.decimals$}");
    if text.starts_with('-') && text[1..].bytes().all(|b| b == b'0' || b == b'.') {
        Some(text[1..].to_string())
    } else {
        Some(text)
    }
}

fn number(value: f64) -> String {
    fixed(value, DECIMALS).unwrap_or_default()
}

/// `[[x, y, z], [q1, q2, q3, q4]]` of a pose: mm and a unit quaternion, w first, q1 ≥ 0.
pub fn pose_literal(pose: &Pose) -> Option<String> {
    let (p, q) = abb_from_pose(pose);
    let p = p
        .iter()
        .map(|v| fixed(*v, DECIMALS))
        .collect::<Option<Vec<_>>>()?;
    let q = q
        .iter()
        .map(|v| fixed(*v, QUATERNION_DECIMALS))
        .collect::<Option<Vec<_>>>()?;
    Some(format!("[[{}], [{}]]", p.join(", "), q.join(", ")))
}

/// A `robtarget` aggregate: the pose, configuration 0 and no external axes.
pub fn robtarget_literal(pose: &Pose) -> Option<String> {
    let pose = pose_literal(pose)?;
    Some(format!(
        "[{}, [0, 0, 0, 0], [9E9, 9E9, 9E9, 9E9, 9E9, 9E9]]",
        &pose[1..pose.len() - 1]
    ))
}

/// The signal of 1-based output `n` of the configured bank.
pub fn signal(tool: bool, n: u8) -> String {
    if tool {
        format!("semskill_tool_do{n}")
    } else {
        format!("semskill_do{n}")
    }
}

fn check_name(name: &str, context: &str) -> Result<(), Error> {
    if Target::Rapid.sanitise(name, context)? != name {
        return Err(Error::Identifier {
            context: context.to_string(),
            name: name.to_string(),
            reason: "it is a RAPID reserved word or built-in".to_string(),
        });
    }
    Ok(())
}

fn describe_gripper(config: &RobotConfig) -> String {
    let g = &config.gripper;
    let settle = number(g.settle_s);
    crate::emit::describe_gripper(
        config,
        crate::emit::GripperWords {
            valve_output: format!("signal {}", signal(g.tool_output, g.output)),
            close_coil: format!("signal {}", signal(g.tool_output, g.output)),
            open_coil: signal(g.tool_output, g.open_output),
            closing_level: if g.close_when_on { "1" } else { "0" }.to_string(),
            pulse_s: number(g.pulse_s),
            settle_s: settle,
        },
    )
}

/// What only RAPID refuses: `PathAccLim` takes at least 0.1 m/s^2.
pub(crate) fn check_config(config: &RobotConfig) -> Result<(), Error> {
    if config.linear_accel_mm_s2 < 100.0 {
        return Err(Error::Config(diag::FieldError::new(
            "linear_accel_mm_s2",
            format!(
                "RAPID's PathAccLim takes at least 100 mm/s^2 (0.1 m/s^2), got {}",
                number(config.linear_accel_mm_s2)
            ),
        )));
    }
    Ok(())
}

fn prepare(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &RobotConfig,
) -> Result<(Vec<SkillProgram>, Vec<TaskCall>), Error> {
    Target::Rapid.validate(config)?;
    let (skills, calls) = crate::target::sanitised(Target::Rapid, skills, calls)?;
    crate::ir::validate_skills(&skills, check_name, pose_literal)?;
    let reach = config.reach();
    for skill in &skills {
        crate::limits::check_skill_shape(skill, config.transit_height_m(), &reach)?;
    }
    Ok((skills, calls))
}

fn write_header(out: &mut String, config: &RobotConfig, skills: &[SkillProgram]) {
    let lines = [
        "ABB RAPID module generated by semskill from kinaesthetic demonstrations.".to_string(),
        "Do not edit: re-run `semskill learn --target rapid` to regenerate.".to_string(),
        "Units: robtargets in mm with quaternions [q1, q2, q3, q4] = (w, x, y, z), q1 >= 0;"
            .to_string(),
        "  speeds mm/s and deg/s (speeddata), acceleration m/s^2 (PathAccLim), times s."
            .to_string(),
        "Each skill takes, in parameter order, the world pose of the node bound to each"
            .to_string(),
        "  parameter. Set semskill_tool to the gripper's TCP; define the gripper's signals."
            .to_string(),
        format!("Gripper: {}.", describe_gripper(config)),
        if config.transit_height_mm > 0.0 {
            format!(
                "Transit: each skill starts and ends at its first / last waypoint raised to \
                 z >= {} mm in its frame.",
                number(config.transit_height_mm)
            )
        } else {
            crate::emit::TRANSIT_NONE.to_string()
        },
        format!("Skills: {}", crate::emit::skill_signatures(skills)),
    ];
    for line in lines {
        let _ = writeln!(out, "  ! {line}");
    }
    out.push('\n');
}

fn write_data(out: &mut String, config: &RobotConfig) {
    out.push_str(
        "  ! The gripper's TCP in the flange frame: set it on the controller (tool0 = flange).\n",
    );
    out.push_str(
        "  PERS tooldata semskill_tool := [TRUE, [[0, 0, 0], [1, 0, 0, 0]], [1, [0, 0, 1], [1, 0, 0, 0], 0, 0, 0]];\n",
    );
    out.push_str(
        "  ! One work object for all skills, re-targeted by each skill in a parameter's frame.\n",
    );
    out.push_str(
        "  PERS wobjdata semskill_wobj := [FALSE, TRUE, \"\", [[0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0], [1, 0, 0, 0]]];\n",
    );
    let _ = writeln!(
        out,
        "  CONST speeddata semskill_speed := [{}, {}, 5000, 1000];",
        number(config.linear_speed_mm_s),
        number(config.angular_speed_deg_s)
    );
    out.push('\n');
}

fn write_gripper(out: &mut String, config: &RobotConfig) {
    let g = &config.gripper;
    let (active, inactive) = if g.close_when_on { (1, 0) } else { (0, 1) };
    let close = signal(g.tool_output, g.output);
    let open = signal(g.tool_output, g.open_output);
    for (name, closes) in [("semskill_grip_open", false), ("semskill_grip_close", true)] {
        let _ = writeln!(out, "  PROC {name}()");
        match g.valve {
            Valve::Monostable => {
                let _ = writeln!(
                    out,
                    "    SetDO {close}, {};",
                    if closes { active } else { inactive }
                );
            }
            Valve::Bistable => {
                let (coil, other) = if closes {
                    (&close, &open)
                } else {
                    (&open, &close)
                };
                let _ = writeln!(out, "    SetDO {other}, {inactive};");
                let _ = writeln!(out, "    SetDO {coil}, {active};");
                let _ = writeln!(out, "    WaitTime {};", number(g.pulse_s));
                let _ = writeln!(out, "    SetDO {coil}, {inactive};");
            }
        }
        let _ = writeln!(out, "    WaitTime {};", number(g.settle_s));
        out.push_str("  ENDPROC\n\n");
    }
}

fn write_skill(out: &mut String, skill: &SkillProgram, config: &RobotConfig) -> Result<(), Error> {
    let frame_text = match skill.frame {
        ProgramFrame::World => "the world frame (wobj0)".to_string(),
        ProgramFrame::Param(index) => format!(
            "the frame of parameter `{}` (semskill_wobj)",
            skill.params[index]
        ),
    };
    out.push_str(&crate::emit::skill_comment("  !", skill, &frame_text));
    let params: Vec<String> = skill.params.iter().map(|p| format!("pose {p}")).collect();
    let _ = writeln!(out, "  PROC {}({})", skill.name, params.join(", "));
    out.push_str("    ConfL \\Off;\n");
    let acc = number(config.linear_accel_mm_s2 / 1000.0);
    let _ = writeln!(
        out,
        "    PathAccLim TRUE \\AccMax:={acc}, TRUE \\DecelMax:={acc};"
    );
    let wobj = match skill.frame {
        ProgramFrame::World => "wobj0",
        ProgramFrame::Param(index) => {
            let _ = writeln!(out, "    semskill_wobj.uframe := {};", skill.params[index]);
            "semskill_wobj"
        }
    };
    let steps = skill.steps_with_transit(config.transit_height_m());
    for (index, step) in steps.iter().enumerate() {
        match step {
            Step::Move(pose) => {
                let literal = crate::emit::waypoint_literal(skill, pose, robtarget_literal)?;
                // Exactly there where the gripper acts next, and where the skill ends.
                let exact = matches!(steps.get(index + 1), None | Some(Step::Gripper(_)));
                let zone = if exact { "fine" } else { "z10" };
                let _ = writeln!(
                    out,
                    "    MoveL {literal}, semskill_speed, {zone}, semskill_tool \\WObj:={wobj};"
                );
            }
            Step::Gripper(GripperCommand::Open) => out.push_str("    semskill_grip_open;\n"),
            Step::Gripper(GripperCommand::Close) => out.push_str("    semskill_grip_close;\n"),
        }
    }
    out.push_str("  ENDPROC\n\n");
    Ok(())
}

fn write_module_body(
    out: &mut String,
    skills: &[SkillProgram],
    config: &RobotConfig,
) -> Result<(), Error> {
    write_header(out, config, skills);
    write_data(out, config);
    write_gripper(out, config);
    for skill in skills {
        write_skill(out, skill, config)?;
    }
    Ok(())
}

/// One RAPID module (`MODULE semskill_skills … ENDMODULE`) defining every skill.
pub fn emit_module(skills: &[SkillProgram], config: &RobotConfig) -> Result<String, Error> {
    let (skills, _) = prepare(skills, &[], config)?;
    let mut out = String::new();
    let _ = writeln!(out, "MODULE {SKILLS_MODULE}");
    write_module_body(&mut out, &skills, config)?;
    while out.ends_with("\n\n") {
        out.pop();
    }
    out.push_str("ENDMODULE\n");
    Ok(out)
}

/// A complete program: the module of the skills as `MODULE semskill_task`, with a `PROC main()`
/// calling the plan's skills with the world poses of the bound nodes (and parking after each
/// call, if set). The header comes first, as comments.
pub fn emit_task_program(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &RobotConfig,
    header: Option<&TaskHeader>,
) -> Result<String, Error> {
    let (skills, calls) = prepare(skills, calls, config)?;
    crate::limits::check_task(&skills, &calls, config.transit_height_m(), &config.reach())?;
    let mut out = String::new();
    let _ = writeln!(out, "MODULE {TASK_MODULE}");
    // Inside the module: a module file opens with MODULE.
    if let Some(h) = header {
        let mut text = String::new();
        crate::drl::write_task_header_as(&mut text, h, "!");
        for line in text.lines() {
            if line.is_empty() {
                out.push('\n');
            } else {
                let _ = writeln!(out, "  {line}");
            }
        }
    }
    write_module_body(&mut out, &skills, config)?;
    let park = crate::emit::park_literal(config, robtarget_literal)?;
    out.push_str(&crate::emit::task_intro(
        "  !",
        calls.len(),
        "pose",
        park.as_ref().map(|_| "park"),
    ));
    out.push_str("  PROC main()\n");
    for (index, call) in calls.iter().enumerate() {
        let (skill, args) = crate::ir::call_arguments(&skills, index, call, pose_literal)?;
        if args.is_empty() {
            let _ = writeln!(out, "    {};", skill.name);
        } else {
            let _ = writeln!(out, "    {} {};", skill.name, args.join(", "));
        }
        if let Some(park) = &park {
            let _ = writeln!(
                out,
                "    MoveL {park}, semskill_speed, fine, semskill_tool \\WObj:=wobj0;"
            );
        }
    }
    out.push_str("  ENDPROC\nENDMODULE\n");
    Ok(out)
}
