//! Tests of the simulated robot: reach, speed profiles, gripper wiring, protective stops, camera.

use super::*;
use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn robot() -> SimRobot {
    SimRobot::new(&Cell::paper().expect("cell"), 7).expect("robot")
}

fn tool_down_at(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

#[test]
fn out_of_reach_and_below_table_are_errors_and_nothing_moves() {
    let mut r = robot();
    let home = r.world_from_tcp();
    let err = r
        .move_linear(&tool_down_at(0.8, 0.5, 0.2), 0.1, 1.0, 0.5)
        .unwrap_err();
    assert!(
        matches!(&err, ControllerError::OutOfReach { model, .. } if model == "doosan-m0609"),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("(800.0, 500.0, 200.0) mm is out of reach") && text.contains("900 mm"),
        "{text}"
    );
    let err = r
        .move_linear(&tool_down_at(0.45, 0.3, -0.01), 0.1, 1.0, 0.5)
        .unwrap_err();
    assert!(
        matches!(err, ControllerError::BelowTable { surface_z_m, .. } if surface_z_m == 0.0),
        "{err:?}"
    );
    assert!(err.to_string().contains("below the table"), "{err}");
    assert_eq!(r.world_from_tcp(), home);
    assert!(r.frames().is_empty());
}

#[test]
fn zero_speed_is_an_error() {
    let mut r = robot();
    let err = r
        .move_linear(&tool_down_at(0.4, 0.0, 0.2), 0.0, 1.0, 0.5)
        .unwrap_err();
    assert_eq!(err, ControllerError::InvalidLinearSpeed(0.0));
    assert!(err.to_string().contains("speed"), "{err}");
}

#[test]
fn move_takes_the_time_of_its_profile_and_records_frames() {
    let mut r = robot();
    let start = r.world_from_tcp();
    let target = Translation3::new(0.0, 0.0, -0.1) * start;
    let t0 = r.time_s();
    r.move_linear(&target, 0.1, 10.0, 1.0).expect("move");
    let elapsed = r.time_s() - t0;
    // 0.1 m at 0.1 m/s with 1 m/s² ramps: 1.0 + 0.1 s.
    assert!((elapsed - 1.1).abs() < 0.01, "{elapsed}");
    assert_eq!(r.world_from_tcp(), target);
    let frames = r.take_frames();
    assert!(
        (frames.len() as f64 - 1.1 * 30.0).abs() <= 2.0,
        "{}",
        frames.len()
    );
    assert!(frames.windows(2).all(|w| w[0].t <= w[1].t));
    // A straight line: every gripper pose lies on the segment.
    for f in &frames {
        let p = f.world_from_gripper.translation.vector;
        assert!(
            (p.x - start.translation.x).abs() < 1e-9 && (p.y - start.translation.y).abs() < 1e-9
        );
    }
}

#[test]
fn angular_speed_can_govern() {
    let mut r = robot();
    let start = r.world_from_tcp();
    let turned = Pose::from_parts(
        start.translation,
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1.0) * start.rotation,
    );
    let t0 = r.time_s();
    r.move_linear(&turned, 1.0, 0.5, 0.0).expect("move");
    assert!((r.time_s() - t0 - 2.0).abs() < 0.01);
}

#[test]
fn gripper_output_picks_and_places_a_cube_seen_by_the_camera() {
    let mut r = robot();
    let red = r
        .world()
        .object_pose("cube_red")
        .expect("red")
        .translation
        .vector;
    r.move_linear(&tool_down_at(red.x, red.y, 0.15), 0.25, 1.5, 1.0)
        .expect("approach");
    r.move_linear(&tool_down_at(red.x, red.y, red.z), 0.1, 1.5, 1.0)
        .expect("descend");
    // Another output does nothing to the gripper.
    r.set_digital_output(true, 2, true).expect("output 2");
    assert!(!r.gripper_closed());
    assert_eq!(
        r.set_digital_output(true, 7, true),
        Err(ControllerError::NoSuchOutput {
            tool: true,
            index: 7,
            max: 6
        })
    );
    r.set_digital_output(true, 1, true).expect("close");
    r.wait(0.3).expect("wait");
    assert!(r.gripper_closed());
    r.move_linear(&tool_down_at(red.x, red.y, 0.15), 0.1, 1.5, 1.0)
        .expect("lift");
    // The held cube is occluded: absent from the frames while lifted.
    let frames = r.take_frames();
    let last = frames.last().expect("frames");
    assert!(last.objects.iter().all(|o| o.id != "cube_red"));
    assert!(last.gripper_closed);
    let spot_a = r.header().spots[0].world_from_spot.translation.vector;
    // Spot a is occupied by the yellow cube: stack on it.
    r.move_linear(&tool_down_at(spot_a.x, spot_a.y, 0.15), 0.25, 1.5, 1.0)
        .expect("over");
    r.move_linear(&tool_down_at(spot_a.x, spot_a.y, 0.077), 0.05, 1.5, 1.0)
        .expect("down");
    r.set_digital_output(true, 1, false).expect("open");
    r.wait(1.0).expect("settle");
    r.move_linear(&tool_down_at(spot_a.x, spot_a.y, 0.15), 0.1, 1.5, 1.0)
        .expect("retreat");
    let arrangement = r.world().arrangement().expect("arrangement");
    assert_eq!(arrangement.support_of("cube_red"), Some("cube_yellow"));
    let (header, scene) = r.perceive_scene();
    assert_eq!(header.spots.len(), 3);
    assert!(scene.event.is_none());
    let seen = scene.objects.iter().find(|o| o.id == "cube_red");
    if let Some(seen) = seen {
        // Seen through the camera: close to, but not exactly, the truth.
        let truth = r.world().object_pose("cube_red").expect("red");
        let d = (seen.world_from_object.translation.vector - truth.translation.vector).norm();
        assert!(d > 0.0 && d < 0.05, "{d}");
    }
}

