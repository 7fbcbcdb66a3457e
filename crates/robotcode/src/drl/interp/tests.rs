//! Tests of the strict DRL interpreter: accepted programs run, refused constructs are named.

use super::*;
use crate::controller::{ControllerEvent, RecordingController};

const PREAMBLE: &str = "set_velx(100, 30)\nset_accx(200, 60)\n";

fn run_ok(program: &str) -> (RunStats, RecordingController) {
    let mut recorder = RecordingController::default();
    match run(program, &mut recorder) {
        Ok(stats) => (stats, recorder),
        Err(err) => panic!("program failed: {err}\n{program}"),
    }
}

fn run_err(program: &str) -> String {
    let mut recorder = RecordingController::default();
    match run(program, &mut recorder) {
        Ok(_) => panic!("program accepted:\n{program}"),
        Err(err) => err.to_string(),
    }
}

fn close(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-9
        && a.rotation.angle_to(&b.rotation) < 1e-9
}

#[test]
fn world_moves_reach_the_controller_in_metres() {
    let program = format!("{PREAMBLE}movel(posx(400, 0, 300, 0, 180, 0), ref=DR_WORLD)\n");
    let (stats, recorder) = run_ok(&program);
    assert_eq!(stats.moves, 1);
    let ControllerEvent::Move {
        world_from_tcp,
        speed_m_per_s,
        angular_speed_rad_per_s,
        accel_m_per_s2,
    } = &recorder.events[0]
    else {
        panic!("{:?}", recorder.events);
    };
    let expected = pose_from_posx([400.0, 0.0, 300.0, 0.0, 180.0, 0.0]);
    assert!(close(world_from_tcp, &expected));
    assert!((world_from_tcp.translation.vector.x - 0.4).abs() < 1e-12);
    assert!((speed_m_per_s - 0.1).abs() < 1e-12);
    assert!((angular_speed_rad_per_s - 30f64.to_radians()).abs() < 1e-12);
    assert!((accel_m_per_s2 - 0.2).abs() < 1e-12);
}

#[test]
fn user_coordinates_compose_like_tv6_and_tv7() {
    // docs/robot-conventions.md §9 TV6: tool z points down with the relative b = 180.
    let program = format!(
        "{PREAMBLE}UC = set_user_cart_coord(posx(500, 100, 20, 90, 0, 0), ref=DR_WORLD)\n\
         movel(posx(0, 0, 200, 0, 180, 0), ref=UC)\n\
         overwrite_user_cart_coord(UC, posx(600, -200, 50, 45, 0, 0), ref=DR_WORLD)\n\
         movel(posx(28.2843, 0, 200, -10, 180, 0), ref=UC)\n"
    );
    let (stats, recorder) = run_ok(&program);
    assert_eq!(stats.user_coords_allocated, 1);
    assert_eq!(stats.user_coord_overwrites, 1);
    let targets = recorder.move_targets();
    assert!(close(
        &targets[0],
        &pose_from_posx([500.0, 100.0, 220.0, 90.0, 180.0, 0.0])
    ));
    let tool_z = targets[0].rotation * geom::nalgebra::Vector3::z();
    assert!((tool_z.z + 1.0).abs() < 1e-12);
    // TV7: ^wT_o·^oT_g = posx(620, −180, 250, 35, 180, 0).
    let expected = pose_from_posx([620.0, -180.0, 250.0, 35.0, 180.0, 0.0]);
    assert!((targets[1].translation.vector - expected.translation.vector).norm() < 1e-6);
    assert!(targets[1].rotation.angle_to(&expected.rotation) < 1e-9);
}

