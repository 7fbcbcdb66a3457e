//! End to end through the binary: `semskill plan` explains unsolvable tasks with the cause a
//! person can act on (in skills for a learned domain, in PDDL terms for any other), and
//! `--time-limit` bounds the whole command.

mod common;

use common::{root, semskill, stderr, stdout};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn example(name: &str) -> PathBuf {
    root().join("examples/paper-cell").join(name)
}

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// The shipped recording with its third demonstration (unstack) no longer pressed: its frames
/// stay (the cell moves the same), its start, stop, gripper and waypoint events are gone.
fn recording_without_unstack() -> String {
    let text = std::fs::read_to_string(example("demonstrations.jsonl")).expect("example");
    let mut starts = 0;
    let mut inside = false;
    let mut out = String::new();
    for line in text.lines() {
        let mut line = line.to_string();
        if line.contains(r#""event":"start""#) {
            starts += 1;
            inside = starts == 3;
        }
        if inside {
            if line.contains(r#""event":"stop""#) {
                inside = false;
            }
            for event in ["start", "stop", "gripper", "waypoint"] {
                line = line.replace(&format!(r#","event":"{event}""#), "");
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    assert_eq!(starts, 4, "the example has four demonstrations");
    out
}

/// Learns `recording` into `dir/learned`; returns the learn command's stdout.
fn learn(dir: &Path, recording: &Path) -> String {
    let learned = dir.join("learned");
    let run = semskill(dir, &["learn", arg(recording), "--out", arg(&learned)]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    stdout(&run)
}

/// The README's tower problem against `dir/learned`, written to `dir/tower.pddl`.
fn tower_problem(dir: &Path) -> PathBuf {
    let problem = dir.join("tower.pddl");
    let run = semskill(
        dir,
        &[
            "problem",
            "--init",
            arg(&example("scene-spread.jsonl")),
            "--goal",
            arg(&example("scene-tower.jsonl")),
            "--domain",
            arg(&dir.join("learned")),
            "-o",
            arg(&problem),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    problem
}

#[test]
fn a_tower_taught_without_unstack_exits_11_asking_for_unstack_as_the_study_does() {
    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("no-unstack.jsonl");
    std::fs::write(&recording, recording_without_unstack()).unwrap();
    let learned = learn(dir.path(), &recording);
    assert!(learned.contains("learned 3 skill(s)"), "{learned}");
    assert!(!learned.contains("\n  unstack "), "{learned}");
    let problem = tower_problem(dir.path());
    let domain = dir.path().join("learned/domain.pddl");

    let run = semskill(dir.path(), &["plan", arg(&domain), arg(&problem)]);
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    assert!(stdout(&run).is_empty(), "{}", stdout(&run));
    let text = stderr(&run);
    // The phrase the study's report uses for the same cause, from the same table.
    let phrase = skill::explain::Need::all(&[skill::SkillKind::Unstack], "cube").to_string();
    assert_eq!(
        phrase,
        "no skill takes a cube off another cube: demonstrate unstack"
    );
    assert!(
        text.starts_with(&format!("semskill: unsolvable: {phrase}\n")),
        "{text}"
    );
    assert!(exec::report::missing_message(1, &["unstack".to_string()], "cube").ends_with(&phrase));
    // Then the planner's own account, in PDDL terms.
    assert!(
        text.contains("(is_clear_from_top cube_red)")
            && text.contains("`stack` deletes them and no action adds them back"),
        "{text}"
    );
    assert!(
        text.ends_with("  no plan exists: search exhausted all 13 reachable states without reaching the goal\n"),
        "{text}"
    );

    // With the unstack demonstration, the same problem has the README's plan.
    let full = tempfile::tempdir().unwrap();
    learn(full.path(), &example("demonstrations.jsonl"));
    let problem = tower_problem(full.path());
    let run = semskill(
        full.path(),
        &[
            "plan",
            arg(&full.path().join("learned/domain.pddl")),
            arg(&problem),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
}

#[test]
fn a_floating_cube_is_named_as_the_scenes_fault() {
    let dir = tempfile::tempdir().unwrap();
    learn(dir.path(), &example("demonstrations.jsonl"));
    let problem = tower_problem(dir.path());
    // cube_yellow seen in the air: on no spot (spot_a then looks empty) and on no cube.
    let text = std::fs::read_to_string(&problem).unwrap();
    let floating = text.replace(
        "(is_occupying_spot cube_yellow spot_a))",
        "(is_spot_empty spot_a))",
    );
    assert_ne!(floating, text);
    std::fs::write(&problem, floating).unwrap();
    let domain = dir.path().join("learned/domain.pddl");
    let run = semskill(dir.path(), &["plan", arg(&domain), arg(&problem)]);
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    let text = stderr(&run);
    assert!(
        text.starts_with(
            "semskill: unsolvable: no skill can grasp cube_yellow: in the initial scene it rests on no spot and on no other cube"
        ),
        "{text}"
    );
    // Why (is_holding ?g cube_yellow) never holds, down to the cycle.
    assert!(
        text.contains("needs (is_holding ?g cube_yellow), which never holds: ")
            && text.contains("`pick` needs (is_occupying_spot cube_yellow ?s)")
            && text.contains("again: a cycle, and none of its atoms holds initially"),
        "{text}"
    );
}

const BLOCKSWORLD_WITHOUT_UNSTACK: &str = "(define (domain blocksworld)
  (:requirements :strips)
  (:predicates (clear ?x) (ontable ?x) (handempty) (holding ?x) (on ?x ?y))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y))))";

/// A tabletop with spots in IPC style (its own predicate names), without unstack.
const SPOTS_WITHOUT_UNSTACK: &str = "(define (domain spots)
  (:requirements :strips :typing)
  (:types block spot)
  (:predicates (at ?b - block ?s - spot) (free ?s - spot) (clear ?b - block)
               (on ?b ?c - block) (holding ?b - block) (handempty))
  (:action lift :parameters (?b - block ?s - spot)
    :precondition (and (at ?b ?s) (clear ?b) (handempty))
    :effect (and (holding ?b) (free ?s) (not (at ?b ?s)) (not (handempty))))
  (:action drop :parameters (?b - block ?s - spot)
    :precondition (and (holding ?b) (free ?s))
    :effect (and (at ?b ?s) (handempty) (not (free ?s)) (not (holding ?b))))
  (:action stack :parameters (?b ?c - block)
    :precondition (and (holding ?b) (clear ?c))
    :effect (and (on ?b ?c) (handempty) (not (clear ?c)) (not (holding ?b)))))";

#[test]
fn an_ipc_domain_missing_an_action_is_explained_in_pddl_terms() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("bw.pddl"), BLOCKSWORLD_WITHOUT_UNSTACK).unwrap();
    std::fs::write(
        d.join("bw-p.pddl"),
        "(define (problem p) (:domain blocksworld) (:objects a b)
           (:init (on b a) (ontable a) (clear b) (handempty)) (:goal (on a b)))",
    )
    .unwrap();
    let run = semskill(d, &["plan", "bw.pddl", "bw-p.pddl"]);
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    assert_eq!(
        stderr(&run),
        "semskill: unsolvable: goal atom (on a b) is unreachable: action `stack` adds it but \
         needs (holding a), which never holds: action `pick-up` adds it but needs (clear a), \
         which never holds: actions `put-down`, `stack` add it but need (holding a) again: a \
         cycle, and none of its atoms holds initially\n"
    );

    // Each goal atom is reachable alone; search exhausts the states, and the cause is the
    // clear tops that `stack` uses up.
    std::fs::write(d.join("spots.pddl"), SPOTS_WITHOUT_UNSTACK).unwrap();
    std::fs::write(
        d.join("tower.pddl"),
        "(define (problem tower) (:domain spots)
           (:objects y r g - block s1 s2 s3 - spot)
           (:init (at y s1) (at r s2) (at g s3) (clear y) (clear r) (clear g) (handempty))
           (:goal (and (at g s1) (on r g) (on y r))))",
    )
    .unwrap();
    let run = semskill(d, &["plan", "spots.pddl", "tower.pddl"]);
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    let text = stderr(&run);
    assert!(
        text.starts_with(
            "semskill: unsolvable: no plan exists: (clear g), (clear r), (clear y) hold initially \
             and `lift`, `stack` need them, but `stack` deletes them and no action adds them \
             back: a plan exists if one did\n"
        ),
        "{text}"
    );
    assert!(text.contains("search exhausted all"), "{text}");
    assert!(!text.contains("demonstrate"), "{text}");
}

#[test]
fn a_time_limit_shorter_than_grounding_stops_grounding_with_exit_12() {
    // The transitive closure of a 200-cycle: 40,000 atoms and 8 million joins, which take
    // seconds to ground (far more than the limit); the goal is one no action adds, which
    // grounding would prove unsolvable (exit 11) if it ran to its end.
    let dir = tempfile::tempdir().unwrap();
    let n = 200;
    let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
    let init: Vec<String> = (0..n)
        .map(|i| format!("(r o{i} o{})", (i + 1) % n))
        .collect();
    std::fs::write(
        dir.path().join("d.pddl"),
        "(define (domain closure) (:requirements :strips)
           (:predicates (r ?x ?y) (never))
           (:action link :parameters (?x ?y ?z) :precondition (and (r ?x ?y) (r ?y ?z))
             :effect (r ?x ?z)))",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("p.pddl"),
        format!(
            "(define (problem p) (:domain closure) (:objects {}) (:init {}) (:goal (never)))",
            objects.join(" "),
            init.join(" ")
        ),
    )
    .unwrap();
    let started = Instant::now();
    let run = semskill(
        dir.path(),
        &["plan", "d.pddl", "p.pddl", "--time-limit", "0.2"],
    );
    let took = started.elapsed();
    assert_eq!(run.status.code(), Some(12), "{}", stderr(&run));
    assert_eq!(
        stderr(&run),
        "semskill: stopped by the time limit while grounding\n"
    );
    assert!(stdout(&run).is_empty());
    // Generous: the deadline is 0.2 s; only a grounding that ignored it would take this long.
    assert!(took < Duration::from_secs(30), "{took:?}");
}

