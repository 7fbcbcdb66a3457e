//! Golden tests of every backend: the exact text of a module and a task program.
//!
//! `UPDATE_GOLDEN=1 cargo test -p robotcode --test golden` rewrites the files in
//! `tests/golden/`; otherwise a mismatch fails with a line diff. Every golden is also run
//! through the strict interpreter, so the checked-in text is known to execute.

use std::path::PathBuf;

use geom::{pose_from_posx, Pose};
use robotcode::drl::{emit_module, emit_task_program, interp, DrlConfig};
use robotcode::Valve;
use robotcode::{
    ControllerEvent, ProgramFrame, ProgramWaypoint, RecordingController, RobotConfig, SkillProgram,
    Target, TaskCall,
};

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("golden")
        .join(name)
}

/// Lines of `expected` and `actual` that differ, `-` expected / `+` actual, with line numbers.
fn line_diff(expected: &str, actual: &str) -> String {
    let e: Vec<&str> = expected.lines().collect();
    let a: Vec<&str> = actual.lines().collect();
    let mut out = String::new();
    for i in 0..e.len().max(a.len()) {
        let (le, la) = (e.get(i), a.get(i));
        if le != la {
            if let Some(l) = le {
                out.push_str(&format!("{:>4} - {l}\n", i + 1));
            }
            if let Some(l) = la {
                out.push_str(&format!("{:>4} + {l}\n", i + 1));
            }
        }
    }
    out
}

fn check_golden(name: &str, actual: &str) {
    let path = golden_path(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().expect("golden dir")).expect("create golden dir");
        std::fs::write(&path, actual).expect("write golden");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with UPDATE_GOLDEN=1 to create it)",
            path.display()
        )
    });
    if expected != actual {
        panic!(
            "{} differs from the generated text (UPDATE_GOLDEN=1 rewrites it):\n{}",
            path.display(),
            line_diff(&expected, actual)
        );
    }
}

fn posx(p: [f64; 6]) -> Pose {
    pose_from_posx(p)
}

fn waypoint(p: [f64; 6], closed: bool) -> ProgramWaypoint {
    ProgramWaypoint {
        frame_from_tcp: posx(p),
        closed,
    }
}

/// A stack-like skill: held cube `c` released on `s`, waypoints in the frame of `s`, tool down.
fn stack_skill() -> SkillProgram {
    SkillProgram {
        name: "stack".into(),
        params: vec!["g".into(), "c".into(), "s".into()],
        frame: ProgramFrame::Param(2),
        gripper_closed_at_start: true,
        waypoints: vec![
            waypoint([0.0, 0.0, 200.0, 0.0, 180.0, 12.5], true),
            waypoint([1.25, -0.5, 75.0, 0.0, 180.0, 12.5], true),
            waypoint([1.25, -0.5, 76.0, 0.0, 180.0, 12.5], false),
            waypoint([0.0, 0.0, 200.0, 0.0, 180.0, 0.0], false),
        ],
    }
}

/// A pick skill in the frame of the picked cube.
fn pick_skill() -> SkillProgram {
    SkillProgram {
        name: "pick".into(),
        params: vec!["g".into(), "c".into(), "s".into()],
        frame: ProgramFrame::Param(1),
        gripper_closed_at_start: false,
        waypoints: vec![
            waypoint([0.0, 0.0, 150.0, 0.0, 180.0, -90.0], false),
            waypoint([0.0, 0.0, 25.0, 0.0, 180.0, -90.0], true),
            waypoint([0.0, 0.0, 150.0, 0.0, 180.0, -90.0], true),
        ],
    }
}

/// A place skill in the world frame, with a generic (non-gimbal) orientation.
fn place_world_skill() -> SkillProgram {
    SkillProgram {
        name: "place".into(),
        params: vec!["g".into(), "c".into(), "p".into()],
        frame: ProgramFrame::World,
        gripper_closed_at_start: true,
        waypoints: vec![
            waypoint([450.0, -120.0, 300.0, 30.0, 170.0, -45.0], true),
            waypoint([450.0, -120.0, 130.0, 30.0, 170.0, -45.0], false),
            waypoint([450.0, -120.0, 300.0, 0.0, 180.0, 0.0], false),
        ],
    }
}

