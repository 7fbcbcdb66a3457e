//! `semskill study --cell examples/cells/kitting.toml` end to end through the binary: the
//! kitting study learns skills into and out of trays over a type hierarchy, every plan it
//! finds validates and is executed to the goal, every problem it cannot plan names a skill
//! the domain really lacks, and the same study twice writes the same files.

mod common;

use common::{semskill, stderr, stdout};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every file under `dir`, relative, with its bytes.
fn files_under(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("read dir") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let bytes = std::fs::read(&path).expect("read");
                out.insert(path.strip_prefix(dir).expect("under").to_path_buf(), bytes);
            }
        }
    }
    out
}

/// report.json without what varies between runs (timings).
fn without_timings(bytes: &[u8]) -> Value {
    let mut report: Value = serde_json::from_slice(bytes).expect("report.json");
    report.as_object_mut().expect("object").remove("timings");
    for run in report["runs"].as_array_mut().expect("runs") {
        run["plan"].as_object_mut().expect("plan").remove("time_ms");
    }
    report
}

/// A domain's actions: name and the type of `?x`, the part every learned skill moves.
fn actions_of(domain: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut lines = domain.lines();
    while let Some(line) = lines.next() {
        let Some(name) = line.trim().strip_prefix("(:action ") else {
            continue;
        };
        let params = lines.next().unwrap_or_default();
        // `:parameters (?g - gripper ?x ?y - cube)`: the type after ?x's group.
        let after = params.split("?x").nth(1).unwrap_or_default();
        let ty = after
            .split(" - ")
            .nth(1)
            .and_then(|t| t.split([' ', ')']).next())
            .unwrap_or_default();
        out.push((name.trim().to_string(), ty.to_string()));
    }
    out
}

/// Whether a domain has a skill of `need`: `pick`, `place_into_tray` (its name, or with a
/// repeat's suffix `_2`), or `place[cube]`: such a skill whose part is a cube or any part.
fn has_role(actions: &[(String, String)], need: &str) -> bool {
    let (role, class) = match need.strip_suffix(']').and_then(|n| n.split_once('[')) {
        Some((role, class)) => (role, Some(class)),
        None => (need, None),
    };
    actions.iter().any(|(name, ty)| {
        let named = name == role
            || name
                .strip_prefix(role)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()));
        named && class.is_none_or(|c| ty == c || ty == "part")
    })
}

fn study(root: &Path, out: &str) -> std::process::Output {
    let cell = common::root().join("examples/cells/kitting.toml");
    let cell = cell.to_str().expect("utf-8 path");
    semskill(root, &["study", "--cell", cell, "--out", out])
}

