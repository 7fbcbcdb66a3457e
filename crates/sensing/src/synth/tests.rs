//! Unit tests of `synth`, beside the code they test.

use super::*;

const CUBE_HALF: f64 = PAPER_CUBE_SIZE_M / 2.0;

fn spot(id: &str) -> Pose {
    paper_cell_header()
        .spots
        .iter()
        .find(|s| s.id == id)
        .map(|s| s.world_from_spot)
        .expect("paper spot")
}

fn cube_on(spot_id: &str, yaw: f64) -> Pose {
    let mut pose = spot(spot_id);
    pose.translation.vector.z = CUBE_HALF;
    pose.rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
    pose
}

fn cell(seed: u64) -> Script {
    Script::new(
        paper_cell_header(),
        vec![
            ("cube_yellow".into(), "cube".into(), cube_on("spot_a", 0.1)),
            ("cube_red".into(), "cube".into(), cube_on("spot_b", -0.3)),
            ("cube_green".into(), "cube".into(), cube_on("spot_c", 0.0)),
        ],
        seed,
    )
}

fn horizontal_distance(a: &Pose, b: &Pose) -> f64 {
    (a.translation.vector.xy() - b.translation.vector.xy()).norm()
}

/// Checks the docs/recording-format.md rules on a frame sequence and returns the events in order.
fn checked_events(frames: &[Frame]) -> Vec<Event> {
    let mut inside = false;
    let mut events = vec![];
    let mut previous_t = f64::NEG_INFINITY;
    let mut previous_closed = None;
    for (index, frame) in frames.iter().enumerate() {
        assert!(frame.t >= previous_t, "time goes back at frame {index}");
        previous_t = frame.t;
        if let Some(closed) = previous_closed {
            // The gripper state changes exactly at gripper events.
            assert_eq!(
                closed != frame.gripper_closed,
                frame.event == Some(Event::Gripper),
                "frame {index}"
            );
        }
        previous_closed = Some(frame.gripper_closed);
        let mut ids: Vec<&str> = frame.objects.iter().map(|o| o.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(
            ids.len(),
            frame.objects.len(),
            "duplicate ids at frame {index}"
        );
        match frame.event {
            Some(Event::Start) => {
                assert!(!inside, "start inside a skill at frame {index}");
                inside = true;
            }
            Some(Event::Stop) => {
                assert!(inside, "stop outside a skill at frame {index}");
                inside = false;
            }
            Some(Event::Waypoint) => assert!(inside, "waypoint outside at frame {index}"),
            Some(Event::Gripper) | None => {}
        }
        events.extend(frame.event);
    }
    assert!(!inside, "recording ends inside a skill");
    events
}

#[test]
fn paper_cell_header_matches_the_brief() {
    let header = paper_cell_header();
    assert_eq!(header.gripper_id, "gripper");
    let ids: Vec<&str> = header.spots.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["spot_a", "spot_b", "spot_c"]);
    for pair in header.spots.windows(2) {
        let gap = (pair[1].world_from_spot.translation.vector
            - pair[0].world_from_spot.translation.vector)
            .norm();
        assert!((gap - 0.15).abs() < 1e-12);
    }
    for spot in &header.spots {
        let p = spot.world_from_spot.translation.vector;
        assert!((0.45..=0.5).contains(&p.x) && p.z == 0.0);
        assert_eq!(spot.size_m, [0.08, 0.08]);
    }
    assert_eq!(header.classes["cube"].size_m, [0.05; 3]);
    assert_eq!(header.robot.as_deref(), Some("doosan-m0609"));
}

#[test]
fn tool_down_is_doosan_b_180() {
    let rotation = tool_down(0.7);
    let z = rotation * Vector3::z();
    assert!((z + Vector3::z()).norm() < 1e-12);
    let x = rotation * Vector3::x();
    assert!((x.y.atan2(x.x) - 0.7).abs() < 1e-12);
    assert!((yaw_of(&rotation) - 0.7).abs() < 1e-12);
}

