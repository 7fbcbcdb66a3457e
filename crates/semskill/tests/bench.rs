//! End-to-end tests of `semskill bench` through the binary on tiny inputs: the report's shape
//! and figures that do not depend on speed (coverage, plan lengths, statuses), never timings.

mod common;

use std::path::Path;
use std::process::{Command, Output};

const DOMAIN: &str = "(define (domain tiny-blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block)
               (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
";

/// Two blocks on the table; goal a on b: two steps.
const P1: &str = "(define (problem p1) (:domain tiny-blocks) (:objects a b - block)
  (:init (ontable a) (ontable b) (clear a) (clear b) (handempty))
  (:goal (on a b)))";

/// A tower c on b on a; goal the reverse tower: six steps at least.
const P2: &str = "(define (problem p2) (:domain tiny-blocks) (:objects a b c - block)
  (:init (ontable a) (on b a) (on c b) (clear c) (handempty))
  (:goal (and (on a b) (on b c))))";

/// A goal no plan reaches: stacking a on itself needs `holding a` and `clear a` together, which
/// no reachable state has (relaxed reachability allows it, so the search has to prove it).
const UNSOLVABLE: &str = "(define (problem p3) (:domain tiny-blocks) (:objects a - block)
  (:init (ontable a) (clear a) (handempty))
  (:goal (on a a)))";

fn semskill(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_semskill"))
        .args(args)
        .output()
        .expect("run semskill")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn suite(dir: &Path, problems: &[(&str, &str)]) {
    std::fs::write(dir.join("domain.pddl"), DOMAIN).unwrap();
    for (name, body) in problems {
        std::fs::write(dir.join(name), body).unwrap();
    }
}

fn row<'a>(out: &'a str, problem: &str) -> &'a str {
    out.lines()
        .find(|l| l.starts_with(problem))
        .unwrap_or_else(|| panic!("no row for {problem} in:\n{out}"))
}

/// The whitespace-separated fields of a row, `|` separators dropped.
fn fields(line: &str) -> Vec<&str> {
    line.split_whitespace().filter(|f| *f != "|").collect()
}