fn run(seed: u64) -> (Vec<Frame>, Vec<(String, String, Pose)>) {
    let mut r = SimRobot::new(&Cell::paper().expect("cell"), seed).expect("robot");
    let g = r
        .world()
        .object_pose("cube_green")
        .expect("g")
        .translation
        .vector;
    r.move_linear(&tool_down_at(g.x, g.y, 0.1), 0.25, 1.5, 1.0)
        .expect("over");
    r.move_linear(&tool_down_at(g.x, g.y, g.z), 0.1, 1.5, 1.0)
        .expect("down");
    r.set_digital_output(true, 1, true).expect("close");
    r.move_linear(&tool_down_at(g.x, g.y - 0.14, 0.1), 0.25, 1.5, 1.0)
        .expect("carry");
    r.move_linear(&tool_down_at(g.x, g.y - 0.145, 0.08), 0.1, 1.5, 1.0)
        .expect("down");
    r.set_digital_output(true, 1, false).expect("open");
    r.wait(1.5).expect("wait");
    (r.take_frames(), r.world().object_poses())
}

#[test]
fn execution_is_deterministic_for_a_seed() {
    let (frames_a, poses_a) = run(3);
    let (frames_b, poses_b) = run(3);
    assert_eq!(frames_a, frames_b);
    assert_eq!(poses_a, poses_b);
    // Another seed: another camera noise, the same physics.
    let (frames_c, poses_c) = run(4);
    assert_ne!(frames_a, frames_c);
    assert_eq!(poses_a, poses_c);
}

#[test]
fn a_bistable_valve_closes_and_opens_on_pulses_of_its_two_coils() {
    let text = crate::cell::PAPER_CELL_TOML.replace(
        "valve = \"monostable\"",
        "valve = \"bistable\"\nopen_output = 2",
    );
    let cell = Cell::from_toml_str(&text, "bistable.toml").expect("cell");
    let mut r = SimRobot::new(&cell, 1).expect("robot");
    r.set_digital_output(true, 1, true).expect("close pulse on");
    assert!(r.gripper_closed());
    r.set_digital_output(true, 1, false)
        .expect("close pulse off");
    assert!(r.gripper_closed(), "a bistable valve holds its state");
    r.set_digital_output(true, 2, true).expect("open pulse on");
    assert!(!r.gripper_closed());
    r.set_digital_output(true, 2, false)
        .expect("open pulse off");
    assert!(!r.gripper_closed());
    // Control box outputs are not wired to the gripper.
    r.set_digital_output(false, 1, true).expect("box output");
    assert!(!r.gripper_closed());
}

#[test]
fn one_cell_one_camera_the_static_bias_is_shared_by_sessions() {
    let cell = Cell::paper().expect("cell");
    let mean_z = |seed: u64| {
        let mut r = SimRobot::new(&cell, seed).expect("robot");
        let zs: Vec<f64> = (0..400)
            .filter_map(|_| {
                let (_, frame) = r.perceive_scene();
                frame
                    .objects
                    .iter()
                    .find(|o| o.id == "cube_red")
                    .map(|o| o.world_from_object.translation.z)
            })
            .collect();
        let truth = r
            .world()
            .object_pose("cube_red")
            .expect("red")
            .translation
            .z;
        zs.iter().sum::<f64>() / zs.len() as f64 - truth
    };
    let (a, b) = (mean_z(1), mean_z(2));
    assert!((a - b).abs() < 0.0015, "{a} vs {b}");
    let camera = &cell.config().camera;
    let (depth_bias, _) = camera
        .camera(camera.calibration_seed)
        .object_bias_m("cube_red");
    // The overhead camera looks down: a bias along the ray lowers the perceived cube.
    assert!(
        (a + depth_bias).abs() < 0.0015,
        "mean offset {a}, bias {depth_bias}"
    );
}

#[test]
fn descending_onto_a_cube_is_a_protective_stop() {
    let mut r = robot();
    let red = r
        .world()
        .object_pose("cube_red")
        .expect("red")
        .translation
        .vector;
    // Offset so that one pad comes down on the cube's top.
    r.move_linear(&tool_down_at(red.x, red.y + 0.045, 0.15), 0.25, 1.5, 1.0)
        .expect("over");
    let err = r
        .move_linear(&tool_down_at(red.x, red.y + 0.045, red.z), 0.1, 1.5, 1.0)
        .unwrap_err();
    assert!(
        matches!(&err, ControllerError::ProtectiveStop { hit, .. } if hit.contains(&"cube_red".to_string())),
        "{err:?}"
    );
    assert!(err.to_string().starts_with("protective stop at ("), "{err}");
}