fn run_through_interpreter(program: &str) -> RecordingController {
    let mut recorder = RecordingController::default();
    if let Err(err) = interp::run(program, &mut recorder) {
        panic!("golden program does not run: {err}\n{program}");
    }
    recorder
}

#[test]
fn golden_param_frame_module() {
    let module = emit_module(&[stack_skill()], &DrlConfig::default()).expect("emit");
    check_golden("stack_param_frame.drl", &module);
    // Defining functions moves nothing.
    assert!(run_through_interpreter(&module).move_targets().is_empty());
}

#[test]
fn golden_world_frame_module() {
    let module = emit_module(&[place_world_skill()], &DrlConfig::default()).expect("emit");
    assert!(!module.contains("user_cart_coord"));
    check_golden("place_world_frame.drl", &module);
    run_through_interpreter(&module);
}

#[test]
fn golden_task_program_bistable_box_outputs() {
    let mut config = DrlConfig::default();
    config.gripper.tool_output = false;
    config.gripper.output = 9;
    config.gripper.open_output = 10;
    config.gripper.valve = Valve::Bistable;
    config.gripper.pulse_s = 0.15;
    config.gripper.settle_s = 0.4;
    config.linear_speed_mm_s = 250.0;
    let skills = [pick_skill(), stack_skill(), place_world_skill()];
    let gripper = posx([400.0, 0.0, 400.0, 0.0, 180.0, 0.0]);
    let cube = posx([500.0, 150.0, 25.0, 37.0, 0.0, 0.0]);
    let spot = posx([500.0, 150.0, 0.0, 0.0, 0.0, 0.0]);
    let other = posx([350.0, -200.0, 25.0, -15.0, 0.0, 0.0]);
    let calls = [
        TaskCall {
            skill: "pick".into(),
            args: vec![gripper, cube, spot],
        },
        TaskCall {
            skill: "stack".into(),
            args: vec![gripper, cube, other],
        },
    ];
    let program = emit_task_program(&skills, &calls, &config).expect("emit");
    check_golden("task_program.drl", &program);
    let recorder = run_through_interpreter(&program);
    // pick: transit + 3 + transit; stack: transit + 4 + transit.
    assert_eq!(recorder.move_targets().len(), 11);
}

/// The task program of every other backend: its module and a two-call task program with a
/// park pose, both goldens, both run through the backend's interpreter.
fn golden_target(target: Target, config: &RobotConfig) {
    let mut place = place_world_skill();
    place.params[2] = "target".into();
    let skills = [pick_skill(), stack_skill(), place];
    let gripper = posx([400.0, 0.0, 400.0, 0.0, 180.0, 0.0]);
    let cube = posx([500.0, 150.0, 25.0, 37.0, 0.0, 0.0]);
    let other = posx([350.0, -200.0, 25.0, -15.0, 0.0, 0.0]);
    let calls = [
        TaskCall {
            skill: "pick".into(),
            args: vec![gripper, cube, other],
        },
        TaskCall {
            skill: "stack".into(),
            args: vec![gripper, cube, other],
        },
    ];
    let module = target
        .emit_module(&skills, config, "skills")
        .expect("emit module");
    let program = target
        .emit_task_program(&skills, &calls, config, None, "task_program")
        .expect("emit task program");
    for (code, stem) in [(&module, "skills"), (&program, "task_program")] {
        for file in &code.files {
            check_golden(&format!("{stem}.{}", file.extension), &file.text);
            assert!(file.text.is_ascii() && !file.text.contains('\r'));
        }
    }
    let mut recorder = RecordingController::default();
    target
        .run(&module, &config.gripper, &mut recorder)
        .unwrap_or_else(|e| panic!("{target} module does not run: {e}"));
    assert!(recorder.events.is_empty(), "a module only defines");
    target
        .run(&program, &config.gripper, &mut recorder)
        .unwrap_or_else(|e| panic!("{target} task program does not run: {e}"));
    // pick: transit + 3 + transit; stack: transit + 4 + transit; a park move after each.
    assert_eq!(recorder.move_targets().len(), 13, "{target}");
    // The same moves as the DRL program of the same calls.
    let drl = Target::Drl
        .emit_task_program(&skills, &calls, config, None, "task_program")
        .expect("emit DRL");
    let mut reference = RecordingController::default();
    Target::Drl
        .run(&drl, &config.gripper, &mut reference)
        .expect("DRL runs");
    for (ours, theirs) in recorder.move_targets().iter().zip(reference.move_targets()) {
        assert!(geom::translation_distance(ours, &theirs) < 1e-5, "{target}");
        assert!(
            geom::rotation_angle_between(ours, &theirs) < 1e-5,
            "{target}"
        );
    }
    let outputs = |r: &RecordingController| {
        r.events
            .iter()
            .filter(|e| !matches!(e, ControllerEvent::Move { .. }))
            .cloned()
            .collect::<Vec<_>>()
    };
    assert_eq!(outputs(&recorder), outputs(&reference), "{target}");
}

