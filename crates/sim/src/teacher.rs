//! Virtual teachers: kinaesthetic demonstrations in the simulated cell, recorded as camera frames.
//! This is the engine that performs a session; who the study's teachers are is data
//! ([`crate::teachers`]).
//!
//! A teacher holds the arm by hand and moves the gripper along a human-like path
//! ([`HumanMotion`]: minimum-jerk reaches with tremor and hesitations), pauses, and presses the
//! three buttons: start/stop around a skill, the gripper toggle, and waypoint. The physics runs
//! underneath: grasped cubes ride in the fingers, released cubes fall and settle.
//!
//! A teacher sees the cubes, so it plans its own hand motion from the ground truth; the
//! recording it produces contains only what the camera perceived (see [`crate::robot`]'s
//! invariant) and the gripper pose and state from the robot's joints.
//!
//! Waypoint habit, for every grasp or release: a waypoint above the object (approach), one at the
//! grasp or release pose (optional, per teacher), the gripper toggle, a waypoint at the same pose
//! with the new gripper state, and a waypoint back above (retreat). The code generator moves to a
//! waypoint and then toggles when the state changed, so the toggle lands where the teacher made it.

use crate::cell::{Arrangement, Cell, Placement};
use crate::perception::Perception;
use crate::world::World;
use crate::Error;
use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use sensing::synth::motion::{HumanMotion, HumanStyle};
use sensing::synth::tool_down;
use sensing::{Event, Frame, Header, RecordingWriter};
use std::f64::consts::FRAC_PI_2;
use std::io::Write;

/// One hand action of a teacher.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Hand {
    /// Reach the object, close the gripper on it, lift it.
    Grasp(String),
    /// Carry the held object onto a spot or another object, open, retreat.
    ReleaseOn(String),
}

/// One step of a teacher's session.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    /// A demonstrated skill: start, the hand actions with their waypoints, stop.
    Demo(Vec<Hand>),
    /// Hand actions outside any skill (moving the arm to get ready): no start, stop or waypoint.
    Free(Vec<Hand>),
    /// The teacher rearranges the cubes by hand, away from the gripper (outside any skill).
    Rearrange(Arrangement),
}

/// What a teacher demonstrates, in the terms of docs/method.md §7b (the learned skill's kind,
/// named from the network, is `skill::SkillKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DemoKind {
    Pick,
    Place,
    Stack,
    Unstack,
    /// Several atomic skills in one start/stop (a whole pick-and-place).
    NonAtomic,
}

impl DemoKind {
    pub fn name(self) -> &'static str {
        match self {
            DemoKind::Pick => "pick",
            DemoKind::Place => "place",
            DemoKind::Stack => "stack",
            DemoKind::Unstack => "unstack",
            DemoKind::NonAtomic => "non-atomic",
        }
    }
}

/// One virtual teacher: style, habits, and what they demonstrate in which order.
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherProfile {
    /// 1-based, as the volunteers of Table 4.
    pub number: u32,
    /// Seeds the hand (tremor, tempo, aim) and the camera.
    pub seed: u64,
    /// Nominal hand speed of reaches, m/s (each reach's duration is drawn around distance/speed).
    pub hand_speed_m_per_s: f64,
    /// Hold before pressing a button or after toggling the gripper, seconds.
    pub pause_s: f64,
    /// Time spent before each demonstration (thinking, getting ready), seconds.
    pub idle_between_s: f64,
    /// Height of approach and retreat waypoints above the grasp or release pose, metres.
    pub approach_height_m: f64,
    /// Gap left under a cube before releasing it, metres.
    pub release_clearance_m: f64,
    /// How far below the cube's centre the TCP (between the fingertips) goes to grasp, metres.
    pub grasp_depth_m: f64,
    /// Also presses waypoint at the grasp/release pose before toggling the gripper.
    pub waypoint_before_toggle: bool,
    /// Tremor, hesitations, tempo, aim error.
    pub style: HumanStyle,
    /// The arrangement the cubes are in when the session starts.
    pub initial: Arrangement,
    pub steps: Vec<Step>,
    /// The arrangement the teacher leaves at the end (by hand if the last demo did not).
    pub final_arrangement: Arrangement,
}

