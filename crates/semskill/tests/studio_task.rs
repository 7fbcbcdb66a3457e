//! End-to-end tests of the studio's task page endpoints through the real binary: a goal
//! arrangement planned against the library learned from the teach recording, run in the
//! simulated cell with every step's effects checked; no plan explained in the CLI's words;
//! bad requests refused with the field named; the task program byte-identical to `semskill
//! program`'s for the same files; `--target urscript` learning what `learn --target urscript`
//! learns.

mod common;

use serde_json::{json, Value};
use std::net::SocketAddr;
use std::path::Path;

use common::browser::{serve as serve_with, Running};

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
