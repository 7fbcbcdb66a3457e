//! Skill kinds and their names: what a demonstration did, from the decision-tree branch and
//! the classes of the nodes involved, and the name a kind gets in the library.
//!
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
//! A repeated name gets the suffix `_2`, `_3`, ….

use crate::frame::Branch;
use crate::library::Skill;
use semnet::{NodeKind, Snapshot, Vocabulary};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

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

fn kind_of(snapshots: [&Snapshot; 2], node: &str) -> Option<NodeKind> {
    snapshots
        .iter()
        .find_map(|s| s.nodes.get(node))
        .map(|n| n.kind)
}

/// What the demonstration did, for naming.
pub(crate) fn skill_kind(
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

/// The name a new skill of `kind` gets after the skills kept so far (see the module doc).
pub(crate) fn fresh_name(skills: &[Skill], kind: SkillKind) -> String {
    let taken: BTreeSet<&str> = skills.iter().map(|s| s.name.as_str()).collect();
    let mut name = match kind.base_name() {
        Some(base) => {
            let count = skills.iter().filter(|s| s.kind == kind).count();
            if count == 0 {
                base.to_string()
            } else {
                format!("{base}_{}", count + 1)
            }
        }
        None => format!("skill_{}", skills.len()),
    };
    // Only a hand-edited library can make a generated name clash; stay unique anyway.
    while taken.contains(name.as_str()) {
        name.push_str("_b");
    }
    name
}
