//! The semantic network: nodes, triplets, predicates grounded with hysteresis, the update h(G, y).

pub mod triplet;
pub mod vocab;

pub use triplet::{NodeInfo, NodeKind, Snapshot, Triplet};
pub use vocab::{class_predicate, PredicateInfo, Vocabulary};
