//! The alignment of a teaching run's streams into recording frames (docs/perceive.md):
//!
//! - the camera: `world_from_camera` as given, or the mean over every image of the world
//!   marker's `world_from_marker · marker_from_camera`;
//! - the spots that have a marker: placed like the camera, at the mean over every image of
//!   `world_from_camera · camera_from_marker · (spot_from_marker)⁻¹`;
//! - one frame per image at its time: its objects from their markers (objects not seen left
//!   out, as the recording format allows), the gripper interpolated from the robot log (position
//!   linearly, rotation by slerp) and its commanded state of the last sample at or before;
//! - one frame per button press at the press's time (the gripper interpolated likewise, no
//!   objects), or the press on the image frame of exactly that time;
//! - every gap in a stream longer than the tolerance, and every stretch where the streams do
//!   not overlap, reported with its time.

use crate::inputs::{ButtonPress, CameraPlacement, MarkerMap, RobotSample, SeenImage};
use crate::{at, Error};
use geom::nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use sensing::{Event, Frame, Header, ObjectObs, RecordingWriter};
use std::collections::BTreeMap;

/// Tolerances of the alignment.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Longest gap between two samples of a stream (images, robot log) before it is reported,
    /// and how far outside the robot log an image or press may lie (seconds).
    pub tolerance_s: f64,
}

impl Default for Options {
    fn default() -> Options {
        Options { tolerance_s: 0.5 }
    }
}

/// The names of the run's files, for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Sources {
    pub images: String,
    pub robot: String,
    pub events: String,
}

/// A perceived recording and what the user should know about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Perceived {
    pub header: Header,
    pub frames: Vec<Frame>,
    pub world_from_camera: Pose,
    /// Gaps, misalignments and ignored markers, each with its time.
    pub reports: Vec<String>,
    /// Images left out (outside the robot log).
    pub images_left_out: usize,
}

impl Perceived {
    /// The recording as `semskill-demo` v1 JSON Lines.
    pub fn to_jsonl(&self) -> Vec<u8> {
        // Writing into memory cannot fail.
        let Ok(mut writer) = RecordingWriter::new(Vec::new(), &self.header) else {
            return Vec::new();
        };
        for frame in &self.frames {
            if writer.write_frame(frame).is_err() {
                return Vec::new();
            }
        }
        writer.finish().unwrap_or_default()
    }
}

/// The map's header with each spot that has a marker placed at the mean over every image of
/// `world_from_camera · camera_from_marker · (spot_from_marker)⁻¹` (a spread above 10 mm is
/// reported: the spot moved); a spot marker in no image is refused, as an object's is.
fn place_spots(
    map: &MarkerMap,
    images: &[SeenImage],
    world_from_camera: Pose,
    sources: &Sources,
    reports: &mut Vec<String>,
) -> Result<Header, Error> {
    let mut header = map.header.clone();
    for m in &map.spot_markers {
        let spot = &mut header.spots[m.spot];
        let estimates: Vec<Pose> = images
            .iter()
            .flat_map(|i| i.markers.iter().filter(|s| s.id == m.id))
            .map(|s| world_from_camera * s.camera_from_marker * m.spot_from_marker.inverse())
            .collect();
        let Some(mean) = mean_pose(&estimates) else {
            return Err(at(
                &map.source,
                Some(m.line),
                "markers.id",
                format!(
                    "marker {} (spot {}) is in none of the {} images of {}: the spot cannot be placed",
                    m.id,
                    spot.id,
                    images.len(),
                    sources.images
                ),
            ));
        };
        let spread = spread_m(&estimates, &mean);
        if spread > MOVED_M {
            reports.push(format!(
                "{}: marker {} places spot {} up to {:.1} mm from its mean over {} images: did it move?",
                sources.images,
                m.id,
                spot.id,
                spread * 1e3,
                estimates.len()
            ));
        }
        spot.world_from_spot = mean;
    }
    Ok(header)
}

