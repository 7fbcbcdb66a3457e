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
    assert!(
        text.contains("need a skill that unstacks a cube: demonstrate it"),
        "{text}"
    );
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
}

#[test]
fn a_teacher_count_outside_the_study_is_bad_input_and_writes_nothing() {
    let root = tempfile::tempdir().expect("tempdir");
    let out = semskill(root.path(), &["study", "--teachers", "9", "--out", "study"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--teachers"), "{}", stderr(&out));
    assert!(!root.path().join("study").exists());
}
