//! `semskill study` end to end through the binary: a reduced study on a temporary directory.

mod common;

use common::{semskill, stderr, stdout};

#[test]
fn a_two_teacher_study_writes_its_directory_and_a_versioned_report() {
    let root = tempfile::tempdir().expect("tempdir");
    let out = semskill(root.path(), &["study", "--teachers", "2", "--out", "study"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("planned") && text.contains("#1") && text.contains("#2"),
        "{text}"
    );
    let phrase = "no skill takes a cube off another cube: demonstrate unstack";
    assert!(text.contains(phrase), "{text}");
    // Not a terminal: one plain progress line per phase.
    assert!(
        stderr(&out).contains("planning done (4)"),
        "{}",
        stderr(&out)
    );

    let dir = root.path().join("study");
    for file in [
        "report.json",
        "report.txt",
        "teachers/1/recording.jsonl",
        "teachers/1/domain.pddl",
        "teachers/1/skills.drl",
        "teachers/1/skills.json",
        "teachers/2/domain.pddl",
        "problems/1_2.pddl",
        "problems/2_1.pddl",
        "plans/2/1_2.plan",
        "programs/2/1_2.drl",
        "scenes/2.jsonl",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("read"))
            .expect("report.json parses");
    assert_eq!(report["format"], "semskill-study");
    assert_eq!(report["version"], 1);
    assert_eq!(report["runs"].as_array().map(Vec::len), Some(4));
    assert_eq!(report["teachers"][0]["teacher"], 1);
    assert_eq!(report["totals"]["runs"], 4);
    // Cubes of one class: nothing merges by class, and the table has no such section.
    for t in report["teachers"].as_array().expect("teachers") {
        assert_eq!(t["by_class"], serde_json::json!([]), "{t}");
    }
    assert!(!text.contains("learned by class"), "{text}");

    // What the study wrote is what the other commands read: plan a problem against a domain.
    let plan = semskill(
        &dir,
        &["plan", "teachers/2/domain.pddl", "problems/2_1.pddl"],
    );
    assert_eq!(plan.status.code(), Some(0), "{}", stderr(&plan));
    let unsolvable = semskill(
        &dir,
        &["plan", "teachers/1/domain.pddl", "problems/1_2.pddl"],
    );
    assert_eq!(
        unsolvable.status.code(),
        Some(11),
        "{}",
        stderr(&unsolvable)
    );
    // The planner names the same cause in the same words as the study's report (teacher #1
    // never demonstrated unstack).
    assert!(
        stderr(&unsolvable).contains(&format!("semskill: unsolvable: {phrase}\n")),
        "{}",
        stderr(&unsolvable)
    );
    // One task program from a plan and the scene of its initial arrangement.
    let program = semskill(
        &dir,
        &[
            "program",
            "--skills",
            "teachers/2/skills.json",
            "--plan",
            "plans/2/1_2.plan",
            "--scene",
            "scenes/1.jsonl",
        ],
    );
    assert_eq!(program.status.code(), Some(0), "{}", stderr(&program));
    assert!(stdout(&program).contains("# Task program"));
    // The study's libraries record the wiring they were generated with, as `learn`'s do.
    assert!(
        stdout(&program).contains("# Robot configuration: as recorded in skills.json."),
        "{}",
        stdout(&program)
    );
}

#[test]
fn a_teacher_count_outside_the_study_is_bad_input_and_writes_nothing() {
    let root = tempfile::tempdir().expect("tempdir");
    let out = semskill(root.path(), &["study", "--teachers", "9", "--out", "study"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--teachers"), "{}", stderr(&out));
    assert!(!root.path().join("study").exists());
}

#[test]
fn a_study_runs_in_another_cell_from_a_file() {
    let root = tempfile::tempdir().expect("tempdir");
    let cell = common::root().join("examples/cells/arc-cell.toml");
    let cell = cell.to_str().expect("utf-8 path");
    let out = semskill(
        root.path(),
        &["study", "--teachers", "2", "--cell", cell, "--out", "arc"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let dir = root.path().join("arc");
    let problem = std::fs::read_to_string(dir.join("problems/2_1.pddl")).expect("problem");
    // The cell's own names, and the object nobody moves is in every problem, unchanged.
    assert!(
        problem.contains("block_orange")
            && problem.contains("(is_occupying_spot block_spare parking)"),
        "{problem}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("read"))
            .expect("report.json parses");
    // Teacher #2 demonstrated all four atomic skills: both its runs are planned and executed.
    assert_eq!(report["teachers"][1]["planned"], 2, "{}", stdout(&out));
    assert_eq!(report["teachers"][1]["executed"], 2, "{}", stdout(&out));
    // The spare block is declared fixed: the problems say so, and no plan touches it.
    assert!(
        problem.starts_with("; block_spare: fixed, never moved and nothing put on it")
            && !problem.contains("(is_clear_from_top block_spare)"),
        "{problem}"
    );
    let mut plans = 0;
    for teacher in std::fs::read_dir(dir.join("plans")).expect("plans") {
        for entry in std::fs::read_dir(teacher.expect("teacher").path()).expect("plans") {
            let plan = std::fs::read_to_string(entry.expect("entry").path()).expect("plan");
            assert!(!plan.contains("block_spare"), "{plan}");
            plans += 1;
        }
    }
    assert!(plans >= 2, "{plans} plan(s)");
}

#[test]
fn a_bad_cell_file_is_bad_input_named_by_file_and_field_and_writes_nothing() {
    let root = tempfile::tempdir().expect("tempdir");
    let arc = std::fs::read_to_string(common::root().join("examples/cells/arc-cell.toml"))
        .expect("arc cell");
    let cases = [
        // A typo in a field: the TOML reader names the line.
        (
            "typo.toml",
            arc.replace("reach_m = 0.9", "reach_mm = 900"),
            "reach_mm",
        ),
        // The valve on another output than the generated code drives.
        (
            "wired.toml",
            arc.replace("output = 1\n", "output = 2\n"),
            "field gripper.wiring: the cell's valve is monostable on flange output 2",
        ),
        // Valid as a cell, but the study's teachers need three objects.
        (
            "two.toml",
            {
                let cut = arc.find("# Never moved").expect("marker");
                let end = arc
                    .find("# The arrangement the cell starts in")
                    .expect("marker");
                let mut t = format!("{}{}", &arc[..cut], &arc[end..]);
                let white = t.find("[[objects]]\nid = \"block_white\"").expect("white");
                let next = t[white..].find("\n\n").expect("end") + white;
                t.replace_range(white..next, "");
                t.replace(
                    "[[initial]]\nobject = \"block_white\"\non = \"right\"\n",
                    "",
                )
                .replace(
                    "[[initial]]\nobject = \"block_spare\"\non = \"parking\"\n",
                    "",
                )
            },
            "field objects",
        ),
    ];
    for (name, text, expected) in cases {
        std::fs::write(root.path().join(name), text).expect("write");
        let out = semskill(root.path(), &["study", "--cell", name, "--out", "s"]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains(name) && err.contains(expected),
            "{name}: {err}"
        );
        assert!(!root.path().join("s").exists(), "{name}");
    }
    let out = semskill(
        root.path(),
        &["study", "--cell", "missing.toml", "--out", "s"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("missing.toml"), "{}", stderr(&out));
}

/// Stacks of an arrangement as the report writes it: `spot_a:[bottom,top] spot_b:[] …`.
fn stacks(text: &str) -> Vec<Vec<String>> {
    text.split_whitespace()
        .map(|part| {
            let (_, cubes) = part.split_once(':').expect("spot:[…]");
            cubes
                .trim_matches(|c| c == '[' || c == ']')
                .split(',')
                .filter(|c| !c.is_empty())
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// Brute force over the blocks world of the study (cubes on spots and on each other, one
/// gripper): can `goal` be reached from `init` with pick (a clear cube off a spot), place (onto an
/// empty spot), stack (onto a clear cube) and, if `unstack`, picking a clear cube off another?
fn reachable(init: &[Vec<String>], goal: &[Vec<String>], unstack: bool) -> bool {
    use std::collections::{BTreeSet, VecDeque};
    type State = (Vec<Vec<String>>, Option<String>);
    let start: State = (init.to_vec(), None);
    let mut seen: BTreeSet<State> = BTreeSet::from([start.clone()]);
    let mut queue = VecDeque::from([start]);
    while let Some((spots, held)) = queue.pop_front() {
        if held.is_none() && spots == goal {
            return true;
        }
        let mut next: Vec<State> = Vec::new();
        match &held {
            None => {
                for (i, stack) in spots.iter().enumerate() {
                    if stack.len() == 1 || (unstack && stack.len() > 1) {
                        let mut s = spots.clone();
                        let top = s[i].pop();
                        next.push((s, top));
                    }
                }
            }
            Some(cube) => {
                for i in 0..spots.len() {
                    // Onto an empty spot (place) or onto the clear top of a stack (stack).
                    let mut s = spots.clone();
                    s[i].push(cube.clone());
                    next.push((s, None));
                }
            }
        }
        for state in next {
            if seen.insert(state.clone()) {
                queue.push_back(state);
            }
        }
    }
    false
}

#[test]
fn the_full_study_meets_the_protocols_expectations() {
    let root = tempfile::tempdir().expect("tempdir");
    let out = semskill(root.path(), &["study", "--out", "study"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.path().join("study/report.json")).expect("read"),
    )
    .expect("report.json parses");
    let totals = &report["totals"];
    assert_eq!(totals["runs"], 448, "{text}");
    // The perception-based verdict never contradicts the simulator's ground truth.
    assert_eq!(totals["verdicts_contradicted_by_truth"], 0, "{text}");

    let teachers = report["teachers"].as_array().expect("teachers");
    assert_eq!(teachers.len(), 8);
    for t in teachers {
        let kinds: Vec<&str> = t["skills"]
            .as_array()
            .expect("skills")
            .iter()
            .filter_map(|s| s["kind"].as_str())
            .collect();
        let all_four = ["pick", "place", "stack", "unstack"]
            .iter()
            .all(|k| kinds.contains(k));
        if all_four {
            // Every teacher with the four atomic skills solves and executes every problem.
            assert_eq!(t["planned"], 56, "teacher {}: {text}", t["teacher"]);
            assert_eq!(t["executed"], 56, "teacher {}: {text}", t["teacher"]);
        }
    }

    // Teacher #1 never demonstrated unstack: it fails exactly the problems that a brute-force
    // search finds solvable with unstack and not without, and the report says so in its terms.
    let first = &teachers[0];
    assert_eq!(first["teacher"], 1);
    assert_eq!(first["demonstrated"]["unstack"], 0);
    let mut need_unstack = Vec::new();
    for p in report["problems"].as_array().expect("problems") {
        let init = stacks(p["init"].as_str().expect("init"));
        let goal = stacks(p["goal"].as_str().expect("goal"));
        assert!(reachable(&init, &goal, true), "{} is solvable", p["id"]);
        if !reachable(&init, &goal, false) {
            need_unstack.push(p["id"].as_str().expect("id").to_string());
        }
    }
    let missing = first["missing_skills"].as_array().expect("missing skills");
    assert_eq!(missing.len(), 1, "{missing:?}");
    assert_eq!(missing[0]["kinds"], serde_json::json!(["unstack"]));
    let failed: Vec<String> = missing[0]["problems"]
        .as_array()
        .expect("ids")
        .iter()
        .filter_map(|p| p.as_str().map(str::to_string))
        .collect();
    assert_eq!(failed, need_unstack);
    assert_eq!(first["planned"], 56 - need_unstack.len());
    assert_eq!(first["executed"], first["planned"]);
    let message = format!(
        "{} problems without a plan: no skill takes a cube off another cube: demonstrate unstack",
        need_unstack.len()
    );
    assert_eq!(missing[0]["message"], message.as_str());
    assert!(text.contains(&message), "{text}");
    // Beside the paper's figure.
    assert!(text.contains("the paper: 419/448 (93.5 %)"), "{text}");
}
