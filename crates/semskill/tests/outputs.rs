//! Outputs a user can trust, end to end through the binary: output directories hold a manifest
//! and semskill never deletes or overwrites what it did not write; write failures are exit 2
//! with the path, found before any long work; errors name their files; one `-o/--out` option.

mod common;

use common::{root, semskill, stderr, stdout};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

const MANIFEST: &str = ".semskill-manifest.json";

fn example(name: &str) -> PathBuf {
    root().join("examples/paper-cell").join(name)
}

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// Every file under `dir` with its contents and mtime (what "untouched" means).
fn listing(dir: &Path) -> BTreeMap<String, (Vec<u8>, SystemTime)> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, (Vec<u8>, SystemTime)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let entry = entry.unwrap();
            let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
            let meta = entry.metadata().unwrap();
            if meta.is_dir() {
                walk(&entry.path(), &format!("{name}/"), out);
            } else {
                let contents = std::fs::read(entry.path()).unwrap();
                out.insert(name, (contents, meta.modified().unwrap()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

/// The issue's folder: a recording and the user's notes.
fn users_folder(parent: &Path) -> PathBuf {
    let p = parent.join("p");
    std::fs::create_dir(&p).unwrap();
    std::fs::copy(
        example("demonstrations.jsonl"),
        p.join("demonstrations.jsonl"),
    )
    .unwrap();
    std::fs::write(p.join("notes.txt"), "x\n").unwrap();
    p
}

fn learn(cwd: &Path, recording: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["learn", arg(recording), "--out", out];
    args.extend_from_slice(extra);
    semskill(cwd, &args)
}

/// Root ignores file modes, so a read-only folder only stops other users.
fn running_as_root() -> bool {
    use std::os::unix::fs::MetadataExt;
    // /proc/self belongs to the process's effective user.
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

#[test]
fn learn_into_a_folder_of_the_users_files_is_refused_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = users_folder(dir.path());
    let before = listing(&p);
    let run = learn(dir.path(), &p.join("demonstrations.jsonl"), "p", &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    let err = stderr(&run);
    assert!(
        err.contains("p: ") && err.contains("notes.txt") && err.contains("demonstrations.jsonl"),
        "{err}"
    );
    assert!(err.contains("--force"), "{err}");
    assert_eq!(listing(&p), before, "nothing written, nothing removed");
}

#[test]
fn learn_with_force_writes_beside_the_users_files_and_relearning_keeps_them() {
    let dir = tempfile::tempdir().unwrap();
    let p = users_folder(dir.path());
    let before = listing(&p);
    let recording = p.join("demonstrations.jsonl");
    let run = learn(dir.path(), &recording, "p", &["--force"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let first = listing(&p);
    for (name, contents_and_mtime) in &before {
        assert_eq!(
            first.get(name),
            Some(contents_and_mtime),
            "{name} was touched"
        );
    }
    let manifest = std::fs::read_to_string(p.join(MANIFEST)).unwrap();
    let manifest: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    assert_eq!(manifest["tool"], "semskill");
    assert_eq!(manifest["command"], "learn");
    assert_eq!(
        manifest["files"],
        serde_json::json!(["domain.pddl", "skills.drl", "skills.json"])
    );
    // Still foreign: without --force the next run is refused again; with it, both survive.
    let run = learn(dir.path(), &recording, "p", &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    let run = learn(dir.path(), &recording, "p", &["--force"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let second = listing(&p);
    for name in ["notes.txt", "demonstrations.jsonl"] {
        assert_eq!(second.get(name), before.get(name), "{name} was touched");
    }
    // The same input writes byte-identical outputs, the manifest included.
    for name in ["domain.pddl", "skills.drl", "skills.json", MANIFEST] {
        assert_eq!(second[name].0, first[name].0, "{name}");
    }
}

#[test]
fn relearning_replaces_only_what_the_manifest_lists_and_removes_its_stale_files() {
    let dir = tempfile::tempdir().unwrap();
    let recording = example("demonstrations.jsonl");
    let run = learn(dir.path(), &recording, "learned", &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let learned = dir.path().join("learned");
    // An earlier run that wrote one more file, listed in its manifest.
    std::fs::write(learned.join("old.txt"), "from an earlier run").unwrap();
    let manifest = std::fs::read_to_string(learned.join(MANIFEST)).unwrap();
    std::fs::write(
        learned.join(MANIFEST),
        manifest.replace("\"domain.pddl\",", "\"domain.pddl\",\n    \"old.txt\","),
    )
    .unwrap();
    let run = learn(dir.path(), &recording, "learned", &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(!learned.join("old.txt").exists(), "the stale file is gone");
    assert!(stderr(&run).contains("old.txt"), "{}", stderr(&run));
    assert_eq!(
        std::fs::read_to_string(learned.join(MANIFEST)).unwrap(),
        manifest
    );
}

#[test]
fn a_manifest_naming_a_path_outside_its_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("learned");
    std::fs::create_dir(&learned).unwrap();
    std::fs::write(dir.path().join("precious.txt"), "keep").unwrap();
    std::fs::write(
        learned.join(MANIFEST),
        r#"{"tool":"semskill","version":"0.1.0","command":"learn","files":["../precious.txt"]}"#,
    )
    .unwrap();
    for force in [&[][..], &["--force"][..]] {
        let run = learn(
            dir.path(),
            &example("demonstrations.jsonl"),
            "learned",
            force,
        );
        assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
        assert!(
            stderr(&run)
                .contains("learned/.semskill-manifest.json: field files[0]: `../precious.txt`"),
            "{}",
            stderr(&run)
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.path().join("precious.txt")).unwrap(),
        "keep"
    );
    assert!(!learned.join("domain.pddl").exists());
}

#[test]
fn out_dot_in_a_non_empty_folder_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x"), "mine").unwrap();
    let recording = example("demonstrations.jsonl");
    let run = learn(dir.path(), &recording, ".", &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains(".: is not empty"), "{}", stderr(&run));
    assert_eq!(listing(dir.path()).len(), 1, "nothing written");
    let run = learn(dir.path(), &recording, ".", &["--force"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("x")).unwrap(),
        "mine"
    );
    // An empty folder is fine without --force.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let run = learn(&empty, &recording, ".", &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
}

#[test]
fn out_naming_a_file_is_exit_2_and_leaves_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("f"), "mine").unwrap();
    let run = learn(dir.path(), &example("demonstrations.jsonl"), "f", &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("f: exists and is not a directory"),
        "{}",
        stderr(&run)
    );
    let run = semskill(dir.path(), &["study", "--teachers", "1", "--out", "f"]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("f")).unwrap(),
        "mine"
    );
}

#[test]
fn an_unwritable_output_directory_is_exit_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let recording = example("demonstrations.jsonl");
    // A path under a regular file fails for everyone, root included.
    std::fs::write(dir.path().join("file"), "").unwrap();
    let run = learn(dir.path(), &recording, "file/sub", &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains("file/sub"), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("file is not a directory"),
        "{}",
        stderr(&run)
    );
    // A read-only directory means nothing to root, who writes anyway.
    if !running_as_root() {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        for out in ["ro", "ro/sub"] {
            let run = learn(dir.path(), &recording, out, &[]);
            assert_eq!(run.status.code(), Some(2), "{out}: {}", stderr(&run));
            assert!(stderr(&run).contains(out), "{}", stderr(&run));
        }
        let (spread, tower) = (example("scene-spread.jsonl"), example("scene-tower.jsonl"));
        let run = semskill(
            dir.path(),
            &[
                "problem",
                "--init",
                arg(&spread),
                "--goal",
                arg(&tower),
                "-o",
                "ro/p.pddl",
            ],
        );
        assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn a_study_with_an_unwritable_out_fails_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    let run = semskill(
        dir.path(),
        &["study", "--teachers", "1", "--out", "file/sub"],
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    let err = stderr(&run);
    assert!(err.contains("file/sub"), "{err}");
    assert!(!err.contains(" done ("), "no phase ran: {err}");
    assert!(stdout(&run).is_empty(), "{}", stdout(&run));
    assert_eq!(listing(dir.path()).len(), 1, "nothing written");
}

#[test]
fn study_keeps_the_users_notes_refused_without_force_and_written_beside_them_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "x\n").unwrap();
    let before = listing(&out);
    let run = semskill(dir.path(), &["study", "--teachers", "1", "--out", "study"]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains("notes.txt"), "{}", stderr(&run));
    assert!(
        !stderr(&run).contains(" done ("),
        "refused before any work: {}",
        stderr(&run)
    );
    assert_eq!(listing(&out), before);

    let run = semskill(
        dir.path(),
        &["study", "--teachers", "1", "--out", "study", "--force"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let after = listing(&out);
    assert_eq!(
        after.get("notes.txt"),
        before.get("notes.txt"),
        "the notes survive"
    );
    assert!(after.contains_key("report.json") && after.contains_key(MANIFEST));
    assert!(stdout(&run).contains("wrote study ("), "{}", stdout(&run));
}

#[test]
fn dash_o_naming_a_directory_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("d")).unwrap();
    std::fs::write(
        dir.path().join("dom.pddl"),
        "(define (domain t) (:requirements :strips) (:predicates (p)) (:action a :parameters () :effect (p)))",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("prob.pddl"),
        "(define (problem x) (:domain t) (:init) (:goal (p)))",
    )
    .unwrap();
    let spread = example("scene-spread.jsonl");
    let tower = example("scene-tower.jsonl");
    let demos = example("demonstrations.jsonl");
    let commands: [Vec<&str>; 4] = [
        vec![
            "problem",
            "--init",
            arg(&spread),
            "--goal",
            arg(&tower),
            "-o",
            "d",
        ],
        vec!["plan", "dom.pddl", "prob.pddl", "-o", "d"],
        vec!["graph", arg(&demos), "--at", "0", "-o", "d"],
        vec!["graph", arg(&demos), "--at", "0", "-o", "new/"],
    ];
    for args in commands {
        let run = semskill(dir.path(), &args);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {}", stderr(&run));
        assert!(stderr(&run).contains("is a directory"), "{}", stderr(&run));
        assert!(stdout(&run).is_empty(), "no work done: {}", stdout(&run));
    }
    assert!(!dir.path().join("new").exists());
    assert!(listing(&dir.path().join("d")).is_empty());
}

#[test]
fn an_unsolvable_plan_removes_the_stale_plan_semskill_wrote_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("d.pddl"),
        "(define (domain d) (:requirements :strips) (:predicates (p) (q) (r))
           (:action a :parameters () :precondition (p) :effect (q)))",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("ok.pddl"),
        "(define (problem x) (:domain d) (:init (p)) (:goal (q)))",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("no.pddl"),
        "(define (problem y) (:domain d) (:init (p)) (:goal (r)))",
    )
    .unwrap();
    let run = semskill(dir.path(), &["plan", "d.pddl", "ok.pddl", "-o", "t.plan"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(stderr(&run).contains("wrote t.plan"), "{}", stderr(&run));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("t.plan")).unwrap(),
        stdout(&run)
    );

    let run = semskill(dir.path(), &["plan", "d.pddl", "no.pddl", "-o", "t.plan"]);
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    assert!(
        !dir.path().join("t.plan").exists(),
        "the stale plan is gone"
    );
    assert!(stderr(&run).contains("removed t.plan"), "{}", stderr(&run));

    // A file that is not a plan semskill wrote is left alone, with a warning.
    std::fs::write(dir.path().join("t.plan"), "(a)\n; my own notes\n").unwrap();
    let run = semskill(
        dir.path(),
        &["plan", "d.pddl", "no.pddl", "--plan-file", "t.plan"],
    );
    assert_eq!(run.status.code(), Some(11), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("warning: t.plan: left alone"),
        "{}",
        stderr(&run)
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("t.plan")).unwrap(),
        "(a)\n; my own notes\n"
    );
}

#[test]
fn single_file_outputs_follow_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let script = format!(
        "umask 027 && exec '{}' problem --init '{}' --goal '{}' -o p.pddl",
        env!("CARGO_BIN_EXE_semskill"),
        arg(&example("scene-spread.jsonl")),
        arg(&example("scene-tower.jsonl"))
    );
    let run = std::process::Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let mode = std::fs::metadata(dir.path().join("p.pddl"))
        .unwrap()
        .permissions()
        .mode();
    assert_eq!(mode & 0o777, 0o640, "{mode:o}");
}

