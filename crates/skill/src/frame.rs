//! The frame decision tree of docs/method.md §8: in which frame A the waypoints are stored.
//!
//! related(o, n) is a triplet of Π⁺ whose predicate is a binary *spatial* predicate of the
//! vocabulary, from o to a node n ≠ o (for a symmetric predicate, o at either end).
//!
//! Tie-break when several n qualify (the cylinder of Fig. 4 lies on both cubes): the anchor is
//! the candidate nearest to o at the end of the demonstration (a rotation error of A moves the
//! stored waypoints in proportion to their distance from A's origin, so the nearest anchor
//! replays most faithfully); candidates within [`TIE_TOLERANCE_M`] of the nearest count as
//! equally near, and among those the greatest id in natural order ("n10" > "n7") wins, as in
//! the paper, whose loop keeps the last match (Fig. 4 picks z = n7). Several held objects
//! (impossible with one gripper) resolve to the smallest id.

use crate::effects::GroundSkill;
use crate::error::{Context, Error};
use geom::Pose;
use semnet::{Snapshot, Triplet, Vocabulary};
use std::cmp::Ordering;

/// Distances closer than this are a tie, metres.
pub const TIE_TOLERANCE_M: f64 = 1e-3;

/// Which branch of the decision tree a demonstration took.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Branch {
    /// 1: o held at start and released; `onto` = Some(n) when related(o, n) ∈ Π⁺ (1a).
    Released {
        object: String,
        onto: Option<String>,
    },
    /// 2: o grasped during the demonstration.
    Grasped { object: String },
    /// 3: o held throughout; `onto` = Some(n) when related(o, n) ∈ Π⁺ (3a).
    HeldThroughout {
        object: String,
        onto: Option<String>,
    },
    /// 4: nothing held.
    NothingHeld,
}

impl Branch {
    /// The manipulated object, if any.
    pub fn object(&self) -> Option<&str> {
        match self {
            Branch::Released { object, .. }
            | Branch::Grasped { object }
            | Branch::HeldThroughout { object, .. } => Some(object),
            Branch::NothingHeld => None,
        }
    }
    /// Stable name used in skills.json.
    pub fn label(&self) -> &'static str {
        match self {
            Branch::Released { onto: Some(_), .. } => "released_onto",
            Branch::Released { onto: None, .. } => "released",
            Branch::Grasped { .. } => "grasped",
            Branch::HeldThroughout { onto: Some(_), .. } => "held_onto",
            Branch::HeldThroughout { onto: None, .. } => "held",
            Branch::NothingHeld => "nothing_held",
        }
    }
}

/// When the pose of the frame node is taken: at the demonstration's start (G_k) or end.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum NodePoseAt {
    Start,
    End,
}

impl NodePoseAt {
    pub fn as_str(self) -> &'static str {
        match self {
            NodePoseAt::Start => "start",
            NodePoseAt::End => "end",
        }
    }
}

/// The decision: the branch, the frame node (None = world) and A = wT_frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameChoice {
    pub branch: Branch,
    pub node: Option<(String, NodePoseAt)>,
    pub world_from_frame: Pose,
}

/// Natural order of ids: digit runs compare as numbers ("n7" < "n10"), then plain order.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    fn chunks(s: &str) -> Vec<(bool, &str)> {
        let mut out = Vec::new();
        let mut start = 0;
        let bytes = s.as_bytes();
        for i in 1..=bytes.len() {
            if i == bytes.len() || bytes[i].is_ascii_digit() != bytes[start].is_ascii_digit() {
                out.push((bytes[start].is_ascii_digit(), &s[start..i]));
                start = i;
            }
        }
        out
    }
    let (ca, cb) = (chunks(a), chunks(b));
    for ((da, xa), (db, xb)) in ca.iter().zip(&cb) {
        let ord = if *da && *db {
            let (ta, tb) = (xa.trim_start_matches('0'), xb.trim_start_matches('0'));
            ta.len().cmp(&tb.len()).then_with(|| ta.cmp(tb))
        } else {
            xa.cmp(xb)
        };
        if ord != Ordering::Equal {
            return ord;
        }
    }
    ca.len().cmp(&cb.len()).then_with(|| a.cmp(b))
}

fn held_objects<'a>(
    set: &'a std::collections::BTreeSet<Triplet>,
    vocab: &Vocabulary,
) -> Option<&'a str> {
    set.iter()
        .filter(|t| t.predicate == vocab.holding && !t.is_unary())
        .map(|t| t.to.as_str())
        .min_by(|a, b| natural_cmp(a, b))
}

