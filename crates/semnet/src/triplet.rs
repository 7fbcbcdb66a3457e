//! Triplets and network snapshots: the values every later stage (skills, problems) reads.

use geom::Pose;
use std::collections::{BTreeMap, BTreeSet};

/// What kind of node a node is. The world/robot node exists only when a vocabulary uses it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    Gripper,
    Spot,
    Object,
    World,
}

/// A node of the network as seen at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeInfo {
    pub kind: NodeKind,
    /// Finer class: `cube`, `cylinder`, … for objects; `gripper`, `spot`, `world` otherwise.
    pub class: String,
    pub world_from_node: Pose,
}

/// `(from, to, predicate)`: an arc of the network. Unary predicates have `to == from`, so that
/// set operations treat unary and binary triplets alike (docs/method.md §1).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Triplet {
    pub predicate: String,
    pub from: String,
    pub to: String,
}

impl Triplet {
    pub fn binary(predicate: &str, from: &str, to: &str) -> Triplet {
        Triplet {
            predicate: predicate.to_string(),
            from: from.to_string(),
            to: to.to_string(),
        }
    }
    pub fn unary(predicate: &str, node: &str) -> Triplet {
        Triplet::binary(predicate, node, node)
    }
    pub fn is_unary(&self) -> bool {
        self.from == self.to
    }
    /// The nodes this triplet mentions (one for a unary triplet).
    pub fn nodes(&self) -> impl Iterator<Item = &str> {
        let second = if self.is_unary() {
            None
        } else {
            Some(self.to.as_str())
        };
        std::iter::once(self.from.as_str()).chain(second)
    }
}

/// The network G_k at one instant: its nodes (with poses) and the triplets true then.
/// Class predicates (`is_an_object`, `is_a_cube`, …) are included in `triplets`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Snapshot {
    pub nodes: BTreeMap<String, NodeInfo>,
    pub triplets: BTreeSet<Triplet>,
    /// Object nodes that are fixtures (declared fixed in the recording header, by id or by
    /// class): no plan may move them or put anything on them.
    pub fixed: BTreeSet<String>,
}
