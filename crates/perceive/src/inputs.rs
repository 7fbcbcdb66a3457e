//! The files of a teaching run, parsed from their text (docs/perceive.md): the marker map, the
//! image times, the robot log, the button log and marker detections. Every error names the
//! file, the line and the field.

use crate::{at, Error};
use geom::nalgebra::{Quaternion, Translation3, UnitQuaternion};
use geom::Pose;
use sensing::{ClassDecl, Event, Header, SpotDecl};
use serde::Deserialize;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use vision::Dictionary;

/// A quaternion's norm may differ from 1 by this much (smaller deviations are normalised), as
/// in the recording format.
const QUATERNION_TOLERANCE: f64 = 1e-3;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    p: [f64; 3],
    q: [f64; 4],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    marker: Option<usize>,
    size_m: Option<f64>,
    world_from_marker: Option<PoseFile>,
    world_from_camera: Option<PoseFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClassFile {
    size_m: [f64; 3],
    #[serde(default)]
    fixed: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpotFile {
    id: String,
    /// Absent when a `[[markers]]` entry names the spot: its marker places it.
    pose: Option<PoseFile>,
    size_m: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerFile {
    id: usize,
    /// An object's marker: `object` and `class` ...
    object: Option<String>,
    class: Option<String>,
    /// ... or a spot's.
    spot: Option<String>,
    size_m: f64,
    object_from_marker: Option<PoseFile>,
    spot_from_marker: Option<PoseFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    dictionary: String,
    gripper: String,
    robot: Option<String>,
    world: WorldFile,
    #[serde(default)]
    classes: BTreeMap<String, ClassFile>,
    #[serde(default)]
    spots: Vec<SpotFile>,
    #[serde(default)]
    markers: Vec<MarkerFile>,
}

/// How the camera is placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraPlacement {
    /// Given in the map.
    Given(Pose),
    /// Found from a marker whose world pose is known.
    WorldMarker {
        id: usize,
        size_m: f64,
        world_from_marker: Pose,
    },
}

/// One object's marker.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectMarker {
    pub id: usize,
    pub object: String,
    pub class: String,
    /// Printed side, black border included, metres.
    pub size_m: f64,
    /// The marker in the object's frame (default: centred on the top face of its class's box,
    /// z up, x along the object's x).
    pub object_from_marker: Pose,
    /// Line of its `[[markers]]` table in the map.
    pub line: usize,
}

/// A spot's marker: the spot's pose is found from it (as the world marker places the camera).
#[derive(Debug, Clone, PartialEq)]
pub struct SpotMarker {
    pub id: usize,
    /// Index of the spot in the header's `spots`.
    pub spot: usize,
    /// Printed side, black border included, metres.
    pub size_m: f64,
    /// The marker in the spot's frame (default: flat on the spot's centre, axes along the
    /// spot's).
    pub spot_from_marker: Pose,
    /// Line of its `[[markers]]` table in the map.
    pub line: usize,
}

/// The marker map of a cell (docs/perceive.md): dictionary, the recording header's gripper,
/// spots and classes, the camera's placement, each object's marker and the markers that place
/// spots.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerMap {
    pub source: String,
    pub dictionary: Dictionary,
    pub header: Header,
    pub camera: CameraPlacement,
    /// Line of the `[world]` table.
    pub world_line: usize,
    pub markers: Vec<ObjectMarker>,
    /// Spots placed by a marker; their poses in `header.spots` are the identity until the
    /// alignment finds them.
    pub spot_markers: Vec<SpotMarker>,
}

