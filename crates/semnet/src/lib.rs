//! The semantic network: nodes, triplets, predicates grounded with hysteresis, the update h(G, y).

pub mod config;
pub mod error;
pub mod triplet;
pub mod vocab;

pub use config::NetworkConfig;
pub use error::Error;
pub use triplet::{NodeInfo, NodeKind, Snapshot, Triplet};
pub use vocab::{class_predicate, PredicateInfo, Vocabulary};
