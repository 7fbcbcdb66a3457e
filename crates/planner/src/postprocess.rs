//! Plan post-processing: cut state loops, then greedy action elimination (Nakhost & Müller
//! 2010): drop an action, also drop later actions that no longer apply, keep the shorter plan
//! if it still reaches the goal. Quadratic in plan length, cheap next to search.

use crate::fxhash::FxHashMap;
use crate::state::{apply_into, is_goal, pack, test};
use crate::task::{OpId, Task};

/// A plan no longer than `plan` that still reaches the goal (`plan` must be valid).
pub fn improve(task: &Task, plan: &[OpId]) -> Vec<OpId> {
    let plan = remove_loops(task, plan);
    eliminate_actions(task, plan)
}

fn states_along(task: &Task, plan: &[OpId]) -> Vec<Vec<u64>> {
    let words = crate::state::words_for(task.num_facts());
    let mut states = vec![pack(&task.init, words)];
    let mut next = Vec::with_capacity(words);
    for &op in plan {
        let last = states.last().map_or(&[][..], |s| &s[..]);
        apply_into(last, &task.operators[op as usize], &mut next);
        states.push(next.clone());
    }
    states
}

/// Removes the actions between two visits of the same state.
pub fn remove_loops(task: &Task, plan: &[OpId]) -> Vec<OpId> {
    let states = states_along(task, plan);
    let mut last: FxHashMap<&[u64], usize> = FxHashMap::default();
    for (i, s) in states.iter().enumerate() {
        last.insert(&s[..], i);
    }
    let mut out = Vec::with_capacity(plan.len());
    let mut k = 0;
    while k < plan.len() {
        k = last.get(&states[k][..]).copied().unwrap_or(k);
        if k >= plan.len() {
            break;
        }
        out.push(plan[k]);
        k += 1;
    }
    out
}

/// Greedy action elimination.
pub fn eliminate_actions(task: &Task, mut plan: Vec<OpId>) -> Vec<OpId> {
    let words = crate::state::words_for(task.num_facts());
    let mut i = 0;
    let mut next = Vec::with_capacity(words);
    while i < plan.len() {
        // State before step i.
        let mut state = pack(&task.init, words);
        for &op in &plan[..i] {
            apply_into(&state, &task.operators[op as usize], &mut next);
            std::mem::swap(&mut state, &mut next);
        }
        let mut kept: Vec<OpId> = plan[..i].to_vec();
        for &op in &plan[i + 1..] {
            let o = &task.operators[op as usize];
            if o.pre.iter().all(|&p| test(&state, p)) {
                apply_into(&state, o, &mut next);
                std::mem::swap(&mut state, &mut next);
                kept.push(op);
            }
        }
        if is_goal(task, &state) {
            plan = kept;
        } else {
            i += 1;
        }
    }
    plan
}
