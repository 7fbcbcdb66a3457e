//! Unit tests of `world`, beside the code they test.

use super::*;
use std::f64::consts::PI;

fn paper_world() -> World {
    World::new(&Cell::paper().expect("cell")).expect("world")
}

/// Where an object's centre is now (ground truth).
fn centre(world: &World, id: &str) -> Vector3<f64> {
    world.object_pose(id).expect(id).translation.vector
}

fn tool_down_at(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

/// Moves the gripper in small steps to `to`, stepping the physics.
fn move_to(world: &mut World, to: &Pose, steps: usize) {
    let from = world.world_from_tcp();
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        world.set_gripper_pose(&sensing::synth::motion::interpolate(&from, to, s));
        world.step_fixed();
    }
}

/// Picks `id` from where it lies and carries it to `above`, returning with it held.
fn pick(world: &mut World, id: &str) {
    let p = world.object_pose(id).expect("object").translation.vector;
    move_to(world, &tool_down_at(p.x, p.y, p.z + 0.15), 60);
    move_to(world, &tool_down_at(p.x, p.y, p.z), 60);
    assert_eq!(world.close_gripper().as_deref(), Some(id));
    move_to(world, &tool_down_at(p.x, p.y, p.z + 0.15), 60);
}

#[test]
fn initial_arrangement_rests_on_the_table() {
    let world = paper_world();
    for (id, _, pose) in world.object_poses() {
        let z = pose.translation.z;
        assert!((z - 0.025).abs() < 0.002, "{id} at z = {z}");
    }
    assert_eq!(
        world.arrangement().expect("arrangement"),
        world.cell().initial_arrangement()
    );
}

#[test]
fn a_released_cube_falls_and_settles_on_the_table() {
    let mut world = paper_world();
    pick(&mut world, "cube_red");
    assert_eq!(world.held_object(), Some("cube_red"));
    let lifted = world.object_pose("cube_red").expect("red").translation.z;
    assert!(lifted > 0.15, "held cube follows the gripper: z = {lifted}");
    world.open_gripper();
    world.settle().expect("settles");
    let pose = world.object_pose("cube_red").expect("red");
    assert!(
        (pose.translation.z - 0.025).abs() < 0.002,
        "{}",
        pose.translation.z
    );
    assert!((pose.translation.y - 0.0).abs() < 0.005);
    assert_eq!(
        world.arrangement().expect("arr"),
        world.cell().initial_arrangement()
    );
}

#[test]
fn a_well_placed_stack_of_three_is_stable() {
    let mut world = paper_world();
    let tower = Arrangement::from_stacks(&[("spot_b", &["cube_green", "cube_red", "cube_yellow"])]);
    world.set_arrangement(&tower).expect("tower holds");
    world.step(3.0);
    assert_eq!(world.arrangement().expect("arr"), tower);
    let top = world.object_pose("cube_yellow").expect("y").translation;
    assert!((top.z - 0.125).abs() < 0.004, "top at {}", top.z);
    assert!(top.x.hypot(0.0) > 0.4 && top.y.abs() < 0.003);
}

#[test]
fn a_cube_released_half_off_another_topples() {
    let mut world = paper_world();
    pick(&mut world, "cube_yellow");
    // Over the red cube, shifted by 30 mm: the centre of mass overhangs the edge.
    let red = centre(&world, "cube_red");
    move_to(
        &mut world,
        &tool_down_at(red.x, red.y + 0.03, red.z + 0.06),
        120,
    );
    world.open_gripper();
    world.settle().expect("settles");
    let yellow = world.object_pose("cube_yellow").expect("y").translation;
    assert!(
        yellow.z < 0.05,
        "the yellow cube fell off: z = {}",
        yellow.z
    );
    // Placed 5 mm off-centre instead it stays on top.
    let mut world = paper_world();
    pick(&mut world, "cube_yellow");
    let red = centre(&world, "cube_red");
    move_to(
        &mut world,
        &tool_down_at(red.x, red.y + 0.005, red.z + 0.052),
        120,
    );
    world.open_gripper();
    world.settle().expect("settles");
    let arrangement = world.arrangement().expect("arr");
    assert_eq!(arrangement.support_of("cube_yellow"), Some("cube_red"));
}