#[test]
fn a_plan_found_in_time_is_printed_even_when_its_improvement_is_cut_short() {
    let dir = tempfile::tempdir().unwrap();
    learn(dir.path(), &example("demonstrations.jsonl"));
    let problem = tower_problem(dir.path());
    let domain = dir.path().join("learned/domain.pddl");
    let readme_plan =
        std::fs::read_to_string(root().join("crates/semskill/tests/golden/tower/plan.txt"))
            .unwrap();
    // Whatever the machine's speed, each limit ends one of three ways, each consistent.
    for limit in [
        "0.0005", "0.001", "0.002", "0.004", "0.008", "0.016", "0.064", "60",
    ] {
        let run = semskill(
            dir.path(),
            &["plan", arg(&domain), arg(&problem), "--time-limit", limit],
        );
        let (out, err) = (stdout(&run), stderr(&run));
        match run.status.code() {
            // No plan before the deadline: nothing on stdout, the phase named.
            Some(12) => {
                assert!(out.is_empty(), "{limit}: {out}");
                assert!(
                    err.starts_with("semskill: stopped by the time limit "),
                    "{err}"
                );
            }
            Some(0) if err.contains("cut the plan's improvement short") => {
                // The search's plan (14 steps) or a shorter one it was cut down to by then;
                // every step valid.
                let steps = out.lines().filter(|l| l.starts_with('(')).count();
                assert!((10..=14).contains(&steps), "{limit}: {out}");
                assert!(err.contains("of the search's 14"), "{err}");
                std::fs::write(dir.path().join("cut.plan"), &out).unwrap();
                let check = semskill(
                    dir.path(),
                    &["validate", arg(&domain), arg(&problem), "cut.plan"],
                );
                assert_eq!(check.status.code(), Some(0), "{limit}: {}", stdout(&check));
            }
            // The pass ran to its end: the README's plan, as without a limit.
            Some(0) => assert_eq!(out, readme_plan, "{limit}: {err}"),
            other => panic!("{limit}: {other:?}: {err}"),
        }
        if limit == "60" {
            assert_eq!(run.status.code(), Some(0), "{err}");
            assert_eq!(out, readme_plan);
        }
    }
}