#[test]
fn errors_that_named_no_file_name_it() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(example("demonstrations.jsonl")).unwrap();
    // No skill: the header and no frame.
    std::fs::write(
        dir.path().join("empty.jsonl"),
        format!("{}\n", good.lines().next().unwrap()),
    )
    .unwrap();
    let run = semskill(dir.path(), &["learn", "empty.jsonl", "--out", "e"]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("empty.jsonl: no complete skill"),
        "{}",
        stderr(&run)
    );
    assert!(
        !dir.path().join("e").exists(),
        "bad input leaves no directory behind"
    );

    // A goal over a node the initial scene lacks: both scenes named.
    let tower = std::fs::read_to_string(example("scene-tower.jsonl")).unwrap();
    std::fs::write(
        dir.path().join("blue.jsonl"),
        tower.replace("cube_green", "cube_blue"),
    )
    .unwrap();
    let spread = example("scene-spread.jsonl");
    let run = semskill(
        dir.path(),
        &[
            "problem",
            "--init",
            arg(&spread),
            "--goal",
            "blue.jsonl",
            // cube_green is missing from that goal too: allowed, so the unknown node is what fails.
            "--allow-missing",
            "-o",
            "x.pddl",
        ],
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    let err = stderr(&run);
    assert!(
        err.contains(arg(&spread)) && err.contains("blue.jsonl"),
        "{err}"
    );
    assert!(
        err.contains("`cube_blue` is not in the initial scene"),
        "{err}"
    );

    // Two ids mapping to one identifier: the scene file and the line of the frame.
    let spread_text = std::fs::read_to_string(&spread).unwrap();
    std::fs::write(
        dir.path().join("twin.jsonl"),
        spread_text.replace("cube_green", "cube-yellow"),
    )
    .unwrap();
    let run = semskill(
        dir.path(),
        &[
            "problem",
            "--init",
            "twin.jsonl",
            "--goal",
            "twin.jsonl",
            "-o",
            "x.pddl",
        ],
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("twin.jsonl:2: objects: node `cube-yellow` and `cube_yellow`"),
        "{}",
        stderr(&run)
    );
    assert!(!dir.path().join("x.pddl").exists());

    // Two classes mapping to one type name: the recording's header.
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    lines[0] = lines[0].replace(
        r#""classes":{"cube":{"size":[0.05,0.05,0.05]}}"#,
        r#""classes":{"cube":{"size":[0.05,0.05,0.05]},"Cube":{"size":[0.05,0.05,0.05]}}"#,
    );
    assert!(lines[0].contains("Cube"), "the header changed");
    let classes: Vec<String> = lines
        .iter()
        .map(|l| {
            l.replace(
                r#""id":"cube_red","class":"cube""#,
                r#""id":"cube_red","class":"Cube""#,
            )
        })
        .collect();
    std::fs::write(dir.path().join("classes.jsonl"), classes.join("\n") + "\n").unwrap();
    let run = semskill(dir.path(), &["learn", "classes.jsonl", "--out", "c"]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("classes.jsonl:1: classes: class `Cube` and `cube`"),
        "{}",
        stderr(&run)
    );
    assert!(!dir.path().join("c").exists());
}

