//! The skill library: one learned skill per demonstration, named, pruned, as `skills.json`.
//!
//! See `docs/skills-format.md` for every field. Naming (from the decision-tree
//! branch and the classes of the nodes involved):
//! - released onto a spot (branch 1a, n a spot: is_occupying_spot(o, n) ∈ Π⁺) → `place`. This
//!   is how §8's "place o: A = world" and §7b's "place x on spot s: s at end" agree: placing on a
//!   spot adds a spatial relation to the spot, so branch 1a applies and the frame is the spot's.
//!   Branch 1b (released with no new spatial relation, frame = world) is a plain `skill_N`;
//! - released onto an object (1a, n an object) → `stack`;
//! - grasped (2) → `unstack` when a spatial relation from the object to another object was
//!   deleted (it was stacked), otherwise `pick`;
//! - nothing held (4) but an object lost a spatial relation and gained another → `pick_and_place`
//!   (a non-atomic grasp and release in one start/stop);
//! - anything else → `skill_N`, N its 0-based position in the library.
//!
//! A repeated name gets the suffix `_2`, `_3`, …. A skill with the same precondition and effects
//! as an earlier one up to a renaming of parameters (of the same kind and class) is pruned
//! (docs/method.md §11: duplicates only raise the planner's branching factor); the first is kept and
//! the pruned one is listed under `pruned` with the skill it duplicates.

use crate::effects::ground_skill;
use crate::error::{Context, Error};
use crate::frame::{choose_frame, Branch, NodePoseAt};
use crate::json::OrderedJson;
use crate::lift::{lift, parameters, LiftedAtom, Parameter};
use crate::segment::Demonstration;
use geom::Pose;
use semnet::{NodeKind, Snapshot, Vocabulary};
use sensing::ids::is_safe_identifier;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// `"format"` of skills.json.
pub const FORMAT: &str = "semskill-skills";
/// `"version"` of skills.json: 2 adds the `drl` record. A library without the record is
/// written as version 1, which is what it is: readers of version 1 use it correctly, while
/// they would ignore a recorded wiring (an unknown field) and drive the wrong outputs.
pub const VERSION: u32 = 2;
/// The versions [`Library::from_json_str`] reads.
pub const READABLE_VERSIONS: [u32; 2] = [1, 2];

/// A pose as in recordings: position in metres, unit quaternion x, y, z, w.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub p: [f64; 3],
    pub q: [f64; 4],
}

impl PoseRecord {
    pub fn from_pose(pose: &Pose) -> PoseRecord {
        let (p, q) = geom::pq_from_pose(pose);
        PoseRecord { p, q }
    }
    pub fn to_pose(&self) -> Pose {
        geom::pose_from_pq(self.p, self.q)
    }
    fn check(&self, what: &str) -> Result<(), String> {
        if self.p.iter().chain(&self.q).any(|v| !v.is_finite()) {
            return Err(format!("{what}: non-finite number"));
        }
        let norm = self.q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(format!("{what}: quaternion norm {norm} is not 1"));
        }
        Ok(())
    }
}

/// What a skill does, from the decision tree (the base of its name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SkillKind {
    Pick,
    Place,
    Stack,
    Unstack,
    PickAndPlace,
    Other,
}

impl SkillKind {
    pub fn base_name(self) -> Option<&'static str> {
        match self {
            SkillKind::Pick => Some("pick"),
            SkillKind::Place => Some("place"),
            SkillKind::Stack => Some("stack"),
            SkillKind::Unstack => Some("unstack"),
            SkillKind::PickAndPlace => Some("pick_and_place"),
            SkillKind::Other => None,
        }
    }
}

/// The frame the waypoints are stored in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    /// Decision-tree branch: released_onto, released, grasped, held_onto, held, nothing_held.
    pub branch: String,
    /// The parameter whose node is the frame; null = world.
    pub parameter: Option<String>,
    /// When the node's pose was taken (start or end); null for world.
    pub at: Option<NodePoseAt>,
    /// A = wT_frame in the demonstration (identity for world).
    pub world_from_frame: PoseRecord,
}

/// One waypoint in the skill's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointRecord {
    /// A⁻¹ · wT_g.
    pub frame_from_gripper: PoseRecord,
    pub closed: bool,
}

/// Where a parameter's node was in the demonstration, in the world: at start (G_k) and at stop
/// (G_{k+λ}). A program generator predicts where the skill leaves a moved node from these and
/// the frame (`semskill program`); execution with re-perception does not need them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeMotion {
    pub world_from_node_at_start: PoseRecord,
    pub world_from_node_at_end: PoseRecord,
}

