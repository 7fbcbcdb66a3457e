//! The semantic network: nodes, triplets, predicates grounded with hysteresis, the update h(G, y).

pub mod triplet;

pub use triplet::{NodeInfo, NodeKind, Snapshot, Triplet};
