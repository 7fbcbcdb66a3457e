//! The simulated Doosan M0609 with its gripper: a [`robotcode::Controller`] over the physics world.
//!
//! - `move_linear`: the TCP follows a straight line (position lerp, rotation slerp) with a
//!   trapezoidal speed profile at the commanded speed and acceleration; the slower of the linear
//!   and angular motions sets the duration. Physics steps at the cell's fixed step throughout, and
//!   camera frames are recorded at the cell's frame rate as the arm moves.
//! - A target farther from the base than the reach, or below the table surface, is refused with a
//!   message before anything moves. A finger pad hitting an object or the table during a move is a
//!   protective stop: the move ends there with an error, as the controller's collision detection
//!   would end it.
//! - `set_digital_output` drives the gripper valve per the cell's wiring (default flange output 1,
//!   ON = close, as robotcode's DRL defaults); closing grasps whatever lies between the fingers.
//!   The valve acts at once: the generated programs `wait` after it, as on the real cell.
//! - `wait` lets time pass (objects settle).
//!
//! Invariant: perception leaves this module only as camera frames ([`SimRobot::take_frames`],
//! [`SimRobot::perceive_scene`]): noisy, with dropouts and the held object occluded. The ground
//! truth ([`SimRobot::world`]) is for test assertions only; never hand it to learning or to the
//! semantic network.

use crate::cell::{Arrangement, Cell};
use crate::perception::Perception;
use crate::world::World;
use crate::Error;
use geom::Pose;
use robotcode::drl::Valve;
use robotcode::{Controller, ControllerError};
use sensing::synth::motion::interpolate;
use sensing::{Frame, Header};
use std::collections::BTreeMap;

/// A straight-line speed profile: trapezoidal (or triangular when the distance is short).
#[derive(Debug, Clone, Copy)]
struct Profile {
    distance: f64,
    speed: f64,
    /// Zero: no ramps (constant speed).
    accel: f64,
}

impl Profile {
    fn duration(&self) -> f64 {
        if self.distance <= 0.0 {
            return 0.0;
        }
        if self.accel <= 0.0 {
            return self.distance / self.speed;
        }
        let ramp = self.speed * self.speed / self.accel;
        if self.distance >= ramp {
            self.distance / self.speed + self.speed / self.accel
        } else {
            2.0 * (self.distance / self.accel).sqrt()
        }
    }

    /// Fraction of the distance covered at time `t` (0…1).
    fn fraction_at(&self, t: f64) -> f64 {
        let total = self.duration();
        if total <= 0.0 || t >= total {
            return 1.0;
        }
        if self.accel <= 0.0 {
            return (t / total).clamp(0.0, 1.0);
        }
        let ramp = self.speed * self.speed / self.accel;
        let (peak, t_ramp) = if self.distance >= ramp {
            (self.speed, self.speed / self.accel)
        } else {
            let t_half = total / 2.0;
            (self.accel * t_half, t_half)
        };
        let covered = if t < t_ramp {
            0.5 * self.accel * t * t
        } else if t <= total - t_ramp {
            0.5 * self.accel * t_ramp * t_ramp + peak * (t - t_ramp)
        } else {
            let left = total - t;
            self.distance - 0.5 * self.accel * left * left
        };
        (covered / self.distance).clamp(0.0, 1.0)
    }
}

/// The simulated robot, gripper and camera.
#[derive(Debug)]
pub struct SimRobot {
    world: World,
    perception: Perception,
    header: Header,
    outputs: BTreeMap<(bool, u8), bool>,
}

impl SimRobot {
    /// The cell in its initial arrangement, the TCP at home, camera noise from `seed`.
    pub fn new(cell: &Cell, seed: u64) -> Result<SimRobot, Error> {
        let world = World::new(cell)?;
        let perception = Perception::new(cell, seed, &world);
        Ok(SimRobot {
            world,
            perception,
            header: cell.header(),
            outputs: BTreeMap::new(),
        })
    }

    /// [`SimRobot::new`], then the objects put in `arrangement`.
    pub fn with_arrangement(
        cell: &Cell,
        arrangement: &Arrangement,
        seed: u64,
    ) -> Result<SimRobot, Error> {
        let mut robot = SimRobot::new(cell, seed)?;
        robot.set_arrangement(arrangement)?;
        Ok(robot)
    }

    /// Rearranges the objects by hand (teleport and settle), gripper open, TCP at home.
    pub fn set_arrangement(&mut self, arrangement: &Arrangement) -> Result<(), Error> {
        self.world.open_gripper();
        self.world
            .set_gripper_pose(&self.world.cell().config().robot.home.pose());
        self.world.set_arrangement(arrangement)
    }

    /// The recording header of this cell.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// One frame of the scene as the camera sees it now (no event): a `semskill-demo` scene.
    pub fn perceive_scene(&mut self) -> (Header, Frame) {
        let frame = self.perception.snapshot(&self.world, None);
        (self.header.clone(), frame)
    }

    /// The frames recorded since the last [`SimRobot::take_frames`].
    pub fn frames(&self) -> &[Frame] {
        self.perception.frames()
    }

    /// Hands over the frames recorded so far and starts a new batch.
    pub fn take_frames(&mut self) -> Vec<Frame> {
        self.perception.take_frames()
    }

    /// Switches frame recording on or off (off: faster when nobody reads the frames).
    pub fn set_recording(&mut self, on: bool) {
        self.perception.enabled = on;
    }

    /// Simulated time, seconds.
    pub fn time_s(&self) -> f64 {
        self.world.time_s()
    }