/// Aligns a run: `images` in time order with what each shows, the robot log and the presses
/// (as parsed by [`crate::inputs`]). Bad input (a mapped marker never seen, the world marker
/// never seen, a press outside the robot log, presses out of order) is an error naming the
/// file, line and time.
pub fn perceive(
    map: &MarkerMap,
    images: &[SeenImage],
    robot: &[RobotSample],
    presses: &[ButtonPress],
    sources: &Sources,
    options: &Options,
) -> Result<Perceived, Error> {
    let tol = options.tolerance_s;
    let mut reports = Vec::new();
    if images.is_empty() || robot.is_empty() {
        return Err(at(
            &sources.images,
            None,
            "",
            "no images or no robot samples",
        ));
    }
    let world_from_camera = match &map.camera {
        CameraPlacement::Given(pose) => *pose,
        CameraPlacement::WorldMarker {
            id,
            world_from_marker,
            ..
        } => {
            let estimates: Vec<Pose> = images
                .iter()
                .flat_map(|i| i.markers.iter().filter(|m| m.id == *id))
                .map(|m| world_from_marker * m.camera_from_marker.inverse())
                .collect();
            let Some(mean) = mean_pose(&estimates) else {
                return Err(at(
                    &map.source,
                    Some(map.world_line),
                    "world.marker",
                    format!(
                        "the world marker {id} is in none of the {} images of {}: the camera cannot be placed",
                        images.len(),
                        sources.images
                    ),
                ));
            };
            let spread = spread_m(&estimates, &mean);
            if spread > MOVED_M {
                reports.push(format!(
                    "{}: the world marker {id} places the camera up to {:.1} mm from its mean over {} images: did the camera move?",
                    sources.images,
                    spread * 1e3,
                    estimates.len()
                ));
            }
            mean
        }
    };

    // Every mapped marker must be seen somewhere: a marker never seen is a mistake in the map.
    for m in &map.markers {
        if !images
            .iter()
            .any(|i| i.markers.iter().any(|s| s.id == m.id))
        {
            return Err(at(
                &map.source,
                Some(m.line),
                "markers.id",
                format!(
                    "marker {} ({}) is in none of the {} images of {}",
                    m.id,
                    m.object,
                    images.len(),
                    sources.images
                ),
            ));
        }
    }

    let header = place_spots(map, images, world_from_camera, sources, &mut reports)?;

    let (first, last) = (robot[0].t, robot[robot.len() - 1].t);
    for w in robot.windows(2) {
        if w[1].t - w[0].t > tol {
            reports.push(format!(
                "{}: no sample for {:.3} s between t = {} s and t = {} s (lines {}-{}): the gripper is interpolated across it",
                sources.robot,
                w[1].t - w[0].t,
                w[0].t,
                w[1].t,
                w[0].line,
                w[1].line
            ));
        }
    }
    for w in images.windows(2) {
        if w[1].t - w[0].t > tol {
            reports.push(format!(
                "{}: no image for {:.3} s between t = {} s ({}) and t = {} s ({})",
                sources.images,
                w[1].t - w[0].t,
                w[0].t,
                w[0].file,
                w[1].t,
                w[1].file
            ));
        }
    }
    let (img_first, img_last) = (images[0].t, images[images.len() - 1].t);
    if (img_first - first).abs() > tol || (img_last - last).abs() > tol {
        reports.push(format!(
            "{} span t = {img_first} to {img_last} s, {} t = {first} to {last} s: the streams do not cover the same time",
            sources.images, sources.robot
        ));
    }

    let mut unknown: BTreeMap<usize, (usize, f64)> = BTreeMap::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut left_out = 0;
    for image in images {
        let Some((world_from_tcp, closed)) = gripper_at(robot, image.t, tol) else {
            left_out += 1;
            reports.push(format!(
                "{}: {} at t = {} s is outside the robot log (t = {first} to {last} s): left out",
                sources.images, image.file, image.t
            ));
            continue;
        };
        let mut objects: Vec<ObjectObs> = Vec::new();
        for seen in &image.markers {
            if map.size_of(seen.id).is_none() {
                let entry = unknown.entry(seen.id).or_insert((0, image.t));
                entry.0 += 1;
                continue;
            }
            let Some(m) = map.markers.iter().find(|m| m.id == seen.id) else {
                continue; // the world marker
            };
            objects.push(ObjectObs {
                id: m.object.clone(),
                class: m.class.clone(),
                world_from_object: world_from_camera
                    * seen.camera_from_marker
                    * m.object_from_marker.inverse(),
            });
        }
        objects.sort_by(|a, b| a.id.cmp(&b.id));
        frames.push(Frame {
            t: image.t,
            world_from_gripper: world_from_tcp,
            gripper_closed: closed,
            objects,
            event: None,
        });
    }
    for (id, (count, t)) in &unknown {
        reports.push(format!(
            "{}: marker {id} is in {count} image(s), the first at t = {t} s, but not in {}: ignored",
            sources.images, map.source
        ));
    }
    if frames.is_empty() {
        return Err(at(
            &sources.images,
            None,
            "",
            format!("no image lies within the robot log (t = {first} to {last} s)"),
        ));
    }

    check_presses(presses, &sources.events)?;
    for press in presses {
        let Some((world_from_tcp, closed)) = gripper_at(robot, press.t, tol) else {
            return Err(at(
                &sources.events,
                Some(press.line),
                "t",
                format!(
                    "the {} press at t = {} s is outside the robot log {} (t = {first} to {last} s)",
                    press.event.name(),
                    press.t,
                    sources.robot
                ),
            ));
        };
        // On the image frame of exactly that time if it has no press yet, else a frame of its own.
        let i = frames.partition_point(|f| f.t < press.t - 1e-9);
        if let Some(f) = frames.get_mut(i) {
            if (f.t - press.t).abs() <= 1e-9 && f.event.is_none() {
                f.event = Some(press.event);
                continue;
            }
        }
        let j = frames.partition_point(|f| f.t <= press.t);
        frames.insert(
            j,
            Frame {
                t: press.t,
                world_from_gripper: world_from_tcp,
                gripper_closed: closed,
                objects: Vec::new(),
                event: Some(press.event),
            },
        );
    }
    Ok(Perceived {
        header,
        frames,
        world_from_camera,
        reports,
        images_left_out: left_out,
    })
}

