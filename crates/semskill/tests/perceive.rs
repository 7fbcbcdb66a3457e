//! Pixels to skills through the real binary: `semskill render` a teacher's four-skill session,
//! `semskill perceive` its images, `semskill learn`, and compare with learning from the true
//! poses (the renderer's ground truth through the same alignment); and every bad run refused
//! with exit 2 naming the file, line and field, no recording written.

mod common;

use common::{semskill, stderr, stdout};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// Renders teacher 8 into `dir/rendered` (one image every `every` camera frames).
fn render(dir: &Path, every: usize, lens: &str) -> PathBuf {
    let out = dir.join("rendered");
    let every = every.to_string();
    let run = semskill(
        dir,
        &[
            "render",
            "--teacher",
            "8",
            "--idle",
            "2",
            "--every",
            &every,
            "--lens",
            lens,
            "-o",
            arg(&out),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(
        stdout(&run).contains("rendered teacher #8"),
        "{}",
        stdout(&run)
    );
    out
}

/// `semskill perceive` of a rendered run, with extra arguments; the process output.
fn perceive(rendered: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "perceive".to_string(),
        "--camera".into(),
        rendered.join("camera.yaml").display().to_string(),
        "--markers".into(),
        rendered.join("markers.toml").display().to_string(),
        "--images".into(),
        rendered.join("images").display().to_string(),
        "--robot".into(),
        rendered.join("robot.jsonl").display().to_string(),
        "--events".into(),
        rendered.join("events.jsonl").display().to_string(),
        "-o".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(std::string::ToString::to_string));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    semskill(rendered, &args)
}

fn learn(recording: &Path, out: &Path) {
    let run = semskill(
        recording.parent().expect("dir"),
        &["learn", arg(recording), "-o", arg(out)],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json")
}

fn vector(v: &Value, n: usize) -> Vec<f64> {
    let list = v.as_array().expect("list");
    assert_eq!(list.len(), n);
    list.iter().map(|x| x.as_f64().expect("number")).collect()
}

/// Position (m) and angle (rad) between two `{"p", "q"}` poses.
fn pose_distance(a: &Value, b: &Value) -> (f64, f64) {
    let (pa, pb) = (vector(&a["p"], 3), vector(&b["p"], 3));
    let (qa, qb) = (vector(&a["q"], 4), vector(&b["q"], 4));
    let d = pa
        .iter()
        .zip(&pb)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let dot: f64 = qa
        .iter()
        .zip(&qb)
        .map(|(x, y)| x * y)
        .sum::<f64>()
        .abs()
        .min(1.0);
    (d, 2.0 * dot.acos())
}

#[test]
fn pixels_to_skills_gives_the_domain_and_the_skills_of_the_true_poses() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rendered = render(dir.path(), 6, "pinhole");
    let from_pixels = dir.path().join("pixels.jsonl");
    let run = perceive(&rendered, &from_pixels, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(stdout(&run).contains("wrote"), "{}", stdout(&run));
    let from_truth = dir.path().join("truth.jsonl");
    let truth = rendered.join("truth.jsonl");
    let run = perceive(&rendered, &from_truth, &["--detections", arg(&truth)]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));

    let (pixels, truth) = (
        dir.path().join("learned-pixels"),
        dir.path().join("learned-truth"),
    );
    learn(&from_pixels, &pixels);
    learn(&from_truth, &truth);
    let domain = |d: &Path| std::fs::read_to_string(d.join("domain.pddl")).expect("domain");
    assert_eq!(
        domain(&pixels),
        domain(&truth),
        "the same domain, byte for byte"
    );
    for action in ["pick", "place", "stack", "unstack"] {
        assert!(
            domain(&truth).contains(&format!("(:action {action}")),
            "{action}"
        );
    }

    let (a, b) = (
        read_json(&pixels.join("skills.json")),
        read_json(&truth.join("skills.json")),
    );
    let (sa, sb) = (
        a["skills"].as_array().expect("skills"),
        b["skills"].as_array().expect("skills"),
    );
    assert_eq!(sa.len(), 4);
    assert_eq!(sa.len(), sb.len());
    let mut worst = (0.0_f64, 0.0_f64);
    for (x, y) in sa.iter().zip(sb) {
        assert_eq!(x["name"], y["name"]);
        assert_eq!(x["frame"]["parameter"], y["frame"]["parameter"]);
        let (wa, wb) = (
            x["waypoints"].as_array().expect("w"),
            y["waypoints"].as_array().expect("w"),
        );
        assert_eq!(wa.len(), wb.len(), "{}", x["name"]);
        for (p, q) in wa.iter().zip(wb) {
            assert_eq!(p["closed"], q["closed"]);
            let (d, angle) = pose_distance(&p["frame_from_gripper"], &q["frame_from_gripper"]);
            worst = (worst.0.max(d), worst.1.max(angle));
        }
    }
    // Each skill replays from its frame: the same waypoints within 2 mm and 1°.
    assert!(
        worst.0 < 0.002 && worst.1 < 1f64.to_radians(),
        "waypoints {:.2} mm, {:.3}° apart",
        worst.0 * 1e3,
        worst.1.to_degrees()
    );
}

/// A rendered run with few images, its files copied so that each case can spoil one.
fn small_run(dir: &Path) -> PathBuf {
    render(dir, 200, "plumb-bob")
}

fn refused(rendered: &Path, extra: &[&str], expected: &str) {
    let out = rendered.join("out.jsonl");
    let truth = rendered.join("truth.jsonl");
    let mut args = vec!["--detections", arg(&truth)];
    args.extend_from_slice(extra);
    let run = perceive(rendered, &out, &args);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(expected),
        "{expected:?} in {}",
        stderr(&run)
    );
    assert!(!out.exists(), "no partial recording");
}

