//! Duplicate pruning: a skill with the same precondition and effects as an earlier one up to a
//! renaming of parameters (of the same kind and class) is pruned (docs/method.md §11:
//! duplicates only raise the planner's branching factor); the first is kept and the pruned one
//! is listed under `pruned` with the skill it duplicates.

use crate::library::Skill;
use crate::lift::LiftedAtom;
use std::collections::{BTreeMap, BTreeSet};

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

/// The first of `kept` that `skill` duplicates, if any.
pub(crate) fn duplicate_of<'a>(skill: &Skill, kept: &'a [Skill]) -> Option<&'a Skill> {
    kept.iter().find(|k| equivalent(skill, k))
}
