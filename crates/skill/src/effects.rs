//! Effect sets Π⁺ Π⁻ Π⁼, nodes of interest and the ground precondition (docs/method.md §4–5).
//!
//! Two conventions, both documented in docs/skills-format.md:
//! - **Symmetric predicates** (`PredicateInfo::symmetric`) are canonicalised before any set
//!   operation: `p(a, b)` and `p(b, a)` become the one triplet whose `from` is the smaller id,
//!   so a network that reports the pair in either order never produces a spurious add+delete.
//! - **Class triplets** (`is_a_cube(n)`, `is_an_object(n)`, …) describe what a node is, not the
//!   state: they take part in the partition (so it covers every triplet seen) but never in
//!   effects, nodes of interest or invariants. Lifting adds each parameter's class predicate.

use semnet::{class_predicate, NodeKind, Snapshot, Triplet, Vocabulary};
use std::collections::BTreeSet;

/// Π⁺ (added), Π⁻ (deleted), Π⁼ (invariant): a partition of the triplets of G_k ∪ G_{k+λ}.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct EffectSets {
    pub added: BTreeSet<Triplet>,
    pub deleted: BTreeSet<Triplet>,
    pub invariant: BTreeSet<Triplet>,
}

/// Π⁺ = end \ start, Π⁻ = start \ end, Π⁼ = start ∩ end.
pub fn effect_sets(start: &BTreeSet<Triplet>, end: &BTreeSet<Triplet>) -> EffectSets {
    EffectSets {
        added: end.difference(start).cloned().collect(),
        deleted: start.difference(end).cloned().collect(),
        invariant: start.intersection(end).cloned().collect(),
    }
}

impl EffectSets {
    /// NoI: every node in a triplet of Π⁺ ∪ Π⁻.
    pub fn nodes_of_interest(&self) -> BTreeSet<String> {
        self.added
            .iter()
            .chain(&self.deleted)
            .flat_map(|t| t.nodes().map(str::to_string))
            .collect()
    }

    /// ε_NoI(Π⁼): invariant triplets all of whose nodes are in `noi`.
    pub fn invariant_among(&self, noi: &BTreeSet<String>) -> BTreeSet<Triplet> {
        self.invariant
            .iter()
            .filter(|t| t.nodes().all(|n| noi.contains(n)))
            .cloned()
            .collect()
    }
}

/// The triplet with a symmetric predicate's nodes in canonical (sorted) order.
pub fn canonical(triplet: &Triplet, vocab: &Vocabulary) -> Triplet {
    let symmetric = vocab.get(&triplet.predicate).is_some_and(|p| p.symmetric);
    if symmetric && triplet.to < triplet.from {
        Triplet::binary(&triplet.predicate, &triplet.to, &triplet.from)
    } else {
        triplet.clone()
    }
}

/// The name under which PDDL and class predicates know a node kind.
pub fn kind_class(kind: NodeKind) -> &'static str {
    match kind {
        NodeKind::Gripper => "gripper",
        NodeKind::Spot => "spot",
        NodeKind::Object => "object",
        NodeKind::World => "world",
    }
}

/// True when `triplet` states the class or kind of its node in either snapshot.
pub fn is_class_triplet(triplet: &Triplet, vocab: &Vocabulary, snapshots: &[&Snapshot]) -> bool {
    if !triplet.is_unary() || vocab.get(&triplet.predicate).is_some() {
        return false;
    }
    snapshots
        .iter()
        .filter_map(|s| s.nodes.get(&triplet.from))
        .any(|info| {
            triplet.predicate == class_predicate(&info.class)
                || triplet.predicate == class_predicate(kind_class(info.kind))
        })
}

/// The ground description of one demonstration: state effect sets, NoI and precondition.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct GroundSkill {
    /// Π⁺ Π⁻ Π⁼ over state triplets (class triplets removed, symmetric ones canonical).
    pub effects: EffectSets,
    pub nodes_of_interest: BTreeSet<String>,
    /// Π⁻ ∪ ε_NoI(Π⁼); the class predicates are added when lifting.
    pub precondition: BTreeSet<Triplet>,
}

impl GroundSkill {
    /// Π⁺: the add list.
    pub fn add(&self) -> &BTreeSet<Triplet> {
        &self.effects.added
    }
    /// Π⁻: the delete list.
    pub fn delete(&self) -> &BTreeSet<Triplet> {
        &self.effects.deleted
    }
}

/// The state triplets of a snapshot, canonical, without class triplets.
pub fn state_triplets(
    snapshot: &Snapshot,
    vocab: &Vocabulary,
    both: &[&Snapshot],
) -> BTreeSet<Triplet> {
    snapshot
        .triplets
        .iter()
        .filter(|t| !is_class_triplet(t, vocab, both))
        .map(|t| canonical(t, vocab))
        .collect()
}