/// Start and stop alternate, waypoints only inside a skill (the recording format's rule,
/// checked here so that the button log's line is named).
fn check_presses(presses: &[ButtonPress], source: &str) -> Result<(), Error> {
    let mut inside: Option<&ButtonPress> = None;
    for p in presses {
        let problem = match (p.event, inside) {
            (Event::Start, Some(s)) => {
                Some(format!("start inside the skill started at line {}", s.line))
            }
            (Event::Stop | Event::Waypoint, None) => {
                Some(format!("{} outside a skill", p.event.name()))
            }
            _ => None,
        };
        if let Some(problem) = problem {
            return Err(at(
                source,
                Some(p.line),
                "event",
                format!("{problem} (t = {} s)", p.t),
            ));
        }
        match p.event {
            Event::Start => inside = Some(p),
            Event::Stop => inside = None,
            _ => {}
        }
    }
    Ok(())
}

/// The TCP at `t` (interpolated between the samples around it) and the commanded gripper state
/// of the last sample at or before `t`; `None` when `t` lies more than `tol` outside the log.
fn gripper_at(robot: &[RobotSample], t: f64, tol: f64) -> Option<(Pose, bool)> {
    let (first, last) = (&robot[0], &robot[robot.len() - 1]);
    if t < first.t - tol || t > last.t + tol {
        return None;
    }
    let i = robot.partition_point(|s| s.t <= t);
    if i == 0 {
        return Some((first.world_from_tcp, first.gripper_closed));
    }
    let before = &robot[i - 1];
    let Some(after) = robot.get(i) else {
        return Some((before.world_from_tcp, before.gripper_closed));
    };
    let f = (t - before.t) / (after.t - before.t);
    let a = &before.world_from_tcp;
    let b = &after.world_from_tcp;
    let p = a.translation.vector.lerp(&b.translation.vector, f);
    let q = a
        .rotation
        .try_slerp(&b.rotation, f, 1e-9)
        .unwrap_or(if f < 0.5 { a.rotation } else { b.rotation });
    Some((
        Pose::from_parts(Translation3::from(p), q),
        before.gripper_closed,
    ))
}

/// The mean of poses: translations averaged, rotations by the normalised sum of their
/// quaternions (each on the first one's side), which for close rotations is their mean.
/// A marker placed more than this far from its mean over the images has moved between them.
const MOVED_M: f64 = 0.01;

/// How far the farthest of `estimates` lies from `mean` (translation only).
fn spread_m(estimates: &[Pose], mean: &Pose) -> f64 {
    estimates
        .iter()
        .map(|e| (e.translation.vector - mean.translation.vector).norm())
        .fold(0.0, f64::max)
}

fn mean_pose(poses: &[Pose]) -> Option<Pose> {
    let first = poses.first()?;
    let mut p = Vector3::zeros();
    let mut q = Quaternion::new(0.0, 0.0, 0.0, 0.0);
    for pose in poses {
        p += pose.translation.vector;
        let r = pose.rotation.quaternion();
        q += if r.dot(first.rotation.quaternion()) < 0.0 {
            -*r
        } else {
            *r
        };
    }
    let n = poses.len() as f64;
    Some(Pose::from_parts(
        Translation3::from(p / n),
        UnitQuaternion::from_quaternion(q),
    ))
}

#[cfg(test)]
mod tests;