#[test]
fn functions_defaults_and_gripper_helpers() {
    let program = format!(
        "# a comment\n\n{PREAMBLE}GRIPPER_OUT = 1\n\
         def gripper_close(g=None):\n    set_tool_digital_output(GRIPPER_OUT, ON)\n    wait(0.5)\n\
         \n    # comment inside a body, odd indentation ok\n\
         def skill_a(g, c):\n    gripper_close()\n    gripper_close(g)\n    local = c\n\
         \x20   movel(local, ref=DR_BASE)\n    set_digital_output(16, OFF)\n    pass\n\
         skill_a(posx(1, 2, 3, 0, 0, 0), posx(400, 0, 300, 0, 180, 0))\n"
    );
    let (stats, recorder) = run_ok(&program);
    assert_eq!(stats.function_calls, 3);
    assert_eq!(stats.waits, 2);
    assert!((stats.wait_seconds - 1.0).abs() < 1e-12);
    assert_eq!(
        recorder.events[0],
        ControllerEvent::Output {
            tool: true,
            index: 1,
            on: true
        }
    );
    assert_eq!(recorder.events[1], ControllerEvent::Wait(0.5));
    assert_eq!(
        recorder.events.last(),
        Some(&ControllerEvent::Output {
            tool: false,
            index: 16,
            on: false
        })
    );
    assert!(close(
        &recorder.move_targets()[0],
        &pose_from_posx([400.0, 0.0, 300.0, 0.0, 180.0, 0.0])
    ));
}

#[test]
fn crlf_line_ends_are_accepted() {
    let program =
        "set_velx(100, 30)\r\nset_accx(200, 60)\r\nmovel(posx(1, 0, 0, 0, 0, 0), ref=DR_WORLD)\r\n";
    assert_eq!(run_ok(program).0.moves, 1);
}

#[test]
fn movel_without_preamble_fails_like_the_controller() {
    let text = run_err("movel(posx(400, 0, 300, 0, 180, 0), ref=DR_WORLD)\n");
    assert!(text.starts_with("1:1: Invalid value: vel 0.0"), "{text}");
    let text = run_err("set_velx(100, 30)\nmovel(posx(400, 0, 300, 0, 180, 0))\n");
    assert!(text.starts_with("2:1: Invalid value: acc 0.0"), "{text}");
    let text = run_err("set_velx(100, 0)\nset_accx(1, 1)\nmovel(posx(0, 0, 0, 0, 0, 0))\n");
    assert!(text.contains("Invalid value: vel 0.0"), "{text}");
    // An explicit speed overrides the missing preamble.
    let (_, recorder) = run_ok("movel(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD, v=50, a=100)\n");
    let ControllerEvent::Move { speed_m_per_s, .. } = recorder.events[0] else {
        panic!()
    };
    assert!((speed_m_per_s - 0.05).abs() < 1e-12);
}

#[test]
fn unknown_user_coordinate_is_an_error() {
    let text = run_err(&format!(
        "{PREAMBLE}movel(posx(0, 0, 0, 0, 0, 0), ref=101)\n"
    ));
    assert!(
        text.starts_with("3:35: unknown user coordinate id 101"),
        "{text}"
    );
    let text = run_err(&format!(
        "{PREAMBLE}UC = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)\n\
         overwrite_user_cart_coord(102, posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)\n"
    ));
    assert!(text.contains("unknown user coordinate id 102"), "{text}");
    let text = run_err(&format!(
        "{PREAMBLE}UC = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=UC2)\n"
    ));
    assert!(text.contains("name `UC2` is not defined"), "{text}");
}

#[test]
fn user_coordinate_ids_start_at_101_and_run_out_after_20() {
    let mut program = String::from(PREAMBLE);
    for _ in 0..MAX_USER_COORDS {
        program.push_str("UC = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)\n");
    }
    program.push_str(
        "movel(posx(0, 0, 0, 0, 0, 0), ref=120)\nmovel(posx(0, 0, 0, 0, 0, 0), ref=101)\n",
    );
    let (stats, _) = run_ok(&program);
    assert_eq!(stats.user_coords_allocated, MAX_USER_COORDS);
    program.push_str("UC = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)\n");
    let text = run_err(&program);
    assert!(text.contains("at most 20 user coordinates"), "{text}");
}