/// Where a skill came from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceRecord {
    pub recording: String,
    /// 0-based index of the demonstration in its recording.
    pub demonstration: usize,
    pub first_line: usize,
    pub last_line: usize,
}

/// One learned skill.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skill {
    pub name: String,
    pub kind: SkillKind,
    pub parameters: Vec<Parameter>,
    pub precondition: Vec<LiftedAtom>,
    pub add: Vec<LiftedAtom>,
    pub delete: Vec<LiftedAtom>,
    pub frame: FrameRecord,
    pub gripper_closed_at_start: bool,
    pub waypoints: Vec<WaypointRecord>,
    /// Per parameter, in parameter order: where its node was at start and at stop.
    pub motions: Vec<NodeMotion>,
    pub source: SourceRecord,
    pub duration_s: f64,
}

/// A skill dropped because an earlier one has the same precondition and effects.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Pruned {
    pub source: SourceRecord,
    pub duplicate_of: String,
}

/// The library: skills in the order they were demonstrated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Library {
    pub skills: Vec<Skill>,
    pub pruned: Vec<Pruned>,
    /// The robot-side configuration (`[drl]`) the skills' code was generated with, so that a
    /// task program drives the same wiring without being told again. This crate comes before
    /// the robot-code crate and keeps the record as ordered JSON it does not interpret
    /// (`exec::robot_config` gives it its type); `None` in libraries that record none.
    pub drl: Option<OrderedJson>,
}

/// Longest line the skills.json writer keeps on one line.
const JSON_LINE_WIDTH: usize = 100;

/// skills.json as written: the field order of the file.
#[derive(Serialize)]
struct LibraryFileOut<'a> {
    format: &'static str,
    version: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    drl: Option<&'a OrderedJson>,
    skills: &'a [Skill],
    pruned: &'a [Pruned],
}

/// skills.json as read (unknown extra fields are ignored).
#[derive(Deserialize)]
struct LibraryFileIn {
    #[serde(default)]
    drl: Option<OrderedJson>,
    skills: Vec<Skill>,
    #[serde(default)]
    pruned: Vec<Pruned>,
}