#[test]
fn bad_runs_exit_2_naming_the_file_line_and_field_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rendered = small_run(dir.path());
    // The small run perceives (from its truth; the plumb-bob lens in the camera file).
    let ok = rendered.join("ok.jsonl");
    let truth = rendered.join("truth.jsonl");
    let run = perceive(&rendered, &ok, &["--detections", arg(&truth)]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let camera = std::fs::read_to_string(rendered.join("camera.yaml")).expect("camera");
    assert!(
        camera.contains("data: [-0.12, 0.05, 0.0005, -0.0003, 0]"),
        "{camera}"
    );

    let spoil = |file: &str, from: &str, to: &str| {
        let path = rendered.join(file);
        let text = std::fs::read_to_string(&path).expect("read");
        assert!(text.contains(from), "{from:?} in {file}");
        std::fs::write(&path, text.replacen(from, to, 1)).expect("write");
        text
    };
    let restore =
        |file: &str, text: String| std::fs::write(rendered.join(file), text).expect("write");

    // An unknown marker in the map.
    let map = spoil("markers.toml", "id = 3\n", "id = 57\n");
    let line = map.lines().position(|l| l == "id = 3").expect("line");
    refused(
        &rendered,
        &[],
        &format!("markers.toml:{line}: markers.id: unknown marker 57: dictionary 4x4_50 has markers 0 to 49"),
    );
    // A mapped marker never seen.
    spoil("markers.toml", "id = 57\n", "id = 7\n");
    refused(
        &rendered,
        &[],
        "markers.id: marker 7 (cube_green) is in none of the",
    );
    restore("markers.toml", map);

    // A camera without intrinsics.
    let text = spoil("camera.yaml", "camera_matrix:", "camera_matrx:");
    refused(&rendered, &[], "camera.yaml: camera_matrix: missing");
    restore("camera.yaml", text);

    // An image without a timestamp.
    let times = std::fs::read_to_string(rendered.join("images/times.csv")).expect("times");
    let last = times.lines().last().expect("a row").to_string();
    let image = last.split(',').next().expect("file").to_string();
    std::fs::write(
        rendered.join("images/times.csv"),
        times.replace(&format!("{last}\n"), ""),
    )
    .expect("write");
    refused(
        &rendered,
        &[],
        &format!("{image}: no timestamp: the image is not listed in"),
    );
    // Times going backwards.
    let mut rows: Vec<&str> = times.lines().collect();
    rows.swap(1, 2);
    std::fs::write(rendered.join("images/times.csv"), rows.join("\n") + "\n").expect("write");
    refused(&rendered, &[], "times.csv:3: t:");
    std::fs::write(rendered.join("images/times.csv"), &times).expect("write");

    // A robot log going backwards in time.
    let robot = std::fs::read_to_string(rendered.join("robot.jsonl")).expect("robot");
    let mut lines: Vec<&str> = robot.lines().collect();
    lines.swap(4, 5);
    std::fs::write(rendered.join("robot.jsonl"), lines.join("\n") + "\n").expect("write");
    refused(&rendered, &[], "robot.jsonl:6: t:");
    std::fs::write(rendered.join("robot.jsonl"), &robot).expect("write");

    // A stop without a start.
    let events = std::fs::read_to_string(rendered.join("events.jsonl")).expect("events");
    let first = events.lines().next().expect("a press");
    std::fs::write(
        rendered.join("events.jsonl"),
        events.replacen(first, &first.replace("start", "stop"), 1),
    )
    .expect("write");
    refused(
        &rendered,
        &[],
        "events.jsonl:1: event: stop outside a skill (t = ",
    );
    std::fs::write(rendered.join("events.jsonl"), &events).expect("write");

    // And the whole run still perceives as before.
    let again = rendered.join("again.jsonl");
    let run = perceive(&rendered, &again, &["--detections", arg(&truth)]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(
        std::fs::read(&ok).expect("ok"),
        std::fs::read(&again).expect("again")
    );
}

#[test]
fn bench_render_times_each_phase_and_detects_every_marker_in_full_view() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = semskill(dir.path(), &["bench", "render", "--frames", "2"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let out = stdout(&run);
    for phase in [
        "render (4 samples",
        "encode PNG",
        "decode PNG (baseline)",
        "detect + pose",
    ] {
        assert!(out.contains(phase), "{phase} in {out}");
    }
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("markers in full view detected: "))
        .expect("the detection line");
    let (seen, all) = line.split_once('/').expect("seen/all");
    assert_eq!(seen, all, "{out}");
    assert_ne!(all, "0");
    let bad = semskill(dir.path(), &["bench", "render", "--frames", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}

/// Objects' positions by (frame time, object id) in a perceived recording.
fn object_positions(path: &Path) -> std::collections::BTreeMap<(String, String), Vec<f64>> {
    let text = std::fs::read_to_string(path).expect("recording");
    let mut out = std::collections::BTreeMap::new();
    for line in text.lines().skip(1) {
        let frame: Value = serde_json::from_str(line).expect("frame");
        for object in frame["objects"].as_array().expect("objects") {
            out.insert(
                (frame["t"].to_string(), object["id"].to_string()),
                vector(&object["pose"]["p"], 3),
            );
        }
    }
    out
}

#[test]
fn without_times_csv_the_image_names_are_their_times_and_the_lens_is_perceived_from_pixels() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rendered = small_run(dir.path());
    // From pixels through the plumb-bob lens, with times.csv.
    let listed = rendered.join("listed.jsonl");
    let run = perceive(&rendered, &listed, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    // Near the true poses perceived through the same alignment: within 2 mm across the table.
    // Not in height: under this lens the world marker's pose (80 mm, near the image's edge,
    // corners up to 0.15 px from the truth) tilts by about 0.5°, which puts the camera about
    // 5 mm low and every object about 7 mm low (docs/perceive.md, "Accuracy"); the bound holds
    // that measured bias and fails if it grows.
    let truth = rendered.join("truth-perceived.jsonl");
    let run = perceive(
        &rendered,
        &truth,
        &["--detections", arg(&rendered.join("truth.jsonl"))],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let (seen, known) = (object_positions(&listed), object_positions(&truth));
    let mut compared = 0;
    for (key, p) in &seen {
        let Some(q) = known.get(key) else { continue };
        let across = (p[0] - q[0]).hypot(p[1] - q[1]);
        let height = (p[2] - q[2]).abs();
        assert!(
            across < 0.002 && height < 0.01,
            "{key:?}: {:.2} mm across, {:.2} mm in height from the truth",
            across * 1e3,
            height * 1e3
        );
        compared += 1;
    }
    assert!(compared >= 10, "{compared} object poses compared");

    // The same images named by their times in seconds, and no times.csv: the same recording.
    let images = rendered.join("images");
    let times = std::fs::read_to_string(images.join("times.csv")).expect("times");
    std::fs::remove_file(images.join("times.csv")).expect("remove");
    for row in times.lines().skip(1) {
        let (file, t) = row.split_once(',').expect("file,t");
        // An integer name would be nanoseconds: seconds need their decimal point.
        let name = if t.contains('.') {
            format!("{t}.png")
        } else {
            format!("{t}.0.png")
        };
        std::fs::rename(images.join(file), images.join(name)).expect("rename");
        std::fs::remove_file(images.join(file.replace(".png", ".json"))).expect("truth file");
    }
    let named = rendered.join("named.jsonl");
    let run = perceive(&rendered, &named, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_eq!(
        std::fs::read(&listed).expect("listed"),
        std::fs::read(&named).expect("named"),
        "times from the names perceive as times.csv's"
    );

    // A frame counter is not a time: refused, naming the image.
    std::fs::write(images.join("frame_000001.png"), b"").expect("write");
    let out = rendered.join("never.jsonl");
    let run = perceive(&rendered, &out, &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("frame_000001.png: no timestamp:")
            && stderr(&run).contains("has no times.csv and the file's name is not a time"),
        "{}",
        stderr(&run)
    );
    assert!(!out.exists(), "no partial recording");
}
