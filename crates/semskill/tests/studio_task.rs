//! End-to-end tests of the studio's task page endpoints through the real binary: a goal
//! arrangement planned against the library learned from the teach recording, run in the
//! simulated cell with every step's effects checked; no plan explained in the CLI's words;
//! bad requests refused with the field named; the task program byte-identical to `semskill
//! program`'s for the same files; `--target urscript` learning what `learn --target urscript`
//! learns; and in a headless Chromium, a run whose stack does not stack shown red at that
//! step, with the effect not observed, no later step passed, and the view left on the cube
//! where the run left it, not on the goal.

mod common;

use serde_json::{json, Value};
use std::net::SocketAddr;
use std::path::Path;

use common::browser::{serve as serve_with, wait_for, Browser, Running};

/// A workspace whose teach recording is the paper-cell example's demonstrations.
fn taught_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        common::root().join("examples/paper-cell/demonstrations.jsonl"),
        dir.path().join("teach.jsonl"),
    )
    .unwrap();
    dir
}

fn serve(dir: &Path) -> (Running, SocketAddr) {
    serve_with(dir, &[])
}

/// One request; the reply's status and its body as JSON (`null` when it is not JSON).
fn http(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> (u16, Value) {
    let (status, reply) = common::browser::http(addr, method, path, body);
    (
        status,
        serde_json::from_slice(&reply).unwrap_or(Value::Null),
    )
}

fn post(addr: SocketAddr, path: &str, body: &Value) -> (u16, Value) {
    http(addr, "POST", path, body.to_string().as_bytes())
}

#[test]
fn a_goal_is_planned_run_and_checked_and_no_plan_is_explained() {
    let dir = taught_folder();
    let (_server, addr) = serve(dir.path());

    let (status, initial) = http(addr, "GET", "/api/task/initial", b"");
    assert_eq!(status, 200, "{initial}");
    let init = initial["placements"].clone();
    let placed = init.as_array().unwrap();
    assert!(placed.len() >= 2, "{init}");
    // The goal: the first object stacked onto the second where it stands.
    let (a, b) = (&placed[0]["object"], &placed[1]["object"]);
    let mut goal: Vec<Value> = placed.clone();
    goal[0] = json!({ "object": a, "on": b });

    let (status, planned) = post(
        addr,
        "/api/task/plan",
        &json!({ "init": init, "goal": goal }),
    );
    assert_eq!(status, 200, "{planned}");
    assert_eq!(planned["status"], "solved", "{planned}");
    let steps = planned["steps"].as_array().unwrap();
    assert!(!steps.is_empty(), "{planned}");
    let stack = format!(
        "is_stacked_on {} {}",
        a.as_str().unwrap(),
        b.as_str().unwrap()
    );
    assert!(
        planned["problem"].as_str().unwrap().contains(&stack),
        "{planned}"
    );

    let (status, ran) = post(
        addr,
        "/api/task/run",
        &json!({ "init": init, "goal": goal }),
    );
    assert_eq!(status, 200, "{ran}");
    assert_eq!(ran["reached"], true, "{ran}");
    let checks = ran["checks"].as_array().unwrap();
    assert_eq!(checks.len(), steps.len(), "{ran}");
    assert!(checks.iter().all(|c| c == "ok"), "{ran}");
    // The replay: the run's camera frames, the gripper and every object in each.
    let replay = ran["replay"].as_array().unwrap();
    assert!(replay.len() > 10, "{}", replay.len());
    let times: Vec<f64> = replay.iter().map(|f| f["t"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "in order");
    assert_eq!(
        replay.last().unwrap()["objects"].as_array().unwrap().len(),
        placed.len()
    );
    assert!(
        ran["final"]
            .to_string()
            .contains(&format!("{{\"object\":{a},\"on\":{b}}}")),
        "{ran}"
    );

    // The task program, as `semskill program` writes it from the files the studio wrote.
    let (status, made) = post(
        addr,
        "/api/task/program",
        &json!({ "init": init, "goal": goal }),
    );
    assert_eq!(status, 200, "{made}");
    assert_eq!(made["program_file"], "semskill_task.drl", "{made}");
    assert_same_program(dir.path(), &made, "semskill_task.drl", &[]);
    // The scenes it wrote read back as the arrangements asked for.
    let (status, scene) = http(addr, "GET", "/api/task/scene?path=task/goal.jsonl", b"");
    assert_eq!(status, 200, "{scene}");
    let mut asked = goal.clone();
    asked.sort_by_key(|p| p["object"].to_string());
    let mut read = scene["placements"].as_array().unwrap().clone();
    read.sort_by_key(|p| p["object"].to_string());
    assert_eq!(read, asked, "{scene}");
    let (status, current) = http(addr, "GET", "/api/task/current", b"");
    assert_eq!(status, 200, "{current}");
    assert_eq!(
        current["placements"], init,
        "the teach cell starts as the cell's initial"
    );
    let (status, refused) = http(addr, "GET", "/api/task/scene?path=../x.jsonl", b"");
    assert_eq!(status, 404, "{refused}");
    let (status, refused) = http(addr, "GET", "/api/task/scene?path=teach.jsonl", b"");
    assert_eq!(
        status, 400,
        "a recording of many frames is no scene: {refused}"
    );
    assert!(
        refused["error"].as_str().unwrap().contains("teach.jsonl"),
        "{refused}"
    );

    // Without the skills that stack, no plan: the explanation and what to demonstrate.
    let (_, state) = http(addr, "GET", "/api/state", b"");
    for skill in state["learned"]["skills"].as_array().unwrap() {
        let name = skill["name"].as_str().unwrap();
        if name.starts_with("stack") {
            let (status, reply) = post(addr, "/api/teach/delete", &json!({ "name": name }));
            assert_eq!(status, 200, "{reply}");
        }
    }
    let (status, unsolved) = post(
        addr,
        "/api/task/plan",
        &json!({ "init": init, "goal": goal }),
    );
    assert_eq!(status, 200, "{unsolved}");
    assert_eq!(unsolved["status"], "unsolvable", "{unsolved}");
    assert!(
        unsolved["explanation"]
            .as_str()
            .unwrap()
            .contains("is_stacked_on"),
        "{unsolved}"
    );
    assert!(
        unsolved["need"].as_str().unwrap().contains("stack"),
        "{unsolved}"
    );

    // Bad requests: the field named, nothing planned.
    for (body, says) in [
        (json!({ "init": init }), "goal"),
        (
            json!({ "init": init, "goal": [{ "object": "cube_nope", "on": "spot_a" }] }),
            "cube_nope",
        ),
        (
            json!({ "init": init, "goal": [{ "object": a, "on": "the_floor" }] }),
            "the_floor",
        ),
    ] {
        let (status, reply) = post(addr, "/api/task/plan", &body);
        assert_eq!(status, 400, "{reply}");
        assert!(reply["error"].as_str().unwrap().contains(says), "{reply}");
    }
    let (status, _) = http(addr, "POST", "/api/task/run", b"{not json");
    assert_eq!(status, 400);
}

/// `semskill program` run in `dir` on the files the studio wrote under `dir/task/` gives the
/// bytes the studio wrote and answered.
fn assert_same_program(dir: &Path, made: &Value, program: &str, extra: &[&str]) {
    let files: Vec<&str> = made["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    for f in [
        "task/scene.jsonl",
        "task/goal.jsonl",
        "task/plan.txt",
        &format!("task/{program}"),
    ] {
        assert!(files.contains(&f), "{f} not in {files:?}");
    }
    let out = dir.join("cli");
    std::fs::create_dir_all(&out).unwrap();
    let written = out.join(program);
    let mut args = vec![
        "program",
        "--skills",
        "skills.json",
        "--plan",
        "task/plan.txt",
        "--scene",
        "task/scene.jsonl",
        "--goal",
        "task/goal.jsonl",
        "-o",
        written.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let cli = common::semskill(dir, &args);
    assert!(cli.status.success(), "{}", common::stderr(&cli));
    let studio = std::fs::read(dir.join("task").join(program)).unwrap();
    let by_cli = std::fs::read(&written).unwrap();
    assert!(
        studio == by_cli,
        "the studio's task program differs from semskill program's:\n{}\n---\n{}",
        String::from_utf8_lossy(&studio),
        String::from_utf8_lossy(&by_cli)
    );
    assert_eq!(
        made["program"].as_str().unwrap().as_bytes(),
        by_cli.as_slice()
    );
}

#[test]
fn with_target_urscript_the_studio_learns_and_programs_as_the_cli_does() {
    let dir = taught_folder();
    let (_server, addr) = serve_with(dir.path(), &["--target", "urscript"]);
    // A jog: the studio appends to the recording; learning reads what it wrote.
    let (status, state) = post(addr, "/api/teach/jog", &json!({ "dz": 0.01 }));
    assert_eq!(status, 200, "{state}");
    assert_eq!(state["learned"]["target"], "urscript", "{state}");
    let skills = state["learned"]["skills"].as_array().unwrap();
    assert!(!skills.is_empty(), "{state}");
    for s in skills {
        let code = s["code"].as_str().unwrap();
        let name = s["name"].as_str().unwrap();
        assert!(code.contains(&format!("def {name}(")), "{code}");
        assert!(code.ends_with("end"), "{code}");
    }
    assert!(!dir.path().join("skills.drl").exists());
    let learned = common::semskill(
        dir.path(),
        &[
            "learn",
            "teach.jsonl",
            "--target",
            "urscript",
            "-o",
            "learned",
        ],
    );
    assert!(learned.status.success(), "{}", common::stderr(&learned));
    for file in ["domain.pddl", "skills.script", "skills.json"] {
        let studio = std::fs::read(dir.path().join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let cli = std::fs::read(dir.path().join("learned").join(file)).unwrap();
        assert!(
            studio == cli,
            "{file}: the studio's differs from semskill learn's"
        );
    }

    let (_, initial) = http(addr, "GET", "/api/task/initial", b"");
    let init = initial["placements"].clone();
    let placed = init.as_array().unwrap();
    let mut goal: Vec<Value> = placed.clone();
    goal[0] = json!({ "object": placed[0]["object"], "on": placed[1]["object"] });
    let (status, made) = post(
        addr,
        "/api/task/program",
        &json!({ "init": init, "goal": goal }),
    );
    assert_eq!(status, 200, "{made}");
    assert_eq!(made["program_file"], "semskill_task.script", "{made}");
    assert_same_program(dir.path(), &made, "semskill_task.script", &[]);
}

#[test]
fn a_configuration_the_target_cannot_express_is_refused_before_serving() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bad.toml");
    std::fs::write(&config, "[target.krl.gripper]\noutput = 17\n").unwrap();
    let out = common::semskill(
        dir.path(),
        &[
            "studio",
            "ws",
            "--port",
            "0",
            "--target",
            "krl",
            "--config",
            config.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", common::stderr(&out));
    assert!(
        common::stderr(&out).contains("bad.toml"),
        "{}",
        common::stderr(&out)
    );
    assert!(!dir.path().join("ws").exists(), "nothing written");
}

/// `POST /api/task/start` runs the plan in the server's background and `GET
/// /api/task/progress` streams it: the steps' checks turn `ok` one by one while later ones are
/// still running or not run, camera frames arrive before the run ends, a second start is
/// refused while it runs, and at the end the reply is `/api/task/run`'s for the same request.
#[test]
fn a_run_is_streamed_step_by_step_and_ends_as_the_synchronous_run() {
    let dir = taught_folder();
    let (_server, addr) = serve(dir.path());
    let (_, initial) = http(addr, "GET", "/api/task/initial", b"");
    let init = initial["placements"].clone();
    let placed = init.as_array().unwrap();
    // Two steps at least: the first object onto the second, the third onto the first.
    let (a, b, c) = (
        &placed[0]["object"],
        &placed[1]["object"],
        &placed[2]["object"],
    );
    let goal = json!([{ "object": a, "on": b }, { "object": b, "on": placed[1]["on"] }, { "object": c, "on": a }]);
    let request = json!({ "init": init, "goal": goal });

    let (status, started) = post(addr, "/api/task/start", &request);
    assert_eq!(status, 202, "{started}");
    let steps = started["steps"].as_array().unwrap().len();
    assert!(steps >= 2, "{started}");
    let (status, refused) = post(addr, "/api/task/start", &request);
    assert_eq!(status, 409, "{refused}");

    let mut frames = Vec::new();
    let mut intermediate = None;
    let mut frames_while_running = false;
    let last = loop {
        let (status, p) = http(
            addr,
            "GET",
            &format!("/api/task/progress?since={}", frames.len()),
            b"",
        );
        assert_eq!(status, 200, "{p}");
        assert_eq!(p["id"], started["id"], "{p}");
        let new = p["frames"].as_array().unwrap();
        frames.extend(new.iter().cloned());
        assert_eq!(p["next"].as_u64().unwrap() as usize, frames.len());
        if p["running"] == true {
            frames_while_running |= !frames.is_empty();
            let checks: Vec<String> = p["checks"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap().to_string())
                .collect();
            if checks[0] == "ok" && checks[steps - 1] != "ok" {
                intermediate = Some(checks);
            }
        } else {
            break p;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let intermediate = intermediate.expect("a state with the first step checked and the last not");
    assert!(
        intermediate.iter().any(|c| c == "running"),
        "{intermediate:?}"
    );
    assert!(frames_while_running, "frames arrive while the run runs");
    assert!(last["error"].is_null(), "{last}");
    let reply = &last["reply"];
    assert!(
        reply["checks"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c == "ok"),
        "{reply}"
    );
    assert_eq!(last["checks"], reply["checks"]);

    let (status, ran) = post(addr, "/api/task/run", &request);
    assert_eq!(status, 200, "{ran}");
    assert_eq!(&ran, reply, "the streamed run is the synchronous run");
    let streamed_t: Vec<&Value> = frames.iter().map(|f| &f["t"]).collect();
    let replay_t: Vec<&Value> = ran["replay"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| &f["t"])
        .collect();
    assert_eq!(
        streamed_t[..],
        replay_t[..streamed_t.len()],
        "the streamed frames are the replay's"
    );
    let (status, bad) = http(addr, "GET", "/api/task/progress?since=x", b"");
    assert_eq!(status, 400, "{bad}");
}

/// How far the stack demonstration's waypoints are moved along world x: beyond the lower
/// cube's half width plus the held one's (25 + 25 mm) and off spot_b's 80 mm square, so the
/// released cube lands on the table beside the stack.
const STACK_SHIFT_M: f64 = 0.08;

/// A workspace whose teach recording is the example demonstrations with the stack
/// demonstration's waypoints (the poses the robot replays) moved [`STACK_SHIFT_M`] along x, as
/// a waypoint button that recorded the wrong pose would leave them. The camera's frames are as
/// they were: it saw the cube stacked, so `stack` is learned with its usual effects, but its
/// program releases the cube beside the lower one. The `start` line of that demonstration is
/// returned.
fn folder_with_a_stack_that_misses() -> (tempfile::TempDir, usize) {
    let text =
        std::fs::read_to_string(common::root().join("examples/paper-cell/demonstrations.jsonl"))
            .unwrap();
    let (mut starts, mut moved, mut stack_start) = (0, 0, 0);
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut frame: Value = serde_json::from_str(line).unwrap();
        match frame["event"].as_str() {
            Some("start") => {
                starts += 1;
                if starts == 2 {
                    stack_start = i + 1;
                }
            }
            // The second demonstration (pick, stack, unstack, place) is the stack.
            Some("waypoint") if starts == 2 => {
                let x = &mut frame["gripper"]["pose"]["p"][0];
                *x = json!(x.as_f64().unwrap() + STACK_SHIFT_M);
                moved += 1;
                out.push_str(&frame.to_string());
                out.push('\n');
                continue;
            }
            _ => {}
        }
        out.push_str(line);
        out.push('\n');
    }
    assert_eq!(moved, 3, "the stack demonstration's three waypoints");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("teach.jsonl"), out).unwrap();
    (dir, stack_start)
}

/// The task page in a browser, on a library whose `stack` misses its lower cube: the goal (the
/// yellow cube on the red, the green on the yellow) set in the goal table, planned and run. The
/// pick passes, the stack is shown red with the effect that was not observed, and the later
/// steps are never shown passed (nor run) while the run streams, and grey from the moment the
/// stack is shown failed. The view then shows the cell as the run left it (the yellow cube on
/// the table beside the red, the simulator's end state), and the goal again at a click.
#[test]
fn a_step_whose_effect_is_not_observed_is_shown_red_and_nothing_after_it_passes() {
    let (dir, stack_start) = folder_with_a_stack_that_misses();
    let (_server, addr) = serve(dir.path());
    // What the run is made to fail against is a skill learned as usual, not a broken library.
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let stack = state["learned"]["skills"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "stack")
        .unwrap_or_else(|| panic!("stack is learned: {state}"))
        .clone();
    assert!(
        stack["first_line"].as_u64().unwrap() as usize >= stack_start,
        "learned from the moved demonstration: {stack}"
    );
    assert!(
        stack["add"].to_string().contains("is_stacked_on"),
        "{stack}"
    );

    let browser = Browser::start();
    browser.open(
        &format!("http://{addr}/#task"),
        "window.studioTask && window.studioTask.cell && document.querySelector('#goal-cube_green option[value=\"cube_yellow\"]')",
    );
    browser.click("#goal-cube_yellow option[value=\"cube_red\"]");
    browser.click("#goal-cube_green option[value=\"cube_yellow\"]");
    let goal = browser.script("return window.studioTask.arr.goal;");
    assert_eq!(
        goal,
        json!({ "cube_yellow": "cube_red", "cube_red": "spot_b", "cube_green": "cube_yellow" }),
        "the goal table set the goal"
    );
    // Every state of the step list the page shows while it runs, as it changes.
    browser.script(
        "window.seenSteps = []; new MutationObserver(() => window.seenSteps.push([...document.querySelectorAll('#task-steps li')].map((li) => li.className))).observe(document.getElementById('task-steps'), { subtree: true, childList: true, attributes: true, attributeFilter: ['class'] });",
    );
    browser.click("#task-run");
    wait_for(
        &browser,
        "const t = window.studioTask; return !t.busy && !!t.ran && t.ran.checks !== undefined;",
        "the run never ended",
    );
    browser.screenshot("task-failed.png");
    let steps = browser.script(
        "return [...document.querySelectorAll('#task-steps li')].map((li) => { const s = getComputedStyle(li); return [li.textContent, li.className, s.backgroundColor, s.color]; });",
    );
    let steps = steps.as_array().unwrap();
    let column = |i: usize| -> Vec<&str> { steps.iter().map(|s| s[i].as_str().unwrap()).collect() };
    assert_eq!(
        column(0),
        [
            "(pick gripper_ cube_yellow spot_a)",
            "(stack gripper_ cube_yellow cube_red)",
            "(pick gripper_ cube_green spot_c)",
            "(stack gripper_ cube_green cube_yellow)"
        ],
        "the plan"
    );
    assert_eq!(column(1), ["ok", "failed", "not_run", "not_run"]);
    // Green, red, then grey text on no colour (the page's style).
    assert_eq!(
        column(2),
        [
            "rgb(204, 255, 204)",
            "rgb(255, 204, 204)",
            "rgba(0, 0, 0, 0)",
            "rgba(0, 0, 0, 0)"
        ]
    );
    assert_eq!(column(3)[2..], ["rgb(136, 136, 136)"; 2]);
    let outcome = browser.script("return document.getElementById('task-outcome').textContent;");
    assert_eq!(
        outcome.as_str().unwrap(),
        "stopped: step 2 (stack gripper_ cube_yellow cube_red): expected (is_stacked_on cube_yellow cube_red), not observed",
        "the page names the effect not observed"
    );

    let seen = browser.script("return window.seenSteps;");
    let seen: Vec<Vec<&str>> = seen
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            s.as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap())
                .collect()
        })
        .collect();
    // Streamed: the pick shown passed while the stack was still running (so the observer saw
    // the run as it went, not only its end).
    assert!(
        seen.iter()
            .any(|s| s.len() == 4 && s[0] == "ok" && s[1] == "running"),
        "{seen:?}"
    );
    assert!(
        seen.iter().any(|s| s.len() == 4 && s[1] == "failed"),
        "the stack never shown failed: {seen:?}"
    );
    for s in &seen {
        assert!(
            s.iter().skip(1).all(|c| *c != "ok"),
            "a step after the pick shown passed: {seen:?}"
        );
        assert!(
            s.iter()
                .skip(2)
                .all(|c| matches!(*c, "planned" | "not_run")),
            "a step after the failed one shown run: {seen:?}"
        );
        // Grey as soon as the failure is shown, in the stream as after it.
        if s.len() == 4 && s[1] == "failed" {
            assert_eq!(s[2..], ["not_run"; 2], "{seen:?}");
        }
    }

    // The view after the run: the cell as the run left it, where the camera last saw it.
    let shown = |what: &str| -> Value {
        browser.script(&format!(
            "const t = window.studioTask, at = (id) => t.view.state.objects.find((o) => o.id === id).p; return {{ editing: document.getElementById('task-editing').textContent, yellow: at('cube_yellow'), red: at('cube_red'), green: at('cube_green'), table: t.cell.table.surface_z_m, spot_c: t.cell.spots.find((s) => s.id === 'spot_c').pose.p, {what} }};"
        ))
    };
    let coordinate = |v: &Value, i: usize| v[i].as_f64().unwrap();
    let after = shown("last: t.ran.end.objects");
    let (yellow, red, green, table) = (
        &after["yellow"],
        &after["red"],
        &after["green"],
        after["table"].as_f64().unwrap(),
    );
    // Released STACK_SHIFT_M along x from the red cube (the camera, which lost the yellow cube
    // under the parked gripper, last saw it on spot_a, before the pick).
    assert!(
        (coordinate(yellow, 0) - coordinate(red, 0) - STACK_SHIFT_M).abs() < 0.02
            && (coordinate(yellow, 1) - coordinate(red, 1)).abs() < 0.02,
        "the yellow cube shown beside the red, where the stack released it: {after}"
    );
    assert!(
        (coordinate(yellow, 2) - table - 0.025).abs() < 0.01,
        "the yellow cube shown on the table, not on the red: {after}"
    );
    assert!(
        (coordinate(green, 0) - coordinate(&after["spot_c"], 0)).abs() < 0.02
            && (coordinate(green, 1) - coordinate(&after["spot_c"], 1)).abs() < 0.02,
        "the green cube, never picked, shown on spot_c: {after}"
    );
    assert!(
        after["editing"]
            .as_str()
            .unwrap()
            .starts_with("after the run"),
        "labelled as the run's end: {after}"
    );
    for o in after["last"].as_array().unwrap() {
        let id = o["id"].as_str().unwrap().trim_start_matches("cube_");
        assert_eq!(
            o["p"], after[id],
            "drawn where the simulator has it: {after}"
        );
    }
    // The goal a click away, for comparing: the yellow cube drawn on the red.
    browser.click("#edit-goal");
    let goal = shown("");
    assert!(
        goal["editing"]
            .as_str()
            .unwrap()
            .starts_with("goal arrangement"),
        "{goal}"
    );
    let (yellow, red) = (&goal["yellow"], &goal["red"]);
    assert!(
        (coordinate(yellow, 0) - coordinate(red, 0)).abs() < 1e-9
            && (coordinate(yellow, 2) - coordinate(red, 2) - 0.05).abs() < 1e-6,
        "the goal drawn: the yellow cube on the red: {goal}"
    );
    browser.click("#edit-after");
    assert_eq!(
        shown("")["yellow"],
        after["yellow"],
        "and the run's end again"
    );
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
}