impl MarkerMap {
    /// Parses and checks a marker map; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<MarkerMap, Error> {
        let file: MapFile = toml::from_str(text).map_err(|e| {
            Error::Field(diag::FieldError::at_offset(
                text,
                source,
                e.span().map(|s| s.start),
                e.message().trim(),
            ))
        })?;
        let located = |field: &str, line: Option<usize>, message: String| {
            let line = line.or_else(|| diag::line_of_field(text, field));
            at(source, line, field, message)
        };
        let dictionary = Dictionary::from_name(&file.dictionary).ok_or_else(|| {
            let names: Vec<&str> = Dictionary::ALL.iter().map(|d| d.name()).collect();
            located(
                "dictionary",
                None,
                format!(
                    "unknown dictionary {:?}: one of {}",
                    file.dictionary,
                    names.join(", ")
                ),
            )
        })?;
        let count = dictionary.codes().len();
        let marker_id = |id: usize, field: &str, line: Option<usize>| {
            if id < count {
                Ok(id)
            } else {
                Err(located(
                    field,
                    line,
                    format!(
                        "unknown marker {id}: dictionary {} has markers 0 to {}",
                        dictionary.name(),
                        count - 1
                    ),
                ))
            }
        };
        let pose = |p: &PoseFile, field: &str, line: Option<usize>| {
            pose_of(p.p, p.q).map_err(|m| located(field, line, m))
        };
        let positive = |v: f64, field: &str, line: Option<usize>| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(located(
                    field,
                    line,
                    format!("{v} must be a positive length (metres)"),
                ))
            }
        };
        if file.gripper.is_empty() {
            return Err(located("gripper", None, "the gripper's id is empty".into()));
        }
        let world_line = diag::line_of_field(text, "world").unwrap_or(1);
        let w = &file.world;
        let camera = match (&w.world_from_camera, w.marker) {
            (Some(p), None) if w.size_m.is_none() && w.world_from_marker.is_none() => {
                CameraPlacement::Given(pose(p, "world.world_from_camera", None)?)
            }
            (None, Some(id)) => {
                let id = marker_id(id, "world.marker", None)?;
                let size_m = positive(
                    w.size_m.ok_or_else(|| {
                        located(
                            "world.size_m",
                            Some(world_line),
                            "missing: the world marker's printed side".into(),
                        )
                    })?,
                    "world.size_m",
                    None,
                )?;
                let world_from_marker = pose(
                    w.world_from_marker.as_ref().ok_or_else(|| {
                        located(
                            "world.world_from_marker",
                            Some(world_line),
                            "missing: the world marker's pose".into(),
                        )
                    })?,
                    "world.world_from_marker",
                    None,
                )?;
                CameraPlacement::WorldMarker {
                    id,
                    size_m,
                    world_from_marker,
                }
            }
            _ => {
                return Err(located(
                    "world",
                    Some(world_line),
                    "give either world_from_camera, or marker, size_m and world_from_marker".into(),
                ))
            }
        };
        let mut classes = BTreeMap::new();
        for (name, class) in &file.classes {
            let field = format!("classes.{name}.size_m");
            for v in class.size_m {
                positive(v, &field, None)?;
            }
            classes.insert(
                name.clone(),
                ClassDecl {
                    fixed: class.fixed,
                    ..ClassDecl::solid(class.size_m)
                },
            );
        }
        let mut spots = Vec::new();
        let spot_lines = table_lines(text, "spots");
        for (i, spot) in file.spots.iter().enumerate() {
            let line = spot_lines.get(i).copied();
            if spot.id.is_empty() || spots.iter().any(|s: &SpotDecl| s.id == spot.id) {
                return Err(located(
                    "spots.id",
                    line,
                    format!("spot id {:?} is empty or repeated", spot.id),
                ));
            }
            for v in spot.size_m {
                positive(v, "spots.size_m", line)?;
            }
            let world_from_spot = match &spot.pose {
                Some(p) => pose(p, "spots.pose", line)?,
                None => Pose::identity(),
            };
            spots.push(SpotDecl {
                id: spot.id.clone(),
                world_from_spot,
                size_m: spot.size_m,
            });
        }
        let mut markers: Vec<ObjectMarker> = Vec::new();
        let marker_lines = table_lines(text, "markers");
        let world_id = match &camera {
            CameraPlacement::WorldMarker { id, .. } => Some(*id),
            CameraPlacement::Given(_) => None,
        };
        let mut spot_markers: Vec<SpotMarker> = Vec::new();
        for (i, m) in file.markers.iter().enumerate() {
            let line = marker_lines.get(i).copied();
            let id = marker_id(m.id, "markers.id", line)?;
            if Some(id) == world_id
                || markers.iter().any(|o| o.id == id)
                || spot_markers.iter().any(|o| o.id == id)
            {
                return Err(located(
                    "markers.id",
                    line,
                    format!("marker {id} is mapped twice"),
                ));
            }
            let size_m = positive(m.size_m, "markers.size_m", line)?;
            let (object, class_name) = match (&m.object, &m.class, &m.spot) {
                (Some(object), Some(class), None) if m.spot_from_marker.is_none() => {
                    (object, class)
                }
                (None, None, Some(spot_id)) if m.object_from_marker.is_none() => {
                    let Some(spot) = spots.iter().position(|s| &s.id == spot_id) else {
                        return Err(located(
                            "markers.spot",
                            line,
                            format!("spot {spot_id:?} is not declared under [[spots]]"),
                        ));
                    };
                    if spot_markers.iter().any(|o| o.spot == spot) {
                        return Err(located(
                            "markers.spot",
                            line,
                            format!("spot {spot_id:?} is given a second marker"),
                        ));
                    }
                    if file.spots[spot].pose.is_some() {
                        return Err(located(
                            "markers.spot",
                            line,
                            format!(
                                "spot {spot_id:?} has a pose under [[spots]]: give it a pose or a marker, not both"
                            ),
                        ));
                    }
                    let spot_from_marker = match &m.spot_from_marker {
                        Some(p) => pose(p, "markers.spot_from_marker", line)?,
                        None => Pose::identity(),
                    };
                    spot_markers.push(SpotMarker {
                        id,
                        spot,
                        size_m,
                        spot_from_marker,
                        line: line.unwrap_or(1),
                    });
                    continue;
                }
                _ => {
                    return Err(located(
                        "markers",
                        line,
                        "give either object and class (with an optional object_from_marker), or spot (with an optional spot_from_marker)".into(),
                    ))
                }
            };
            if object.is_empty()
                || *object == file.gripper
                || spots.iter().any(|s| &s.id == object)
                || markers.iter().any(|o| &o.object == object)
            {
                return Err(located(
                    "markers.object",
                    line,
                    format!(
                        "object {object:?}: empty, the gripper's or a spot's id, or given a second marker"
                    ),
                ));
            }
            let Some(class) = classes.get(class_name) else {
                return Err(located(
                    "markers.class",
                    line,
                    format!("class {class_name:?} is not declared under [classes]"),
                ));
            };
            let object_from_marker = match &m.object_from_marker {
                Some(p) => pose(p, "markers.object_from_marker", line)?,
                None => Pose::translation(0.0, 0.0, class.size_m[2] / 2.0),
            };
            markers.push(ObjectMarker {
                id,
                object: object.clone(),
                class: class_name.clone(),
                size_m,
                object_from_marker,
                line: line.unwrap_or(1),
            });
        }
        for (i, spot) in file.spots.iter().enumerate() {
            if spot.pose.is_none() && !spot_markers.iter().any(|m| m.spot == i) {
                return Err(located(
                    "spots.pose",
                    spot_lines.get(i).copied(),
                    format!(
                        "missing: spot {:?} needs a pose, or a [[markers]] entry with spot = {:?}",
                        spot.id, spot.id
                    ),
                ));
            }
        }
        if markers.is_empty() {
            return Err(located(
                "markers",
                None,
                "no [[markers]]: nothing to perceive".into(),
            ));
        }
        Ok(MarkerMap {
            source: source.to_string(),
            dictionary,
            header: Header {
                gripper_id: file.gripper.clone(),
                spots,
                classes,
                robot: file.robot.clone(),
                fixed_objects: BTreeSet::new(),
            },
            camera,
            world_line,
            markers,
            spot_markers,
        })
    }

    /// The printed side of marker `id` (an object's, a spot's or the world marker), if the map
    /// has it.
    pub fn size_of(&self, id: usize) -> Option<f64> {
        if let CameraPlacement::WorldMarker { id: w, size_m, .. } = &self.camera {
            if *w == id {
                return Some(*size_m);
            }
        }
        self.markers
            .iter()
            .find(|m| m.id == id)
            .map(|m| m.size_m)
            .or_else(|| {
                self.spot_markers
                    .iter()
                    .find(|m| m.id == id)
                    .map(|m| m.size_m)
            })
    }
}

