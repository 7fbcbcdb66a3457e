//! The run's files: what parses, and every error located.

use super::*;

pub(crate) const MAP: &str = r#"dictionary = "4x4_50"
gripper = "gripper"

[world]
marker = 0
size_m = 0.08
world_from_marker = { p = [0.75, 0.22, 0.0], q = [0.0, 0.0, 0.0, 1.0] }

[classes.cube]
size_m = [0.05, 0.05, 0.05]

[[spots]]
id = "spot_a"
pose = { p = [0.45, -0.15, 0.0], q = [0.0, 0.0, 0.0, 1.0] }
size_m = [0.08, 0.08]

[[markers]]
id = 1
object = "cube_yellow"
class = "cube"
size_m = 0.04

[[markers]]
id = 2
object = "cube_red"
class = "cube"
size_m = 0.04
object_from_marker = { p = [0.0, 0.0, 0.025], q = [0.0, 0.0, 0.0, 1.0] }
"#;

fn error(result: Result<impl std::fmt::Debug, Error>) -> String {
    result.expect_err("refused").to_string()
}

#[test]
fn a_marker_map_gives_the_header_the_camera_and_each_marker() {
    let map = MarkerMap::from_toml_str(MAP, "m.toml").expect("map");
    assert_eq!(map.dictionary, Dictionary::Aruco4x4_50);
    assert_eq!(map.header.gripper_id, "gripper");
    assert_eq!(map.header.spots[0].id, "spot_a");
    assert_eq!(map.markers.len(), 2);
    // The default offset is the top face's centre: the same as the one given.
    assert_eq!(
        map.markers[0].object_from_marker,
        map.markers[1].object_from_marker
    );
    assert_eq!((map.markers[0].line, map.markers[1].line), (17, 23));
    assert_eq!(map.size_of(0), Some(0.08));
    assert_eq!(map.size_of(2), Some(0.04));
    assert_eq!(map.size_of(7), None);
}

#[test]
fn a_bad_marker_map_is_refused_at_its_line_and_field() {
    let unknown = MAP.replace("id = 2\n", "id = 57\n");
    assert_eq!(
        error(MarkerMap::from_toml_str(&unknown, "m.toml")),
        "m.toml:23: markers.id: unknown marker 57: dictionary 4x4_50 has markers 0 to 49"
    );
    let twice = MAP.replace("id = 2\n", "id = 1\n");
    assert!(error(MarkerMap::from_toml_str(&twice, "m.toml"))
        .starts_with("m.toml:23: markers.id: marker 1 is mapped twice"));
    let class = MAP.replace(
        "class = \"cube\"\nsize_m = 0.04\nobject_from",
        "class = \"ball\"\nsize_m = 0.04\nobject_from",
    );
    assert!(error(MarkerMap::from_toml_str(&class, "m.toml"))
        .starts_with("m.toml:23: markers.class: class \"ball\""));
    let dictionary = MAP.replace("4x4_50", "7x7_1000");
    assert!(error(MarkerMap::from_toml_str(&dictionary, "m.toml"))
        .starts_with("m.toml:1: dictionary: unknown dictionary"));
    let no_camera = MAP.replace("marker = 0\n", "");
    assert!(error(MarkerMap::from_toml_str(&no_camera, "m.toml"))
        .starts_with("m.toml:4: world: give either"));
    let quaternion = MAP.replace(
        "q = [0.0, 0.0, 0.0, 1.0] }\n\n[classes",
        "q = [0.0, 0.0, 0.0, 2.0] }\n\n[classes",
    );
    assert!(error(MarkerMap::from_toml_str(&quaternion, "m.toml"))
        .contains("world.world_from_marker: quaternion norm 2"));
    let typo = MAP.replace("size_m = 0.08\n", "size_mm = 0.08\n");
    assert!(error(MarkerMap::from_toml_str(&typo, "m.toml")).starts_with("m.toml:6:"));
}

