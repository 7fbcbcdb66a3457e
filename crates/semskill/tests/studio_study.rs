//! End-to-end tests of the studio's study page through the real binary: `/api/study/start`,
//! `progress`, `runs` and `run` over HTTP (the output byte-identical to `semskill study --runs`
//! for the same options, its refusals with the CLI's messages, one study at a time), and a real
//! headless Chromium running a small study from the page, opening a run and replaying it.

mod common;

use common::browser::{http, json_of, serve, Browser};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The fewest teachers that make a problem: two (2 problems, 4 runs).
const TEACHERS: usize = 2;
const SEED: u64 = 3;

/// Long enough for a small study on a loaded machine (two cores shared with other builds).
const STUDY_WAIT: Duration = Duration::from_secs(900);

fn get(addr: SocketAddr, path: &str) -> (u16, Value) {
    let (status, body) = http(addr, "GET", path, b"");
    (status, json_of(&body))
}

fn start(addr: SocketAddr, body: &str) -> (u16, Value) {
    let (status, reply) = http(addr, "POST", "/api/study/start", body.as_bytes());
    (status, json_of(&reply))
}

/// What `semskill` prints on stderr after `semskill: error: `.
fn cli_error(args: &[&str]) -> String {
    let out = common::semskill(&common::root(), args);
    assert_eq!(out.status.code(), Some(2), "{}", common::stderr(&out));
    let text = common::stderr(&out);
    text.trim_end()
        .strip_prefix("semskill: error: ")
        .unwrap_or_else(|| panic!("not an error line: {text}"))
        .to_string()
}

