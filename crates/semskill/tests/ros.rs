//! End-to-end tests of ROS 2 bags in and out through the real binary: bags written by the
//! independent `rosbags` package imported and compared with the recording they came from,
//! exported files read back by the `mcap` package and decoded with rosbags and Foxglove's own
//! schemas (an executed study run's too: its plan log and attached problem, plan and program),
//! and every bad input named.

mod common;

use common::{root, semskill, stderr, stdout, tools};
use serde_json::Value;
use std::path::{Path, PathBuf};

const WRITE_BAG: &str = include_str!("ros/write_bag.py");
const READ_EXPORT: &str = include_str!("ros/read_export.py");

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

fn example() -> PathBuf {
    root().join("examples/paper-cell/demonstrations.jsonl")
}

/// The example's header line as a header file.
fn header_file(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(example()).unwrap();
    let path = dir.join("header.json");
    std::fs::write(&path, text.lines().next().unwrap()).unwrap();
    path
}

/// A bag of the example written by rosbags in `mode`.
fn rosbags_bag(dir: &Path, mode: &str) -> PathBuf {
    let bag = dir.join(format!("bag-{mode}"));
    let run = tools::run_python(WRITE_BAG, &[arg(&example()), arg(&bag), mode]);
    assert!(run.status.success(), "rosbags writer: {}", stderr(&run));
    bag
}

fn lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn close(a: &Value, b: &Value, tolerance: f64, what: &str) {
    let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() <= tolerance, "{what}: {x} vs {y}");
    }
}

/// Same rotation: the quaternions agree up to sign.
fn same_rotation(a: &Value, b: &Value, what: &str) {
    let dot: f64 = a
        .as_array()
        .unwrap()
        .iter()
        .zip(b.as_array().unwrap())
        .map(|(x, y)| x.as_f64().unwrap() * y.as_f64().unwrap())
        .sum();
    assert!((dot.abs() - 1.0).abs() < 1e-9, "{what}: {a} vs {b}");
}

/// Frame by frame: times to the nanosecond, poses to 1e-9 m, states, objects and events.
fn assert_same_recording(original: &[Value], imported: &[Value]) {
    assert_eq!(original.len(), imported.len(), "frame count");
    assert_eq!(original[0], imported[0], "header");
    for (i, (a, b)) in original[1..].iter().zip(&imported[1..]).enumerate() {
        let at = format!("frame {i}");
        assert!(
            (a["t"].as_f64().unwrap() - b["t"].as_f64().unwrap()).abs() < 1e-9,
            "{at}: t"
        );
        close(
            &a["gripper"]["pose"]["p"],
            &b["gripper"]["pose"]["p"],
            1e-9,
            &at,
        );
        same_rotation(&a["gripper"]["pose"]["q"], &b["gripper"]["pose"]["q"], &at);
        assert_eq!(a["gripper"]["closed"], b["gripper"]["closed"], "{at}");
        assert_eq!(a.get("event"), b.get("event"), "{at}: event");
        let (oa, ob) = (
            a["objects"].as_array().unwrap(),
            b["objects"].as_array().unwrap(),
        );
        assert_eq!(oa.len(), ob.len(), "{at}: objects");
        for (x, y) in oa.iter().zip(ob) {
            assert_eq!(x["id"], y["id"], "{at}");
            assert_eq!(x["class"], y["class"], "{at}");
            close(&x["pose"]["p"], &y["pose"]["p"], 1e-9, &at);
            same_rotation(&x["pose"]["q"], &y["pose"]["q"], &at);
        }
    }
}