#[test]
fn core_reports_every_size_the_growth_and_the_learning_split() {
    let run = semskill(&[
        "bench",
        "core",
        "--sizes",
        "3,6,12",
        "--min-seconds",
        "0.01",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    for objects in ["3", "6", "12"] {
        let line = out
            .lines()
            .find(|l| l.split_whitespace().next() == Some(objects))
            .unwrap_or_else(|| panic!("no row for {objects} objects:\n{out}"));
        let numbers: Vec<f64> = line
            .split_whitespace()
            .map(|f| f.parse().expect("numeric row"))
            .collect();
        // objects, nodes (gripper + spots + objects), cpu µs/update, wall µs/update, updates/s.
        assert_eq!(numbers.len(), 5, "{line}");
        assert!(numbers[1] > numbers[0], "{line}");
        assert!(numbers[2..].iter().all(|x| *x > 0.0), "{line}");
    }
    assert!(out.contains("3 -> 6 objects"), "{out}");
    assert!(out.contains("6 -> 12 objects"), "{out}");
    assert!(out.contains("linear x2, quadratic x4"), "{out}");
    assert!(
        out.contains("learning one demonstration (300 frames"),
        "{out}"
    );
    assert!(out.contains("-> skill `pick`"), "{out}");
    for part in [
        "network updates",
        "learner (learn_skill)",
        "total per demonstration",
    ] {
        assert!(out.contains(part), "{part}: {out}");
    }
}

#[test]
fn core_refuses_a_zero_size() {
    let run = semskill(&["bench", "core", "--sizes", "0"]);
    assert_eq!(run.status.code(), Some(2));
}

#[test]
fn planner_reports_each_problem_and_the_suite_summary() {
    let dir = tempfile::tempdir().unwrap();
    suite(
        dir.path(),
        &[("p1.pddl", P1), ("p2.pddl", P2), ("p3.pddl", UNSOLVABLE)],
    );
    let run = semskill(&[
        "bench",
        "planner",
        dir.path().to_str().unwrap(),
        "--time-limit",
        "30",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    let p1 = fields(row(&out, "p1.pddl"));
    // problem, status, time_s, cpu_s, pgs_s, search_s, length, expanded, peak_MB.
    assert_eq!(p1.len(), 9, "{p1:?}");
    assert_eq!(p1[1], "solved");
    assert_eq!(p1[6], "2");
    let p2 = fields(row(&out, "p2.pddl"));
    assert_eq!(p2[1], "solved");
    assert!(p2[6].parse::<usize>().unwrap() >= 6, "{p2:?}");
    let p3 = fields(row(&out, "p3.pddl"));
    assert_eq!(p3[1], "unsolvable");
    assert_eq!(p3[6], "-");
    assert!(
        p1[8].parse::<f64>().unwrap() > 0.0,
        "peak memory measured: {p1:?}"
    );
    assert!(out.contains("ours 2/3 solved"), "{out}");
    assert!(!out.contains("theirs"), "{out}");
}

/// The command running Fast Downward's driver from the test venv's `up-fast-downward`.
fn fast_downward() -> String {
    let out = common::tools::run_python(
        "import os, up_fast_downward; print(os.path.dirname(up_fast_downward.__file__))",
        &[],
    );
    assert!(
        out.status.success(),
        "up-fast-downward is missing from the test venv: run scripts/test ({})",
        text(&out.stderr)
    );
    let driver = Path::new(text(&out.stdout).trim()).join("downward/fast-downward.py");
    assert!(
        driver.is_file(),
        "{}: no Fast Downward driver",
        driver.display()
    );
    format!("{} {}", common::tools::python().display(), driver.display())
}

#[test]
fn planner_vs_fd_reports_every_engine_coverage_time_and_cost_ratios() {
    let dir = tempfile::tempdir().unwrap();
    suite(
        dir.path(),
        &[("p1.pddl", P1), ("p2.pddl", P2), ("p3.pddl", UNSOLVABLE)],
    );
    let run = Command::new(env!("CARGO_BIN_EXE_semskill"))
        .args([
            "bench",
            "planner",
            dir.path().to_str().unwrap(),
            "--vs",
            "fd",
            "--fd",
            &fast_downward(),
            "--time-limit",
            "20",
        ])
        .env_remove("SEMSKILL_FD")
        .output()
        .expect("run semskill");
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    let header = fields(row(&out, "problem"));
    assert_eq!(
        header,
        [
            "problem",
            "ours-lama",
            "time_s",
            "cost",
            "fd-lama",
            "time_s",
            "cost",
            "ours-any",
            "time_s",
            "cost",
            "ours-opt",
            "time_s",
            "cost",
            "fd-lmcut",
            "time_s",
            "cost"
        ],
        "{out}"
    );
    // Per column: status, time, cost. Both planners solve p1 and p2 (unit costs: the cost is
    // the length; the optimal ones agree), and neither solves p3.
    let column =
        |cells: &[&str], i: usize| (cells[1 + 3 * i].to_string(), cells[3 + 3 * i].to_string());
    for (problem, optimal) in [("p1.pddl", "2"), ("p2.pddl", "6")] {
        let cells = fields(row(&out, problem));
        assert_eq!(cells.len(), 16, "{cells:?}");
        for i in 0..5 {
            let (status, cost) = column(&cells, i);
            assert_eq!(status, "solved", "{problem} column {i}: {cells:?}");
            assert!(
                cost.parse::<u64>().unwrap() >= optimal.parse().unwrap(),
                "{cells:?}"
            );
            assert!(cells[2 + 3 * i].parse::<f64>().unwrap() > 0.0, "{cells:?}");
        }
        assert_eq!(column(&cells, 3).1, optimal, "ours optimal: {cells:?}");
        assert_eq!(column(&cells, 4).1, optimal, "seq-opt-lmcut: {cells:?}");
    }
    let p3 = fields(row(&out, "p3.pddl"));
    assert_eq!(column(&p3, 0), ("unsolvable".into(), "-".into()), "{p3:?}");
    for i in 1..5 {
        assert_ne!(column(&p3, i).0, "solved", "{p3:?}");
        assert_eq!(column(&p3, i).1, "-", "{p3:?}");
    }
    let label = dir.path().file_name().unwrap().to_str().unwrap();
    let summary = |what: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("summary {label}: {what}")))
            .unwrap_or_else(|| panic!("no `{what}` summary in:\n{out}"))
            .to_string()
    };
    assert_eq!(
        summary("coverage"),
        format!("summary {label}: coverage ours-lama 2/3, fd-lama 2/3, ours-any 2/3, ours-opt 2/3, fd-lmcut 2/3")
    );
    let times = summary("median time ratio ours/fd");
    for pair in ["lama-first/lama-first ", "optimal/seq-opt-lmcut "] {
        let rest = times
            .split(pair)
            .nth(1)
            .unwrap_or_else(|| panic!("{times}"));
        let (value, on) = rest.split_once(" on ").unwrap();
        assert!(value.parse::<f64>().unwrap() > 0.0, "{times}");
        assert!(on.starts_with('2'), "{times}");
    }
    let costs = summary("cost ratio ours/fd");
    assert!(
        costs.contains("optimal/seq-opt-lmcut 1.000 (8/8 on 2)"),
        "{costs}"
    );
    assert!(costs.contains("anytime/lama-first "), "{costs}");
    assert!(
        !out.contains("summary all"),
        "one domain: no overall summary\n{out}"
    );
}

#[test]
fn planner_vs_fd_without_fast_downward_names_the_option() {
    let dir = tempfile::tempdir().unwrap();
    suite(dir.path(), &[("p1.pddl", P1)]);
    let run = Command::new(env!("CARGO_BIN_EXE_semskill"))
        .args([
            "bench",
            "planner",
            dir.path().to_str().unwrap(),
            "--vs",
            "fd",
        ])
        .env_remove("SEMSKILL_FD")
        .output()
        .expect("run semskill");
    assert_eq!(run.status.code(), Some(2), "{}", text(&run.stderr));
    assert!(
        text(&run.stderr).contains("--fd: --vs fd needs Fast Downward"),
        "{}",
        text(&run.stderr)
    );
    assert!(run.stdout.is_empty(), "{}", text(&run.stdout));
}

#[test]
fn planner_vs_itself_agrees_on_coverage_and_plan_length() {
    let dir = tempfile::tempdir().unwrap();
    suite(dir.path(), &[("p1.pddl", P1), ("p2.pddl", P2)]);
    let theirs = format!(
        "{} plan --plan-file plan.txt",
        env!("CARGO_BIN_EXE_semskill")
    );
    let run = semskill(&[
        "bench",
        "planner",
        dir.path().to_str().unwrap(),
        "--time-limit",
        "30",
        "--vs",
        &theirs,
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    for problem in ["p1.pddl", "p2.pddl"] {
        let f = fields(row(&out, problem));
        // … ours (9 fields) | theirs status, time_s, cpu_s, length, peak_MB | ratio, cpu ratio.
        assert_eq!(f.len(), 16, "{f:?}");
        assert_eq!(f[9], "solved", "{f:?}");
        assert_eq!(f[6], f[12], "same planner, same plan length: {f:?}");
        assert!(f[14].parse::<f64>().unwrap() > 0.0, "{f:?}");
    }
    assert!(out.contains("theirs 2/2 solved"), "{out}");
    assert!(out.contains("both solve 2/2"), "{out}");
    assert!(out.contains("plan length ours/theirs 1.00"), "{out}");
}

#[test]
fn a_competitor_past_the_time_limit_is_killed_and_one_without_a_plan_is_unsolved() {
    let dir = tempfile::tempdir().unwrap();
    suite(dir.path(), &[("p1.pddl", P1)]);
    let path = dir.path().to_str().unwrap();
    // `#` makes the shell ignore the appended domain and problem paths.
    let slow = semskill(&[
        "bench",
        "planner",
        path,
        "--time-limit",
        "1",
        "--vs",
        "sleep 20 #",
    ]);
    assert_eq!(slow.status.code(), Some(0), "{}", text(&slow.stderr));
    let out = text(&slow.stdout);
    let line = row(&out, "p1.pddl");
    assert!(line.contains("| time limit"), "{line}");
    // The killed shell's descendants were never reaped: their CPU time and memory are unknown
    // (fields 12 and 14: the status "time limit" is two fields).
    let f = fields(line);
    assert_eq!((f[12], f[14]), ("-", "-"), "{line}");
    assert!(out.contains("theirs 0/1 solved"), "{out}");
    assert!(out.contains("both solve 0/1"), "{out}");

    let failing = semskill(&["bench", "planner", path, "--vs", "exit 12 #"]);
    let out = text(&failing.stdout);
    assert!(row(&out, "p1.pddl").contains("| exit 12"), "{out}");

    let no_plan = semskill(&["bench", "planner", path, "--vs", "true"]);
    let out = text(&no_plan.stdout);
    assert!(row(&out, "p1.pddl").contains("| no plan file"), "{out}");
}

#[test]
fn a_competitor_writing_sas_plan_is_counted_by_its_action_lines() {
    let dir = tempfile::tempdir().unwrap();
    suite(dir.path(), &[("p1.pddl", P1)]);
    let fake =
        "printf '(pick-up a)\\n(stack a b)\\n(noop)\\n; cost = 3 (unit cost)\\n' > sas_plan #";
    let run = semskill(&[
        "bench",
        "planner",
        dir.path().to_str().unwrap(),
        "--vs",
        fake,
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    let f = fields(row(&out, "p1.pddl"));
    assert_eq!(f[9], "solved", "{f:?}");
    assert_eq!(f[12], "3", "{f:?}");
    assert!(out.contains("plan length ours/theirs 0.67 (2/3)"), "{out}");
}

#[test]
fn each_run_reports_its_own_peak_memory_not_the_largest_so_far() {
    let dir = tempfile::tempdir().unwrap();
    suite(dir.path(), &[("p1.pddl", P1), ("p2.pddl", P1)]);
    // On p1 only, the competitor holds ~50 MB (sort keeps the whole unterminated line); the
    // kernel keeps the largest child's peak for the whole process, so every later run would
    // show at least that much if the runs were not measured one child per measurer.
    let competitor = "case \"$2\" in *p1.pddl) head -c 50000000 /dev/zero | sort > /dev/null;; esac; echo '(a)' > sas_plan #";
    let run = semskill(&[
        "bench",
        "planner",
        dir.path().to_str().unwrap(),
        "--vs",
        competitor,
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run.stderr));
    let out = text(&run.stdout);
    let peak = |problem: &str, field: usize| -> f64 {
        let f = fields(row(&out, problem));
        assert_eq!(f[9], "solved", "{f:?}");
        f[field].parse().unwrap()
    };
    // Fields 8 and 13: our peak_MB and theirs.
    assert!(peak("p1.pddl", 13) > 40.0, "{out}");
    assert!(peak("p2.pddl", 13) < 20.0, "{out}");
    assert!(peak("p2.pddl", 8) < 20.0, "{out}");
}

#[test]
fn planner_refuses_a_folder_without_problems() {
    let dir = tempfile::tempdir().unwrap();
    let run = semskill(&["bench", "planner", dir.path().to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        text(&run.stderr).contains("no problem files"),
        "{}",
        text(&run.stderr)
    );
}

#[test]
fn bench_study_times_every_phase_against_a_one_thread_baseline_and_checks_determinism() {
    let out = semskill(&["bench", "study", "--teachers", "2", "--threads", "2"]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        stdout,
        text(&out.stderr)
    );
    for phase in ["record", "learn", "problems", "plan", "execute", "total"] {
        let row = stdout
            .lines()
            .find(|l| l.starts_with(phase))
            .unwrap_or_else(|| panic!("no {phase} row: {stdout}"));
        // Two timings and a ratio; their values are the machine's, never checked here.
        assert!(
            row.trim_end().ends_with('x') && row.split_whitespace().count() == 4,
            "{row}"
        );
    }
    assert!(
        stdout.contains("1 thread s") && stdout.contains("2 threads s"),
        "{stdout}"
    );
    assert!(
        stdout.contains("outputs of the two runs: byte-identical"),
        "{stdout}"
    );
    // Two teachers: four runs, teacher #2's two plans executed.
    assert!(stdout.contains("result: planned 2, executed 2"), "{stdout}");
    assert!(stdout.contains("target: learning + planning"), "{stdout}");

    let bad = semskill(&["bench", "study", "--threads", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
}

#[test]
fn bench_markers_measures_ours_and_opencv_on_the_same_frames() {
    let python = common::tools::python();
    let out = semskill(&[
        "bench",
        "markers",
        "--frames",
        "2",
        "--python",
        python.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(
        report.contains("bench markers: 2 rendered 1280x720 frames"),
        "{report}"
    );
    // Both detectors' rows: detection rate, false detections, then the error and time columns.
    for name in ["semskill ", "OpenCV (ArUco, subpix, IPPE_SQUARE) "] {
        let row = report
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{name:?} row in {report}"));
        let columns: Vec<&str> = row[name.len()..].split_whitespace().collect();
        // detected, false, corner px, max px, three bins of "mm / deg", ms per frame.
        assert_eq!(columns.len(), 4 + 3 * 3 + 1, "{row}");
        let rate: f64 = columns[0].trim_end_matches('%').parse().unwrap();
        let corner: f64 = columns[2].parse().unwrap();
        let ms: f64 = columns[13].parse().unwrap();
        assert!(rate > 0.0 && corner.is_finite() && ms > 0.0, "{row}");
        if name == "semskill " {
            // Ours on its own frames: every marker, no false one, sub-pixel corners.
            assert_eq!(columns[0], "100.0%", "{row}");
            assert_eq!(columns[1], "0", "{row}");
            assert!(corner < 0.5, "{row}");
        }
    }
    let versus = report
        .lines()
        .find_map(|l| l.strip_prefix("semskill's corners against OpenCV's: "))
        .unwrap_or_else(|| panic!("the comparison line in {report}"));
    let corners: usize = versus
        .rsplit_once("over ")
        .and_then(|(_, n)| n.strip_suffix(" corners"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{versus}"));
    // At most the 2 frames' 6 markers' 4 corners each, found by both.
    assert!(corners > 0 && corners <= 48, "{versus}");
    let bad = semskill(&["bench", "markers", "--frames", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
}

#[test]
fn bench_ros_round_trips_the_session_and_exports_every_executed_study_run() {
    let out = semskill(&["bench", "ros", "--frames", "300"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(
        report.contains("session: 300 frames (0.2 min at 30 Hz), 3 cubes;"),
        "{report}"
    );
    for step in [
        "baseline: read the recording's JSON Lines",
        "export: recording -> MCAP (network included)",
        "import: MCAP -> recording",
    ] {
        assert!(
            report.lines().any(|l| l.starts_with(step)),
            "{step} in {report}"
        );
    }
    // The rate is printed against its target (met or not: speed is not tested here).
    let rate = report
        .lines()
        .filter_map(|l| l.strip_prefix("import: "))
        .find(|l| l.contains("TF messages/s on one core (target >= 10000: "))
        .unwrap_or_else(|| panic!("the import rate line in {report}"));
    assert!(rate.contains("export of the session: "), "{rate}");
    let runs = report
        .lines()
        .find_map(|l| l.strip_prefix("study runs: "))
        .unwrap_or_else(|| panic!("the study runs line in {report}"));
    let count: usize = runs.split_whitespace().next().unwrap().parse().unwrap();
    assert!(count >= 1, "{runs}");
    let bad = semskill(&["bench", "ros", "--frames", "2"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
}

#[test]
fn bench_robotcode_emits_and_interprets_every_language_with_the_commands_of_drl() {
    let out = semskill(&["bench", "robotcode", "--teachers", "2"]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        stdout,
        text(&out.stderr)
    );
    // Two teachers: teacher #2's library and its two executed plans (as bench study's).
    assert!(
        stdout.contains("1 skill module(s), 2 task program(s) of the study"),
        "{stdout}"
    );
    let mut moves = Vec::new();
    for language in ["drl", "urscript", "rapid", "krl"] {
        let row = fields(row(&stdout, &format!("{language} ")));
        // language, module ms, program ms, interpret ms, bytes, moves, emit/DRL, interp/DRL.
        assert_eq!(row.len(), 8, "{row:?}");
        let bytes: usize = row[4].parse().unwrap();
        assert!(bytes > 1000, "{language}: a program of {bytes} bytes");
        moves.push(row[5].to_string());
        if language == "drl" {
            assert_eq!(&row[6..], ["1.00", "1.00"], "DRL is the baseline");
        }
        assert!(
            stdout.contains(&format!("{language:<9} interprets the 2 programs in"))
                && stdout.contains("s of simulated execution"),
            "{stdout}"
        );
    }
    // Each language's programs make as many moves (the bench fails on other commands).
    assert!(
        moves.iter().all(|m| *m == moves[0] && m != "0"),
        "{moves:?}"
    );

    let bad = semskill(&["bench", "robotcode", "--teachers", "9"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
    assert!(
        text(&bad.stderr).contains("--teachers"),
        "{}",
        text(&bad.stderr)
    );
}