/// The 1-based lines of each `[[name]]` table header, in order.
fn table_lines(text: &str, name: &str) -> Vec<usize> {
    let header = format!("[[{name}]]");
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with(&header))
        .map(|(i, _)| i + 1)
        .collect()
}

/// A pose from position and quaternion (x, y, z, w), normalised; an error when not unit.
fn pose_of(p: [f64; 3], q: [f64; 4]) -> Result<Pose, String> {
    if p.iter().chain(&q).any(|v| !v.is_finite()) {
        return Err("a number is not finite".into());
    }
    let quaternion = Quaternion::new(q[3], q[0], q[1], q[2]);
    let norm = quaternion.norm();
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(format!(
            "quaternion norm {norm} is not 1 (x, y, z, w order)"
        ));
    }
    Ok(Pose::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(quaternion),
    ))
}

/// An image and its time.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageTime {
    pub file: String,
    pub t: f64,
    /// Its line in `times.csv`; 0 when the time is the file's name ([`times_from_names`]).
    pub line: usize,
}

/// The time a file name states, in seconds: the name before its extension is seconds with a
/// decimal point (`1305031102.175304.png`, as the TUM datasets name their images) or integer
/// nanoseconds (`1403636579763555584.png`, as EuRoC and Kalibr's bag extractor do). No sign,
/// exponent or other characters: a frame counter such as `frame_000003.png` is not a time.
fn time_of_name(file: &str) -> Option<f64> {
    let (stem, _) = file.rsplit_once('.')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if digits(stem) {
        // Nanoseconds: whole seconds and the rest apart, so that 19 digits keep their precision.
        let ns: u64 = stem.parse().ok()?;
        return Some((ns / 1_000_000_000) as f64 + (ns % 1_000_000_000) as f64 * 1e-9);
    }
    let (whole, fraction) = stem.split_once('.')?;
    if digits(whole) && digits(fraction) {
        stem.parse().ok().filter(|t: &f64| t.is_finite())
    } else {
        None
    }
}