#[test]
fn grasp_attaches_only_between_the_fingers() {
    let mut world = paper_world();
    let p = centre(&world, "cube_red");
    // Above the cube: the pads do not reach it.
    world.set_gripper_pose(&tool_down_at(p.x, p.y, p.z + 0.06));
    assert_eq!(world.close_gripper(), None);
    world.open_gripper();
    // The fingertips 22 mm above the centre: 3 mm of pad on the cube is not a grip.
    world.set_gripper_pose(&tool_down_at(p.x, p.y, p.z + 0.022));
    assert_eq!(world.close_gripper(), None);
    world.open_gripper();
    // Beside the cube (between spots): nothing between the fingers.
    world.set_gripper_pose(&tool_down_at(p.x, p.y + 0.075, p.z));
    assert_eq!(world.close_gripper(), None);
    world.open_gripper();
    // Off along the pads' depth axis by more than half the cube: the pads miss it.
    world.set_gripper_pose(&tool_down_at(p.x + 0.03, p.y, p.z));
    assert_eq!(world.close_gripper(), None);
    world.open_gripper();
    // 18 mm above: 7 mm of pad holds it.
    world.set_gripper_pose(&tool_down_at(p.x, p.y, p.z + 0.018));
    assert_eq!(world.close_gripper().as_deref(), Some("cube_red"));
    world.open_gripper();
    world.settle().expect("settles");
    // Around it, slightly off-centre: grasped and centred between the pads.
    world.set_gripper_pose(&tool_down_at(p.x, p.y + 0.01, p.z));
    assert_eq!(world.close_gripper().as_deref(), Some("cube_red"));
    world.step_fixed();
    let held = world.object_pose("cube_red").expect("red").translation;
    assert!(
        (held.y - (p.y + 0.01)).abs() < 1e-6,
        "centred on the TCP: {}",
        held.y
    );
}

#[test]
fn a_cube_wider_than_the_grasp_is_not_held() {
    let text = crate::cell::PAPER_CELL_TOML.replace(
        "size_m = [0.05, 0.05, 0.05]",
        "size_m = [0.075, 0.075, 0.05]",
    );
    let cell = Cell::from_toml_str(&text, "wide.toml").expect("cell");
    let mut world = World::new(&cell).expect("world");
    let p = centre(&world, "cube_red");
    world.set_gripper_pose(&tool_down_at(p.x, p.y, p.z));
    assert_eq!(world.close_gripper(), None);
}

#[test]
fn pressing_a_held_cube_onto_another_slips_instead_of_crushing() {
    let mut world = paper_world();
    pick(&mut world, "cube_yellow");
    let red = centre(&world, "cube_red");
    // 8 mm too low: the cube would sink into the red one.
    move_to(&mut world, &tool_down_at(red.x, red.y, red.z + 0.05), 120);
    move_to(&mut world, &tool_down_at(red.x, red.y, red.z + 0.042), 60);
    let yellow = world.object_pose("cube_yellow").expect("y").translation;
    assert!(
        yellow.z > red.z + 0.0495,
        "rests on top, slipped: {}",
        yellow.z
    );
    let red_now = world.object_pose("cube_red").expect("red").translation;
    assert!(
        (red_now.z - red.z).abs() < 0.002,
        "red not crushed: {}",
        red_now.z
    );
    world.open_gripper();
    world.settle().expect("settles");
    assert_eq!(
        world.arrangement().expect("arr").support_of("cube_yellow"),
        Some("cube_red")
    );
}