#[test]
fn the_kitting_study_executes_every_plan_and_names_the_skills_to_demonstrate() {
    let root = tempfile::tempdir().expect("tempdir");
    let out = study(root.path(), "k");
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let table = stdout(&out);
    let dir = root.path().join("k");
    let report: Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).expect("report"))
            .expect("report.json parses");

    // Three kitting teachers, sixteen named problems, every problem against every domain.
    let teachers = report["teachers"].as_array().expect("teachers");
    let problems = report["problems"].as_array().expect("problems");
    let runs = report["runs"].as_array().expect("runs");
    assert_eq!(teachers.len(), 3, "{table}");
    assert_eq!(problems.len(), 16, "{table}");
    assert_eq!(runs.len(), 48);
    assert!(
        report.get("paper").is_none(),
        "no paper figures beside kitting"
    );
    for p in problems {
        let name = p["name"].as_str().expect("a kitting problem has a name");
        assert_eq!(p["id"].as_str(), Some(name.replace(' ', "_").as_str()));
        assert!(p.get("init_teacher").is_none(), "{p}");
        // The arrangements are described with the trays and what is inside them.
        assert!(p["goal"].as_str().expect("goal").contains("tray_1{"), "{p}");
    }
    assert!(table.contains("time: planning per run: median"), "{table}");

    // The learned domains: the type hierarchy, skills into and out of trays.
    let mut actions = BTreeSet::new();
    for t in 1..=3 {
        let domain =
            std::fs::read_to_string(dir.join(format!("teachers/{t}/domain.pddl"))).expect("domain");
        assert!(
            domain.contains("- part") && domain.contains("tray - container"),
            "teacher {t}:\n{domain}"
        );
        for line in domain.lines() {
            if let Some(name) = line.trim().strip_prefix("(:action ") {
                actions.insert(name.trim().to_string());
            }
        }
    }
    for expected in [
        "place_into_tray",
        "pick_from_tray",
        "stack",
        "pick",
        "place",
    ] {
        assert!(actions.contains(expected), "{expected}: {actions:?}");
    }

    // Merging by class is told: teacher 1 puts a cylinder and then a cube into a tray, one
    // skill over `part`, said in report.json, in the table, and by `semskill learn` on the
    // same recording in the same words.
    let by_class: Vec<&str> = teachers[0]["by_class"]
        .as_array()
        .expect("by_class")
        .iter()
        .map(|l| l.as_str().expect("a line"))
        .collect();
    let merge = by_class
        .iter()
        .find(|l| l.contains(": merged into place_into_tray over part (cube, cylinder)"))
        .unwrap_or_else(|| panic!("{by_class:?}"));
    assert!(merge.starts_with("teachers/1/recording.jsonl:"), "{merge}");
    assert!(table.contains("learned by class:\n"), "{table}");
    assert!(table.contains(&format!("  teacher #1: {merge}")), "{table}");
    // Beside the study's directory, which the determinism check below compares whole.
    let learned = root.path().join("learned_1");
    let learned = learned.to_str().expect("utf-8 path");
    let learn = semskill(
        &dir,
        &["learn", "teachers/1/recording.jsonl", "--out", learned],
    );
    assert_eq!(learn.status.code(), Some(0), "{}", stderr(&learn));
    assert!(
        stdout(&learn).contains(&format!("  (merged)         from {merge}")),
        "{}",
        stdout(&learn)
    );

    // Every plan found validates against its domain and problem, and was executed to the
    // goal: by perception and by the simulator's ground truth.
    let mut plans = 0;
    for run in runs {
        let (teacher, problem) = (&run["teacher"], run["problem"].as_str().expect("id"));
        if run["plan"]["status"] != "solved" {
            assert!(run["execution"].is_null(), "{run}");
            continue;
        }
        plans += 1;
        let e = &run["execution"];
        assert_eq!(e["reached"], true, "teacher {teacher} {problem}: {e}");
        assert_eq!(e["truth_reached"], true, "teacher {teacher} {problem}: {e}");
        let validate = semskill(
            &dir,
            &[
                "validate",
                &format!("teachers/{teacher}/domain.pddl"),
                &format!("problems/{problem}.pddl"),
                &format!("plans/{teacher}/{problem}.plan"),
            ],
        );
        assert_eq!(
            validate.status.code(),
            Some(0),
            "teacher {teacher} {problem}: {}",
            stderr(&validate)
        );
    }
    assert!(plans > 0, "{table}");
    assert_eq!(report["totals"]["executed"], plans, "{table}");

    // Every run without a plan is told with skills to demonstrate: roles its teacher's library
    // lacks and another teacher's has, in the words of the phrase table.
    let names: Vec<Vec<(String, String)>> = (1..=3)
        .map(|t| {
            actions_of(
                &std::fs::read_to_string(dir.join(format!("teachers/{t}/domain.pddl")))
                    .expect("domain"),
            )
        })
        .collect();
    let mut told = 0;
    for (i, t) in teachers.iter().enumerate() {
        for m in t["missing_skills"].as_array().expect("missing") {
            let message = m["message"].as_str().expect("message");
            let kinds: Vec<&str> = m["kinds"]
                .as_array()
                .expect("kinds")
                .iter()
                .map(|k| k.as_str().expect("kind"))
                .collect();
            assert!(!kinds.is_empty(), "{m}");
            for kind in &kinds {
                assert!(!has_role(&names[i], kind), "teacher {}: has {kind}", i + 1);
                assert!(
                    names.iter().any(|n| has_role(n, kind)),
                    "no teacher has {kind}"
                );
                let role = kind.split('[').next().unwrap_or(kind);
                assert!(message.contains(role), "{message}");
            }
            assert!(message.contains(": demonstrate "), "{message}");
            assert!(table.contains(message), "{table}");
            told += m["problems"].as_array().expect("problems").len();
        }
    }
    let unplanned = runs
        .iter()
        .filter(|r| r["plan"]["status"] != "solved")
        .count();
    assert_eq!(told, unplanned, "{table}");
    assert_eq!(report["totals"]["lost_otherwise"], 0, "{table}");

    // Deterministic: the same study again writes the same files (the report but its timings).
    let again = study(root.path(), "k2");
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    let (a, b) = (files_under(&dir), files_under(&root.path().join("k2")));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (path, bytes) in &a {
        let name = path.to_str().expect("utf-8");
        if name == "report.json" {
            assert_eq!(without_timings(bytes), without_timings(&b[path]));
        } else if name != "report.txt" {
            assert!(bytes == &b[path], "{name} differs");
        }
    }
}

#[test]
fn the_kitting_study_has_three_teachers() {
    let root = tempfile::tempdir().expect("tempdir");
    let cell = common::root().join("examples/cells/kitting.toml");
    let cell = cell.to_str().expect("utf-8 path");
    let out = semskill(
        root.path(),
        &["study", "--cell", cell, "--teachers", "4", "--out", "k"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out)
            .contains("--teachers: 4 is not in 1..=3 (the kitting study has three teachers)"),
        "{}",
        stderr(&out)
    );
    assert!(!root.path().join("k").exists());
}