/// [`MAP`] with spot_a placed by marker 5 instead of its pose.
pub(crate) fn map_with_spot_marker() -> String {
    MAP.replace(
        "pose = { p = [0.45, -0.15, 0.0], q = [0.0, 0.0, 0.0, 1.0] }\n",
        "",
    ) + "\n[[markers]]\nid = 5\nspot = \"spot_a\"\nsize_m = 0.06\n"
}

#[test]
fn a_marker_may_place_a_spot_instead_of_its_pose() {
    let text = map_with_spot_marker();
    let map = MarkerMap::from_toml_str(&text, "m.toml").expect("map");
    assert_eq!(map.markers.len(), 2);
    assert_eq!(
        map.spot_markers,
        [SpotMarker {
            id: 5,
            spot: 0,
            size_m: 0.06,
            spot_from_marker: Pose::identity(),
            line: 29
        }]
    );
    assert_eq!(map.size_of(5), Some(0.06));
    // A spot with neither a pose nor a marker, or with both, and a marker naming no spot.
    let no_pose = MAP.replace(
        "pose = { p = [0.45, -0.15, 0.0], q = [0.0, 0.0, 0.0, 1.0] }\n",
        "",
    );
    assert_eq!(
        error(MarkerMap::from_toml_str(&no_pose, "m.toml")),
        "m.toml:12: spots.pose: missing: spot \"spot_a\" needs a pose, or a [[markers]] entry with spot = \"spot_a\""
    );
    let both = format!("{MAP}\n[[markers]]\nid = 5\nspot = \"spot_a\"\nsize_m = 0.06\n");
    assert!(error(MarkerMap::from_toml_str(&both, "m.toml"))
        .starts_with("m.toml:30: markers.spot: spot \"spot_a\" has a pose under [[spots]]"));
    let unknown = text.replace("spot = \"spot_a\"", "spot = \"spot_z\"");
    assert_eq!(
        error(MarkerMap::from_toml_str(&unknown, "m.toml")),
        "m.toml:29: markers.spot: spot \"spot_z\" is not declared under [[spots]]"
    );
    let mixed = text.replace("spot = \"spot_a\"", "spot = \"spot_a\"\nclass = \"cube\"");
    assert!(error(MarkerMap::from_toml_str(&mixed, "m.toml"))
        .starts_with("m.toml:29: markers: give either object and class"));
    let twice = format!("{text}\n[[markers]]\nid = 6\nspot = \"spot_a\"\nsize_m = 0.06\n");
    assert!(error(MarkerMap::from_toml_str(&twice, "m.toml"))
        .starts_with("m.toml:34: markers.spot: spot \"spot_a\" is given a second marker"));
}

#[test]
fn times_are_read_in_order_and_refused_out_of_order() {
    let times = parse_times("file,t\na.png,0.0\nb.png,0.1\n", "times.csv").expect("times");
    assert_eq!(
        times[1],
        ImageTime {
            file: "b.png".into(),
            t: 0.1,
            line: 3
        }
    );
    assert_eq!(
        error(parse_times("file,t\na.png,0.2\nb.png,0.1\n", "times.csv")),
        "times.csv:3: t: 0.1 s is not after the previous image's 0.2 s (line 2)"
    );
    assert!(error(parse_times("name,time\n", "times.csv"))
        .starts_with("times.csv:1: the header must be"));
    assert!(error(parse_times("file,t\na.png,soon\n", "times.csv")).starts_with("times.csv:2: t:"));
    assert!(error(parse_times("file,t\na.png,1\na.png,2\n", "times.csv")).contains("listed twice"));
}