    /// Where the TCP is (the robot knows its joints).
    pub fn world_from_tcp(&self) -> Pose {
        self.world.world_from_tcp()
    }

    /// The gripper's commanded state.
    pub fn gripper_closed(&self) -> bool {
        self.world.gripper_closed()
    }

    /// Ground truth, for test assertions only (see the module's invariant).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Checks that `world_from_tcp` is reachable: within the reach of the base, above the table.
    pub fn check_reach(&self, world_from_tcp: &Pose) -> Result<(), ControllerError> {
        let c = self.world.cell().config();
        let t = world_from_tcp.translation.vector;
        if !t.iter().all(|v| v.is_finite())
            || !world_from_tcp.rotation.coords.iter().all(|v| v.is_finite())
        {
            return Err(ControllerError::NonFiniteTarget);
        }
        let base_from_tcp = c.robot.base.pose().inverse() * world_from_tcp;
        let distance = base_from_tcp.translation.vector.norm();
        if distance > c.robot.reach_m {
            return Err(ControllerError::OutOfReach {
                world_from_tcp_m: [t.x, t.y, t.z],
                distance_m: distance,
                model: c.robot.model.clone(),
                reach_m: c.robot.reach_m,
            });
        }
        if t.z < c.table.surface_z_m {
            return Err(ControllerError::BelowTable {
                world_from_tcp_m: [t.x, t.y, t.z],
                surface_z_m: c.table.surface_z_m,
            });
        }
        Ok(())
    }

    fn step(&mut self) {
        self.world.step_fixed();
        self.perception.after_step(&self.world);
    }
}

impl Controller for SimRobot {
    fn move_linear(
        &mut self,
        world_from_tcp: &Pose,
        speed_m_per_s: f64,
        angular_speed_rad_per_s: f64,
        accel_m_per_s2: f64,
    ) -> Result<(), ControllerError> {
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(ControllerError::InvalidLinearSpeed(speed_m_per_s));
        }
        if !(angular_speed_rad_per_s.is_finite() && angular_speed_rad_per_s > 0.0) {
            return Err(ControllerError::InvalidAngularSpeed(
                angular_speed_rad_per_s,
            ));
        }
        if !accel_m_per_s2.is_finite() || accel_m_per_s2 < 0.0 {
            return Err(ControllerError::InvalidAcceleration(accel_m_per_s2));
        }
        self.check_reach(world_from_tcp)?;
        let from = self.world.world_from_tcp();
        let linear = Profile {
            distance: (world_from_tcp.translation.vector - from.translation.vector).norm(),
            speed: speed_m_per_s,
            accel: accel_m_per_s2,
        };
        let angular = Profile {
            distance: from.rotation.angle_to(&world_from_tcp.rotation),
            speed: angular_speed_rad_per_s,
            // The angular ramp takes as long as the linear one would at its own speed.
            accel: accel_m_per_s2 * angular_speed_rad_per_s / speed_m_per_s,
        };
        let governing = if angular.duration() > linear.duration() {
            angular
        } else {
            linear
        };
        let duration = governing.duration();
        let dt = self.world.time_step_s();
        let steps = (duration / dt).ceil().max(0.0) as u64;
        for k in 1..=steps {
            let t = duration * k as f64 / steps as f64;
            let pose = interpolate(&from, world_from_tcp, governing.fraction_at(t));
            self.world.set_gripper_pose(&pose);
            self.step();
            let hits = self.world.finger_contacts();
            if !hits.is_empty() {
                let p = pose.translation.vector;
                return Err(ControllerError::ProtectiveStop {
                    world_from_tcp_m: [p.x, p.y, p.z],
                    hit: hits,
                });
            }
        }
        // The target exactly, whatever the rounding of the profile.
        self.world.set_gripper_pose(world_from_tcp);
        Ok(())
    }

    fn set_digital_output(
        &mut self,
        tool: bool,
        index: u8,
        on: bool,
    ) -> Result<(), ControllerError> {
        // Flange outputs 1…6, control box outputs 1…16.
        let max = if tool { 6 } else { 16 };
        if index == 0 || index > max {
            return Err(ControllerError::NoSuchOutput { tool, index, max });
        }
        let before = self.outputs.insert((tool, index), on);
        let wiring = self.world.cell().config().gripper.wiring.clone();
        if wiring.tool_output != tool {
            return Ok(());
        }
        match wiring.valve {
            Valve::Monostable => {
                if index == wiring.output {
                    if on == wiring.close_when_on {
                        self.world.close_gripper();
                    } else {
                        self.world.open_gripper();
                    }
                }
            }
            Valve::Bistable => {
                // A coil acts on its switch to the active level (a pulse's leading edge).
                let active = wiring.close_when_on;
                // Coils rest at the inactive level until first switched.
                let switched_on = on == active && before.unwrap_or(!active) != active;
                if switched_on && index == wiring.output {
                    self.world.close_gripper();
                } else if switched_on && index == wiring.open_output {
                    self.world.open_gripper();
                }
            }
        }
        Ok(())
    }

    fn wait(&mut self, seconds: f64) -> Result<(), ControllerError> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(ControllerError::InvalidWait(seconds));
        }
        let steps = (seconds / self.world.time_step_s() - 1e-9).ceil().max(0.0) as u64;
        for _ in 0..steps {
            self.step();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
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
                (p.x - start.translation.x).abs() < 1e-9
                    && (p.y - start.translation.y).abs() < 1e-9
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
}