#[test]
fn a_held_cube_pressed_onto_another_and_held_there_never_shoves_it() {
    // The situation that ejected the lower cube in whole study runs (teacher #3's stacks):
    // the gripper comes to rest too low over it, turned a little, and waits before opening.
    // The solver's blow-up was chaotic and did not recur in isolation; this checks the
    // invariant it broke (the lower cube stays put) over a sweep of such rests.
    for (k, (yaw_deg, low_mm)) in [(-1.17, 8.0), (1.2, 6.0), (0.3, 12.0), (-2.5, 4.0)]
        .into_iter()
        .enumerate()
    {
        let mut world = paper_world();
        pick(&mut world, "cube_yellow");
        let red = centre(&world, "cube_red");
        let turned = |z: f64| {
            Pose::from_parts(
                Translation3::new(red.x - 0.002, red.y + 0.002, z),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), f64::to_radians(yaw_deg))
                    * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
            )
        };
        move_to(&mut world, &turned(red.z + 0.06), 120);
        move_to(&mut world, &turned(red.z + 0.05 - low_mm / 1000.0), 240);
        for _ in 0..480 {
            world.step_fixed();
            let now = world.object_pose("cube_red").expect("red").translation;
            let moved = ((now.x - red.x).powi(2) + (now.y - red.y).powi(2)).sqrt();
            assert!(
                moved < 0.001 && (now.z - red.z).abs() < 0.001,
                "case {k}: red shoved at t = {:.3} s: moved {moved} m, z {}",
                world.time_s(),
                now.z
            );
        }
        world.open_gripper();
        world.settle().expect("settles");
        assert_eq!(
            world.arrangement().expect("arr").support_of("cube_yellow"),
            Some("cube_red"),
            "case {k}"
        );
    }
}

#[test]
fn a_cube_pushed_back_past_the_grip_depth_falls_out_of_the_fingers() {
    let mut world = paper_world();
    pick(&mut world, "cube_yellow");
    let red = centre(&world, "cube_red");
    let held = centre(&world, "cube_yellow");
    let tcp_below_centre = held.z - world.world_from_tcp().translation.z;
    move_to(&mut world, &tool_down_at(red.x, red.y, red.z + 0.08), 120);
    // Down to where the yellow cube would sit 20 mm deep in the red one: slipping 20 mm
    // still leaves pad on it.
    let contact = red.z + 0.05 - tcp_below_centre;
    move_to(&mut world, &tool_down_at(red.x, red.y, contact - 0.02), 240);
    assert_eq!(world.held_object(), Some("cube_yellow"));
    // 65 mm: it has slid along the pads past their ends (toward the flange) until less
    // than min_grip_depth_m of pad remains on it, so it is free again.
    move_to(
        &mut world,
        &tool_down_at(red.x, red.y, contact - 0.065),
        240,
    );
    assert_eq!(world.held_object(), None);
    world.settle().expect("settles");
    let red_now = centre(&world, "cube_red");
    assert!((red_now - red).norm() < 0.002, "red stays put: {red_now:?}");
}

#[test]
fn finger_contacts_report_what_the_pads_touch() {
    let mut world = paper_world();
    let p = centre(&world, "cube_green");
    world.set_gripper_pose(&tool_down_at(p.x, p.y, p.z + 0.1));
    assert!(world.finger_contacts().is_empty());
    // Coming down on the cube's top with the pads over its faces' planes, off-centre.
    world.set_gripper_pose(&tool_down_at(p.x, p.y + 0.045, p.z + 0.01));
    assert_eq!(world.finger_contacts(), ["cube_green"]);
    world.set_gripper_pose(&tool_down_at(0.6, 0.3, -0.001));
    assert_eq!(world.finger_contacts(), ["table"]);
}

#[test]
fn same_commands_give_bit_identical_poses() {
    let run = || {
        let mut world = paper_world();
        pick(&mut world, "cube_green");
        let red = centre(&world, "cube_red");
        move_to(
            &mut world,
            &tool_down_at(red.x, red.y + 0.012, red.z + 0.055),
            90,
        );
        world.open_gripper();
        world.step(1.5);
        world
            .object_poses()
            .into_iter()
            .map(|(_, _, p)| {
                let (p, q) = geom::pq_from_pose(&p);
                [p[0], p[1], p[2], q[0], q[1], q[2], q[3]].map(f64::to_bits)
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn step_keeps_time_on_the_fixed_grid() {
    let mut world = paper_world();
    let dt = world.time_step_s();
    world.step(0.1);
    world.step(0.1);
    let (steps, _) = world.step_counts();
    assert_eq!(steps, (0.2 / dt + 1e-9).floor() as u64);
    assert!((world.time_s() - steps as f64 * dt).abs() < 1e-12);
}
