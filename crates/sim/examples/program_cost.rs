//! Measures the CPU cost of one simulated program: 4 skills (pick, stack, unstack, place), 20 moves.
//!
//! `cargo run --release -p sim --example program_cost`
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use robotcode::{Controller, ControllerError};
use sim::{Cell, SimRobot};
use std::time::Instant;

fn tool_down_at(p: Vector3<f64>) -> Pose {
    Pose::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

/// Grasp (close = true) or release at `at`, through an approach 0.1 m above: 5 moves.
fn visit(robot: &mut SimRobot, at: Vector3<f64>, close: bool) -> Result<(), ControllerError> {
    let above = at + Vector3::new(0.0, 0.0, 0.1);
    robot.move_linear(&tool_down_at(above), 0.25, 1.0, 1.0)?;
    robot.move_linear(
        &tool_down_at(above - Vector3::new(0.0, 0.0, 0.05)),
        0.1,
        1.0,
        1.0,
    )?;
    robot.move_linear(&tool_down_at(at), 0.05, 1.0, 0.5)?;
    robot.set_digital_output(true, 1, close)?;
    robot.wait(0.3)?;
    robot.move_linear(
        &tool_down_at(above - Vector3::new(0.0, 0.0, 0.05)),
        0.05,
        1.0,
        0.5,
    )?;
    robot.move_linear(&tool_down_at(above), 0.1, 1.0, 1.0)?;
    Ok(())
}

/// Ground truth stands in for perception here: this example measures the simulator only.
fn pose(robot: &SimRobot, id: &str) -> Result<Vector3<f64>, String> {
    robot
        .world()
        .object_pose(id)
        .map(|p| p.translation.vector)
        .ok_or_else(|| format!("no {id}"))
}

fn program(robot: &mut SimRobot) -> Result<(), Box<dyn std::error::Error>> {
    let on_top = Vector3::new(0.0, 0.0, 0.052);
    let red = pose(robot, "cube_red")?;
    visit(robot, red, true)?; // pick red
    let yellow = pose(robot, "cube_yellow")?;
    visit(robot, yellow + on_top, false)?; // stack red on yellow
    let red = pose(robot, "cube_red")?;
    visit(robot, red, true)?; // unstack red
    let green = pose(robot, "cube_green")?;
    visit(robot, green + on_top, false)?; // stack red on green
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cell = Cell::paper()?;
    let runs = 20;
    let mut total_s = 0.0;
    let mut sim_s = 0.0;
    let mut frames = 0;
    let mut steps = (0, 0);
    for seed in 0..runs {
        let mut robot = SimRobot::new(&cell, seed)?;
        let start = Instant::now();
        program(&mut robot)?;
        robot.wait(1.0)?;
        total_s += start.elapsed().as_secs_f64();
        sim_s += robot.time_s();
        frames += robot.take_frames().len();
        let (s, p) = robot.world().step_counts();
        steps = (steps.0 + s, steps.1 + p);
        let arrangement = robot.world().arrangement()?;
        if arrangement.support_of("cube_red") != Some("cube_green") {
            return Err(format!("program failed: {arrangement:?}").into());
        }
    }
    let n = runs as f64;
    println!(
        "one program (4 skills, 20 moves, {:.1} s simulated, {} frames): {:.1} ms CPU; \
         {:.0}% of {} fixed steps ran the physics pipeline",
        sim_s / n,
        frames / runs as usize,
        1000.0 * total_s / n,
        100.0 * steps.1 as f64 / steps.0 as f64,
        steps.0 / runs
    );
    Ok(())
}