/// The image times of a folder without `times.csv`, from each image file's name (see
/// [`time_of_name`]; docs/perceive.md): `files` are the folder's image file names, `dir` names
/// the folder in errors. Returned in time order; a name that is not a time, and two names of
/// the same time, are refused naming the files.
pub fn times_from_names(files: &[String], dir: &str) -> Result<Vec<ImageTime>, Error> {
    let mut out = Vec::with_capacity(files.len());
    for file in files {
        let Some(t) = time_of_name(file) else {
            return Err(at(
                &format!("{dir}/{file}"),
                None,
                "",
                format!(
                    "no timestamp: {dir} has no times.csv and the file's name is not a time (seconds as in 1305031102.175304.png, or nanoseconds as in 1403636579763555584.png)"
                ),
            ));
        };
        out.push(ImageTime {
            file: file.clone(),
            t,
            line: 0,
        });
    }
    if out.is_empty() {
        return Err(at(dir, None, "", "no PNG or JPEG images in the folder"));
    }
    out.sort_by(|a, b| a.t.total_cmp(&b.t).then_with(|| a.file.cmp(&b.file)));
    for w in out.windows(2) {
        if w[1].t <= w[0].t {
            return Err(at(
                &format!("{dir}/{}", w[1].file),
                None,
                "",
                format!(
                    "its name's time {} s is {}'s: two images at one time",
                    w[1].t, w[0].file
                ),
            ));
        }
    }
    Ok(out)
}