#[test]
fn a_leaking_skill_fails_when_called_often() {
    let mut program = format!(
        "{PREAMBLE}def leak(x):\n    uc = set_user_cart_coord(x, ref=DR_WORLD)\n    \
         movel(posx(0, 0, 100, 0, 180, 0), ref=uc)\n"
    );
    for _ in 0..21 {
        program.push_str("leak(posx(400, 0, 0, 0, 0, 0))\n");
    }
    let text = run_err(&program);
    assert!(
        text.starts_with("4:10: set_user_cart_coord: at most 20"),
        "{text}"
    );
}

#[test]
fn runtime_type_errors_name_the_argument() {
    for (body, message) in [
        (
            "movel(1, ref=DR_WORLD)",
            "the movel target must be a posx, got a number",
        ),
        (
            "set_tool_digital_output(1, 1)",
            "must be ON or OFF, got a number",
        ),
        (
            "set_tool_digital_output(7, ON)",
            "Invalid value: index 7 (flange outputs are 1..6)",
        ),
        ("set_digital_output(0, ON)", "Invalid value: index 0"),
        ("set_tool_digital_output(1.5, ON)", "must be an integer"),
        ("wait(-1)", "Invalid value: wait time -1.0"),
        ("wait(ON)", "wait time must be a number, got ON/OFF"),
        ("set_velx(-1, 30)", "Invalid value: set_velx -1.0"),
        (
            "posx(1, 2, 3, 4, 5, DR_WORLD)",
            "a posx component must be a number",
        ),
        (
            "set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=5)",
            "ref must be DR_BASE or DR_WORLD",
        ),
        (
            "movel(posx(0, 0, 0, 0, 0, 0), ref=ON)",
            "a user coordinate id must be a number",
        ),
        ("x = y", "name `y` is not defined"),
    ] {
        let text = run_err(&format!("{PREAMBLE}{body}\n"));
        assert!(
            text.starts_with("3:") && text.contains(message),
            "{body}: {text}"
        );
    }
}

#[test]
fn calls_before_def_and_recursion_fail() {
    let text = run_err("f()\ndef f():\n    pass\n");
    assert!(
        text.starts_with("1:1: function `f` is called before its def"),
        "{text}"
    );
    let text = run_err("def f():\n    f()\nf()\n");
    assert!(text.contains("nested deeper than"), "{text}");
}

#[test]
fn controller_errors_carry_the_line() {
    struct Refusing;
    impl Controller for Refusing {
        fn move_linear(&mut self, _: &Pose, _: f64, _: f64, _: f64) -> Result<(), ControllerError> {
            Err(ControllerError::Other("target out of reach".to_string()))
        }
        fn set_digital_output(&mut self, _: bool, _: u8, _: bool) -> Result<(), ControllerError> {
            Ok(())
        }
        fn wait(&mut self, _: f64) -> Result<(), ControllerError> {
            Ok(())
        }
    }
    let err = run(
        &format!("{PREAMBLE}\nmovel(posx(5000, 0, 0, 0, 0, 0), ref=DR_WORLD)\n"),
        &mut Refusing,
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "4:1: controller: target out of reach");
    assert_eq!(err.location(), Some((4, 1)));
    // The controller's report arrives typed, not flattened into text.
    assert!(
        matches!(&err, Error::Controller { error: ControllerError::Other(m), .. } if m == "target out of reach"),
        "{err:?}"
    );
}