/// A teacher's session: what the camera recorded, and what was left on the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub header: Header,
    pub frames: Vec<Frame>,
    /// Ground truth at the end (equal to the profile's final arrangement).
    pub final_arrangement: Arrangement,
    /// Duration of the recording, seconds.
    pub demo_time_s: f64,
    /// The kind of each demonstrated skill, in order.
    pub skills: Vec<DemoKind>,
}

impl Recording {
    /// Writes the recording as `semskill-demo` v1 JSON Lines.
    pub fn write_jsonl<W: Write>(&self, out: W) -> Result<W, Error> {
        let io = |e: std::io::Error| Error::Recording(e.to_string());
        let mut writer = RecordingWriter::new(out, &self.header).map_err(io)?;
        for frame in &self.frames {
            writer.write_frame(frame).map_err(io)?;
        }
        writer.finish().map_err(io)
    }

    /// The recording as one string.
    pub fn to_jsonl(&self) -> Result<String, Error> {
        let bytes = self.write_jsonl(Vec::new())?;
        String::from_utf8(bytes).map_err(|e| Error::Recording(e.to_string()))
    }
}

impl TeacherProfile {
    /// The kind of each demonstrated skill, from the symbolic state the steps go through; an
    /// error when a step is impossible (grasping a covered cube, releasing onto an occupied spot).
    pub fn skill_kinds(&self, cell: &Cell) -> Result<Vec<DemoKind>, Error> {
        cell.check_arrangement(&self.initial)?;
        cell.check_arrangement(&self.final_arrangement)?;
        let spots = cell.spot_ids();
        let mut state: Vec<Placement> = self.initial.placements.clone();
        let mut held: Option<String> = None;
        let mut kinds = Vec::new();
        for (i, step) in self.steps.iter().enumerate() {
            let fail = |action: &str, message: String| Error::Teacher {
                teacher: self.number,
                step: i + 1,
                action: action.to_string(),
                message,
            };
            match step {
                Step::Rearrange(a) => {
                    if held.is_some() {
                        return Err(fail("rearrange", "the gripper still holds a cube".into()));
                    }
                    cell.check_arrangement(a)?;
                    state = a.placements.clone();
                }
                Step::Demo(hands) | Step::Free(hands) => {
                    let mut demo = Vec::new();
                    for hand in hands {
                        match hand {
                            Hand::Grasp(x) => {
                                if held.is_some() {
                                    return Err(fail("grasp", format!("{x}: the gripper is full")));
                                }
                                if state.iter().any(|p| &p.on == x) {
                                    return Err(fail("grasp", format!("{x} is covered")));
                                }
                                let Some(k) = state.iter().position(|p| &p.object == x) else {
                                    return Err(fail("grasp", format!("no object {x}")));
                                };
                                let from = state.remove(k);
                                demo.push(if spots.contains(&from.on) {
                                    DemoKind::Pick
                                } else {
                                    DemoKind::Unstack
                                });
                                held = Some(x.clone());
                            }
                            Hand::ReleaseOn(target) => {
                                let Some(x) = held.take() else {
                                    return Err(fail("release", "the gripper is empty".into()));
                                };
                                if state.iter().any(|p| &p.on == target) {
                                    return Err(fail("release", format!("{target} is occupied")));
                                }
                                let is_spot = spots.contains(target);
                                if !is_spot && !state.iter().any(|p| &p.object == target) {
                                    return Err(fail(
                                        "release",
                                        format!("{target} is not on the table"),
                                    ));
                                }
                                demo.push(if is_spot {
                                    DemoKind::Place
                                } else {
                                    DemoKind::Stack
                                });
                                state.push(Placement {
                                    object: x,
                                    on: target.clone(),
                                });
                            }
                        }
                    }
                    if let Step::Demo(_) = step {
                        match demo.as_slice() {
                            [] => return Err(fail("demo", "an empty demonstration".into())),
                            [one] => kinds.push(*one),
                            _ => kinds.push(DemoKind::NonAtomic),
                        }
                    }
                }
            }
        }
        if held.is_some() {
            return Err(Error::Teacher {
                teacher: self.number,
                step: self.steps.len(),
                action: "end".into(),
                message: "the session ends with a cube in the gripper".into(),
            });
        }
        Ok(kinds)
    }
}

