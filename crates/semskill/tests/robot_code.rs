//! End-to-end tests of the four robot languages through the real binary: `learn` and `program`
//! with `--target`, every program run through its language's interpreter against the DRL one,
//! the RAPID modules checked by rapidchecker (an independent checker, run as an external tool),
//! configurations a language cannot express refused before any file is written, each
//! language's `[target.NAME]` section reaching its code, and a study executed in every language.

mod common;

use common::{root, semskill, stderr, stdout, tools};
use robotcode::{Code, CodeFile, ControllerEvent, RecordingController, RobotConfig, Target};
use std::path::{Path, PathBuf};

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

fn example(name: &str) -> String {
    format!("examples/paper-cell/{name}")
}

fn learn(dir: &Path, target: Target) -> PathBuf {
    let out = dir.join(target.name());
    let run = semskill(
        &root(),
        &[
            "learn",
            &example("demonstrations.jsonl"),
            "--out",
            arg(&out),
            "--target",
            target.name(),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{target}: {}", stderr(&run));
    out
}

/// The tower plan of the README, planned with the DRL library's domain.
fn tower_plan(dir: &Path, learned: &Path) -> PathBuf {
    let problem = dir.join("problem.pddl");
    let plan = dir.join("tower.plan");
    let run = semskill(
        &root(),
        &[
            "problem",
            "--init",
            &example("scene-spread.jsonl"),
            "--goal",
            &example("scene-tower.jsonl"),
            "--domain",
            arg(learned),
            "-o",
            arg(&problem),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let run = semskill(
        &root(),
        &[
            "plan",
            arg(&learned.join("domain.pddl")),
            arg(&problem),
            "--plan-file",
            arg(&plan),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    plan
}

fn program(skills: &Path, plan: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "program",
        "--skills",
        arg(skills),
        "--plan",
        arg(plan),
        "--scene",
        "examples/paper-cell/scene-spread.jsonl",
        "-o",
        arg(out),
    ];
    args.extend_from_slice(extra);
    semskill(&root(), &args)
}

/// The files `target` wrote at `stem` (KRL: .src and .dat).
fn read_code(target: Target, stem: &Path) -> Code {
    Code {
        files: target
            .extensions()
            .iter()
            .map(|ext| CodeFile {
                extension: ext,
                text: std::fs::read_to_string(stem.with_extension(ext))
                    .unwrap_or_else(|e| panic!("{}.{ext}: {e}", stem.display())),
            })
            .collect(),
    }
}

fn run_code(target: Target, code: &Code) -> RecordingController {
    let mut robot = RecordingController::default();
    target
        .run(code, &RobotConfig::default().gripper, &mut robot)
        .unwrap_or_else(|e| panic!("{target}: the program does not run: {e}"));
    robot
}

#[test]
fn every_language_learns_and_programs_the_tower_and_moves_as_the_drl_program() {
    let dir = tempfile::tempdir().unwrap();
    let drl = learn(dir.path(), Target::Drl);
    let plan = tower_plan(dir.path(), &drl);
    let mut reference = None;
    for target in Target::ALL {
        let learned = learn(dir.path(), target);
        for ext in target.extensions() {
            assert!(learned.join(format!("skills.{ext}")).is_file(), "{target}");
        }
        let json = std::fs::read_to_string(learned.join("skills.json")).unwrap();
        assert_eq!(
            json.contains(&format!("\"target\": \"{target}\"")),
            target != Target::Drl,
            "{target}: skills.json records the language"
        );
        // The module defines and moves nothing.
        let module = read_code(target, &learned.join("skills"));
        assert!(run_code(target, &module).events.is_empty(), "{target}");
        // No --target: the language skills.json records.
        let stem = dir.path().join(format!("tower_{target}"));
        let out = stem.with_extension(target.extension());
        let run = program(&learned.join("skills.json"), &plan, &out, &[]);
        assert_eq!(run.status.code(), Some(0), "{target}: {}", stderr(&run));
        assert!(
            stdout(&run).contains("10 skill call(s)"),
            "{}",
            stdout(&run)
        );
        let code = read_code(target, &stem);
        assert!(code
            .main()
            .contains("(stack gripper_ cube_yellow cube_red)"));
        let robot = run_code(target, &code);
        let moves = robot.move_targets();
        assert_eq!(moves.len(), 50, "{target}: 10 calls of 5 moves each");
        match &reference {
            None => reference = Some(robot),
            Some(drl) => {
                for (i, (ours, theirs)) in moves.iter().zip(drl.move_targets()).enumerate() {
                    assert!(
                        geom::translation_distance(ours, &theirs) < 0.01e-3
                            && geom::rotation_angle_between(ours, &theirs) < 0.01f64.to_radians(),
                        "{target}: move {i} differs from DRL's"
                    );
                }
                let io = |r: &RecordingController| {
                    r.events
                        .iter()
                        .filter(|e| !matches!(e, ControllerEvent::Move { .. }))
                        .cloned()
                        .collect::<Vec<_>>()
                };
                assert_eq!(io(&robot), io(drl), "{target}: gripper I/O");
            }
        }
    }
    // The same program for a library recorded in another language, with --target.
    let out = dir.path().join("from_drl.mod");
    let run = program(
        &drl.join("skills.json"),
        &plan,
        &out,
        &["--target", "rapid"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("the ABB RAPID defaults: skills.json records a Doosan DRL configuration"),
        "{text}"
    );
}

fn rapidchecker(path: &Path) -> std::process::Output {
    std::process::Command::new(tools::python())
        .args(["-m", "rapidchecker", arg(path)])
        .output()
        .expect("the venv's python runs")
}

#[test]
fn the_rapid_modules_pass_rapidchecker() {
    let dir = tempfile::tempdir().unwrap();
    let drl = learn(dir.path(), Target::Drl);
    let plan = tower_plan(dir.path(), &drl);
    let learned = learn(dir.path(), Target::Rapid);
    let task = dir.path().join("tower.mod");
    let run = program(&learned.join("skills.json"), &plan, &task, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    for file in [learned.join("skills.mod"), task.clone()] {
        let check = rapidchecker(&file);
        assert_eq!(
            check.status.code(),
            Some(0),
            "{}: {}{}",
            file.display(),
            stdout(&check),
            stderr(&check)
        );
        assert!(stdout(&check).contains("No RAPID format errors found"));
    }
    // The checker does check: a statement without its `;` is refused.
    let text = std::fs::read_to_string(&task).unwrap();
    let broken = dir.path().join("broken.mod");
    std::fs::write(
        &broken,
        text.replacen("semskill_grip_close;", "semskill_grip_close", 1),
    )
    .unwrap();
    let check = rapidchecker(&broken);
    assert_eq!(check.status.code(), Some(1), "{}", stdout(&check));
}

#[test]
fn a_configuration_a_language_cannot_express_is_refused_before_any_file_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for (target, toml, field) in [
        (
            "urscript",
            "[target.urscript.gripper]\noutput = 3\n",
            "site.toml:2: target.urscript.gripper.output: URScript tool outputs",
        ),
        (
            "krl",
            "[target.krl.gripper]\ntool_output = false\noutput = 0\n",
            "site.toml:3: target.krl.gripper.output:",
        ),
        (
            "rapid",
            "[target.rapid]\nlinear_accel_mm_s2 = 50.0\n",
            "site.toml:2: target.rapid.linear_accel_mm_s2: RAPID's PathAccLim",
        ),
        (
            "drl",
            "[target.abb]\n",
            "site.toml:1: target.abb: unknown field",
        ),
    ] {
        let config = dir.path().join("site.toml");
        std::fs::write(&config, toml).unwrap();
        let out = dir.path().join(format!("out_{target}"));
        let run = semskill(
            dir.path(),
            &[
                "learn",
                arg(&root().join(example("demonstrations.jsonl"))),
                "--out",
                arg(&out),
                "--config",
                "site.toml",
                "--target",
                target,
            ],
        );
        assert_eq!(run.status.code(), Some(2), "{toml}");
        assert!(stderr(&run).contains(field), "{toml}: {}", stderr(&run));
        assert!(!out.exists(), "{toml}: nothing written");
    }
    let run = semskill(
        dir.path(),
        &["learn", "x.jsonl", "--out", "o", "--target", "abb"],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("unknown target `abb`; known: drl, urscript, rapid, krl"),
        "{}",
        stderr(&run)
    );
    // KRL writes a .src/.dat pair named as its first DEF: -o FILE.src, FILE a KRL name.
    let learned = learn(dir.path(), Target::Krl);
    let plan = tower_plan(dir.path(), &learn(dir.path(), Target::Drl));
    for (out, expected) in [
        ("task.krl", "a KRL program is FILE.src"),
        ("1task.src", "the KRL file name"),
        (
            "a_name_longer_than_twenty_four.src",
            "KUKA KRL allows at most 24",
        ),
    ] {
        let path = dir.path().join(out);
        let run = program(&learned.join("skills.json"), &plan, &path, &[]);
        assert_eq!(run.status.code(), Some(2), "{out}");
        assert!(stderr(&run).contains(expected), "{out}: {}", stderr(&run));
        assert!(
            !path.exists() && !path.with_extension("dat").exists(),
            "{out}"
        );
    }
}

#[test]
fn a_study_in_every_language_executes_every_plan_as_the_drl_study() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for target in ["drl", "urscript", "rapid", "krl"] {
        let out = dir.path().join(target);
        let run = semskill(
            dir.path(),
            &[
                "study",
                "--teachers",
                "2",
                "--out",
                arg(&out),
                "--target",
                target,
            ],
        );
        assert_eq!(run.status.code(), Some(0), "{target}: {}", stderr(&run));
        let text = stdout(&run);
        let table: String = text
            .lines()
            .take_while(|l| !l.starts_with("time:"))
            .collect::<Vec<_>>()
            .join("\n");
        // `executed: …, N of the N plans (100.0 %)`: every plan reached its goal.
        let executed = text
            .lines()
            .find(|l| l.starts_with("executed:"))
            .unwrap_or_else(|| panic!("{target}: {text}"));
        let counts: Vec<&str> = executed
            .split(", ")
            .nth(1)
            .and_then(|s| s.split(" plans").next())
            .map(|s| s.split(" of the ").collect())
            .unwrap_or_default();
        assert!(
            counts.len() == 2 && counts[0] == counts[1] && counts[0] != "0",
            "{target}: {executed}"
        );
        tables.push(table);
        // Each plan's program is written in the study's language (and executed from it).
        let extension = Target::from_name(target, "target").unwrap().extension();
        assert!(
            out.join(format!("teachers/2/skills.{extension}")).is_file(),
            "{target}"
        );
        if target != "krl" {
            assert!(
                out.join(format!("programs/2/1_2.{extension}")).is_file(),
                "{target}"
            );
        }
        if target == "krl" {
            assert!(out.join("teachers/2/skills.src").is_file());
            assert!(out.join("teachers/2/skills.dat").is_file());
            assert!(out.join("programs/2/plan_1_2.src").is_file());
            assert!(out.join("programs/2/plan_1_2.dat").is_file());
            let json = std::fs::read_to_string(out.join("teachers/2/skills.json")).unwrap();
            assert!(json.contains("\"target\": \"krl\""));
        }
    }
    for (target, table) in ["urscript", "rapid", "krl"].iter().zip(&tables[1..]) {
        assert_eq!(&tables[0], table, "{target}: the same report as DRL's");
    }
}

#[test]
fn every_command_with_a_target_offers_the_four_languages_in_its_help() {
    // The first complaint: `semskill learn --help` offered no target.
    for command in ["learn", "program", "study", "studio"] {
        let run = semskill(&root(), &[command, "--help"]);
        assert_eq!(run.status.code(), Some(0), "{command}: {}", stderr(&run));
        let help = stdout(&run);
        assert!(help.contains("--target <LANG>"), "{command}:\n{help}");
        for target in Target::ALL {
            assert!(
                help.contains(target.name()),
                "{command} --help: {target}\n{help}"
            );
        }
        assert!(help.contains("[target.NAME]"), "{command}:\n{help}");
    }
}

/// Every language's section of one configuration file, each with its own values, so that a
/// value reaching the wrong language shows.
const SECTIONS: &str = "\
[target.drl]
linear_speed_mm_s = 110.0
linear_accel_mm_s2 = 210.0
transit_height_mm = 260.0
park = [300.0, -400.0, 310.0, 0.0, 180.0, 0.0]
[target.drl.gripper]
tool_output = false
output = 3
settle_s = 0.31

[target.urscript]
linear_speed_mm_s = 120.0
linear_accel_mm_s2 = 220.0
transit_height_mm = 270.0
park = [300.0, -400.0, 320.0, 0.0, 180.0, 0.0]
[target.urscript.gripper]
tool_output = false
output = 4
settle_s = 0.32

[target.rapid]
linear_speed_mm_s = 130.0
linear_accel_mm_s2 = 230.0
transit_height_mm = 280.0
park = [300.0, -400.0, 330.0, 0.0, 180.0, 0.0]
[target.rapid.gripper]
tool_output = false
output = 5
settle_s = 0.33

[target.krl]
linear_speed_mm_s = 140.0
linear_accel_mm_s2 = 240.0
transit_height_mm = 290.0
park = [300.0, -400.0, 340.0, 0.0, 180.0, 0.0]
[target.krl.gripper]
tool_output = false
output = 6
settle_s = 0.34
";

#[test]
fn each_target_section_reaches_its_language_and_no_other() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("site.toml");
    std::fs::write(&config, SECTIONS).unwrap();
    let plan = tower_plan(dir.path(), &learn(dir.path(), Target::Drl));
    for (i, target) in Target::ALL.into_iter().enumerate() {
        let i = i as f64;
        let (speed, accel, transit, park_z, output, settle) = (
            0.110 + 0.010 * i,
            0.210 + 0.010 * i,
            260.0 + 10.0 * i,
            310.0 + 10.0 * i,
            3 + i as u8,
            0.31 + 0.01 * i,
        );
        let out = dir.path().join(format!("site_{target}"));
        let run = semskill(
            &root(),
            &[
                "learn",
                &example("demonstrations.jsonl"),
                "--out",
                arg(&out),
                "--config",
                arg(&config),
                "--target",
                target.name(),
            ],
        );
        assert_eq!(run.status.code(), Some(0), "{target}: {}", stderr(&run));
        // The transit height is written in the module's header, in each language's comment.
        let module = read_code(target, &out.join("skills"));
        let transit_line = match target {
            Target::Urscript => format!("{:.6} m", transit / 1000.0),
            _ => format!("{transit:.4} mm"),
        };
        assert!(
            module.main().contains(&transit_line),
            "{target}: no {transit_line}:\n{}",
            module.main()
        );
        // The program uses the section skills.json records; what it sends the robot is the
        // section's speeds, acceleration, park pose and wiring.
        let stem = dir.path().join(format!("site_tower_{target}"));
        let run = program(
            &out.join("skills.json"),
            &plan,
            &stem.with_extension(target.extension()),
            &[],
        );
        assert_eq!(run.status.code(), Some(0), "{target}: {}", stderr(&run));
        let code = read_code(target, &stem);
        let wiring = robotcode::GripperWiring {
            tool_output: false,
            output,
            ..RobotConfig::default().gripper
        };
        let mut robot = RecordingController::default();
        target
            .run(&code, &wiring, &mut robot)
            .unwrap_or_else(|e| panic!("{target}: {e}"));
        let park = geom::pose_from_posx([300.0, -400.0, park_z, 0.0, 180.0, 0.0]);
        let (mut parked, mut outputs, mut settles) = (0, 0, 0);
        for event in &robot.events {
            match event {
                ControllerEvent::Move {
                    world_from_tcp,
                    speed_m_per_s,
                    accel_m_per_s2,
                    ..
                } => {
                    assert!(
                        (speed_m_per_s - speed).abs() < 1e-9
                            && (accel_m_per_s2 - accel).abs() < 1e-9,
                        "{target}: a move at {speed_m_per_s} m/s, {accel_m_per_s2} m/s²"
                    );
                    if geom::translation_distance(world_from_tcp, &park) < 1e-6
                        && geom::rotation_angle_between(world_from_tcp, &park) < 1e-6
                    {
                        parked += 1;
                    }
                }
                ControllerEvent::Output { tool, index, .. } => {
                    assert!(!tool && *index == output, "{target}: {event:?}");
                    outputs += 1;
                }
                ControllerEvent::Wait(s) => {
                    if (s - settle).abs() < 1e-9 {
                        settles += 1;
                    }
                }
            }
        }
        assert_eq!(parked, 10, "{target}: parked after each of the 10 calls");
        assert!(
            outputs >= 10 && settles == outputs,
            "{target}: {outputs} outputs, {settles} settles"
        );
    }
}

#[test]
fn a_skill_name_too_long_for_the_language_is_refused_before_any_file_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let drl = learn(dir.path(), Target::Drl);
    let plan = tower_plan(dir.path(), &drl);
    let json = std::fs::read_to_string(drl.join("skills.json")).unwrap();
    let plan_text = std::fs::read_to_string(&plan).unwrap();
    assert!(json.contains("\"name\": \"stack\""), "{json}");
    // 29 characters: a RAPID name (at most 32), not a KRL one (at most 24); 33: neither.
    for (name, target, refused) in [
        ("stack_a_cube_onto_another_one", Target::Krl, true),
        ("stack_a_cube_onto_another_one", Target::Rapid, false),
        ("stack_a_cube_onto_another_cube_x", Target::Rapid, false),
        ("stack_a_cube_onto_another_cube_xy", Target::Rapid, true),
    ] {
        let work = tempfile::tempdir_in(dir.path()).unwrap();
        let skills = work.path().join("skills.json");
        std::fs::write(
            &skills,
            json.replace("\"name\": \"stack\"", &format!("\"name\": \"{name}\"")),
        )
        .unwrap();
        let renamed_plan = work.path().join("tower.plan");
        std::fs::write(
            &renamed_plan,
            plan_text.replace("(stack ", &format!("({name} ")),
        )
        .unwrap();
        let stem = work.path().join("tower");
        let out = stem.with_extension(target.extension());
        let run = program(&skills, &renamed_plan, &out, &["--target", target.name()]);
        if refused {
            assert_eq!(
                run.status.code(),
                Some(2),
                "{name} in {target}: {}",
                stdout(&run)
            );
            let message = stderr(&run);
            // The library's name, said against the library.
            assert!(
                message.contains(&format!("{}: skill name: {name:?}", skills.display()))
                    && message.contains(&format!("{} characters long", name.len()))
                    && message.contains(&format!("at most {}", target.max_name_len())),
                "{name} in {target}: {message}"
            );
            for ext in target.extensions() {
                assert!(
                    !stem.with_extension(ext).exists(),
                    "{name}: nothing written"
                );
            }
        } else {
            assert_eq!(
                run.status.code(),
                Some(0),
                "{name} in {target}: {}",
                stderr(&run)
            );
            assert!(
                std::fs::read_to_string(&out)
                    .unwrap()
                    .contains(&format!("PROC {name}(")),
                "{name}"
            );
        }
    }
}