/// Parses `times.csv`: a `file,t` header, then one image file name and its time (seconds) per
/// line, times strictly increasing.
pub fn parse_times(text: &str, source: &str) -> Result<Vec<ImageTime>, Error> {
    let mut lines = text.lines().enumerate();
    let header = lines.next().map_or("", |(_, l)| l.trim());
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    if columns != ["file", "t"] {
        return Err(at(
            source,
            Some(1),
            "",
            format!("the header must be `file,t`, found {header:?}"),
        ));
    }
    let mut out: Vec<ImageTime> = Vec::new();
    let mut names = BTreeSet::new();
    for (i, line) in lines {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let Some((file, t)) = line.rsplit_once(',') else {
            return Err(at(source, Some(n), "", "expected `file,t`"));
        };
        let file = file.trim().to_string();
        if file.is_empty() {
            return Err(at(source, Some(n), "file", "empty file name"));
        }
        let t: f64 = t
            .trim()
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite())
            .ok_or_else(|| {
                at(
                    source,
                    Some(n),
                    "t",
                    format!("{:?} is not a time in seconds", t.trim()),
                )
            })?;
        if let Some(prev) = out.last() {
            if t <= prev.t {
                return Err(at(
                    source,
                    Some(n),
                    "t",
                    format!(
                        "{t} s is not after the previous image's {} s (line {})",
                        prev.t, prev.line
                    ),
                ));
            }
        }
        if !names.insert(file.clone()) {
            return Err(at(
                source,
                Some(n),
                "file",
                format!("{file} is listed twice"),
            ));
        }
        out.push(ImageTime { file, t, line: n });
    }
    if out.is_empty() {
        return Err(at(source, None, "", "no images listed"));
    }
    Ok(out)
}

/// One line of the robot log.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSample {
    pub t: f64,
    pub world_from_tcp: Pose,
    pub gripper_closed: bool,
    pub line: usize,
}

/// One button press.
#[derive(Debug, Clone, PartialEq)]
pub struct ButtonPress {
    pub t: f64,
    pub event: Event,
    pub line: usize,
}

fn json_lines<'a>(
    text: &'a str,
    source: &'a str,
) -> impl Iterator<Item = Result<(usize, serde_json::Map<String, Value>), Error>> + 'a {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(move |(i, l)| {
            let n = i + 1;
            match serde_json::from_str::<Value>(l) {
                Ok(Value::Object(map)) => Ok((n, map)),
                Ok(_) => Err(at(source, Some(n), "", "not a JSON object")),
                Err(e) => Err(at(source, Some(n), "", format!("malformed JSON: {e}"))),
            }
        })
}

fn number(
    map: &serde_json::Map<String, Value>,
    field: &str,
    source: &str,
    n: usize,
) -> Result<f64, Error> {
    map.get(field)
        .and_then(Value::as_f64)
        .filter(|v| v.is_finite())
        .ok_or_else(|| at(source, Some(n), field, "missing or not a finite number"))
}