fn park_config() -> RobotConfig {
    RobotConfig {
        park: Some([300.0, -400.0, 300.0, 0.0, 180.0, 0.0]),
        ..RobotConfig::default()
    }
}

#[test]
fn golden_urscript() {
    golden_target(Target::Urscript, &park_config());
}

#[test]
fn golden_rapid() {
    golden_target(Target::Rapid, &park_config());
}

#[test]
fn golden_krl() {
    let mut config = park_config();
    // A bistable valve on the cabinet, so KRL's two-output helpers are in a golden too.
    config.gripper.tool_output = false;
    config.gripper.valve = Valve::Bistable;
    config.gripper.output = 9;
    config.gripper.open_output = 10;
    golden_target(Target::Krl, &config);
}

/// The code blocks of docs/robot-code.md tagged `lang`, as lists of lines.
fn doc_examples(doc: &str, lang: &str) -> Vec<Vec<String>> {
    let fence = format!("```{lang}\n");
    doc.split(fence.as_str())
        .skip(1)
        .map(|rest| {
            rest.split("```")
                .next()
                .unwrap_or("")
                .lines()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

#[test]
fn the_examples_in_docs_robot_code_are_the_backends_own_lines() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/robot-code.md"),
    )
    .expect("docs/robot-code.md");
    for (lang, golden) in [
        ("drl", "stack_param_frame.drl"),
        ("urscript", "skills.script"),
        ("rapid", "skills.mod"),
        ("krl", "skills.src"),
    ] {
        let examples = doc_examples(&doc, lang);
        assert_eq!(
            examples.len(),
            1,
            "one {lang} example in docs/robot-code.md"
        );
        let text = std::fs::read_to_string(golden_path(golden)).expect("golden");
        let lines: Vec<&str> = text.lines().collect();
        // In the golden's order, `…` standing for lines left out.
        let mut at = 0;
        for line in examples[0].iter().filter(|l| l.trim() != "…") {
            match lines[at..].iter().position(|l| l == line) {
                Some(i) => at += i + 1,
                None => panic!("{lang}: `{line}` is not a line of {golden} (in this order)"),
            }
        }
    }
    // The .dat line the KRL section quotes.
    let dat = std::fs::read_to_string(golden_path("skills.dat")).expect("golden");
    let quoted = "DECL E6POS SEMSKILL_W1_1={X 0.0000, Y 0.0000, Z 250.0000, A -90.0000,\nB 0.0000, C -180.0000}";
    assert!(doc.contains(quoted), "docs/robot-code.md quotes skills.dat");
    assert!(dat.contains(&quoted.replace('\n', " ")), "skills.dat");
}