#[test]
fn pick_demo_ends_with_the_cube_attached_and_lifted() {
    let mut script = cell(1);
    script.demo_pick_from_spot("cube_red").expect("pick");
    assert_eq!(script.held(), Some("cube_red"));
    assert!(script.gripper_closed());
    let frames = script.true_frames();
    let last = frames.last().expect("frames");
    assert_eq!(last.event, Some(Event::Stop));
    assert!(last.gripper_closed);
    let red = last
        .objects
        .iter()
        .find(|o| o.id == "cube_red")
        .expect("red in truth");
    let lift = red.world_from_object.translation.vector.z - CUBE_HALF;
    assert!(lift > APPROACH_HEIGHT_M - 0.005, "lift {lift}");
    // Held between the fingers: the cube centre stays at the TCP.
    let offset = (red.world_from_object.translation.vector
        - last.world_from_gripper.translation.vector)
        .norm();
    assert!(offset < GRASP_TOLERANCE_M);
    // The other cubes did not move.
    let yellow = script.object_pose("cube_yellow").expect("yellow");
    assert!((yellow.translation.vector - cube_on("spot_a", 0.1).translation.vector).norm() < 1e-12);
    // Top-down grasp, yaw aligned with the cube (modulo quarter turns).
    let grip = last.world_from_gripper.rotation;
    assert!((grip * Vector3::z()).z < -0.99);
    let relative = wrap_pi(yaw_of(&grip) - (-0.3));
    let off_quarter = (relative / FRAC_PI_2 - (relative / FRAC_PI_2).round()).abs() * FRAC_PI_2;
    assert!(off_quarter < 0.02, "yaw misalignment {off_quarter}");
}

#[test]
fn place_demo_leaves_the_cube_resting_on_the_spot() {
    let mut script = cell(2);
    script
        .demo_pick_from_spot("cube_red")
        .expect("pick")
        .rearrange("cube_yellow", Pose::translation(0.30, 0.25, CUBE_HALF))
        .expect("rearrange is outside a skill");
    // spot_a is free now.
    script.demo_place_on_spot("spot_a").expect("place");
    assert_eq!(script.held(), None);
    assert!(!script.gripper_closed());
    let red = script.object_pose("cube_red").expect("red");
    assert!(
        (red.translation.vector.z - 0.025).abs() < 1e-9,
        "z {}",
        red.translation.vector.z
    );
    assert!(horizontal_distance(&red, &spot("spot_a")) < 0.005);
    // It lies flat after settling.
    assert!((red.rotation * Vector3::z()).z > 1.0 - 1e-9);
    let events = checked_events(&script.true_frames());
    assert_eq!(events.iter().filter(|e| **e == Event::Start).count(), 2);
}

#[test]
fn stack_demo_leaves_the_cube_on_the_other() {
    let mut script = cell(3);
    script.demo_pick_from_spot("cube_yellow").expect("pick");
    script.demo_stack_on("cube_green").expect("stack");
    let yellow = script.object_pose("cube_yellow").expect("yellow");
    let green = script.object_pose("cube_green").expect("green");
    assert!((yellow.translation.vector.z - 0.075).abs() < 1e-9);
    assert!(horizontal_distance(&yellow, &green) < 0.005);
    assert!((green.translation.vector.z - 0.025).abs() < 1e-12);
    // And it comes off again.
    script.demo_unstack("cube_yellow").expect("unstack");
    assert_eq!(script.held(), Some("cube_yellow"));
    assert!(
        script
            .object_pose("cube_yellow")
            .expect("yellow")
            .translation
            .vector
            .z
            > 0.15
    );
}

#[test]
fn a_cube_released_off_its_support_falls_to_the_table() {
    let mut script = cell(4).with_style(HumanStyle::machine());
    script.demo_pick_from_spot("cube_yellow").expect("pick");
    // Release 6 cm beside the red cube: its centre is off red's footprint.
    let red = script.object_pose("cube_red").expect("red");
    let beside = Pose::from_parts(
        Translation3::new(red.translation.x + 0.06, red.translation.y, 0.2),
        tool_down(0.0),
    );
    script
        .start()
        .and_then(|s| s.move_to(beside, 1.0))
        .and_then(|s| s.toggle_gripper())
        .and_then(|s| s.stop())
        .expect("steps");
    let yellow = script.object_pose("cube_yellow").expect("yellow");
    assert!((yellow.translation.vector.z - CUBE_HALF).abs() < 1e-12);
}