#[derive(Deserialize)]
struct Envelope {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

fn kind_of(snapshots: [&Snapshot; 2], node: &str) -> Option<NodeKind> {
    snapshots
        .iter()
        .find_map(|s| s.nodes.get(node))
        .map(|n| n.kind)
}

/// What the demonstration did, for naming.
fn skill_kind(
    branch: &Branch,
    ground: &crate::effects::GroundSkill,
    vocab: &Vocabulary,
    snaps: [&Snapshot; 2],
) -> SkillKind {
    let spatial_from = |set: &BTreeSet<semnet::Triplet>, o: &str, to_kind: Option<NodeKind>| {
        set.iter().any(|t| {
            vocab.is_spatial(&t.predicate)
                && t.from == o
                && t.to != o
                && to_kind.is_none_or(|k| kind_of(snaps, &t.to) == Some(k))
        })
    };
    match branch {
        Branch::Released { onto: Some(n), .. } => match kind_of(snaps, n) {
            Some(NodeKind::Spot) => SkillKind::Place,
            Some(NodeKind::Object) => SkillKind::Stack,
            _ => SkillKind::Other,
        },
        Branch::Grasped { object } => {
            if spatial_from(&ground.effects.deleted, object, Some(NodeKind::Object)) {
                SkillKind::Unstack
            } else {
                SkillKind::Pick
            }
        }
        Branch::NothingHeld => {
            let moved = ground.nodes_of_interest.iter().any(|o| {
                kind_of(snaps, o) == Some(NodeKind::Object)
                    && spatial_from(&ground.effects.deleted, o, None)
                    && spatial_from(&ground.effects.added, o, None)
            });
            if moved {
                SkillKind::PickAndPlace
            } else {
                SkillKind::Other
            }
        }
        _ => SkillKind::Other,
    }
}

/// A skill needs motion: without a waypoint its code would neither move nor switch the
/// gripper, and the planner would still chain it.
fn check_not_empty(demo: &Demonstration, context: &Context) -> Result<(), Error> {
    if demo.waypoints.is_empty() {
        return Err(Error::EmptySkill {
            context: context.clone(),
            last_line: demo.source.last_line,
        });
    }
    Ok(())
}

/// Learns one skill (unnamed: `name` is empty until [`Library::add`]) from a demonstration.
/// A demonstration without a waypoint is refused ([`Error::EmptySkill`]).
pub fn learn_skill(demo: &Demonstration, vocab: &Vocabulary) -> Result<Skill, Error> {
    let context = Context {
        recording: demo.source.recording.clone(),
        line: Some(demo.source.first_line),
        skill: Some(demo.index),
    };
    check_not_empty(demo, &context)?;
    let ground = ground_skill(&demo.g_start, &demo.g_end, vocab);
    let choice = choose_frame(&ground, &demo.g_start, &demo.g_end, vocab, &context)?;
    let params = parameters(
        &ground.nodes_of_interest,
        choice.branch.object(),
        &demo.g_start,
        &demo.g_end,
        &context,
    )?;
    let lifted = lift(&ground, params, &context)?;
    let frame_parameter = match &choice.node {
        Some((node, _)) => Some(
            lifted
                .parameters
                .iter()
                .find(|p| &p.bound_to == node)
                .map(|p| p.name.clone())
                .ok_or_else(|| Error::UnknownNode {
                    context: context.clone(),
                    node: node.clone(),
                })?,
        ),
        None => None,
    };
    let frame_from_world = choice.world_from_frame.inverse();
    let waypoints = demo
        .waypoints
        .iter()
        .map(|w| WaypointRecord {
            frame_from_gripper: PoseRecord::from_pose(&(frame_from_world * w.world_from_gripper)),
            closed: w.closed,
        })
        .collect();
    let motions: Vec<NodeMotion> = lifted
        .parameters
        .iter()
        .map(|p| {
            let pose_in = |g: &semnet::Snapshot| {
                g.nodes
                    .get(&p.bound_to)
                    .map(|n| PoseRecord::from_pose(&n.world_from_node))
            };
            let missing = || Error::UnknownNode {
                context: context.clone(),
                node: p.bound_to.clone(),
            };
            Ok(NodeMotion {
                world_from_node_at_start: pose_in(&demo.g_start).ok_or_else(missing)?,
                world_from_node_at_end: pose_in(&demo.g_end).ok_or_else(missing)?,
            })
        })
        .collect::<Result<_, Error>>()?;
    Ok(Skill {
        name: String::new(),
        kind: skill_kind(&choice.branch, &ground, vocab, [&demo.g_start, &demo.g_end]),
        parameters: lifted.parameters,
        precondition: lifted.precondition,
        add: lifted.add,
        delete: lifted.delete,
        frame: FrameRecord {
            branch: choice.branch.label().to_string(),
            parameter: frame_parameter,
            at: choice.node.as_ref().map(|(_, at)| *at),
            world_from_frame: PoseRecord::from_pose(&choice.world_from_frame),
        },
        gripper_closed_at_start: demo.gripper_closed_at_start,
        waypoints,
        motions,
        source: SourceRecord {
            recording: demo.source.recording.clone(),
            demonstration: demo.index,
            first_line: demo.source.first_line,
            last_line: demo.source.last_line,
        },
        duration_s: demo.duration_s,
    })
}

/// What [`Library::add`] did with a skill.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Added {
    /// Kept under this name.
    Kept(String),
    /// Pruned as a duplicate of this skill.
    Pruned { duplicate_of: String },
}

/// Same precondition and effects up to a renaming of parameters of the same kind and class.
pub fn equivalent(a: &Skill, b: &Skill) -> bool {
    if a.parameters.len() != b.parameters.len()
        || a.precondition.len() != b.precondition.len()
        || a.add.len() != b.add.len()
        || a.delete.len() != b.delete.len()
    {
        return false;
    }
    let sets = |s: &Skill| -> [BTreeSet<LiftedAtom>; 3] {
        [&s.precondition, &s.add, &s.delete].map(|v| v.iter().cloned().collect())
    };
    let target = sets(b);
    let mut mapping: BTreeMap<String, String> = BTreeMap::new();
    let mut used = vec![false; b.parameters.len()];
    // Bounded backtracking over type-preserving bijections (skills have a handful of parameters).
    let mut budget = 100_000usize;
    fn search(
        i: usize,
        a: &Skill,
        b: &Skill,
        target: &[BTreeSet<LiftedAtom>; 3],
        mapping: &mut BTreeMap<String, String>,
        used: &mut [bool],
        budget: &mut usize,
    ) -> bool {
        if *budget == 0 {
            return false;
        }
        *budget -= 1;
        if i == a.parameters.len() {
            let rename = |atoms: &[LiftedAtom]| -> BTreeSet<LiftedAtom> {
                atoms
                    .iter()
                    .map(|x| LiftedAtom {
                        predicate: x.predicate.clone(),
                        args: x
                            .args
                            .iter()
                            .map(|n| mapping.get(n).cloned().unwrap_or_default())
                            .collect(),
                    })
                    .collect()
            };
            return rename(&a.precondition) == target[0]
                && rename(&a.add) == target[1]
                && rename(&a.delete) == target[2];
        }
        let pa = &a.parameters[i];
        for (j, pb) in b.parameters.iter().enumerate() {
            if used[j] || pa.kind != pb.kind || pa.class != pb.class {
                continue;
            }
            used[j] = true;
            mapping.insert(pa.name.clone(), pb.name.clone());
            if search(i + 1, a, b, target, mapping, used, budget) {
                return true;
            }
            used[j] = false;
        }
        false
    }
    search(0, a, b, &target, &mut mapping, &mut used, &mut budget)
}

