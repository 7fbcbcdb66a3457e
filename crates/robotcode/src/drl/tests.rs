//! Unit tests of `drl`, beside the code they test.

use super::*;
use crate::ir::ProgramWaypoint;

fn skill(name: &str, params: &[&str], frame: ProgramFrame) -> SkillProgram {
    SkillProgram {
        name: name.to_string(),
        params: params
            .iter()
            .map(std::string::ToString::to_string)
            .collect(),
        frame,
        gripper_closed_at_start: false,
        waypoints: vec![ProgramWaypoint {
            frame_from_tcp: Pose::translation(0.0, 0.0, 0.2),
            closed: true,
        }],
    }
}

#[test]
fn numbers_are_fixed_and_never_negative_zero() {
    assert_eq!(format_number(0.0).unwrap(), "0.0000");
    assert_eq!(format_number(-0.0).unwrap(), "0.0000");
    assert_eq!(format_number(-0.00001).unwrap(), "0.0000");
    assert_eq!(format_number(-0.00005001).unwrap(), "-0.0001");
    assert_eq!(format_number(180.0).unwrap(), "180.0000");
    assert_eq!(format_number(-12.345678).unwrap(), "-12.3457");
    assert!(format_number(f64::NAN).is_none());
    assert!(format_number(f64::INFINITY).is_none());
}

#[test]
fn refuses_unsafe_names() {
    let config = DrlConfig::default();
    let bad = skill("a\"); import os #", &["g"], ProgramFrame::World);
    let err = emit_module(&[bad], &config).unwrap_err();
    assert!(matches!(err, Error::Identifier { .. }), "{err}");
    let bad = skill("pick", &["g", "wait"], ProgramFrame::World);
    let text = emit_module(&[bad], &config).unwrap_err().to_string();
    assert!(text.contains("parameter 1 of skill `pick`"), "{text}");
    let bad = skill("pick", &["g", "g"], ProgramFrame::World);
    assert!(emit_module(&[bad], &config).is_err());
    let twice = [
        skill("pick", &["g"], ProgramFrame::World),
        skill("pick", &["g"], ProgramFrame::World),
    ];
    assert!(emit_module(&twice, &config).is_err());
}

#[test]
fn refuses_frame_outside_params_and_bad_poses() {
    let config = DrlConfig::default();
    let bad = skill("pick", &["g"], ProgramFrame::Param(1));
    let text = emit_module(&[bad], &config).unwrap_err().to_string();
    assert!(text.contains("frame is parameter 1"), "{text}");
    let mut bad = skill("pick", &["g"], ProgramFrame::World);
    bad.waypoints[0].frame_from_tcp = Pose::translation(f64::NAN, 0.0, 0.0);
    let text = emit_module(&[bad], &config).unwrap_err().to_string();
    assert!(text.contains("waypoint 0"), "{text}");
}

#[test]
fn refuses_invalid_config() {
    let mut config = DrlConfig::default();
    config.gripper.output = 0;
    assert!(matches!(emit_module(&[], &config), Err(Error::Config(_))));
}

#[test]
fn user_coordinate_only_when_needed_and_allocated_once() {
    let config = DrlConfig::default();
    let world = emit_module(&[skill("a", &["g"], ProgramFrame::World)], &config).unwrap();
    assert!(!world.contains("set_user_cart_coord"));
    let both = emit_module(
        &[
            skill("a", &["g", "c"], ProgramFrame::Param(1)),
            skill("b", &["g", "c"], ProgramFrame::Param(0)),
        ],
        &config,
    )
    .unwrap();
    assert_eq!(both.matches("set_user_cart_coord(").count(), 1);
    assert_eq!(both.matches("overwrite_user_cart_coord(").count(), 2);
    assert!(both.is_ascii());
    assert!(both.ends_with(")\n") && !both.ends_with("\n\n"));
}

#[test]
fn skills_without_waypoints_still_run() {
    let mut world = skill("a", &["g"], ProgramFrame::World);
    world.waypoints.clear();
    let mut framed = skill("b", &["g"], ProgramFrame::Param(0));
    framed.waypoints.clear();
    let calls = [
        TaskCall {
            skill: "a".into(),
            args: vec![Pose::identity()],
        },
        TaskCall {
            skill: "b".into(),
            args: vec![Pose::identity()],
        },
    ];
    let program = emit_task_program(&[world, framed], &calls, &DrlConfig::default()).unwrap();
    assert!(program.contains("def a(g):\n    pass\n"), "{program}");
    let mut recorder = crate::RecordingController::default();
    let stats = interp::run(&program, &mut recorder).unwrap();
    assert_eq!(stats.moves, 0);
    assert_eq!(stats.function_calls, 2);
}

