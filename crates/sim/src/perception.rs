//! Frames from the camera model: the only place in the simulator where perception is made.
//!
//! Objects are perceived through [`sensing::noise::Camera`] (noise, flips, dropouts), the held
//! object occluded by the fingers; the gripper pose and state come from the robot's joints and
//! commands, exact, as on the real cell. Ground truth never leaves through a frame unfiltered.

use crate::world::World;
use sensing::noise::Camera;
use sensing::{Event, Frame};
use std::collections::VecDeque;

/// A camera sampling frames on a fixed period of simulated time.
#[derive(Debug, Clone)]
pub(crate) struct Perception {
    camera: Camera,
    period_s: f64,
    next_frame_s: f64,
    /// Time of the recording's first frame is the world time when recording began.
    origin_s: f64,
    pending: VecDeque<Event>,
    frames: Vec<Frame>,
    pub(crate) enabled: bool,
}

impl Perception {
    pub(crate) fn new(camera: Camera, frame_rate_hz: f64, world: &World) -> Perception {
        Perception {
            camera,
            period_s: 1.0 / frame_rate_hz,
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
                self.camera.observe(&id, &class, &pose, occluded)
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

    pub(crate) fn frames(&self) -> &[Frame] {
        &self.frames
    }

    pub(crate) fn take_frames(&mut self) -> Vec<Frame> {
        std::mem::take(&mut self.frames)
    }
}
