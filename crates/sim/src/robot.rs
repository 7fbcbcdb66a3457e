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
use robotcode::{Controller, ControllerError, Valve};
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
        // The simulated controller is a Doosan one: its flange and control-box outputs are
        // those the DRL backend checks the wiring against.
        let banks = &robotcode::drl::DRL_BANKS;
        let range = if tool { &banks.tool } else { &banks.cabinet };
        let max = *range.end();
        if !range.contains(&index) {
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
mod tests;
