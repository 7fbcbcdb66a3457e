//! The alignment: camera from the world marker, objects from markers, gripper interpolated,
//! presses on frames of their own, gaps reported, bad input refused.

use super::*;
use crate::inputs::{tests::MAP, SeenMarker};
use geom::nalgebra::Vector3;

fn camera() -> Pose {
    // 1 m above (0.45, 0), looking down (a half turn about x).
    Pose::from_parts(
        Translation3::new(0.45, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

fn seen(id: usize, world_from_marker: Pose) -> SeenMarker {
    SeenMarker {
        id,
        camera_from_marker: camera().inverse() * world_from_marker,
    }
}

fn sources() -> Sources {
    Sources {
        images: "images".into(),
        robot: "robot.jsonl".into(),
        events: "events.jsonl".into(),
    }
}

fn sample(t: f64, x: f64, closed: bool, line: usize) -> RobotSample {
    RobotSample {
        t,
        world_from_tcp: Pose::from_parts(
            Translation3::new(x, 0.0, 0.3),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), x),
        ),
        gripper_closed: closed,
        line,
    }
}

fn run() -> (MarkerMap, Vec<SeenImage>, Vec<RobotSample>) {
    let map = MarkerMap::from_toml_str(MAP, "m.toml").expect("map");
    let world = Pose::translation(0.75, 0.22, 0.0);
    let yellow_top = Pose::translation(0.45, -0.15, 0.05);
    let red_top = Pose::translation(0.45, 0.0, 0.05);
    let images = vec![
        SeenImage {
            file: "a.png".into(),
            t: 0.0,
            markers: vec![seen(0, world), seen(1, yellow_top), seen(9, world)],
        },
        SeenImage {
            file: "b.png".into(),
            t: 0.2,
            markers: vec![seen(2, red_top), seen(0, world)],
        },
        SeenImage {
            file: "c.png".into(),
            t: 1.0,
            markers: vec![],
        },
    ];
    let robot = vec![
        sample(0.0, 0.0, false, 1),
        sample(0.1, 0.1, false, 2),
        sample(0.3, 0.3, true, 3),
        sample(1.0, 0.4, true, 4),
    ];
    (map, images, robot)
}

fn press(t: f64, event: Event, line: usize) -> ButtonPress {
    ButtonPress { t, event, line }
}

#[test]
fn frames_carry_the_objects_seen_and_the_gripper_interpolated_at_their_time() {
    let (map, images, robot) = run();
    let presses = [
        press(0.2, Event::Start, 1),
        press(0.25, Event::Gripper, 2),
        press(1.0, Event::Stop, 3),
    ];
    let out = perceive(
        &map,
        &images,
        &robot,
        &presses,
        &sources(),
        &Options::default(),
    )
    .expect("perceived");
    assert!((out.world_from_camera.translation.vector - camera().translation.vector).norm() < 1e-9);
    let times: Vec<f64> = out.frames.iter().map(|f| f.t).collect();
    assert_eq!(times, [0.0, 0.2, 0.25, 1.0]);
    let events: Vec<Option<Event>> = out.frames.iter().map(|f| f.event).collect();
    assert_eq!(
        events,
        [
            None,
            Some(Event::Start),
            Some(Event::Gripper),
            Some(Event::Stop)
        ]
    );
    // The yellow cube's centre is 25 mm below its marker.
    let yellow = &out.frames[0].objects[0];
    assert_eq!(yellow.id, "cube_yellow");
    assert!(
        (yellow.world_from_object.translation.vector - Vector3::new(0.45, -0.15, 0.025)).norm()
            < 1e-9
    );
    // At 0.2 s, halfway from the 0.1 s sample to the 0.3 s one: x = 0.2, yaw 0.2 rad.
    let g = &out.frames[1].world_from_gripper;
    assert!((g.translation.x - 0.2).abs() < 1e-12 && (g.rotation.angle() - 0.2).abs() < 1e-9);
    assert!(
        !out.frames[1].gripper_closed,
        "the state of the sample before"
    );
    assert!(
        out.frames[2].objects.is_empty(),
        "a press of its own carries no objects"
    );
    assert_eq!(out.frames[1].objects[0].id, "cube_red");
    assert!(out.frames[3].objects.is_empty() && out.frames[3].gripper_closed);
    // The unknown marker 9 and the 0.7 s robot gap and 0.8 s image gap are reported.
    let reports = out.reports.join("\n");
    assert!(
        reports.contains("marker 9 is in 1 image(s), the first at t = 0 s"),
        "{reports}"
    );
    assert!(
        reports.contains(
            "robot.jsonl: no sample for 0.700 s between t = 0.3 s and t = 1 s (lines 3-4)"
        ),
        "{reports}"
    );
    assert!(
        reports
            .contains("images: no image for 0.800 s between t = 0.2 s (b.png) and t = 1 s (c.png)"),
        "{reports}"
    );
    let text = String::from_utf8(out.to_jsonl()).expect("utf-8");
    let mut reader =
        sensing::RecordingReader::from_reader("out.jsonl", text.as_bytes()).expect("header");
    assert_eq!(reader.by_ref().count(), 4);
    assert!(reader.unterminated_skill().is_none());
}

#[test]
fn bad_runs_are_refused_naming_the_file_line_and_time() {
    let (map, images, robot) = run();
    let go = |images: &[SeenImage], presses: &[ButtonPress]| {
        perceive(
            &map,
            images,
            &robot,
            presses,
            &sources(),
            &Options::default(),
        )
        .expect_err("refused")
        .to_string()
    };
    let outside = [press(0.2, Event::Start, 1), press(3.0, Event::Stop, 2)];
    assert_eq!(
        go(&images, &outside),
        "events.jsonl:2: t: the stop press at t = 3 s is outside the robot log robot.jsonl (t = 0 to 1 s)"
    );
    assert_eq!(
        go(&images, &[press(0.2, Event::Stop, 4)]),
        "events.jsonl:4: event: stop outside a skill (t = 0.2 s)"
    );
    let no_red: Vec<SeenImage> = images
        .iter()
        .map(|i| SeenImage {
            markers: i.markers.iter().filter(|m| m.id != 2).cloned().collect(),
            ..i.clone()
        })
        .collect();
    assert_eq!(
        go(&no_red, &[]),
        "m.toml:23: markers.id: marker 2 (cube_red) is in none of the 3 images of images"
    );
    let no_world: Vec<SeenImage> = images
        .iter()
        .map(|i| SeenImage {
            markers: i.markers.iter().filter(|m| m.id != 0).cloned().collect(),
            ..i.clone()
        })
        .collect();
    assert!(go(&no_world, &[])
        .starts_with("m.toml:4: world.marker: the world marker 0 is in none of the 3 images"));
}

#[test]
fn a_camera_pose_given_in_the_map_places_the_objects_without_a_world_marker() {
    let (_, images, robot) = run();
    let given = crate::inputs::tests::MAP.replace(
        "marker = 0\nsize_m = 0.08\nworld_from_marker = { p = [0.75, 0.22, 0.0], q = [0.0, 0.0, 0.0, 1.0] }",
        "world_from_camera = { p = [0.45, 0.0, 1.0], q = [1.0, 0.0, 0.0, 0.0] }",
    );
    let map = MarkerMap::from_toml_str(&given, "m.toml").expect("map");
    let CameraPlacement::Given(given) = map.camera else {
        panic!("{:?}", map.camera)
    };
    assert!(given.rotation.angle_to(&camera().rotation) < 1e-12);
    let out =
        perceive(&map, &images, &robot, &[], &sources(), &Options::default()).expect("perceived");
    assert_eq!(out.world_from_camera, given);
    let yellow = &out.frames[0].objects[0];
    assert!(
        (yellow.world_from_object.translation.vector - Vector3::new(0.45, -0.15, 0.025)).norm()
            < 1e-9
    );
    // Marker 0 is now unknown to the map: reported, not used.
    assert!(
        out.reports
            .iter()
            .any(|r| r.contains("marker 0 is in 2 image(s), the first at t = 0 s")),
        "{:?}",
        out.reports
    );
}

#[test]
fn a_spot_with_a_marker_is_placed_where_the_images_see_it() {
    let (_, mut images, robot) = run();
    let map = MarkerMap::from_toml_str(&crate::inputs::tests::map_with_spot_marker(), "m.toml")
        .expect("map");
    let spot = Pose::from_parts(
        Translation3::new(0.45, -0.15, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3),
    );
    // Seen twice, 2 mm apart: placed at the mean.
    images[0]
        .markers
        .push(seen(5, Pose::translation(0.001, 0.0, 0.0) * spot));
    images[1]
        .markers
        .push(seen(5, Pose::translation(-0.001, 0.0, 0.0) * spot));
    let out =
        perceive(&map, &images, &robot, &[], &sources(), &Options::default()).expect("perceived");
    let placed = &out.header.spots[0];
    assert_eq!(placed.id, "spot_a");
    assert!((placed.world_from_spot.translation.vector - spot.translation.vector).norm() < 1e-9);
    assert!(placed.world_from_spot.rotation.angle_to(&spot.rotation) < 1e-9);
    assert!(
        !out.reports.iter().any(|r| r.contains("marker 5")),
        "{:?}",
        out.reports
    );
    // The recording's header carries the found pose.
    let text = String::from_utf8(out.to_jsonl()).expect("utf-8");
    let reader =
        sensing::RecordingReader::from_reader("out.jsonl", text.as_bytes()).expect("header");
    let read = &reader.header().spots[0].world_from_spot;
    assert!((read.translation.vector - spot.translation.vector).norm() < 1e-6);
    // Moved by 30 mm between images: reported; never seen: refused at its line.
    images[1].markers.pop();
    images[1]
        .markers
        .push(seen(5, Pose::translation(0.03, 0.0, 0.0) * spot));
    let out =
        perceive(&map, &images, &robot, &[], &sources(), &Options::default()).expect("perceived");
    assert!(
        out.reports
            .iter()
            .any(|r| r
                .contains("marker 5 places spot spot_a up to 14.5 mm from its mean over 2 images")),
        "{:?}",
        out.reports
    );
    for image in &mut images {
        image.markers.retain(|m| m.id != 5);
    }
    assert_eq!(
        perceive(&map, &images, &robot, &[], &sources(), &Options::default())
            .expect_err("refused")
            .to_string(),
        "m.toml:29: markers.id: marker 5 (spot spot_a) is in none of the 3 images of images: the spot cannot be placed"
    );
}