/// The teacher's session in progress.
struct Session<'a> {
    profile: &'a TeacherProfile,
    world: World,
    perception: Perception,
    hand: HumanMotion,
    rate_hz: f64,
    step_index: usize,
    in_skill: bool,
    /// Where the hand means to be (the gripper pose is this plus tremor).
    nominal: Pose,
}

impl Session<'_> {
    fn fail(&self, action: &str, message: impl Into<String>) -> Error {
        Error::Teacher {
            teacher: self.profile.number,
            step: self.step_index,
            action: action.to_string(),
            message: message.into(),
        }
    }

    /// Follows `poses` (one per fixed step), the physics and the camera running.
    fn follow(&mut self, poses: Vec<Pose>, action: &str) -> Result<(), Error> {
        for pose in poses {
            self.world.set_gripper_pose(&pose);
            self.world.step_fixed();
            self.perception.after_step(&self.world);
            let hits = self.world.finger_contacts();
            if !hits.is_empty() {
                return Err(self.fail(
                    action,
                    format!("the fingers hit {} (a planning bug)", hits.join(", ")),
                ));
            }
        }
        Ok(())
    }

    fn reach(&mut self, to: &Pose, action: &str) -> Result<(), Error> {
        let from = self.nominal;
        let distance = (to.translation.vector - from.translation.vector).norm();
        let turn = from.rotation.angle_to(&to.rotation);
        let nominal = (distance / self.profile.hand_speed_m_per_s)
            .max(turn / 1.5)
            .max(0.4);
        let duration = self.hand.tempo(nominal);
        let poses = self.hand.segment(&from, to, duration, self.rate_hz);
        self.nominal = *to;
        self.follow(poses, action)
    }

    fn hold(&mut self, seconds: f64, action: &str) -> Result<(), Error> {
        // Around the nominal pose, so that tremor does not accumulate across holds.
        let at = self.nominal;
        let poses = self.hand.pause(&at, seconds, self.rate_hz);
        self.follow(poses, action)
    }

    /// Presses a button and holds still until its frame is recorded.
    fn press(&mut self, event: Event, action: &str) -> Result<(), Error> {
        self.perception.press(event);
        let period = 1.0 / self.world.cell().config().camera.frame_rate_hz;
        while self.perception.has_pending() {
            self.hold(period, action)?;
        }
        Ok(())
    }

    fn waypoint(&mut self, action: &str) -> Result<(), Error> {
        if self.in_skill {
            self.hold(self.profile.pause_s, action)?;
            self.press(Event::Waypoint, action)?;
        }
        Ok(())
    }

    /// The tool yaw that aligns the fingers with `rotation`'s horizontal faces, the nearest
    /// (modulo a quarter turn) to the hand's current yaw.
    fn aligned_yaw(&self, rotation: &UnitQuaternion<f64>) -> f64 {
        let m = rotation.to_rotation_matrix();
        let m = m.matrix();
        // The body axis closest to horizontal gives the faces' yaw.
        let col = (0..3)
            .min_by(|a, b| m[(2, *a)].abs().total_cmp(&m[(2, *b)].abs()))
            .unwrap_or(0);
        let face_yaw = m[(1, col)].atan2(m[(0, col)]);
        let hand = self.nominal.rotation * Vector3::x();
        let hand_yaw = hand.y.atan2(hand.x);
        let quarter = ((hand_yaw - face_yaw) / FRAC_PI_2).round();
        face_yaw + quarter * FRAC_PI_2
    }

    fn grasp(&mut self, object: &str) -> Result<(), Error> {
        let action = format!("grasp {object}");
        let world_from_object = self
            .world
            .object_pose(object)
            .ok_or_else(|| self.fail(&action, "no such object"))?;
        let yaw = self.aligned_yaw(&world_from_object.rotation);
        let aim = self.hand.aim_offset();
        let at = world_from_object.translation.vector + aim
            - Vector3::new(0.0, 0.0, self.profile.grasp_depth_m);
        let grasp_pose = Pose::from_parts(Translation3::from(at), tool_down(yaw));
        let above = Translation3::new(0.0, 0.0, self.profile.approach_height_m) * grasp_pose;
        self.reach(&above, &action)?;
        self.waypoint(&action)?;
        self.reach(&grasp_pose, &action)?;
        if self.profile.waypoint_before_toggle {
            self.waypoint(&action)?;
        }
        self.hold(self.profile.pause_s, &action)?;
        let grasped = self.world.close_gripper();
        if grasped.as_deref() != Some(object) {
            return Err(self.fail(&action, format!("the gripper closed on {grasped:?}")));
        }
        self.press(Event::Gripper, &action)?;
        self.hold(self.profile.pause_s, &action)?;
        self.waypoint(&action)?;
        self.reach(&above, &action)?;
        self.waypoint(&action)
    }

    fn release_on(&mut self, target: &str) -> Result<(), Error> {
        let action = format!("release on {target}");
        let held = self
            .world
            .held_object()
            .map(str::to_string)
            .ok_or_else(|| self.fail(&action, "the gripper holds nothing"))?;
        let cell = self.world.cell().clone();
        let held_height = cell.object_size(&held).map_or(0.0, |s| s[2]);
        // Where the bottom of the held cube goes, and the yaw of what it goes on.
        let (surface, support_rotation) = if let Some(spot) = cell.spot(target) {
            let pose = spot.pose.pose();
            (pose.translation.vector, pose.rotation)
        } else {
            let pose = self
                .world
                .object_pose(target)
                .ok_or_else(|| self.fail(&action, "no such spot or object"))?;
            // An object's top, or a container's floor (what goes "on" a tray goes into it,
            // into its next free slot: docs/simulator.md).
            let up = cell
                .support_height_m(target)
                .unwrap_or_else(|| cell.object_size(target).map_or(0.0, |s| s[2] / 2.0));
            let others: Vec<Pose> = self
                .world
                .object_poses()
                .into_iter()
                .filter(|(id, _, _)| id != &held && id != target)
                .map(|(_, _, p)| p)
                .collect();
            match cell.free_slot(target, pose, &others) {
                Some((_, slot)) => (slot.translation.vector, pose.rotation),
                None => (
                    pose.translation.vector + Vector3::new(0.0, 0.0, up),
                    pose.rotation,
                ),
            }
        };
        let yaw = self.aligned_yaw(&support_rotation);
        // The cube hangs in the fingers as grasped: aim its centre, not the TCP.
        let world_from_tcp = self.world.world_from_tcp();
        let cube = self
            .world
            .object_pose(&held)
            .ok_or_else(|| self.fail(&action, "the held cube vanished"))?;
        let tcp_from_cube = world_from_tcp.inverse() * cube;
        let rotation = tool_down(yaw);
        let cube_centre = surface
            + Vector3::new(
                0.0,
                0.0,
                held_height / 2.0 + self.profile.release_clearance_m,
            )
            + self.hand.aim_offset();
        let offset = rotation * tcp_from_cube.translation.vector;
        let release_pose = Pose::from_parts(Translation3::from(cube_centre - offset), rotation);
        let above = Translation3::new(0.0, 0.0, self.profile.approach_height_m) * release_pose;
        self.reach(&above, &action)?;
        self.waypoint(&action)?;
        self.reach(&release_pose, &action)?;
        if self.profile.waypoint_before_toggle {
            self.waypoint(&action)?;
        }
        self.hold(self.profile.pause_s, &action)?;
        self.world.open_gripper();
        self.press(Event::Gripper, &action)?;
        self.hold(self.profile.pause_s.max(0.3), &action)?;
        self.waypoint(&action)?;
        self.reach(&above, &action)?;
        self.waypoint(&action)
    }

    fn hands(&mut self, hands: &[Hand]) -> Result<(), Error> {
        for hand in hands {
            match hand {
                Hand::Grasp(x) => self.grasp(x)?,
                Hand::ReleaseOn(t) => self.release_on(t)?,
            }
        }
        Ok(())
    }

    fn go_home(&mut self) -> Result<(), Error> {
        let home = self.world.cell().config().robot.home.pose();
        self.go_to(&home, "go home")
    }

    /// Straight up (or down) to `to`'s height first, clear of the stacks, then across.
    fn go_to(&mut self, to: &Pose, action: &str) -> Result<(), Error> {
        let here = self.nominal;
        let up = Pose::from_parts(
            Translation3::new(here.translation.x, here.translation.y, to.translation.z),
            here.rotation,
        );
        if (here.translation.z - to.translation.z).abs() > 0.01 {
            self.reach(&up, action)?;
        }
        self.reach(to, action)
    }

    fn rearrange(&mut self, arrangement: &Arrangement) -> Result<(), Error> {
        self.go_home()?;
        self.world
            .set_arrangement(arrangement)
            .map_err(|e| self.fail("rearrange", e.to_string()))?;
        // The arm stays at home while the teacher sets the cubes: a gap in the frames.
        self.hold(1.0, "rearrange")
    }
}