impl Library {
    pub fn new() -> Library {
        Library::default()
    }

    /// Names `skill` (see the module doc) and appends it, unless it duplicates a kept skill.
    pub fn add(&mut self, mut skill: Skill) -> Added {
        if let Some(first) = self.skills.iter().find(|k| equivalent(&skill, k)) {
            let duplicate_of = first.name.clone();
            self.pruned.push(Pruned {
                source: skill.source,
                duplicate_of: duplicate_of.clone(),
            });
            return Added::Pruned { duplicate_of };
        }
        let taken: BTreeSet<&str> = self.skills.iter().map(|s| s.name.as_str()).collect();
        let mut name = match skill.kind.base_name() {
            Some(base) => {
                let count = self.skills.iter().filter(|s| s.kind == skill.kind).count();
                if count == 0 {
                    base.to_string()
                } else {
                    format!("{base}_{}", count + 1)
                }
            }
            None => format!("skill_{}", self.skills.len()),
        };
        // Only a hand-edited library can make a generated name clash; stay unique anyway.
        while taken.contains(name.as_str()) {
            name.push_str("_b");
        }
        skill.name = name.clone();
        self.skills.push(skill);
        Added::Kept(name)
    }

    /// Learns every demonstration in order into a fresh library.
    pub fn learn(demos: &[Demonstration], vocab: &Vocabulary) -> Result<Library, Error> {
        let mut lib = Library::new();
        for demo in demos {
            lib.add(learn_skill(demo, vocab)?);
        }
        Ok(lib)
    }

    /// The skill named `name`.
    pub fn get(&self, name: &str) -> Option<&Skill> {
        self.skills.iter().find(|s| s.name == name)
    }

    /// skills.json text: pretty JSON, fields in a fixed order (the structs' declaration
    /// order, through serde), a final newline.
    ///
    /// A library that would not read back (see [`Library::validate`]; e.g. a non-finite
    /// number, which JSON cannot hold) or a value serde cannot serialise is an error, never
    /// an empty or partial text.
    pub fn to_json_string(&self) -> Result<String, Error> {
        self.validate()?;
        self.check_drl()?;
        let file = LibraryFileOut {
            format: FORMAT,
            version: if self.drl.is_some() { VERSION } else { 1 },
            drl: self.drl.as_ref(),
            skills: &self.skills,
            pruned: &self.pruned,
        };
        let tree = OrderedJson::from_serialize(&file).map_err(|e| Error::Library {
            message: format!("cannot be written: {e}"),
        })?;
        let mut text = tree.pretty(JSON_LINE_WIDTH);
        text.push('\n');
        Ok(text)
    }

    /// The `drl` record, when present, is an object (its fields are `exec`'s to check).
    fn check_drl(&self) -> Result<(), Error> {
        match &self.drl {
            None | Some(OrderedJson::Object(_)) => Ok(()),
            Some(other) => Err(Error::Library {
                message: format!("drl: expected an object, found {}", other.compact()),
            }),
        }
    }