#[test]
fn a_bag_written_by_rosbags_imports_as_the_recording_it_came_from() {
    let dir = tempfile::tempdir().unwrap();
    let bag = rosbags_bag(dir.path(), "ok");
    let out = dir.path().join("imported.jsonl");
    let header = header_file(dir.path());
    let run = semskill(
        dir.path(),
        &[
            "import",
            "rosbag",
            arg(&bag),
            "--header",
            arg(&header),
            "-o",
            arg(&out),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let original = lines(&example());
    assert!(
        stdout(&run).contains(&format!("{} frame(s)", original.len() - 1)),
        "{}",
        stdout(&run)
    );
    assert!(
        stdout(&run).contains("(ignored): base_link, camera"),
        "{}",
        stdout(&run)
    );
    assert_same_recording(&original, &lines(&out));
    // And it teaches what the recording teaches.
    let learned = semskill(dir.path(), &["learn", arg(&out), "--out", "learned"]);
    assert_eq!(learned.status.code(), Some(0), "{}", stderr(&learned));
    assert!(
        stdout(&learned).contains("learned 4 skill(s)"),
        "{}",
        stdout(&learned)
    );
}

#[test]
fn an_exported_file_reads_back_with_the_mcap_package_and_foxglove_schemas() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo.mcap");
    let run = semskill(
        dir.path(),
        &["export", "mcap", arg(&example()), "-o", arg(&out)],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let read = tools::run_python(READ_EXPORT, &[arg(&out), arg(&example())]);
    assert!(read.status.success(), "reader: {}", stderr(&read));
    let summary: Value = serde_json::from_str(&stdout(&read)).unwrap();
    let frames = lines(&example()).len() - 1;
    assert_eq!(summary["counts"]["/tf"], frames);
    assert_eq!(summary["counts"]["/scene"], 1);
    assert_eq!(
        summary["counts"]["/buttons"], 24,
        "start, stop and waypoints"
    );
    assert_eq!(
        summary["schemas"]["/scene"],
        serde_json::json!(["foxglove.SceneUpdate", "jsonschema", "json"])
    );
    assert_eq!(
        summary["schemas"]["/network"],
        serde_json::json!(["foxglove.Log", "jsonschema", "json"])
    );
    assert_eq!(
        summary["schemas"]["/tf"],
        serde_json::json!(["tf2_msgs/msg/TFMessage", "ros2msg", "cdr"])
    );
    assert!(summary["tf_checked"].as_u64().unwrap() > frames as u64);
    assert_eq!(
        summary["schemas"]["/transforms"],
        serde_json::json!(["foxglove.FrameTransforms", "jsonschema", "json"])
    );
    // The spots' message, then one per frame, each transform equal to /tf's.
    assert_eq!(summary["counts"]["/transforms"], frames + 1);
    assert_eq!(summary["transforms_checked"], summary["tf_checked"]);
    assert_eq!(
        summary["static"],
        serde_json::json!(["spot_a", "spot_b", "spot_c"])
    );
    assert!(
        summary["static_qos"]
            .as_str()
            .unwrap()
            .contains("durability: 1"),
        "latched: transient local"
    );
    let scene = summary["scene"].as_array().unwrap();
    assert_eq!(scene.len(), 6, "three spots and three cubes: {scene:?}");
    assert_eq!(
        scene[3],
        serde_json::json!(["object/cube_yellow", "cube_yellow", true, [0.05]])
    );
    assert!(
        summary["logs"].as_u64().unwrap() >= 4,
        "the network changes with every skill"
    );
    assert!(summary["last_log"]
        .as_str()
        .unwrap()
        .contains("(is_occupying_spot cube_yellow spot_a)"));
}

#[test]
fn an_executed_study_run_exports_with_its_plan_log_and_attachments() {
    let dir = tempfile::tempdir().unwrap();
    let run = semskill(
        dir.path(),
        &["study", "--teachers", "2", "--runs", "--out", "study"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    // The first executed run's folder.
    let runs = dir.path().join("study/runs");
    let mut folders: Vec<PathBuf> = std::fs::read_dir(&runs)
        .unwrap()
        .flat_map(|teacher| std::fs::read_dir(teacher.unwrap().path()).unwrap())
        .map(|problem| problem.unwrap().path())
        .collect();
    folders.sort();
    let folder = folders.first().expect("an executed run");
    let info: Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("run.json")).unwrap()).unwrap();
    let steps = info["steps"].as_array().unwrap();
    assert!(!steps.is_empty(), "{info}");
    let out = dir.path().join("run.mcap");
    let run = semskill(
        dir.path(),
        &["export", "mcap", arg(folder), "-o", arg(&out)],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let recording = folder.join("recording.jsonl");
    let read = tools::run_python(READ_EXPORT, &[arg(&out), arg(&recording)]);
    assert!(read.status.success(), "reader: {}", stderr(&read));
    let summary: Value = serde_json::from_str(&stdout(&read)).unwrap();
    // Every executed frame is on /tf, checked against the run's recording by the reader.
    assert_eq!(summary["counts"]["/tf"], lines(&recording).len() - 1);
    assert_eq!(
        summary["schemas"]["/plan"],
        serde_json::json!(["foxglove.Log", "jsonschema", "json"])
    );
    // The plan, then each step as it starts (at its time in run.json), then the outcome.
    let plan = summary["plan"].as_array().unwrap();
    assert_eq!(plan.len(), steps.len() + 2, "{plan:?}");
    assert!(plan[0][2]
        .as_str()
        .unwrap()
        .contains(&format!("plan of {} step(s) run", steps.len())));
    for (i, step) in steps.iter().enumerate() {
        let logged = &plan[i + 1];
        let action = step["action"].as_str().unwrap();
        assert_eq!(
            logged[2],
            format!("step {}/{} {action}", i + 1, steps.len())
        );
        let (at, t) = (logged[0].as_f64().unwrap(), step["t"].as_f64().unwrap());
        assert!(
            (at - t).abs() < 1e-6,
            "step {i} logged at {at} s, started at {t} s"
        );
    }
    let last = plan.last().unwrap();
    if info["reached"] == true {
        assert_eq!(last[1], 2);
        assert!(
            last[2].as_str().unwrap().ends_with("goal reached"),
            "{last}"
        );
    } else {
        assert_eq!(last[1], 4);
        assert!(last[2]
            .as_str()
            .unwrap()
            .ends_with(info["outcome"].as_str().unwrap()));
    }
    let attachments = summary["attachments"].as_object().unwrap();
    let names: Vec<&String> = attachments.keys().collect();
    assert_eq!(names, ["plan.plan", "problem.pddl", "program.drl"]);
    for name in names {
        assert_eq!(
            attachments[name][1],
            std::fs::read_to_string(folder.join(name)).unwrap(),
            "{name}"
        );
    }
    // A folder that is not a run is the user's mistake, named.
    let not_a_run = semskill(dir.path(), &["export", "mcap", arg(&runs), "-o", arg(&out)]);
    assert_eq!(not_a_run.status.code(), Some(2));
    assert!(
        stderr(&not_a_run).contains("run.json: not a study run's folder"),
        "{}",
        stderr(&not_a_run)
    );
}

#[test]
fn a_bag_directory_export_opens_in_rosbags_and_imports_back_to_the_same_recording() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("demo");
    let run = semskill(
        dir.path(),
        &["export", "mcap", arg(&example()), "-o", arg(&bag)],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(bag.join("metadata.yaml").is_file() && bag.join("demo_0.mcap").is_file());
    let script = "import sys\nfrom rosbags.rosbag2 import Reader\nwith Reader(sys.argv[1]) as r:\n    print(sorted((c.topic, c.msgtype, c.msgcount) for c in r.connections), r.message_count)\n";
    let read = tools::run_python(script, &[arg(&bag)]);
    assert!(read.status.success(), "rosbags: {}", stderr(&read));
    let frames = lines(&example()).len() - 1;
    assert_eq!(
        stdout(&read).trim(),
        format!("[('/buttons', 'std_msgs/msg/String', 24), ('/gripper', 'std_msgs/msg/Bool', 5), ('/tf', 'tf2_msgs/msg/TFMessage', {frames}), ('/tf_static', 'tf2_msgs/msg/TFMessage', 1)] {}", frames + 30)
    );
    let header = header_file(dir.path());
    let back = dir.path().join("back.jsonl");
    let run = semskill(
        dir.path(),
        &[
            "import",
            "rosbag",
            arg(&bag),
            "--header",
            arg(&header),
            "-o",
            arg(&back),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert_same_recording(&lines(&example()), &lines(&back));
}

/// Runs an import that must fail with exit 2 saying `says`, writing nothing.
fn refused(dir: &Path, bag: &Path, extra: &[&str], says: &str) {
    let header = header_file(dir);
    let out = dir.join("never.jsonl");
    let mut args = vec![
        "import",
        "rosbag",
        arg(bag),
        "--header",
        arg(&header),
        "-o",
        arg(&out),
    ];
    args.extend_from_slice(extra);
    let run = semskill(dir, &args);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(says),
        "expected `{says}` in: {}",
        stderr(&run)
    );
    assert!(!out.exists(), "no partial recording");
}

#[test]
fn bad_bags_are_exit_2_naming_file_topic_time_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let no_gripper = rosbags_bag(d, "no-gripper");
    refused(
        d,
        &no_gripper,
        &[],
        &format!(
            "{}: topic /gripper: no `std_msgs/msg/Bool` message in the bag; its topics: /buttons (std_msgs/msg/String), /tf (tf2_msgs/msg/TFMessage), /tf_static (tf2_msgs/msg/TFMessage)",
            arg(&no_gripper.join("bag-no-gripper.mcap"))
        ),
    );
    refused(
        d,
        &rosbags_bag(d, "int-buttons"),
        &[],
        "topic /buttons: message type `std_msgs/msg/Int32`, expected `std_msgs/msg/String`",
    );
    refused(
        d,
        &rosbags_bag(d, "bad-button"),
        &[],
        "topic /buttons, stamp 1700000002.033333333 s: data: unknown button `pause`",
    );
    // A stamp earlier than the frame before it.
    refused(
        d,
        &rosbags_bag(d, "backwards"),
        &[],
        "topic /tf, stamp 1700000002.333333333 s: gripper: header.stamp: time goes backwards (after stamp 1700000003.300000000 s)",
    );
    // A topic named on the command line that the bag lacks.
    let ok = rosbags_bag(d, "ok");
    refused(
        d,
        &ok,
        &["--topics", "gripper=/robot/gripper"],
        "topic /robot/gripper: no `std_msgs/msg/Bool`",
    );
    refused(
        d,
        &ok,
        &["--topics", "grip=/x"],
        "--topics: unknown role `grip`",
    );
    // Corrupt files: cut in half, and not MCAP at all.
    let bytes = std::fs::read(ok.join("bag-ok.mcap")).unwrap();
    let half = d.join("half.mcap");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    refused(
        d,
        &half,
        &[],
        &format!("{}: not a readable MCAP file", arg(&half)),
    );
    let text = d.join("text.mcap");
    std::fs::write(&text, "not a bag\n").unwrap();
    refused(
        d,
        &text,
        &[],
        &format!("{}: not a readable MCAP file", arg(&text)),
    );
}

#[test]
fn a_bad_header_file_is_exit_2_naming_its_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bag = rosbags_bag(d, "ok");
    let header = d.join("h.json");
    let first = std::fs::read_to_string(example()).unwrap();
    let first: Value = serde_json::from_str(first.lines().next().unwrap()).unwrap();
    let mut with_ros = first.clone();
    with_ros["ros"] = serde_json::json!({"objects": {"cube_red": "sphere"}});
    std::fs::write(&header, serde_json::to_string_pretty(&with_ros).unwrap()).unwrap();
    let out = d.join("never.jsonl");
    let run = semskill(
        d,
        &[
            "import",
            "rosbag",
            arg(&bag),
            "--header",
            arg(&header),
            "-o",
            arg(&out),
        ],
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(&format!(
            "{}: ros.objects.cube_red: class `sphere` is not declared in `classes`",
            arg(&header)
        )),
        "{}",
        stderr(&run)
    );
    let mut world = first;
    world["ros"] = serde_json::json!({"world_frame": "map"});
    std::fs::write(&header, world.to_string()).unwrap();
    let run = semskill(
        d,
        &[
            "import",
            "rosbag",
            arg(&bag),
            "--header",
            arg(&header),
            "-o",
            arg(&out),
        ],
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(
            "frame `gripper` is not connected to `map`: its chain of parents ends at `world`"
        ),
        "{}",
        stderr(&run)
    );
    assert!(!out.exists());
}
