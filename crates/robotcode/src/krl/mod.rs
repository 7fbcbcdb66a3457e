//! The KRL backend (KUKA): a `.src`/`.dat` pair per module, a `DEF` per skill.
//!
//! The `.src` opens with the module's own `DEF` (named as the file, as KRL requires), then the
//! gripper helpers and one `DEF` per skill (`GLOBAL` in a skill library, so that other programs
//! can call them) taking a `FRAME` per parameter: the world frame of the node bound to it. A
//! skill in a parameter's frame sets `$BASE` to that frame (a world-frame skill to
//! `$NULLFRAME`), sets `$VEL.CP` (m/s), `$VEL.ORI1/2` (deg/s) and `$ACC.CP`, `$ACC.ORI1/2`, and
//! moves `LIN` to `E6POS` waypoints kept in the `.dat`: mm, and A, B, C in degrees, intrinsic
//! Z-Y'-X'' (R = Rz(A) Ry(B) Rx(C)). The gripper is `$OUT[n]` (the controller's I/O mapping
//! decides whether n is on the flange) and `WAIT SEC`. A task program's `.dat` also holds the
//! calls' arguments (`FRAME`s) and the park pose.
//!
//! Names follow KRL's rules: at most 24 characters, keywords and the data types used here
//! renamed (`Target::sanitise`), compared case-insensitively.

pub mod interp;

use std::fmt::Write as _;

use geom::{kuka_from_pose, Pose};

use crate::drl::TaskHeader;
use crate::gripper::{OutputBanks, Valve};
use crate::ir::{GripperCommand, ProgramFrame, SkillProgram, Step, TaskCall};
use crate::target::{Code, CodeFile, RobotConfig, Target};
use crate::Error;

/// KRL's longest name.
pub const MAX_NAME_LEN: usize = 24;

/// KRL keywords and the data types and system names the generated code uses (lower case;
/// KRL compares names case-insensitively).
pub const RESERVED: &[&str] = &[
    "and",
    "anin",
    "anout",
    "axis",
    "b_and",
    "b_exor",
    "b_not",
    "b_or",
    "bas",
    "bool",
    "brake",
    "case",
    "char",
    "circ",
    "circ_rel",
    "const",
    "continue",
    "decl",
    "def",
    "default",
    "defdat",
    "deffct",
    "delay",
    "do",
    "e6axis",
    "e6pos",
    "else",
    "end",
    "enddat",
    "endfct",
    "endfor",
    "endif",
    "endloop",
    "endswitch",
    "endwhile",
    "enum",
    "exit",
    "exor",
    "ext",
    "extfct",
    "false",
    "for",
    "frame",
    "global",
    "goto",
    "halt",
    "if",
    "imports",
    "in",
    "int",
    "interrupt",
    "is",
    "lin",
    "lin_rel",
    "loop",
    "maximum",
    "minimum",
    "not",
    "or",
    "out",
    "pos",
    "prio",
    "ptp",
    "ptp_rel",
    "public",
    "real",
    "repeat",
    "resume",
    "return",
    "sec",
    "signal",
    "struc",
    "switch",
    "then",
    "to",
    "trigger",
    "true",
    "until",
    "wait",
    "when",
    "while",
];

/// True when `name` must be renamed in KRL.
pub fn is_reserved(name: &str) -> bool {
    crate::ident::is_reserved_ignoring_case(RESERVED, name)
}

/// KRL's outputs: `$OUT[n]`; which ones reach the flange is the controller's I/O mapping.
pub const BANKS: OutputBanks = OutputBanks {
    language: "KRL",
    tool: 1..=16,
    tool_name: "KRL outputs mapped to the flange ($OUT[1..16])",
    cabinet: 1..=255,
    cabinet_name: "KRL outputs ($OUT[1..255] here)",
};

/// Decimals of every number: 1e-4 mm and 1e-4°.
pub const DECIMALS: usize = 4;