/// Every construct outside the subset, with the position and wording of its refusal.
#[test]
fn refused_constructs_are_named() {
    let cases: &[(&str, &str)] = &[
        ("import os", "1:1: unsupported import statement `import`"),
        (
            "from math import pi",
            "1:1: unsupported import statement `from`",
        ),
        ("if x:", "1:1: unsupported if statement `if`"),
        ("else:", "1:1: unsupported if statement `else`"),
        ("while 1:", "1:1: unsupported while loop `while`"),
        ("for i in range(3):", "1:1: unsupported for loop `for`"),
        (
            "f = lambda: 0",
            "1:5: unsupported lambda expression `lambda`",
        ),
        ("return 1", "1:1: unsupported return statement `return`"),
        ("class A:", "1:1: unsupported class definition `class`"),
        ("try:", "1:1: unsupported try statement `try`"),
        ("with x:", "1:1: unsupported with statement `with`"),
        ("global x", "1:1: unsupported global declaration `global`"),
        ("x = True", "1:5: unsupported boolean literal `True`"),
        ("x = not y", "1:5: unsupported boolean operator `not`"),
        ("x = a.b", "1:6: unsupported attribute access `.`"),
        ("math.pi", "1:5: unsupported attribute access `.`"),
        ("tp_popup(1)", "1:1: unsupported function `tp_popup`"),
        ("print(1)", "1:1: unsupported function `print`"),
        ("x = \"a\"", "1:5: unsupported string literal"),
        ("x = 'a'", "1:5: unsupported string literal"),
        ("x = f\"{a}\"", "1:5: unsupported f-string"),
        ("x = rb'a'", "1:5: unsupported string literal"),
        ("x = a @ b", "1:7: unsupported operator `@`"),
        ("@decorator", "1:1: unsupported decorator `@`"),
        ("x = 1 + 2", "1:7: unsupported operator `+`"),
        ("x = 1 - 2", "1:7: unsupported operator `-`"),
        (
            "x = -y",
            "1:5: unsupported unary `-` on something other than a number",
        ),
        ("x = 2 * 3", "1:7: unsupported operator `*`"),
        ("x += 1", "1:3: unsupported augmented assignment `+=`"),
        ("x -= 1", "1:3: unsupported augmented assignment `-=`"),
        ("x = [1, 2]", "1:5: unsupported list or subscript `[`"),
        ("x = {}", "1:5: unsupported dict or set literal `{`"),
        (
            "x = (1)",
            "1:5: unsupported parenthesised expression or tuple `(`",
        ),
        ("x, y = 1, 2", "1:2: unsupported tuple `,`"),
        ("x = y = 1", "1:7: unsupported chained assignment `=`"),
        ("x = 1 if y else 2", "1:7: unsupported if statement `if`"),
        ("x == 1", "1:3: unsupported comparison operator `==`"),
        ("(x := 1)", "1:4: unsupported assignment expression `:=`"),
        ("x = 1; y = 2", "1:6: unsupported statement separator `;`"),
        ("x = 1e3", "1:5: unsupported number literal `1e3`"),
        ("x = 0x10", "1:5: unsupported number literal `0x10`"),
        (
            "x = .5",
            "1:5: unsupported number literal without a leading digit",
        ),
        ("x = 1.", "1:5: unsupported number literal `1.`"),
        (
            "movel(posx(0, 0, 0, 0, 0, 0),\n    ref=DR_WORLD)",
            "1:30: unsupported multi-line expression",
        ),
        ("x = \\", "1:5: unsupported line continuation `\\`"),
        ("x = caf\u{e9}", "1:8: unsupported non-ASCII character"),
        ("\tx = 1", "1:1: unsupported tab indentation"),
        ("x = 1\t", "1:6: unsupported tab character"),
        ("x", "1:1: unsupported expression statement (not a call)"),
        ("1", "1:1: unsupported expression statement (not a call)"),
        (
            "def f(x=1):\n    pass",
            "1:9: unsupported parameter default other than `None`",
        ),
        (
            "def f(x: int):\n    pass",
            "1:8: unsupported parameter annotation `:`",
        ),
        (
            "def f() -> int:\n    pass",
            "1:9: unsupported return annotation `->`",
        ),
        (
            "def f(): pass",
            "1:10: unsupported statement on the same line as `def`",
        ),
        ("def f(*a):\n    pass", "1:7: unsupported operator `*`"),
        (
            "def f():\n    def g():\n        pass",
            "2:5: unsupported nested def",
        ),
        (
            "def f():\n    pass\nf(x=1)",
            "3:3: unsupported keyword argument `x=` to defined function `f`",
        ),
        (
            "movel(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD, radius=5)",
            "1:45: unsupported argument `radius=` of movel",
        ),
        (
            "movel(posx(0, 0, 0, 0, 0, 0), 100, 200)",
            "1:1: unsupported movel with positional speed arguments",
        ),
        (
            "set_user_cart_coord(a, b, c, d, ref=DR_WORLD)",
            "1:1: unsupported set_user_cart_coord from points or axis vectors",
        ),
        (
            "set_tool_digital_output(-1)",
            "1:1: unsupported set_tool_digital_output shorthand with one argument",
        ),
        (
            "x = posx",
            "1:5: unsupported function `posx` used as a value",
        ),
        (
            "x = posx(1, 2, 3, 4, 5, 6)(1)",
            "1:27: unsupported call of a call result `(`",
        ),
        (
            "def f(a):\n    a(1)",
            "2:5: unsupported call of the variable `a`",
        ),
        ("x = 1 # ok\ny = \"#\"", "2:5: unsupported string literal"),
        (
            "posx(1, 2)",
            "1:1: unsupported posx with 2 positional argument(s) (the subset passes 6)",
        ),
        (
            "set_velx(100)",
            "1:1: unsupported set_velx with 1 positional argument(s)",
        ),
    ];
    for (program, expected) in cases {
        let text = run_err(&format!("{program}\n"));
        assert!(
            text.starts_with(expected),
            "{program:?}\n  got:      {text}\n  expected: {expected}"
        );
    }
}