fn numbers<const N: usize>(
    v: Option<&Value>,
    field: &str,
    source: &str,
    n: usize,
) -> Result<[f64; N], Error> {
    let bad = || {
        at(
            source,
            Some(n),
            field,
            format!("expected {N} finite numbers"),
        )
    };
    let list = v.and_then(Value::as_array).ok_or_else(bad)?;
    if list.len() != N {
        return Err(bad());
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(list) {
        *o = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
    }
    Ok(out)
}

fn pose_field(v: Option<&Value>, field: &str, source: &str, n: usize) -> Result<Pose, Error> {
    let Some(Value::Object(m)) = v else {
        return Err(at(
            source,
            Some(n),
            field,
            "missing pose {\"p\": [x, y, z], \"q\": [x, y, z, w]}",
        ));
    };
    let p = numbers::<3>(m.get("p"), &format!("{field}.p"), source, n)?;
    let q = numbers::<4>(m.get("q"), &format!("{field}.q"), source, n)?;
    pose_of(p, q).map_err(|message| at(source, Some(n), &format!("{field}.q"), message))
}

fn check_order(
    t: f64,
    previous: Option<(f64, usize)>,
    strict: bool,
    source: &str,
    n: usize,
) -> Result<(), Error> {
    if let Some((p, line)) = previous {
        if t < p || (strict && t == p) {
            return Err(at(
                source,
                Some(n),
                "t",
                format!("{t} s is not after line {line}'s {p} s: times must increase"),
            ));
        }
    }
    Ok(())
}

/// Parses the robot log: one JSON object per line, `{"t": S, "tcp": {"p": [...], "q": [...]},
/// "gripper_closed": B}` (extra fields ignored), times strictly increasing.
pub fn parse_robot_log(text: &str, source: &str) -> Result<Vec<RobotSample>, Error> {
    let mut out: Vec<RobotSample> = Vec::new();
    for item in json_lines(text, source) {
        let (n, map) = item?;
        let t = number(&map, "t", source, n)?;
        check_order(t, out.last().map(|s| (s.t, s.line)), true, source, n)?;
        let world_from_tcp = pose_field(map.get("tcp"), "tcp", source, n)?;
        let gripper_closed = map
            .get("gripper_closed")
            .and_then(Value::as_bool)
            .ok_or_else(|| {
                at(
                    source,
                    Some(n),
                    "gripper_closed",
                    "missing or not true/false",
                )
            })?;
        out.push(RobotSample {
            t,
            world_from_tcp,
            gripper_closed,
            line: n,
        });
    }
    if out.is_empty() {
        return Err(at(source, None, "", "no samples: the robot log is empty"));
    }
    Ok(out)
}

/// Parses the button log: `{"t": S, "event": "start" | "stop" | "waypoint" | "gripper"}` per
/// line, times never decreasing.
pub fn parse_events(text: &str, source: &str) -> Result<Vec<ButtonPress>, Error> {
    let mut out: Vec<ButtonPress> = Vec::new();
    for item in json_lines(text, source) {
        let (n, map) = item?;
        let t = number(&map, "t", source, n)?;
        check_order(t, out.last().map(|s| (s.t, s.line)), false, source, n)?;
        let name = map.get("event").and_then(Value::as_str).unwrap_or("");
        let event = Event::from_name(name).ok_or_else(|| {
            at(
                source,
                Some(n),
                "event",
                format!("{name:?}: one of start, stop, waypoint, gripper"),
            )
        })?;
        out.push(ButtonPress { t, event, line: n });
    }
    Ok(out)
}

/// A marker seen in an image.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenMarker {
    pub id: usize,
    /// Metres, for the marker's printed size in the map.
    pub camera_from_marker: Pose,
}

/// What was seen in one image.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenImage {
    pub file: String,
    pub t: f64,
    pub markers: Vec<SeenMarker>,
}

/// Parses detections in `semskill markers --json`'s shape, one image per line:
/// `{"image": PATH, "markers": [{"id": N, "camera_from_marker": {"p", "q"}, …}, …]}`. A marker
/// with `"visible"` below 1 (a renderer's ground truth of a partly hidden marker) counts as not
/// seen. Returns per image file name (the path's last component) its markers.
pub fn parse_detections(
    text: &str,
    source: &str,
) -> Result<BTreeMap<String, (usize, Vec<SeenMarker>)>, Error> {
    let mut out = BTreeMap::new();
    for item in json_lines(text, source) {
        let (n, map) = item?;
        let image = map
            .get("image")
            .and_then(Value::as_str)
            .ok_or_else(|| at(source, Some(n), "image", "missing or not a string"))?;
        let name = image
            .rsplit(['/', '\\'])
            .next()
            .unwrap_or(image)
            .to_string();
        let list = map
            .get("markers")
            .and_then(Value::as_array)
            .ok_or_else(|| at(source, Some(n), "markers", "missing or not a list"))?;
        let mut markers = Vec::new();
        for (k, m) in list.iter().enumerate() {
            let field = format!("markers[{k}]");
            let Value::Object(m) = m else {
                return Err(at(source, Some(n), &field, "not an object"));
            };
            let id = m.get("id").and_then(Value::as_u64).ok_or_else(|| {
                at(
                    source,
                    Some(n),
                    &format!("{field}.id"),
                    "missing or not a marker id",
                )
            })?;
            if m.get("visible")
                .and_then(Value::as_f64)
                .is_some_and(|v| v < 1.0)
            {
                continue;
            }
            let camera_from_marker = pose_field(
                m.get("camera_from_marker"),
                &format!("{field}.camera_from_marker"),
                source,
                n,
            )?;
            markers.push(SeenMarker {
                id: id as usize,
                camera_from_marker,
            });
        }
        if out.insert(name.clone(), (n, markers)).is_some() {
            return Err(at(
                source,
                Some(n),
                "image",
                format!("{name} has a second line"),
            ));
        }
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests;