fn number(value: f64) -> Option<String> {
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

fn n(value: f64) -> String {
    number(value).unwrap_or_default()
}

/// `{X x, Y y, Z z, A a, B b, C c}` of a pose (mm, degrees, Z-Y'-X'').
pub fn frame_literal(pose: &Pose) -> Option<String> {
    let [x, y, z, a, b, c] = kuka_from_pose(pose);
    Some(format!(
        "{{X {}, Y {}, Z {}, A {}, B {}, C {}}}",
        number(x)?,
        number(y)?,
        number(z)?,
        number(a)?,
        number(b)?,
        number(c)?
    ))
}

/// Checks the name a `.src` file is given: its first `DEF` carries it, so it must be a KRL name
/// (a letter, then letters, digits and `_`; at most 24 characters; no keyword and neither
/// gripper helper's name).
pub fn check_stem(stem: &str) -> Result<(), Error> {
    let refuse = |reason: String| Error::Identifier {
        context: "the KRL file name".to_string(),
        name: stem.to_string(),
        reason,
    };
    let mut chars = stem.chars();
    if !(chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_'))
    {
        return Err(refuse(
            "a KRL name starts with a letter and holds only letters, digits and '_'".to_string(),
        ));
    }
    if stem.len() > MAX_NAME_LEN {
        return Err(refuse(format!(
            "it is {} characters long; KUKA KRL allows at most {MAX_NAME_LEN}",
            stem.len()
        )));
    }
    let lower = stem.to_ascii_lowercase();
    if is_reserved(stem) || lower == "semskill_grip_open" || lower == "semskill_grip_close" {
        return Err(refuse(
            "it is a KRL keyword or a generated helper's name: the file's first DEF is named \
             after it"
                .to_string(),
        ));
    }
    Ok(())
}

fn check_name(name: &str, context: &str) -> Result<(), Error> {
    if Target::Krl.sanitise(name, context)? != name {
        return Err(Error::Identifier {
            context: context.to_string(),
            name: name.to_string(),
            reason: "it is a KRL keyword".to_string(),
        });
    }
    Ok(())
}

fn prepare(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &RobotConfig,
    stem: &str,
) -> Result<(Vec<SkillProgram>, Vec<TaskCall>), Error> {
    Target::Krl.validate(config)?;
    check_stem(stem)?;
    let (skills, calls) = crate::target::sanitised(Target::Krl, skills, calls)?;
    crate::ir::validate_skills(&skills, check_name, frame_literal)?;
    if let Some(skill) = skills.iter().find(|s| s.name.eq_ignore_ascii_case(stem)) {
        return Err(Error::Skill {
            skill: skill.name.clone(),
            message: format!("has the name of the KRL file `{stem}`, whose first DEF it is"),
        });
    }
    let reach = config.reach();
    for skill in &skills {
        crate::limits::check_skill_shape(skill, config.transit_height_m(), &reach)?;
    }
    Ok((skills, calls))
}

fn describe_gripper(config: &RobotConfig) -> String {
    let g = &config.gripper;
    let bank = if g.tool_output {
        "mapped to the flange"
    } else {
        "on the cabinet"
    };
    crate::emit::describe_gripper(
        config,
        crate::emit::GripperWords {
            valve_output: format!("$OUT[{}] ({bank})", g.output),
            close_coil: format!("$OUT[{}]", g.output),
            open_coil: format!("$OUT[{}] ({bank})", g.open_output),
            closing_level: if g.close_when_on { "TRUE" } else { "FALSE" }.to_string(),
            pulse_s: n(g.pulse_s),
            settle_s: n(g.settle_s),
        },
    )
}

fn write_header(out: &mut String, config: &RobotConfig, skills: &[SkillProgram]) {
    let lines = [
        "KUKA KRL generated by semskill from kinaesthetic demonstrations.".to_string(),
        "Do not edit: re-run `semskill learn --target krl` to regenerate.".to_string(),
        "Units: E6POS and FRAME in mm and degrees, A, B, C = Z-Y'-X'' intrinsic".to_string(),
        "  (R = Rz(A) Ry(B) Rx(C)); $VEL.CP m/s, $VEL.ORI deg/s, $ACC.CP m/s^2; times s."
            .to_string(),
        "Each skill takes, in parameter order, the world FRAME of the node bound to each"
            .to_string(),
        "  parameter, and sets $BASE. Select the gripper's $TOOL before running.".to_string(),
        format!("Gripper: {}.", describe_gripper(config)),
        if config.transit_height_mm > 0.0 {
            format!(
                "Transit: each skill starts and ends at its first / last waypoint raised to \
                 Z >= {} mm in its frame.",
                n(config.transit_height_mm)
            )
        } else {
            crate::emit::TRANSIT_NONE.to_string()
        },
        format!("Skills: {}", crate::emit::skill_signatures(skills)),
    ];
    for line in lines {
        let _ = writeln!(out, "; {line}");
    }
    out.push('\n');
}

fn write_gripper(out: &mut String, config: &RobotConfig) {
    let g = &config.gripper;
    let (active, inactive) = if g.close_when_on {
        ("TRUE", "FALSE")
    } else {
        ("FALSE", "TRUE")
    };
    for (name, closes) in [("semskill_grip_open", false), ("semskill_grip_close", true)] {
        let _ = writeln!(out, "DEF {name}( )");
        match g.valve {
            Valve::Monostable => {
                let _ = writeln!(
                    out,
                    "  $OUT[{}] = {}",
                    g.output,
                    if closes { active } else { inactive }
                );
            }
            Valve::Bistable => {
                let (coil, other) = if closes {
                    (g.output, g.open_output)
                } else {
                    (g.open_output, g.output)
                };
                let _ = writeln!(out, "  $OUT[{other}] = {inactive}");
                let _ = writeln!(out, "  $OUT[{coil}] = {active}");
                let _ = writeln!(out, "  WAIT SEC {}", n(g.pulse_s));
                let _ = writeln!(out, "  $OUT[{coil}] = {inactive}");
            }
        }
        let _ = writeln!(out, "  WAIT SEC {}", n(g.settle_s));
        out.push_str("END\n\n");
    }
}

fn write_skills(
    src: &mut String,
    dat: &mut String,
    skills: &[SkillProgram],
    config: &RobotConfig,
    global: bool,
) -> Result<(), Error> {
    for (k, skill) in skills.iter().enumerate() {
        let frame_text = match skill.frame {
            ProgramFrame::World => "the world frame ($BASE = $NULLFRAME)".to_string(),
            ProgramFrame::Param(index) => {
                format!("the frame of parameter `{}` ($BASE)", skill.params[index])
            }
        };
        let params: Vec<String> = skill.params.iter().map(|p| format!("{p}:IN")).collect();
        let _ = writeln!(
            src,
            "{}DEF {}({})",
            if global { "GLOBAL " } else { "" },
            skill.name,
            if params.is_empty() {
                " ".to_string()
            } else {
                params.join(", ")
            }
        );
        if !skill.params.is_empty() {
            let _ = writeln!(src, "  DECL FRAME {}", skill.params.join(", "));
        }
        src.push_str(&crate::emit::skill_comment("  ;", skill, &frame_text));
        let _ = writeln!(src, "  $VEL.CP = {}", n(config.linear_speed_mm_s / 1000.0));
        let _ = writeln!(src, "  $VEL.ORI1 = {}", n(config.angular_speed_deg_s));
        let _ = writeln!(src, "  $VEL.ORI2 = {}", n(config.angular_speed_deg_s));
        let _ = writeln!(src, "  $ACC.CP = {}", n(config.linear_accel_mm_s2 / 1000.0));
        let _ = writeln!(src, "  $ACC.ORI1 = {}", n(config.angular_accel_deg_s2));
        let _ = writeln!(src, "  $ACC.ORI2 = {}", n(config.angular_accel_deg_s2));
        match skill.frame {
            ProgramFrame::World => src.push_str("  $BASE = $NULLFRAME\n"),
            ProgramFrame::Param(index) => {
                let _ = writeln!(src, "  $BASE = {}", skill.params[index]);
            }
        }
        let _ = writeln!(dat, "  ; skill {}", skill.name);
        let mut w = 0;
        for step in skill.steps_with_transit(config.transit_height_m()) {
            match step {
                Step::Move(pose) => {
                    w += 1;
                    let name = format!("SEMSKILL_W{}_{w}", k + 1);
                    let literal = crate::emit::waypoint_literal(skill, &pose, frame_literal)?;
                    let _ = writeln!(dat, "  DECL E6POS {name}={literal}");
                    let _ = writeln!(src, "  LIN {name}");
                }
                Step::Gripper(GripperCommand::Open) => src.push_str("  semskill_grip_open( )\n"),
                Step::Gripper(GripperCommand::Close) => {
                    src.push_str("  semskill_grip_close( )\n");
                }
            }
        }
        src.push_str("END\n\n");
    }
    Ok(())
}

fn finish(mut src: String, mut dat: String) -> Code {
    while src.ends_with("\n\n") {
        src.pop();
    }
    dat.push_str("ENDDAT\n");
    Code {
        files: vec![
            CodeFile {
                extension: "src",
                text: src,
            },
            CodeFile {
                extension: "dat",
                text: dat,
            },
        ],
    }
}

/// `stem.src` (an empty `DEF stem( )`, the helpers and a `GLOBAL DEF` per skill) and
/// `stem.dat` (the waypoints).
pub fn emit_module(
    skills: &[SkillProgram],
    config: &RobotConfig,
    stem: &str,
) -> Result<Code, Error> {
    let (skills, _) = prepare(skills, &[], config, stem)?;
    let mut src = String::new();
    let mut dat = String::new();
    write_header(&mut src, config, &skills);
    let _ = writeln!(src, "DEF {stem}( )");
    src.push_str("  ; A skill library: call its skills from a program.\nEND\n\n");
    let _ = writeln!(dat, "DEFDAT {stem}");
    write_gripper(&mut src, config);
    write_skills(&mut src, &mut dat, &skills, config, true)?;
    Ok(finish(src, dat))
}

/// `stem.src` running the plan's calls in its first `DEF` (then the helpers and the skills,
/// local), `stem.dat` with the waypoints, the calls' arguments and the park pose.
pub fn emit_task_program(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    config: &RobotConfig,
    header: Option<&TaskHeader>,
    stem: &str,
) -> Result<Code, Error> {
    let (skills, calls) = prepare(skills, calls, config, stem)?;
    crate::limits::check_task(&skills, &calls, config.transit_height_m(), &config.reach())?;
    let mut src = String::new();
    let mut dat = String::new();
    if let Some(h) = header {
        crate::drl::write_task_header_as(&mut src, h, ";");
    }
    write_header(&mut src, config, &skills);
    let _ = writeln!(src, "DEF {stem}( )");
    let _ = writeln!(dat, "DEFDAT {stem}");
    let park = crate::emit::park_literal(config, frame_literal)?;
    src.push_str(&crate::emit::task_intro(
        "  ;",
        calls.len(),
        "FRAME",
        park.as_ref().map(|_| "park"),
    ));
    if let Some(park) = &park {
        let _ = writeln!(dat, "  DECL E6POS SEMSKILL_PARK={park}");
    }
    dat.push_str("  ; the calls' arguments\n");
    for (index, call) in calls.iter().enumerate() {
        let (skill, args) = crate::ir::call_arguments(&skills, index, call, frame_literal)?;
        let mut names = Vec::with_capacity(args.len());
        for (a, literal) in args.iter().enumerate() {
            let name = format!("SEMSKILL_A{}_{}", index + 1, a + 1);
            let _ = writeln!(dat, "  DECL FRAME {name}={literal}");
            names.push(name);
        }
        let _ = writeln!(
            src,
            "  {}({})",
            skill.name,
            if names.is_empty() {
                " ".to_string()
            } else {
                names.join(", ")
            }
        );
        if park.is_some() {
            src.push_str("  $BASE = $NULLFRAME\n  LIN SEMSKILL_PARK\n");
        }
    }
    src.push_str("END\n\n");
    write_gripper(&mut src, config);
    write_skills(&mut src, &mut dat, &skills, config, false)?;
    Ok(finish(src, dat))
}