/// Records one teacher's session in `cell`.
pub fn record_teacher(cell: &Cell, profile: &TeacherProfile) -> Result<Recording, Error> {
    Ok(record_session(cell, profile, false)?.0)
}

/// [`record_teacher`], with the ground truth of every recorded frame for the renderer.
pub fn record_teacher_scenes(
    cell: &Cell,
    profile: &TeacherProfile,
) -> Result<(Recording, Vec<crate::render::SceneState>), Error> {
    record_session(cell, profile, true)
}

fn record_session(
    cell: &Cell,
    profile: &TeacherProfile,
    keep_scenes: bool,
) -> Result<(Recording, Vec<crate::render::SceneState>), Error> {
    let skills = profile.skill_kinds(cell)?;
    if !(profile.hand_speed_m_per_s.is_finite() && profile.hand_speed_m_per_s > 0.0) {
        return Err(Error::Teacher {
            teacher: profile.number,
            step: 0,
            action: "profile".into(),
            message: "hand speed must be positive".into(),
        });
    }
    let mut world = World::new(cell)?;
    world.set_arrangement(&profile.initial)?;
    let mut perception = Perception::new(cell, profile.seed, &world);
    perception.restart(&world);
    perception.scenes = keep_scenes.then(Vec::new);
    let mut session = Session {
        profile,
        world,
        perception,
        hand: HumanMotion::with_style(profile.seed, profile.style.clone()),
        rate_hz: 1.0 / cell.config().physics.time_step_s,
        step_index: 0,
        in_skill: false,
        nominal: cell.config().robot.home.pose(),
    };
    session.hold(1.0, "begin")?;
    let park = cell.config().robot.park.pose();
    for (i, step) in profile.steps.iter().enumerate() {
        session.step_index = i + 1;
        match step {
            Step::Rearrange(a) => session.rearrange(a)?,
            Step::Free(hands) => session.hands(hands)?,
            Step::Demo(hands) => {
                // Start and stop with the arm out of the camera's view of the spots: the
                // scene before and after the skill must be seen, not remembered.
                session.go_to(&park, "park")?;
                session.hold(profile.idle_between_s, "get ready")?;
                session.press(Event::Start, "start")?;
                session.in_skill = true;
                session.hold(profile.pause_s, "start")?;
                session.hands(hands)?;
                session.go_to(&park, "park")?;
                // Let the scene settle in view before stopping.
                session.hold(profile.pause_s.max(1.0), "stop")?;
                session.press(Event::Stop, "stop")?;
                session.in_skill = false;
            }
        }
    }
    session.step_index = profile.steps.len() + 1;
    let left = session
        .world
        .arrangement()
        .map_err(|e| session.fail("end", e.to_string()))?;
    if left != profile.final_arrangement {
        session.rearrange(&profile.final_arrangement)?;
    }
    session.go_home()?;
    session.hold(2.0, "end")?;
    let final_arrangement = session
        .world
        .arrangement()
        .map_err(|e| session.fail("end", e.to_string()))?;
    if final_arrangement != profile.final_arrangement {
        return Err(session.fail(
            "end",
            format!(
                "left {:?}, meant {:?}",
                final_arrangement, profile.final_arrangement
            ),
        ));
    }
    let frames = session.perception.take_frames();
    let scenes = session.perception.scenes.take().unwrap_or_default();
    let demo_time_s = frames.last().map_or(0.0, |f| f.t);
    Ok((
        Recording {
            header: cell.header(),
            frames,
            final_arrangement,
            demo_time_s,
            skills,
        },
        scenes,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::teachers::paper_teachers;

    #[test]
    fn impossible_steps_are_refused() {
        let cell = Cell::paper().expect("cell");
        let mut t = paper_teachers().remove(7);
        // The red cube lies on spot b: placing onto spot b is impossible.
        let grasp_yellow = Step::Demo(vec![Hand::Grasp("cube_yellow".into())]);
        t.steps = vec![
            grasp_yellow.clone(),
            Step::Demo(vec![Hand::ReleaseOn("spot_b".into())]),
        ];
        let err = t.skill_kinds(&cell).unwrap_err().to_string();
        assert!(err.contains("step 2") && err.contains("occupied"), "{err}");
        t.steps = vec![grasp_yellow];
        assert!(t.skill_kinds(&cell).is_err(), "ends holding a cube");
    }

    /// Checks docs/recording-format.md's event rules: start/stop nest, waypoints only inside skills.
    fn check_events(frames: &[Frame]) -> (usize, usize) {
        let mut inside = false;
        let mut skills = 0;
        let mut waypoints = 0;
        for (i, f) in frames.iter().enumerate() {
            match f.event {
                Some(Event::Start) => {
                    assert!(!inside, "start inside a skill at frame {i}");
                    inside = true;
                }
                Some(Event::Stop) => {
                    assert!(inside, "stop outside a skill at frame {i}");
                    inside = false;
                    skills += 1;
                }
                Some(Event::Waypoint) => {
                    assert!(inside, "waypoint outside a skill at frame {i}");
                    waypoints += 1;
                }
                Some(Event::Gripper) => {
                    assert!(i > 0 && frames[i - 1].gripper_closed != f.gripper_closed);
                }
                None => {}
            }
        }
        assert!(!inside, "the recording ends inside a skill");
        (skills, waypoints)
    }

    #[test]
    fn a_teachers_recording_is_a_valid_demo_sequence_and_round_trips() {
        let cell = Cell::paper().expect("cell");
        let profile = paper_teachers().remove(7);
        let recording = record_teacher(&cell, &profile).expect("recording");
        assert_eq!(recording.final_arrangement, profile.final_arrangement);
        assert_eq!(recording.skills.len(), 4);
        let frames = &recording.frames;
        assert!(frames.windows(2).all(|w| w[0].t <= w[1].t));
        let (skills, waypoints) = check_events(frames);
        assert_eq!(skills, 4);
        // Approach, grasp/release, after the toggle, retreat: four per skill.
        assert_eq!(waypoints, 16);
        // A held cube is occluded: never seen while the gripper is closed on it.
        for f in frames.iter().filter(|f| f.gripper_closed) {
            assert!(f.objects.iter().all(|o| o.id != "cube_green"));
        }
        // Perception, not ground truth: the seen poses are noisy.
        let truth_z = 0.025;
        let off = frames
            .iter()
            .flat_map(|f| f.objects.iter())
            .filter(|o| o.id == "cube_red")
            .any(|o| (o.world_from_object.translation.z - truth_z).abs() > 1e-4);
        assert!(off);
        assert!((recording.demo_time_s - frames.last().expect("frames").t).abs() < 1e-12);

        let text = recording.to_jsonl().expect("jsonl");
        let mut reader = sensing::RecordingReader::from_reader("teacher8.jsonl", text.as_bytes())
            .expect("header");
        assert_eq!(reader.header(), &recording.header);
        let read: Vec<Frame> = reader
            .by_ref()
            .map(|f| f.map(|f| f.frame))
            .collect::<Result<_, _>>()
            .expect("valid recording");
        assert!(reader.unterminated_skill().is_none());
        assert_eq!(read.len(), frames.len());
        for (a, b) in read.iter().zip(frames) {
            assert_eq!(a.event, b.event);
            assert_eq!(a.gripper_closed, b.gripper_closed);
            assert!((a.t - b.t).abs() < 1e-9);
        }
    }

    #[test]
    fn a_teacher_is_deterministic_for_a_seed() {
        let cell = Cell::paper().expect("cell");
        let mut profile = paper_teachers().remove(7);
        profile.idle_between_s = 0.5;
        let a = record_teacher(&cell, &profile).expect("a");
        let b = record_teacher(&cell, &profile).expect("b");
        assert_eq!(a, b);
        profile.seed += 1;
        let c = record_teacher(&cell, &profile).expect("c");
        assert_ne!(a.frames, c.frames);
    }
}