#[test]
fn syntax_errors_are_located() {
    let cases: &[(&str, &str)] = &[
        ("  x = 1", "1:3: syntax error: indentation of 2 spaces"),
        ("    x = 1", "1:5: syntax error: unexpected indentation"),
        (
            "def f():\n        pass",
            "2:9: syntax error: indentation of 8 spaces",
        ),
        (
            "def f():\nx = 1",
            "1:1: syntax error: expected an indented block after `def f`",
        ),
        (
            "def f():",
            "1:1: syntax error: expected an indented block after `def f`",
        ),
        (
            "def f():\n    pass\ndef f():\n    pass",
            "3:1: syntax error: function `f` defined twice",
        ),
        (
            "ON = 1",
            "1:1: syntax error: cannot assign to built-in name `ON`",
        ),
        (
            "posx = 1",
            "1:1: syntax error: cannot assign to built-in name `posx`",
        ),
        (
            "def movel():\n    pass",
            "1:5: syntax error: cannot define built-in name `movel`",
        ),
        (
            "def f(a, a):\n    pass",
            "1:10: syntax error: duplicate parameter `a`",
        ),
        (
            "def f(a=None, b):\n    pass",
            "1:15: syntax error: parameter without a default follows",
        ),
        (
            "def f(a):\n    pass\nf()",
            "3:1: syntax error: `f` takes 1 argument(s), 0 given",
        ),
        (
            "def f(a, b=None):\n    pass\nf(1, 2, 3)",
            "3:1: syntax error: `f` takes 1 to 2 argument(s), 3 given",
        ),
        ("wait(t=1)", "1:6: unsupported argument `t=` of wait"),
        (
            "movel(ref=DR_WORLD, posx(0, 0, 0, 0, 0, 0))",
            "1:21: syntax error: positional argument follows keyword argument",
        ),
        (
            "movel(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD, ref=DR_BASE)",
            "1:45: syntax error: keyword argument `ref` repeated",
        ),
        ("x = 007", "1:5: syntax error: leading zeros"),
        ("x = 1 2", "1:7: syntax error: unexpected a number"),
        (
            "def f():\n    pass\nf = 1",
            "3:1: syntax error: cannot assign to function `f`",
        ),
    ];
    for (program, expected) in cases {
        let text = run_err(&format!("{program}\n"));
        assert!(
            text.starts_with(expected),
            "{program:?}\n  got:      {text}\n  expected: {expected}"
        );
    }
}

#[test]
fn nothing_runs_when_a_later_line_is_refused() {
    let mut recorder = RecordingController::default();
    let program = format!("{PREAMBLE}movel(posx(0, 0, 0, 0, 0, 0))\nimport os\n");
    assert!(run(&program, &mut recorder).is_err());
    assert!(recorder.events.is_empty());
}