/// `semskill study --runs` with the test's options into `out`; its stdout.
fn cli_study(out: &Path) -> String {
    let (teachers, seed) = (TEACHERS.to_string(), SEED.to_string());
    let done = common::semskill(
        &common::root(),
        &[
            "study",
            "--runs",
            "--teachers",
            &teachers,
            "--seed",
            &seed,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(done.status.success(), "{}", common::stderr(&done));
    common::stdout(&done)
}

/// The report's table without its time line (timings vary between runs).
fn without_time(table: &str) -> String {
    table
        .lines()
        .filter(|l| !l.starts_with("time: "))
        .collect::<Vec<_>>()
        .join("\n")
}

/// report.json without what varies between runs (timings).
fn report_without_timings(path: &Path) -> Value {
    let mut report: Value =
        serde_json::from_slice(&std::fs::read(path).unwrap()).expect("report.json");
    report.as_object_mut().expect("an object").remove("timings");
    for run in report["runs"].as_array_mut().expect("runs") {
        run["plan"]
            .as_object_mut()
            .expect("a plan row")
            .remove("time_ms");
    }
    report
}

/// Every file under `dir`, relative, sorted.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Polls the progress until the study has ended; its last answer, and the answers seen while
/// it ran.
fn wait_for_study(addr: SocketAddr) -> (Value, Vec<Value>) {
    let deadline = Instant::now() + STUDY_WAIT;
    let mut seen = Vec::new();
    loop {
        let (status, progress) = get(addr, "/api/study/progress");
        assert_eq!(status, 200, "{progress}");
        if !matches!(progress["state"].as_str(), Some("running" | "writing")) {
            return (progress, seen);
        }
        seen.push(progress.clone());
        assert!(
            Instant::now() < deadline,
            "the study never ended: {progress}"
        );
        // Often enough to see each phase of a small study (about a second in all) under way.
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn the_study_endpoints_write_what_semskill_study_writes_and_refuse_what_they_must() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    let (server, addr) = serve(&dir, &[]);

    let (status, progress) = get(addr, "/api/study/progress");
    assert_eq!(status, 200);
    assert_eq!(progress["state"], "idle", "{progress}");
    assert!(progress["report"].is_null(), "{progress}");
    assert_eq!(get(addr, "/api/study/runs").0, 409);
    assert_eq!(get(addr, "/api/study/run?teacher=1&problem=1_2").0, 409);
    assert_eq!(http(addr, "GET", "/api/study/start", b"").0, 405);
    assert_eq!(http(addr, "POST", "/api/study/progress", b"").0, 405);

    // Refused before any work: bad requests, and what `semskill study` refuses, in its words.
    for bad in [
        "{not json",
        "{\"teachers\": \"two\"}",
        "{\"teacher\": 2}",
        "[]",
    ] {
        let (status, reply) = start(addr, bad);
        assert_eq!(status, 400, "{bad}: {reply}");
        assert!(
            reply["error"]
                .as_str()
                .unwrap()
                .starts_with("request body:"),
            "{reply}"
        );
    }
    let (status, reply) = start(addr, "{\"teachers\": 9}");
    assert_eq!(status, 400, "{reply}");
    let out = dir.join("study");
    let out_arg = out.to_str().unwrap();
    assert_eq!(
        reply["error"].as_str().unwrap(),
        cli_error(&["study", "--teachers", "9", "--out", out_arg])
    );
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let (status, reply) = start(addr, "{\"teachers\": 2}");
    assert_eq!(status, 400, "{reply}");
    assert_eq!(
        reply["error"].as_str().unwrap(),
        cli_error(&["study", "--teachers", "2", "--out", out_arg])
    );
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    assert_eq!(get(addr, "/api/study/progress").1["state"], "idle");

    // One study at a time.
    let (status, reply) = start(
        addr,
        &json!({"teachers": TEACHERS, "seed": SEED}).to_string(),
    );
    assert_eq!(status, 202, "{reply}");
    let (status, reply) = start(addr, "{}");
    assert_eq!(status, 409, "{reply}");
    assert!(
        reply["error"].as_str().unwrap().contains("already running"),
        "{reply}"
    );
    let (progress, seen) = wait_for_study(addr);
    assert_eq!(progress["state"], "finished", "{progress}");
    // While it ran: the current phase with its counts, done never past total, as the page's
    // progress bar shows them.
    let running: Vec<&Value> = seen.iter().filter(|p| p["state"] == "running").collect();
    assert!(!running.is_empty(), "never seen running: {seen:?}");
    for p in &running {
        assert!(p["options"]["command"]
            .as_str()
            .is_some_and(|c| c.starts_with("semskill study --runs --teachers 2 --seed 3 --out ")));
        if let (Some(done), Some(total)) = (p["done"].as_u64(), p["total"].as_u64()) {
            assert!(done <= total, "{p}");
            assert!(!p["phase"].as_str().unwrap_or_default().is_empty(), "{p}");
        }
    }
    assert!(
        running.iter().any(|p| p["total"].is_u64()),
        "no phase with counts while running: {running:?}"
    );
    for phase in progress["phases"].as_array().unwrap() {
        assert!(
            phase["total"].is_u64() && phase["done"] == phase["total"],
            "{phase}"
        );
    }

    // The same study as the CLI's: the table, report.json and every other file byte for byte.
    let cli = root.path().join("cli");
    let printed = cli_study(&cli);
    let report = progress["report"].as_str().unwrap();
    assert!(
        printed.starts_with(&without_time(report)),
        "the page's report:\n{report}\nsemskill study printed:\n{printed}"
    );
    assert_eq!(
        without_time(report),
        without_time(&std::fs::read_to_string(cli.join("report.txt")).unwrap())
    );
    let files = files_under(&out);
    assert_eq!(files, files_under(&cli));
    assert_eq!(progress["files"].as_u64(), Some(files.len() as u64 - 1));
    for file in &files {
        let name = file.to_str().unwrap();
        if name == "report.json" {
            assert_eq!(
                report_without_timings(&out.join(file)),
                report_without_timings(&cli.join(file))
            );
        } else if name != "report.txt" {
            assert!(
                std::fs::read(out.join(file)).unwrap() == std::fs::read(cli.join(file)).unwrap(),
                "{name} differs from semskill study's"
            );
        }
    }

    // The runs, and one executed run with everything the page shows of it.
    let (status, runs) = get(addr, "/api/study/runs");
    assert_eq!(status, 200, "{runs}");
    let list = runs["runs"].as_array().unwrap();
    assert_eq!(list.len(), TEACHERS * TEACHERS * (TEACHERS - 1), "{runs}");
    assert_eq!(runs["teachers"], json!([1, 2]));
    let executed = list
        .iter()
        .find(|r| r["executed"] == json!(true))
        .unwrap_or_else(|| panic!("no run executed: {runs}"));
    let (teacher, problem) = (
        executed["teacher"].as_u64().unwrap(),
        executed["problem"].as_str().unwrap(),
    );
    let (status, run) = get(
        addr,
        &format!("/api/study/run?teacher={teacher}&problem={problem}"),
    );
    assert_eq!(status, 200, "{run}");
    let read = |rel: String| std::fs::read_to_string(cli.join(rel)).unwrap();
    assert_eq!(
        run["problem_pddl"].as_str().unwrap(),
        read(format!("problems/{problem}.pddl"))
    );
    assert_eq!(
        run["plan"].as_str().unwrap(),
        read(format!("plans/{teacher}/{problem}.plan"))
    );
    assert_eq!(
        run["program"].as_str().unwrap(),
        read(format!("runs/{teacher}/{problem}/program.drl"))
    );
    let steps = run["steps"].as_array().unwrap();
    assert_eq!(steps.len(), executed["steps"].as_u64().unwrap() as usize);
    let checks = run["checks"].as_array().unwrap();
    assert_eq!(checks.len(), steps.len());
    if executed["reached"] == json!(true) {
        assert!(checks.iter().all(|c| c == "ok"), "{run}");
    } else {
        assert!(checks.iter().any(|c| c == "failed"), "{run}");
    }
    let replay = run["replay"].as_array().expect("a replay");
    assert!(replay.len() > 10, "{} replay frames", replay.len());
    assert_eq!(replay[0]["objects"].as_array().map(Vec::len), Some(3));
    assert!(replay[0]["gripper_p"].is_array());

    for (bad, code) in [
        ("/api/study/run?teacher=7&problem=1_2", 404),
        (
            &format!("/api/study/run?teacher={teacher}&problem=9_9"),
            404,
        ),
        ("/api/study/run?teacher=one&problem=1_2", 400),
        ("/api/study/run?teacher=1&problem=..%2Fx", 400),
        ("/api/study/run?teacher=1", 400),
        ("/api/study/run", 400),
    ] {
        let (status, reply) = get(addr, bad);
        assert_eq!(status, code, "{bad}: {reply}");
        assert!(reply["error"].is_string(), "{bad}: {reply}");
    }

    // Started again on the folder: the study written there opens as it was left.
    drop(server);
    let (_again, addr) = serve(&dir, &[]);
    let (_, progress) = get(addr, "/api/study/progress");
    assert_eq!(progress["state"], "idle", "{progress}");
    assert_eq!(progress["report"].as_str(), Some(report));
    assert_eq!(get(addr, "/api/study/runs").1, runs);
}

#[test]
fn a_small_study_run_from_the_page_shows_the_clis_report_and_replays_a_run() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    let (_server, addr) = serve(&dir, &[]);
    let browser = Browser::start();
    browser.open(
        &format!("http://{addr}/#study"),
        "window.studioStudy && window.studioStudy.progress && window.studio.cell",
    );
    let type_into = |css: &str, text: &str| {
        let id = browser.element(css);
        browser.call("POST", &format!("/element/{id}/clear"), &json!({}));
        browser.call(
            "POST",
            &format!("/element/{id}/value"),
            &json!({ "text": text }),
        );
    };
    let wait = |js: &str, what: &str| {
        let deadline = Instant::now() + STUDY_WAIT;
        while browser.script(js) != json!(true) {
            assert!(Instant::now() < deadline, "{what}");
            std::thread::sleep(Duration::from_millis(100));
        }
    };

    // A study that cannot start: the CLI's message in the page's error bar.
    type_into("#study-teachers", "9");
    browser.click("#study-start");
    wait(
        "return !document.getElementById('error').hidden;",
        "the refusal was never shown",
    );
    let shown = browser.script("return document.getElementById('error').textContent;");
    let out = dir.join("study");
    assert_eq!(
        shown.as_str().unwrap(),
        cli_error(&["study", "--teachers", "9", "--out", out.to_str().unwrap()])
    );

    type_into("#study-teachers", &TEACHERS.to_string());
    type_into("#study-seed", &SEED.to_string());
    browser.click("#study-start");
    wait(
        "const s = window.studioStudy; return !!(s.progress && s.progress.state === 'finished' && s.runs.length > 0 && !s.watching);",
        "the study never finished in the page",
    );
    let report = browser.script("return document.getElementById('study-report').textContent;");
    let printed = cli_study(&root.path().join("cli"));
    assert!(
        printed.starts_with(&without_time(report.as_str().unwrap())),
        "the page's report:\n{report}\nsemskill study printed:\n{printed}"
    );

    // Only the runs that reached their goal, then the first of them opened and replayed.
    browser.click("#study-outcome-filter option[value=reached]");
    wait(
        "return document.querySelectorAll('#study-runs tbody tr').length > 0 && [...document.querySelectorAll('#study-runs tbody tr')].every((r) => r.classList.contains('reached'));",
        "the filter shows runs that did not reach their goal",
    );
    browser.click("#study-runs tbody tr.reached");
    wait(
        "return window.studioStudy.replays > 0;",
        "the run was never replayed",
    );
    let run = browser.script("return window.studioStudy.run;");
    let frames = run["replay"].as_array().expect("replay frames").len();
    assert!(frames > 10, "{frames} replay frames");
    assert_eq!(
        browser.script("return window.studioStudy.framesShown;"),
        json!(frames),
        "every replay frame drawn"
    );
    let steps = run["steps"].as_array().unwrap().len();
    assert!(steps > 0);
    assert_eq!(
        browser.script("return document.querySelectorAll('#study-steps li.ok').length;"),
        json!(steps),
        "every step green"
    );
    let program = browser.script("return document.getElementById('study-program').textContent;");
    assert_eq!(program, run["program"]);
    assert!(program.as_str().unwrap().contains("def "), "{program}");
    let plan = browser.script("return document.getElementById('study-steps').textContent;");
    for step in run["steps"].as_array().unwrap() {
        assert!(plan.as_str().unwrap().contains(step.as_str().unwrap()));
    }
    let png = browser.screenshot("study.png");
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        let docs = common::root().join("docs/studio");
        std::fs::create_dir_all(&docs).unwrap();
        std::fs::copy(&png, docs.join("study.png")).unwrap();
    }
    // The browser logs the refused start provoked above (a 400 reply); nothing else.
    let severe: Vec<String> = browser
        .severe_console_messages()
        .into_iter()
        .filter(|m| !(m.contains("/api/study/start") && m.contains("status of 400")))
        .collect();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
}
