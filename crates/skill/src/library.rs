//! The skill library: one learned skill per demonstration, named, pruned, as `skills.json`.
//!
//! See `SKILLS-FORMAT.md` beside this crate for every field. Naming (from the decision-tree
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
//! (METHOD.md §11: duplicates only raise the planner's branching factor); the first is kept and
//! the pruned one is listed under `pruned` with the skill it duplicates.

use crate::effects::ground_skill;
use crate::error::{Context, Error};
use crate::frame::{choose_frame, Branch, FrameAt};
use crate::ids::is_safe_identifier;
use crate::lift::{lift, parameters, LiftedAtom, Parameter};
use crate::segment::Demonstration;
use geom::Pose;
use semnet::{NodeKind, Snapshot, Vocabulary};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// `"format"` of skills.json.
pub const FORMAT: &str = "semskill-skills";
/// `"version"` of skills.json.
pub const VERSION: u32 = 1;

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
    pub at: Option<FrameAt>,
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
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Library {
    pub skills: Vec<Skill>,
    pub pruned: Vec<Pruned>,
}

#[derive(Serialize, Deserialize)]
struct LibraryFile {
    format: String,
    version: u32,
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

/// Learns one skill (unnamed: `name` is empty until [`Library::add`]) from a demonstration.
pub fn learn_skill(demo: &Demonstration, vocab: &Vocabulary) -> Result<Skill, Error> {
    let context = Context {
        recording: demo.source.recording.clone(),
        line: Some(demo.source.first_line),
        skill: Some(demo.index),
    };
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

    /// skills.json text: pretty JSON, fields in a fixed order, a final newline.
    pub fn to_json_string(&self) -> String {
        let file = LibraryFile {
            format: FORMAT.to_string(),
            version: VERSION,
            skills: self.skills.clone(),
            pruned: self.pruned.clone(),
        };
        // Serialising plain structs of strings, numbers and vectors cannot fail.
        let mut text = serde_json::to_string_pretty(&file).unwrap_or_default();
        text.push('\n');
        text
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
        match envelope.version {
            Some(v) if v.as_u64() == Some(u64::from(VERSION)) => {}
            other => {
                return Err(lib_err(format!(
                    "version: expected {VERSION}, found {}",
                    other.map_or("nothing".to_string(), |v| v.to_string())
                )))
            }
        }
        let file: LibraryFile = serde_json::from_str(text).map_err(|e| lib_err(e.to_string()))?;
        let lib = Library {
            skills: file.skills,
            pruned: file.pruned,
        };
        lib.validate()?;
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
            if !skill.duration_s.is_finite() {
                return Err(bad("duration_s: non-finite".into()));
            }
        }
        Ok(())
    }
}