#[test]
fn a_parameter_may_share_a_function_name() {
    let program = format!(
        "{PREAMBLE}def cube(g=None):\n    pass\ndef pick(cube):\n    movel(cube, ref=DR_WORLD)\n\
         pick(posx(1, 2, 3, 0, 0, 0))\n"
    );
    assert_eq!(run_ok(&program).0.moves, 1);
}

#[test]
fn huge_or_hostile_input_does_not_panic() {
    let huge = format!("x = {}", "9".repeat(400));
    for program in [
        huge.as_str(),
        "movel(",
        "movel(posx(",
        "def",
        "def (",
        "def f(",
        "def f(a",
        "def f(a=",
        "def f(a,",
        "def f()",
        "=",
        "x =",
        ")",
        "\u{0}",
        "x = -",
        "f(a=)",
        "\u{feff}x = 1",
    ] {
        let mut recorder = RecordingController::default();
        assert!(run(program, &mut recorder).is_err(), "{program:?}");
    }
}

/// Fragments a hostile or broken program is made of.
const FRAGMENTS: &[&str] = &[
    "def ",
    "f",
    "(",
    ")",
    ",",
    "=",
    ":",
    "-",
    "1",
    "0.5",
    "posx",
    "movel",
    "ref",
    "DR_WORLD",
    "ON",
    "None",
    "wait",
    "set_velx",
    "set_user_cart_coord",
    "overwrite_user_cart_coord",
    "set_tool_digital_output",
    "\n",
    "\n    ",
    " ",
    "#",
    "\"",
    "'",
    ".",
    "[",
    "@",
    "\t",
    "\r\n",
    "import",
    "if",
    "x",
    "g",
    "101",
    "9999999",
    "\u{e9}",
    "pass",
];

proptest::proptest! {
    #[test]
    fn arbitrary_programs_never_panic(picks in proptest::collection::vec(0..FRAGMENTS.len(), 0..60)) {
        let program: String = picks.iter().map(|&i| FRAGMENTS[i]).collect();
        let mut recorder = RecordingController::default();
        let _ = run(&program, &mut recorder);
    }

    #[test]
    fn arbitrary_bytes_never_panic(text in "\\PC{0,200}") {
        let mut recorder = RecordingController::default();
        let _ = run(&text, &mut recorder);
    }

    #[test]
    fn every_valid_configuration_emits_a_runnable_module(
        tool in proptest::bool::ANY,
        output in 1u8..=6,
        open_offset in 1u8..=5,
        close_when_on in proptest::bool::ANY,
        bistable in proptest::bool::ANY,
        settle in 0.0..2.0f64,
        pulse in 0.01..1.0f64,
        speed in 1.0..1000.0f64,
    ) {
        let mut config = crate::drl::DrlConfig::default();
        config.gripper.tool_output = tool;
        config.gripper.output = output;
        config.gripper.open_output = (output - 1 + open_offset) % 6 + 1;
        config.gripper.close_when_on = close_when_on;
        config.gripper.valve = if bistable { crate::Valve::Bistable } else { crate::Valve::Monostable };
        config.gripper.settle_s = settle;
        config.gripper.pulse_s = pulse;
        config.linear_speed_mm_s = speed;
        let skill = crate::ir::SkillProgram {
            name: "pick".into(),
            params: vec!["g".into(), "c".into()],
            frame: crate::ir::ProgramFrame::Param(1),
            gripper_closed_at_start: false,
            waypoints: vec![crate::ir::ProgramWaypoint {
                frame_from_tcp: Pose::translation(0.0, 0.0, 0.1),
                closed: true,
            }],
        };
        let call = crate::ir::TaskCall { skill: "pick".into(), args: vec![Pose::identity(); 2] };
        let program = crate::drl::emit_task_program(&[skill], &[call], &config).unwrap();
        let (_, recorder) = run_ok(&program);
        // Closing drives the close output to the active level at some point.
        let active = close_when_on;
        let closes = recorder.events.iter().any(|e| matches!(e,
            ControllerEvent::Output { tool: t, index, on } if *t == tool && *index == output && *on == active));
        proptest::prop_assert!(closes, "{:?}", recorder.events);
    }
}