/// The nodes n ≠ o with related(o, n) ∈ Π⁺.
pub fn related_added(ground: &GroundSkill, object: &str, vocab: &Vocabulary) -> Vec<String> {
    let mut out: Vec<String> = ground
        .effects
        .added
        .iter()
        .filter(|t| vocab.is_spatial(&t.predicate) && !t.is_unary())
        .filter_map(|t| {
            let symmetric = vocab.get(&t.predicate).is_some_and(|p| p.symmetric);
            if t.from == object {
                Some(t.to.clone())
            } else if symmetric && t.to == object {
                Some(t.from.clone())
            } else {
                None
            }
        })
        .collect();
    out.sort_by(|a, b| natural_cmp(a, b));
    out.dedup();
    out
}

fn pose_at(
    snapshot: &Snapshot,
    node: &str,
    at: NodePoseAt,
    context: &Context,
) -> Result<Pose, Error> {
    snapshot
        .nodes
        .get(node)
        .map(|n| n.world_from_node)
        .ok_or_else(|| Error::MissingPose {
            context: context.clone(),
            node: node.to_string(),
            at: at.as_str(),
        })
}

/// The anchor among `candidates` by the documented tie-break.
fn pick_anchor(
    candidates: &[String],
    object: &str,
    g_end: &Snapshot,
    context: &Context,
) -> Result<String, Error> {
    let object_at = g_end
        .nodes
        .get(object)
        .map(|n| n.world_from_node.translation.vector);
    let mut scored = Vec::with_capacity(candidates.len());
    for n in candidates {
        let pose = pose_at(g_end, n, NodePoseAt::End, context)?;
        let d = object_at.map_or(0.0, |o| (pose.translation.vector - o).norm());
        scored.push((d, n));
    }
    let nearest = scored.iter().map(|(d, _)| *d).fold(f64::INFINITY, f64::min);
    scored
        .into_iter()
        .filter(|(d, _)| *d <= nearest + TIE_TOLERANCE_M)
        .map(|(_, n)| n)
        .max_by(|a, b| natural_cmp(a, b))
        .cloned()
        .ok_or_else(|| Error::MissingPose {
            context: context.clone(),
            node: object.to_string(),
            at: "end",
        })
}

/// Runs the decision tree of docs/method.md §8.
pub fn choose_frame(
    ground: &GroundSkill,
    g_start: &Snapshot,
    g_end: &Snapshot,
    vocab: &Vocabulary,
    context: &Context,
) -> Result<FrameChoice, Error> {
    let world = |branch| FrameChoice {
        branch,
        node: None,
        world_from_frame: Pose::identity(),
    };
    let at_node =
        |branch, node: String, at: NodePoseAt, snapshot: &Snapshot| -> Result<FrameChoice, Error> {
            let world_from_frame = pose_at(snapshot, &node, at, context)?;
            Ok(FrameChoice {
                branch,
                node: Some((node, at)),
                world_from_frame,
            })
        };
    let e = &ground.effects;
    if let Some(o) = held_objects(&e.deleted, vocab) {
        let candidates = related_added(ground, o, vocab);
        if candidates.is_empty() {
            return Ok(world(Branch::Released {
                object: o.to_string(),
                onto: None,
            }));
        }
        let n = pick_anchor(&candidates, o, g_end, context)?;
        let branch = Branch::Released {
            object: o.to_string(),
            onto: Some(n.clone()),
        };
        return at_node(branch, n, NodePoseAt::End, g_end);
    }
    if let Some(o) = held_objects(&e.added, vocab) {
        return at_node(
            Branch::Grasped {
                object: o.to_string(),
            },
            o.to_string(),
            NodePoseAt::Start,
            g_start,
        );
    }
    if let Some(o) = held_objects(&e.invariant, vocab) {
        let candidates = related_added(ground, o, vocab);
        if candidates.is_empty() {
            return Ok(world(Branch::HeldThroughout {
                object: o.to_string(),
                onto: None,
            }));
        }
        let n = pick_anchor(&candidates, o, g_end, context)?;
        let branch = Branch::HeldThroughout {
            object: o.to_string(),
            onto: Some(n.clone()),
        };
        return at_node(branch, n, NodePoseAt::End, g_end);
    }
    Ok(world(Branch::NothingHeld))
}

#[cfg(test)]
mod tests;