/// Π⁺, Π⁻, Π⁼, NoI and precondition of the demonstration from G_k to G_{k+λ}.
pub fn ground_skill(g_start: &Snapshot, g_end: &Snapshot, vocab: &Vocabulary) -> GroundSkill {
    let both = [g_start, g_end];
    let effects = effect_sets(
        &state_triplets(g_start, vocab, &both),
        &state_triplets(g_end, vocab, &both),
    );
    let nodes_of_interest = effects.nodes_of_interest();
    let precondition = effects
        .deleted
        .union(&effects.invariant_among(&nodes_of_interest))
        .cloned()
        .collect();
    GroundSkill {
        effects,
        nodes_of_interest,
        precondition,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use semnet::PredicateInfo;

    fn vocab() -> Vocabulary {
        let p = |name: &str, arity, symmetric| PredicateInfo {
            name: name.to_string(),
            arity,
            spatial: arity == 2,
            symmetric,
        };
        Vocabulary {
            holding: "h".into(),
            predicates: vec![
                p("h", 2, false),
                p("on", 2, false),
                p("near", 2, true),
                p("clear", 1, false),
            ],
        }
    }

    fn triplet_strategy() -> impl Strategy<Value = Triplet> {
        let node = prop::sample::select(vec!["a", "b", "c", "d", "e"]);
        let pred = prop::sample::select(vec!["h", "on", "near", "clear"]);
        (pred, node.clone(), node).prop_map(|(p, a, b)| {
            if p == "clear" {
                Triplet::unary(p, a)
            } else {
                Triplet::binary(p, a, b)
            }
        })
    }

    fn snapshot_strategy() -> impl Strategy<Value = Snapshot> {
        prop::collection::btree_set(triplet_strategy(), 0..14).prop_map(|triplets| Snapshot {
            nodes: Default::default(),
            triplets,
            fixed: Default::default(),
        })
    }

    #[test]
    fn symmetric_pairs_in_either_order_are_the_same_fact() {
        let v = vocab();
        let mut start = Snapshot::default();
        start.triplets.insert(Triplet::binary("near", "b", "a"));
        let mut end = Snapshot::default();
        end.triplets.insert(Triplet::binary("near", "a", "b"));
        end.triplets.insert(Triplet::binary("on", "b", "a"));
        let g = ground_skill(&start, &end, &v);
        assert_eq!(g.effects.added, [Triplet::binary("on", "b", "a")].into());
        assert!(g.effects.deleted.is_empty());
        assert_eq!(g.precondition, [Triplet::binary("near", "a", "b")].into());
    }

    proptest! {
        #[test]
        fn partition_covers_every_triplet_exactly_once(start in snapshot_strategy(), end in snapshot_strategy()) {
            let e = effect_sets(&start.triplets, &end.triplets);
            let seen: BTreeSet<_> = start.triplets.union(&end.triplets).cloned().collect();
            let mut count = 0;
            for t in &seen {
                let inside = [&e.added, &e.deleted, &e.invariant].iter().filter(|s| s.contains(t)).count();
                prop_assert_eq!(inside, 1, "{:?}", t);
                count += 1;
            }
            prop_assert_eq!(e.added.len() + e.deleted.len() + e.invariant.len(), count);
        }

        #[test]
        fn precondition_contains_the_delete_list_and_only_noi(start in snapshot_strategy(), end in snapshot_strategy()) {
            let g = ground_skill(&start, &end, &vocab());
            prop_assert!(g.precondition.is_superset(&g.effects.deleted));
            for t in &g.precondition {
                prop_assert!(t.nodes().all(|n| g.nodes_of_interest.contains(n)));
            }
        }

        #[test]
        fn applying_the_effect_to_g_start_gives_g_end_on_noi(start in snapshot_strategy(), end in snapshot_strategy()) {
            let v = vocab();
            let g = ground_skill(&start, &end, &v);
            let none: [&Snapshot; 0] = [];
            let canon = |s: &Snapshot| state_triplets(s, &v, &none);
            let noi = &g.nodes_of_interest;
            let on_noi = |s: BTreeSet<Triplet>| -> BTreeSet<Triplet> {
                s.into_iter().filter(|t| t.nodes().all(|n| noi.contains(n))).collect()
            };
            let mut after: BTreeSet<Triplet> = canon(&start);
            for t in g.delete() { after.remove(t); }
            after.extend(g.add().iter().cloned());
            prop_assert_eq!(on_noi(after), on_noi(canon(&end)));
        }
    }
}
