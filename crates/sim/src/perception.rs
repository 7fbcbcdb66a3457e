//! Frames from the camera model: the only place in the simulator where perception is made.
//!
//! Objects are perceived through [`sensing::noise::Camera`] (noise, flips, dropouts), the held
//! object occluded by the fingers; the gripper pose and state come from the robot's joints and
//! commands, exact, as on the real cell. Ground truth never leaves through a frame unfiltered.
//!
//! One cell, one camera: its static errors (each object's bias along and across the viewing ray)
//! are drawn once from the cell's `camera.calibration_seed`, so the teachers' sessions and the
//! robot's executions see the same biases, as they would with one physical camera. The
//! per-frame noise, flips and dropouts come from the session's own seed.

use crate::cell::Cell;
use crate::world::World;
use geom::nalgebra::{Translation3, Vector3};
use geom::Pose;
use sensing::noise::Camera;
use sensing::{Event, Frame};
use std::collections::BTreeMap;
use std::collections::VecDeque;

/// A camera sampling frames on a fixed period of simulated time.
#[derive(Debug, Clone)]
pub(crate) struct Perception {
    /// Per-frame noise only (its own static biases are zero).
    camera: Camera,
    /// The cell camera's static bias per object: along the ray, then across it (m).
    biases: BTreeMap<String, (f64, [f64; 2])>,
    period_s: f64,
    next_frame_s: f64,
    /// Time of the recording's first frame is the world time when recording began.
    origin_s: f64,
    pending: VecDeque<Event>,
    frames: Vec<Frame>,
    pub(crate) enabled: bool,
}

impl Perception {
    /// The cell's camera for one session (`seed`: that session's per-frame noise).
    pub(crate) fn new(cell: &Cell, seed: u64, world: &World) -> Perception {
        let config = &cell.config().camera;
        let mut calibration = config.camera(config.calibration_seed);
        let biases = cell
            .object_ids()
            .into_iter()
            .map(|id| {
                let bias = calibration.object_bias_m(&id);
                (id, bias)
            })
            .collect();
        let mut noise = config.noise();
        noise.bias_depth_max_m = 0.0;
        noise.bias_lateral_max_m = 0.0;
        Perception {
            camera: Camera::new(noise, config.pose.pose(), seed),
            biases,
            period_s: 1.0 / config.frame_rate_hz,
            next_frame_s: world.time_s(),
            origin_s: world.time_s(),
            pending: VecDeque::new(),
            frames: Vec::new(),
            enabled: true,
        }
    }

    /// Restarts the recording clock at the world's current time.
    pub(crate) fn restart(&mut self, world: &World) {
        self.origin_s = world.time_s();
        self.next_frame_s = world.time_s();
        self.pending.clear();
        self.frames.clear();
    }

    /// A button press: attached to the next frame (one event per frame, in order).
    pub(crate) fn press(&mut self, event: Event) {
        self.pending.push_back(event);
    }

    /// Whether button presses still wait for a frame.
    pub(crate) fn has_pending(&self) -> bool {
        !self.pending.is_empty()
    }

    /// Called after every fixed step: records a frame when one is due.
    pub(crate) fn after_step(&mut self, world: &World) {
        if !self.enabled {
            return;
        }
        // A microsecond of slack: frame times are sums of fixed steps.
        if world.time_s() + 1e-6 >= self.next_frame_s {
            let event = self.pending.pop_front();
            let frame = self.snapshot(world, event);
            self.frames.push(frame);
            while self.next_frame_s <= world.time_s() + 1e-6 {
                self.next_frame_s += self.period_s;
            }
        }
    }

    /// One frame of the current instant through the camera.
    pub(crate) fn snapshot(&mut self, world: &World, event: Option<Event>) -> Frame {
        let held = world.held_object().map(str::to_string);
        let objects = world
            .object_poses()
            .into_iter()
            .filter_map(|(id, class, pose)| {
                let occluded = held.as_deref() == Some(id.as_str());
                let biased = self.biased(&id, &pose);
                self.camera.observe(&id, &class, &biased, occluded)
            })
            .collect();
        Frame {
            t: (world.time_s() - self.origin_s).max(0.0),
            world_from_gripper: world.world_from_tcp(),
            gripper_closed: world.gripper_closed(),
            objects,
            event,
        }
    }

    /// `world_from_object` shifted by the camera's static bias for that object.
    fn biased(&self, id: &str, world_from_object: &Pose) -> Pose {
        let Some((depth, [u, v])) = self.biases.get(id).copied() else {
            return *world_from_object;
        };
        let camera = self.camera.world_from_camera();
        let to_object = world_from_object.translation.vector - camera.translation.vector;
        let Some(ray) = to_object.try_normalize(1e-9) else {
            return *world_from_object;
        };
        // Lateral axes: the camera's x taken off the ray, and the ray × that.
        let camera_x = camera.rotation * Vector3::x();
        let lateral_u = (camera_x - ray * camera_x.dot(&ray))
            .try_normalize(1e-6)
            .unwrap_or_else(|| ray.cross(&Vector3::z()).normalize());
        let lateral_v = ray.cross(&lateral_u);
        let shift = ray * depth + lateral_u * u + lateral_v * v;
        Translation3::from(shift) * world_from_object
    }

    pub(crate) fn frames(&self) -> &[Frame] {
        &self.frames
    }

    pub(crate) fn take_frames(&mut self) -> Vec<Frame> {
        std::mem::take(&mut self.frames)
    }
}