#[test]
fn a_park_pose_follows_every_call_and_runs_as_a_world_move() {
    let mut world = skill("a", &["g"], ProgramFrame::World);
    world.waypoints.clear();
    let calls = vec![
        TaskCall {
            skill: "a".into(),
            args: vec![Pose::identity()],
        };
        2
    ];
    let config = DrlConfig {
        park: Some([300.0, -400.0, 300.0, 0.0, 180.0, 0.0]),
        ..DrlConfig::default()
    };
    let program = emit_task_program(std::slice::from_ref(&world), &calls, &config).unwrap();
    let park = "movel(posx(300.0000, -400.0000, 300.0000, 0.0000, 180.0000, 0.0000), ref=DR_WORLD)";
    let body = &program[program.find("# Task program").expect("task")..];
    assert_eq!(body.matches(park).count(), 2, "{program}");
    assert!(
        body.ends_with(&format!(
            "a(posx(0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000))\n{park}\n"
        )),
        "{body}"
    );
    let mut recorder = crate::RecordingController::default();
    let stats = interp::run(&program, &mut recorder).unwrap();
    assert_eq!(stats.moves, 2);
    // Unset: no park move at all.
    let plain = emit_task_program(&[world], &calls, &DrlConfig::default()).unwrap();
    assert!(
        !plain.contains("posx(300.0000") && !plain.contains("parks"),
        "{plain}"
    );
    // A park pose must be finite.
    let bad = DrlConfig {
        park: Some([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
        ..DrlConfig::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("park"));
}

#[test]
fn header_states_the_transit_height_or_its_absence() {
    let skills = [skill("a", &["g"], ProgramFrame::World)];
    let on = emit_module(&skills, &DrlConfig::default()).unwrap();
    assert!(on.contains("z >= 250.0000 mm"), "{on}");
    assert_eq!(on.matches("movel(").count(), 3);
    let off = DrlConfig {
        transit_height_mm: 0.0,
        ..DrlConfig::default()
    };
    let off = emit_module(&skills, &off).unwrap();
    assert!(off.contains("# Transit: none"), "{off}");
    assert_eq!(off.matches("movel(").count(), 1);
}

#[test]
fn the_header_states_the_plan_and_checksums_and_cannot_inject_code() {
    let skills = [skill("pick", &["g", "c"], ProgramFrame::Param(1))];
    let calls = [TaskCall {
        skill: "pick".into(),
        args: vec![Pose::identity(); 2],
    }];
    let config = DrlConfig::default();
    let header = TaskHeader {
        plan: "p.plan".into(),
        check: "every precondition holds".into(),
        steps: vec!["(pick gripper cube)".into()],
        inputs: vec![
            HeaderInput {
                role: "Scene".into(),
                file: "evil\nimport os\r.jsonl".into(),
                sha256: "ab".repeat(32),
            },
            HeaderInput {
                role: "Skills".into(),
                file: "skills.json".into(),
                sha256: "cd".repeat(32),
            },
        ],
        configuration: "recorded in skills.json".into(),
    };
    let plain = emit_task_program(&skills, &calls, &config).unwrap();
    let program = emit_task_program_with_header(&skills, &calls, &config, &header).unwrap();
    let (top, rest) = program.split_at(program.find("# Doosan DRL module").expect("module"));
    assert_eq!(rest, plain, "the header only comes before the program");
    assert_eq!(
        top,
        format!(
            "# Task program generated by semskill from a checked plan; do not edit: re-run\n\
                 #   `semskill program` to regenerate.\n\
                 # Plan: p.plan, 1 step(s):\n\
                 #    1 (pick gripper cube)\n\
                 # Checked: every precondition holds.\n\
                 # Scene: evil\\u{{a}}import os\\u{{d}}.jsonl, sha256 {}\n\
                 # Skills: skills.json, sha256 {}\n\
                 # Robot configuration: recorded in skills.json.\n\n",
            "ab".repeat(32),
            "cd".repeat(32)
        )
    );
    assert!(top.lines().all(|l| l.is_empty() || l.starts_with('#')));
    assert!(program.is_ascii());
    // Comments only: the interpreter runs it exactly as the program without the header.
    let mut with = crate::RecordingController::default();
    let mut without = crate::RecordingController::default();
    assert_eq!(
        interp::run(&program, &mut with).unwrap(),
        interp::run(&plain, &mut without).unwrap()
    );
}

#[test]
fn task_program_checks_calls() {
    let config = DrlConfig::default();
    let skills = [skill("pick", &["g", "c"], ProgramFrame::Param(1))];
    let call = |name: &str, n: usize| TaskCall {
        skill: name.to_string(),
        args: vec![Pose::identity(); n],
    };
    let text = emit_task_program(&skills, &[call("place", 2)], &config)
        .unwrap_err()
        .to_string();
    assert!(text.contains("task call 0 (`place`)"), "{text}");
    let text = emit_task_program(&skills, &[call("pick", 2), call("pick", 1)], &config)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("task call 1") && text.contains("1 argument(s)"),
        "{text}"
    );
    let program = emit_task_program(&skills, &[call("pick", 2)], &config).unwrap();
    assert!(program.ends_with(
        "pick(posx(0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000), \
             posx(0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000))\n"
    ));
}