    /// Reads skills.json, checking format, version and internal consistency.
    pub fn from_json_str(text: &str) -> Result<Library, Error> {
        let lib_err = |message: String| Error::Library { message };
        let envelope: Envelope =
            serde_json::from_str(text).map_err(|e| lib_err(format!("not a skill library: {e}")))?;
        match envelope.format {
            Some(serde_json::Value::String(f)) if f == FORMAT => {}
            other => {
                return Err(lib_err(format!(
                    "format: expected \"{FORMAT}\", found {}",
                    other.map_or("nothing".to_string(), |v| v.to_string())
                )))
            }
        }
        let version = envelope
            .version
            .as_ref()
            .and_then(serde_json::Value::as_u64);
        if !READABLE_VERSIONS
            .iter()
            .any(|v| version == Some(u64::from(*v)))
        {
            return Err(lib_err(format!(
                "version: expected {}, found {}",
                READABLE_VERSIONS.map(|v| v.to_string()).join(" or "),
                envelope
                    .version
                    .map_or("nothing".to_string(), |v| v.to_string())
            )));
        }
        let file: LibraryFileIn = serde_json::from_str(text).map_err(|e| lib_err(e.to_string()))?;
        let lib = Library {
            skills: file.skills,
            pruned: file.pruned,
            drl: file.drl,
        };
        lib.validate()?;
        lib.check_drl()?;
        Ok(lib)
    }