#[test]
fn events_come_in_a_valid_order() {
    let mut script = cell(5);
    script.demo_pick_from_spot("cube_green").expect("pick");
    script.demo_place_on_spot("spot_c").expect("place back");
    let frames = script.true_frames();
    let events = checked_events(&frames);
    use Event::*;
    let pick = [Start, Waypoint, Gripper, Waypoint, Waypoint, Stop];
    assert_eq!(&events[..6], &pick);
    assert_eq!(&events[6..12], &pick);
    // A little perception time before the first start.
    let first_start = frames
        .iter()
        .find(|f| f.event == Some(Start))
        .expect("start");
    assert!(first_start.t >= SETTLE_S);
    assert_eq!(frames[0].t, 0.0);
    // At least a second of stillness before every stop.
    for (index, frame) in frames.iter().enumerate() {
        if frame.event == Some(Stop) {
            let since = frames[..index]
                .iter()
                .rev()
                .take_while(|f| f.event.is_none())
                .count();
            assert!(since as f64 / DEFAULT_RATE_HZ >= 1.0);
        }
    }
}

#[test]
fn pick_and_place_is_one_skill() {
    let mut script = cell(6);
    // Free spot_b: red goes on green in one non-atomic demonstration first.
    script.demo_pick_from_spot("cube_red").expect("pick");
    script.demo_stack_on("cube_green").expect("stack");
    script
        .demo_pick_and_place("cube_yellow", "spot_b")
        .expect("pick and place");
    let events = checked_events(&script.true_frames());
    let last_start = events
        .iter()
        .rposition(|e| *e == Event::Start)
        .expect("start");
    let tail = &events[last_start..];
    assert_eq!(tail.iter().filter(|e| **e == Event::Gripper).count(), 2);
    assert_eq!(tail.iter().filter(|e| **e == Event::Waypoint).count(), 6);
    assert_eq!(tail.last(), Some(&Event::Stop));
    let yellow = script.object_pose("cube_yellow").expect("yellow");
    assert!((yellow.translation.vector.z - 0.025).abs() < 1e-9);
    assert!(horizontal_distance(&yellow, &spot("spot_b")) < 0.005);
}

#[test]
fn observed_frames_hide_the_held_cube_and_add_noise() {
    let mut script = cell(7);
    script.demo_pick_from_spot("cube_red").expect("pick");
    let truth = script.true_frames();
    let seen = script.frames();
    assert_eq!(truth.len(), seen.len());
    let mut held_seen = 0;
    let mut held_frames = 0;
    let mut errors = vec![];
    let mut dropped = 0usize;
    for (t, s) in truth.iter().zip(&seen) {
        assert_eq!(t.t, s.t);
        assert_eq!(t.event, s.event);
        assert_eq!(t.world_from_gripper, s.world_from_gripper);
        if t.gripper_closed {
            held_frames += 1;
            held_seen += s.objects.iter().filter(|o| o.id == "cube_red").count();
        }
        dropped += t.objects.len() - s.objects.len();
        for obs in &s.objects {
            let true_pose = &t
                .objects
                .iter()
                .find(|o| o.id == obs.id)
                .expect("same ids")
                .world_from_object;
            errors.push(
                (obs.world_from_object.translation.vector - true_pose.translation.vector).norm(),
            );
        }
    }
    assert!(held_frames > 10);
    assert_eq!(held_seen, 0, "the held cube is occluded");
    assert!(dropped > held_frames, "dropouts besides the occlusion");
    // Noisy but about right: depth σ 5 mm plus up to 10 mm of bias.
    assert!(errors.iter().all(|e| *e < 0.05));
    assert!(errors.iter().any(|e| *e > 0.001));
    // No noise: observed = truth minus the held cube.
    let mut clean = cell(7).with_noise(CameraNoise::none());
    clean.demo_pick_from_spot("cube_red").expect("pick");
    for (t, s) in clean.true_frames().iter().zip(clean.frames()) {
        let expected = if t.gripper_closed { 2 } else { 3 };
        assert_eq!(s.objects.len(), expected);
    }
}

#[test]
fn deterministic_for_a_seed() {
    let run = |seed| {
        let mut script = cell(seed);
        script.demo_pick_from_spot("cube_yellow").expect("pick");
        script.demo_stack_on("cube_red").expect("stack");
        (script.frames(), script.true_frames())
    };
    assert_eq!(run(11), run(11));
    assert_ne!(run(11).0, run(12).0);
    assert_ne!(run(11).1, run(12).1);
    // Asking twice gives the same observation.
    let mut script = cell(11);
    script.demo_pick_from_spot("cube_yellow").expect("pick");
    assert_eq!(script.frames(), script.frames());
}