#[test]
fn without_times_csv_the_names_are_the_times_in_seconds_or_nanoseconds() {
    let names = |n: &[&str]| n.iter().map(|s| (*s).to_string()).collect::<Vec<_>>();
    let times = times_from_names(
        &names(&[
            "1305031102.5.png",
            "1305031102.175304.jpg",
            "1305031103.png",
        ]),
        "images",
    )
    .expect("times");
    let order: Vec<&str> = times.iter().map(|t| t.file.as_str()).collect();
    // Sorted by time; an integer name is nanoseconds.
    assert_eq!(
        order,
        [
            "1305031103.png",
            "1305031102.175304.jpg",
            "1305031102.5.png"
        ]
    );
    assert!((times[0].t - 1.305_031_103).abs() < 1e-15);
    assert!((times[1].t - 1_305_031_102.175_304).abs() < 1e-6);
    let ns = times_from_names(&names(&["1403636579763555584.png"]), "images").expect("ns");
    assert!(
        (ns[0].t - 1_403_636_579.763_555_6).abs() < 1e-6,
        "{}",
        ns[0].t
    );
    assert_eq!(ns[0].line, 0);
    for bad in [
        "frame_000003.png",
        "-1.5.png",
        "1e9.png",
        "12..png",
        ".5.png",
    ] {
        assert_eq!(
            error(times_from_names(&names(&["1.png", bad]), "images")),
            format!("images/{bad}: no timestamp: images has no times.csv and the file's name is not a time (seconds as in 1305031102.175304.png, or nanoseconds as in 1403636579763555584.png)"),
            "{bad}"
        );
    }
    assert_eq!(
        error(times_from_names(&names(&["2.5.png", "2.50.jpg"]), "images")),
        "images/2.50.jpg: its name's time 2.5 s is 2.5.png's: two images at one time"
    );
    assert!(error(times_from_names(&[], "images")).contains("no PNG or JPEG images"));
}

#[test]
fn the_robot_and_button_logs_are_read_and_their_errors_located() {
    let robot = "{\"t\": 0.0, \"tcp\": {\"p\": [0.3, 0, 0.3], \"q\": [1, 0, 0, 0]}, \"gripper_closed\": false}\n\
                 {\"t\": 0.1, \"tcp\": {\"p\": [0.3, 0, 0.2], \"q\": [1, 0, 0, 0]}, \"gripper_closed\": true, \"joint\": [0]}\n";
    let samples = parse_robot_log(robot, "robot.jsonl").expect("robot");
    assert_eq!(samples.len(), 2);
    assert!(samples[1].gripper_closed);
    let back = robot.replace("\"t\": 0.1", "\"t\": 0.0");
    assert_eq!(
        error(parse_robot_log(&back, "robot.jsonl")),
        "robot.jsonl:2: t: 0 s is not after line 1's 0 s: times must increase"
    );
    let no_q = robot.replace(
        "\"q\": [1, 0, 0, 0]}, \"gripper_closed\": true",
        "\"q\": [1, 0]}, \"gripper_closed\": true",
    );
    assert_eq!(
        error(parse_robot_log(&no_q, "robot.jsonl")),
        "robot.jsonl:2: tcp.q: expected 4 finite numbers"
    );
    let events = parse_events(
        "{\"t\": 1, \"event\": \"start\"}\n{\"t\": 1, \"event\": \"stop\"}\n",
        "e.jsonl",
    )
    .expect("events");
    assert_eq!(events[1].event, Event::Stop);
    assert!(
        error(parse_events("{\"t\": 1, \"event\": \"jump\"}\n", "e.jsonl"))
            .starts_with("e.jsonl:1: event: \"jump\"")
    );
    assert!(error(parse_events(
        "{\"t\": 2, \"event\": \"start\"}\n{\"t\": 1, \"event\": \"stop\"}\n",
        "e.jsonl"
    ))
    .starts_with("e.jsonl:2: t:"));
}

#[test]
fn detections_are_read_per_image_and_partly_hidden_truth_is_not_seen() {
    let text = "{\"image\": \"run/images/a.png\", \"markers\": [{\"id\": 1, \"corners\": [], \"camera_from_marker\": {\"p\": [0, 0, 1], \"q\": [0, 0, 0, 1]}}, {\"id\": 2, \"visible\": 0.4, \"camera_from_marker\": {\"p\": [0, 0, 1], \"q\": [0, 0, 0, 1]}}]}\n";
    let seen = parse_detections(text, "d.jsonl").expect("detections");
    assert_eq!(seen["a.png"].1.len(), 1);
    let twice = format!("{text}{text}");
    assert!(error(parse_detections(&twice, "d.jsonl"))
        .starts_with("d.jsonl:2: image: a.png has a second line"));
}