    /// Checks what generated code relies on: safe unique names, atoms over parameters, poses.
    pub fn validate(&self) -> Result<(), Error> {
        let mut names = BTreeSet::new();
        for skill in &self.skills {
            let bad = |message: String| Error::InvalidSkill {
                skill: skill.name.clone(),
                message,
            };
            if !is_safe_identifier(&skill.name) {
                return Err(bad("name: not a safe identifier ([a-z][a-z0-9_]*)".into()));
            }
            if !names.insert(skill.name.as_str()) {
                return Err(bad("name: used by two skills".into()));
            }
            let mut params = BTreeSet::new();
            for p in &skill.parameters {
                if !is_safe_identifier(&p.name) {
                    return Err(bad(format!(
                        "parameters: `{}` is not a safe identifier",
                        p.name
                    )));
                }
                if !params.insert(p.name.as_str()) {
                    return Err(bad(format!("parameters: `{}` appears twice", p.name)));
                }
            }
            for (field, atoms) in [
                ("precondition", &skill.precondition),
                ("add", &skill.add),
                ("delete", &skill.delete),
            ] {
                for atom in atoms {
                    if !is_safe_identifier(&atom.predicate) {
                        return Err(bad(format!(
                            "{field}: predicate `{}` is not a safe identifier",
                            atom.predicate
                        )));
                    }
                    if !(1..=2).contains(&atom.args.len()) {
                        return Err(bad(format!(
                            "{field}: `{}` needs 1 or 2 arguments",
                            atom.predicate
                        )));
                    }
                    if let Some(a) = atom.args.iter().find(|a| !params.contains(a.as_str())) {
                        return Err(bad(format!(
                            "{field}: `{}` uses `{a}`, which is not a parameter",
                            atom.predicate
                        )));
                    }
                }
            }
            match (&skill.frame.parameter, skill.frame.at) {
                (Some(p), Some(_)) if params.contains(p.as_str()) => {}
                (Some(p), Some(_)) => {
                    return Err(bad(format!("frame.parameter: `{p}` is not a parameter")))
                }
                (None, None) => {}
                _ => {
                    return Err(bad(
                        "frame: `parameter` and `at` must both be set or both be null".into(),
                    ))
                }
            }
            skill
                .frame
                .world_from_frame
                .check("frame.world_from_frame")
                .map_err(bad)?;
            for (i, w) in skill.waypoints.iter().enumerate() {
                w.frame_from_gripper
                    .check(&format!("waypoints[{i}]"))
                    .map_err(bad)?;
            }
            if skill.motions.len() != skill.parameters.len() {
                return Err(bad(format!(
                    "motions: {} entries for {} parameters",
                    skill.motions.len(),
                    skill.parameters.len()
                )));
            }
            for (i, m) in skill.motions.iter().enumerate() {
                m.world_from_node_at_start
                    .check(&format!("motions[{i}].world_from_node_at_start"))
                    .map_err(bad)?;
                m.world_from_node_at_end
                    .check(&format!("motions[{i}].world_from_node_at_end"))
                    .map_err(bad)?;
            }
            if !skill.duration_s.is_finite() {
                return Err(bad("duration_s: non-finite".into()));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::segment::{Source, Waypoint};
    use semnet::{NodeInfo, Triplet};

    fn scene(triplets: &[(&str, &str, &str)]) -> Snapshot {
        let mut s = Snapshot::default();
        let nodes = [
            ("g", NodeKind::Gripper, "gripper", 0.3),
            ("spot_a", NodeKind::Spot, "spot", 0.0),
            ("spot_b", NodeKind::Spot, "spot", 0.1),
            ("c1", NodeKind::Object, "cube", 0.0),
            ("c2", NodeKind::Object, "cube", 0.1),
        ];
        for (id, kind, class, y) in nodes {
            let pose = Pose::translation(0.4, y, 0.02);
            s.nodes.insert(
                id.into(),
                NodeInfo {
                    kind,
                    class: class.into(),
                    world_from_node: pose,
                },
            );
        }
        for (p, a, b) in triplets {
            s.triplets.insert(Triplet::binary(p, a, b));
        }
        s
    }

    fn demo(index: usize, start: Snapshot, end: Snapshot) -> Demonstration {
        Demonstration {
            index,
            source: Source {
                recording: "r \"1\" [x], {y}.jsonl".into(),
                first_line: 10 * index + 2,
                last_line: 10 * index + 9,
            },
            g_start: start,
            g_end: end,
            waypoints: vec![Waypoint {
                world_from_gripper: Pose::translation(0.4, 0.0, 0.2),
                closed: false,
                line: 10 * index + 5,
            }],
            gripper_closed_at_start: false,
            duration_s: 1.5,
        }
    }

    const EMPTY: (&str, &str, &str) = ("is_gripper_empty", "g", "g");

    fn pick(cube: &str, spot: &str, other: &str, other_spot: &str) -> Demonstration {
        let start = scene(&[
            ("is_occupying_spot", cube, spot),
            ("is_occupying_spot", other, other_spot),
            EMPTY,
            ("is_clear_from_top", cube, cube),
            ("is_clear_from_top", other, other),
        ]);
        let end = scene(&[
            ("is_holding", "g", cube),
            ("is_spot_empty", spot, spot),
            ("is_occupying_spot", other, other_spot),
            ("is_clear_from_top", cube, cube),
            ("is_clear_from_top", other, other),
        ]);
        demo(0, start, end)
    }

    #[test]
    fn names_suffixes_and_pruning() {
        let v = Vocabulary::table3();
        let mut lib = Library::new();
        assert_eq!(
            lib.add(learn_skill(&pick("c1", "spot_a", "c2", "spot_b"), &v).expect("pick")),
            Added::Kept("pick".into())
        );
        // The same skill on other nodes: identical up to renaming, pruned.
        let again = learn_skill(&pick("c2", "spot_b", "c1", "spot_a"), &v).expect("pick");
        assert_eq!(
            lib.add(again),
            Added::Pruned {
                duplicate_of: "pick".into()
            }
        );
        // Unstack: c1 stacked on c2.
        let start = scene(&[
            ("is_stacked_on", "c1", "c2"),
            EMPTY,
            ("is_clear_from_top", "c1", "c1"),
        ]);
        let end = scene(&[
            ("is_holding", "g", "c1"),
            ("is_clear_from_top", "c2", "c2"),
            ("is_clear_from_top", "c1", "c1"),
        ]);
        let unstack = learn_skill(&demo(2, start, end), &v).expect("unstack");
        assert_eq!(unstack.kind, SkillKind::Unstack);
        assert_eq!(lib.add(unstack), Added::Kept("unstack".into()));
        // A pick that also saw the gripper... different precondition: a second pick, suffixed.
        let start = scene(&[("is_occupying_spot", "c1", "spot_a"), EMPTY]);
        let end = scene(&[
            ("is_holding", "g", "c1"),
            ("is_spot_empty", "spot_a", "spot_a"),
        ]);
        assert_eq!(
            lib.add(learn_skill(&demo(3, start, end), &v).expect("pick")),
            Added::Kept("pick_2".into())
        );
        // Nothing held but c1 moved from spot_a to spot_b: non-atomic pick and place.
        let start = scene(&[
            ("is_occupying_spot", "c1", "spot_a"),
            EMPTY,
            ("is_spot_empty", "spot_b", "spot_b"),
        ]);
        let end = scene(&[
            ("is_occupying_spot", "c1", "spot_b"),
            EMPTY,
            ("is_spot_empty", "spot_a", "spot_a"),
        ]);
        let pp = learn_skill(&demo(4, start, end), &v).expect("pick and place");
        assert_eq!(
            (pp.kind, pp.frame.parameter.clone()),
            (SkillKind::PickAndPlace, None)
        );
        assert_eq!(lib.add(pp), Added::Kept("pick_and_place".into()));
        // Nothing changed at all: skill_N with N its position.
        let still = learn_skill(&demo(5, scene(&[EMPTY]), scene(&[EMPTY])), &v).expect("no-op");
        assert_eq!(lib.add(still), Added::Kept("skill_4".into()));
        assert_eq!(lib.pruned.len(), 1);

        // skills.json round trip, hostile recording name included.
        let text = lib.to_json_string().expect("writes");
        assert_eq!(Library::from_json_str(&text).expect("round trip"), lib);
        assert_eq!(
            Library::from_json_str(&text)
                .expect("round trip")
                .to_json_string()
                .expect("writes"),
            text
        );
    }

    fn one_pick() -> Library {
        let mut lib = Library::new();
        lib.add(
            learn_skill(&pick("c1", "spot_a", "c2", "spot_b"), &Vocabulary::table3())
                .expect("pick"),
        );
        lib
    }

    #[test]
    fn the_drl_record_round_trips_in_its_own_order_as_version_2() {
        let mut lib = one_pick();
        let plain = lib.to_json_string().expect("writes");
        assert!(
            plain.contains("\"version\": 1,") && !plain.contains("\"drl\""),
            "{plain}"
        );
        // Field order as given (not sorted), nested objects, arrays, strings to escape.
        let record = r#"{"z_last_alphabetically": 1.5, "gripper": {"output": 3, "valve": "bistable", "note": "a \"b\"\n"}, "park": [300.0, -0.0, 1e-7, 12, 0.1, 180.0]}"#;
        lib.drl = Some(serde_json::from_str(record).expect("a record"));
        let text = lib.to_json_string().expect("writes");
        assert!(text.contains("\"version\": 2,"), "{text}");
        let drl_at = text.find("\"drl\"").expect("drl written");
        assert!(drl_at < text.find("\"skills\"").expect("skills"), "{text}");
        assert!(
            text.find("z_last_alphabetically") < text.find("\"gripper\""),
            "order kept: {text}"
        );
        let back = Library::from_json_str(&text).expect("reads back");
        assert_eq!(back, lib);
        assert_eq!(back.to_json_string().expect("writes"), text);
        let drl = back.drl.expect("record");
        assert_eq!(drl.compact(), record);
        assert_eq!(
            drl.get("gripper").and_then(|g| g.get("output")),
            Some(&OrderedJson::Number(3.into()))
        );
        // A record must be an object.
        let bad = text.replacen(
            &text[drl_at..text.find("\"skills\"").expect("skills")],
            "\"drl\": 7,\n  ",
            1,
        );
        let err = Library::from_json_str(&bad)
            .expect_err("a number")
            .to_string();
        assert!(err.contains("drl: expected an object, found 7"), "{err}");
        lib.drl = Some(OrderedJson::Array(Vec::new()));
        assert!(lib.to_json_string().is_err());
    }

    #[test]
    fn a_library_that_would_not_read_back_is_not_written() {
        let mut lib = one_pick();
        // JSON has no NaN: serde_json would print `null`, which no reader accepts.
        lib.skills[0].duration_s = f64::NAN;
        let err = lib.to_json_string().expect_err("non-finite").to_string();
        assert!(err.contains("duration_s"), "{err}");
    }

    #[test]
    fn a_demonstration_without_waypoints_is_refused() {
        let v = Vocabulary::table3();
        let mut d = pick("a", "s1", "b", "s2");
        d.waypoints.clear();
        let text = learn_skill(&d, &v).unwrap_err().to_string();
        assert!(
            text.starts_with(
                "r \"1\" [x], {y}.jsonl:2: skill 0: no waypoint between this start and the stop at line 9"
            ),
            "{text}"
        );
    }

    #[test]
    fn place_and_stack_take_their_frames_at_the_end() {
        let v = Vocabulary::table3();
        let held = [
            ("is_holding", "g", "c1"),
            ("is_spot_empty", "spot_b", "spot_b"),
            ("is_clear_from_top", "c1", "c1"),
        ];
        let placed = [
            ("is_occupying_spot", "c1", "spot_b"),
            EMPTY,
            ("is_clear_from_top", "c1", "c1"),
        ];
        let place = learn_skill(&demo(0, scene(&held), scene(&placed)), &v).expect("place");
        assert_eq!(place.kind, SkillKind::Place);
        assert_eq!(
            (place.frame.parameter.as_deref(), place.frame.at),
            (Some("s"), Some(NodePoseAt::End))
        );
        assert_eq!(place.frame.world_from_frame.p, [0.4, 0.1, 0.02]);
        // The waypoint (0.4, 0, 0.2) in spot_b's frame.
        let p = place.waypoints[0].frame_from_gripper.p;
        assert!(
            (p[0]).abs() < 1e-12 && (p[1] + 0.1).abs() < 1e-12 && (p[2] - 0.18).abs() < 1e-12,
            "{p:?}"
        );
        let held = [
            ("is_holding", "g", "c1"),
            ("is_clear_from_top", "c2", "c2"),
            ("is_clear_from_top", "c1", "c1"),
        ];
        let stacked = [
            ("is_stacked_on", "c1", "c2"),
            EMPTY,
            ("is_clear_from_top", "c1", "c1"),
        ];
        let stack = learn_skill(&demo(0, scene(&held), scene(&stacked)), &v).expect("stack");
        assert_eq!(stack.kind, SkillKind::Stack);
        assert_eq!(stack.frame.parameter.as_deref(), Some("y"));
        assert_eq!(stack.parameters[2].bound_to, "c2");
    }

    #[test]
    fn equivalence_is_up_to_renaming_within_a_class() {
        let v = Vocabulary::table3();
        let base = learn_skill(&pick("c1", "spot_a", "c2", "spot_b"), &v).expect("pick");
        // Rename x <-> a fresh name everywhere: still the same skill.
        let mut renamed = base.clone();
        let swap = |n: &mut String| {
            if n == "x" {
                *n = "q".into();
            }
        };
        renamed
            .parameters
            .iter_mut()
            .for_each(|p| swap(&mut p.name));
        for a in renamed
            .precondition
            .iter_mut()
            .chain(&mut renamed.add)
            .chain(&mut renamed.delete)
        {
            a.args.iter_mut().for_each(swap);
        }
        assert!(equivalent(&base, &renamed) && equivalent(&renamed, &base));
        // A different class for x is a different skill.
        let mut other_class = base.clone();
        other_class.parameters[1].class = "cylinder".into();
        assert!(!equivalent(&base, &other_class));
        // Swapping the arguments of one atom is a different skill (g and x differ in kind).
        let mut flipped = base.clone();
        if let Some(a) = flipped.add.iter_mut().find(|a| a.args.len() == 2) {
            a.args.reverse();
        }
        assert!(!equivalent(&base, &flipped));
        // Two same-class parameters whose roles are exchanged: equivalent by the swap y <-> z.
        let p = |name: &str| Parameter {
            name: name.into(),
            kind: NodeKind::Object,
            class: "cube".into(),
            bound_to: name.into(),
        };
        let on = |a: &str, b: &str| LiftedAtom {
            predicate: "is_stacked_on".into(),
            args: vec![a.into(), b.into()],
        };
        let clear = |a: &str| LiftedAtom {
            predicate: "is_clear_from_top".into(),
            args: vec![a.into()],
        };
        let mut a = base.clone();
        a.parameters = vec![p("y"), p("z")];
        a.precondition = vec![on("y", "z"), clear("y")];
        a.add = vec![clear("z")];
        a.delete = vec![on("y", "z")];
        let mut b = a.clone();
        b.precondition = vec![on("z", "y"), clear("z")];
        b.add = vec![clear("y")];
        b.delete = vec![on("z", "y")];
        assert!(equivalent(&a, &b));
        b.add = vec![clear("z")];
        assert!(!equivalent(&a, &b));
    }

    #[test]
    fn bad_libraries_are_refused_with_a_reason() {
        let v = Vocabulary::table3();
        let mut lib = Library::new();
        lib.add(learn_skill(&pick("c1", "spot_a", "c2", "spot_b"), &v).expect("pick"));
        let good = lib.to_json_string().expect("writes");
        let cases = [
            (good.replace("semskill-skills", "other"), "format"),
            (
                good.replace("\"version\": 1", "\"version\": 3"),
                "version: expected 1 or 2, found 3",
            ),
            ("[1, 2".to_string(), "not a skill library"),
            (
                good.replace("\"name\": \"pick\"", "\"name\": \"a\\\"); import os #\""),
                "safe identifier",
            ),
            (
                good.replace("\"args\": [\"g\"]", "\"args\": [\"q\"]"),
                "not a parameter",
            ),
            (
                good.replace("\"parameter\": \"x\"", "\"parameter\": \"nope\""),
                "frame.parameter",
            ),
            (
                good.replace("\"duration_s\": 1.5", "\"duration_s\": \"long\""),
                "expected f64 at line",
            ),
        ];
        for (text, needle) in cases {
            assert_ne!(text, good, "{needle}: the test must change the text");
            let err = Library::from_json_str(&text).expect_err(needle).to_string();
            assert!(err.contains(needle), "{needle}: {err}");
        }
    }
}