#[test]
fn the_recording_reads_back_as_valid_semskill_demo() {
    let mut script = cell(12);
    script.demo_pick_from_spot("cube_green").expect("pick");
    script.demo_stack_on("cube_red").expect("stack");
    script.demo_unstack("cube_green").expect("unstack");
    script.demo_place_on_spot("spot_c").expect("place");
    let text = script.recording();
    let mut reader = crate::reader::RecordingReader::from_reader("synth.jsonl", text.as_bytes())
        .expect("header");
    assert_eq!(reader.header(), script.header());
    let read: Vec<Frame> = reader
        .by_ref()
        .map(|frame| frame.expect("valid frame").frame)
        .collect();
    assert_eq!(reader.unterminated_skill(), None);
    let observed = script.frames();
    assert_eq!(read.len(), observed.len());
    for (back, original) in read.iter().zip(&observed) {
        assert_eq!(back.event, original.event);
        assert_eq!(back.gripper_closed, original.gripper_closed);
        assert_eq!(back.objects.len(), original.objects.len());
        let moved = (back.world_from_gripper.translation.vector
            - original.world_from_gripper.translation.vector)
            .norm();
        assert!(moved < 1e-9);
    }
}

#[test]
fn rate_sets_the_frame_spacing() {
    let mut script = cell(8).with_rate(60.0);
    script.pause(1.0).expect("pause");
    let frames = script.true_frames();
    assert!((frames[1].t - frames[0].t - 1.0 / 60.0).abs() < 1e-12);
    // The initial settle (1 s) plus the 1 s pause, at 60 Hz.
    assert!((118..=122).contains(&frames.len()), "{}", frames.len());
}

#[test]
fn invalid_requests_are_errors_not_panics() {
    let mut script = cell(9);
    assert!(matches!(
        script.waypoint(),
        Err(SynthError::InvalidStep { .. })
    ));
    assert!(matches!(script.stop(), Err(SynthError::InvalidStep { .. })));
    assert!(matches!(
        script.demo_place_on_spot("spot_a"),
        Err(SynthError::InvalidStep { .. })
    ));
    assert!(matches!(
        script.demo_pick_from_spot("cube_blue"),
        Err(SynthError::UnknownObject { .. })
    ));
    script.demo_pick_from_spot("cube_red").expect("pick");
    assert!(matches!(
        script.demo_place_on_spot("spot_z"),
        Err(SynthError::UnknownSpot { .. })
    ));
    assert!(matches!(
        script.rearrange("cube_red", cube_on("spot_b", 0.0)),
        Err(SynthError::InvalidStep { .. })
    ));
    script.start().expect("start");
    assert!(script.start().is_err());
    assert!(script
        .rearrange("cube_green", cube_on("spot_b", 0.0))
        .is_err());
    assert!(script.move_to(home_pose(), f64::NAN).is_err());
    assert!(script.pause(-1.0).is_err());

    let bad_class = Script::new(
        paper_cell_header(),
        vec![("x".into(), "sphere".into(), cube_on("spot_a", 0.0))],
        0,
    );
    assert!(matches!(
        bad_class.clone().pause(1.0),
        Err(SynthError::UndeclaredClass { .. })
    ));
    assert!(bad_class.true_frames().is_empty());
    let mut bad_rate = cell(0).with_rate(0.0);
    assert!(matches!(
        bad_rate.pause(1.0),
        Err(SynthError::InvalidRate { .. })
    ));
    let mut twice = Script::new(
        paper_cell_header(),
        vec![
            ("x".into(), "cube".into(), cube_on("spot_a", 0.0)),
            ("x".into(), "cube".into(), cube_on("spot_b", 0.0)),
        ],
        0,
    );
    assert!(matches!(
        twice.pause(1.0),
        Err(SynthError::DuplicateObject { .. })
    ));
}

#[test]
fn closing_on_nothing_holds_nothing() {
    let mut script = cell(10);
    script.toggle_gripper().expect("close");
    assert!(script.gripper_closed());
    assert_eq!(script.held(), None);
    assert!(matches!(
        script.demo_pick_from_spot("cube_red"),
        Err(SynthError::InvalidStep { .. })
    ));
}