#[test]
fn every_command_says_what_it_wrote_and_the_old_option_names_still_work() {
    let dir = tempfile::tempdir().unwrap();
    let run = learn(dir.path(), &example("demonstrations.jsonl"), "learned", &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(
        stdout(&run).ends_with("\nwrote learned: domain.pddl, skills.drl, skills.json\n"),
        "{}",
        stdout(&run)
    );
    let demos = example("demonstrations.jsonl");
    let run = semskill(
        dir.path(),
        &["graph", arg(&demos), "--at", "0", "--output", "g.dot"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(stdout(&run), "wrote g.dot\n");
    assert!(std::fs::read_to_string(dir.path().join("g.dot"))
        .unwrap()
        .starts_with("digraph"));
    let spread = example("scene-spread.jsonl");
    let tower = example("scene-tower.jsonl");
    let run = semskill(
        dir.path(),
        &[
            "problem",
            "--init",
            arg(&spread),
            "--goal",
            arg(&tower),
            "--domain",
            "learned",
            "--out",
            "t.pddl",
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(
        stdout(&run).starts_with("wrote t.pddl: "),
        "{}",
        stdout(&run)
    );
    let run = semskill(
        dir.path(),
        &[
            "plan",
            "learned/domain.pddl",
            "t.pddl",
            "--plan-file",
            "t.plan",
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(stderr(&run).contains("wrote t.plan"), "{}", stderr(&run));
    assert!(
        stdout(&run).ends_with("(unit cost)\n"),
        "the plan stays on stdout"
    );
    let run = semskill(
        dir.path(),
        &[
            "program",
            "--skills",
            "learned/skills.json",
            "--plan",
            "t.plan",
            "--scene",
            arg(&spread),
            "-o",
            "t.drl",
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(stdout(&run), "wrote t.drl: 10 skill call(s)\n");
    assert!(std::fs::read_to_string(dir.path().join("t.drl"))
        .unwrap()
        .contains("# Task program"));

    // `semskill help CMD` shows the one spelling, the old one as an alias, and help on each.
    let run = semskill(dir.path(), &["help", "plan"]);
    let help = stdout(&run);
    assert!(
        help.contains("-o, --out <FILE>") && help.contains("[alias: --plan-file]"),
        "{help}"
    );
    assert!(help.contains("<DOMAIN>   PDDL domain file"), "{help}");
}
