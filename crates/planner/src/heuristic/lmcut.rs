//! LM-cut (Helmert & Domshlak 2009): admissible, repeatedly cuts the h_max justification graph
//! and sums the cut costs. As in Fast Downward's implementation, h_max is explored once per
//! state and then updated incrementally after each cut: only the cut operators' effects and
//! what their lowered h_max values support are visited again.
//!
//! The relaxed task is precomputed once into flat arrays (preconditions, effects, the
//! operators each fact is a precondition of, its achievers: offsets into one `Vec` each), the
//! per-operator search state sits in one array, and the priority queue is a bucket queue over
//! the integer h_max values; an evaluation allocates nothing once the buffers have grown.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::{Heuristic, HeuristicKind};
use crate::task::{OpId, Task};

const INF: u32 = u32::MAX;
const NONE: u32 = u32::MAX;

// Zones of the cut computation, one byte per fact.
const UNREACHED: u8 = 0;
const REACHED: u8 = 1;
const GOAL: u8 = 2;
const BEFORE_GOAL: u8 = 3;

/// Lists of `u32` per index, stored flat: list `i` is `items[start[i]..start[i + 1]]`.
struct Csr {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    fn from_lists<'a>(lists: impl Iterator<Item = &'a [u32]>) -> Csr {
        let mut start = vec![0];
        let mut items = Vec::new();
        for l in lists {
            items.extend_from_slice(l);
            start.push(items.len() as u32);
        }
        Csr { start, items }
    }

    /// Inverts `lists` (over `n` targets): for each target, the lists containing it, ascending.
    fn inverse(lists: &Csr, n: usize) -> Csr {
        let mut count = vec![0u32; n + 1];
        for &x in &lists.items {
            count[x as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items = vec![0; lists.items.len()];
        for i in 0..lists.len() {
            for &x in lists.get(i) {
                items[fill[x as usize] as usize] = i as u32;
                fill[x as usize] += 1;
            }
        }
        Csr { start, items }
    }

    fn len(&self) -> usize {
        self.start.len() - 1
    }

    #[inline]
    fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// A monotone priority queue of facts by integer key, popping the least key first and, among
/// equal keys, the greatest fact first (so that supporters, cuts and the heuristic's values
/// do not depend on the order of pushes): one small heap of facts per key below `BUCKETS`, a
/// binary heap of (key, Reverse(fact)) above.
///
/// The fact order is LM-cut's tie-breaking: an operator's supporter is the precondition
/// popped last, so among preconditions of equal h_max the lowest fact id. Measured against
/// the highest (release build, A* expansions): elevators p03 4,457 against 4,868, scanalyzer
/// p03 14,257 against 16,138, pegsol p03 2,829 against 5,902, floortile p01 1,590 against
/// 1,626, pegsol p02 157,995 against 156,075 (docs/benchmarks.md, "Fifth round").
struct BucketQueue {
    buckets: Vec<BinaryHeap<u32>>,
    /// Lowest bucket that may be non-empty.
    cursor: usize,
    /// Entries in `buckets`.
    len: usize,
    overflow: BinaryHeap<Reverse<(u32, Reverse<u32>)>>,
}

/// Keys below this go to a bucket; h_max values of real tasks are far smaller.
const BUCKETS: u32 = 1 << 16;

impl BucketQueue {
    fn new() -> BucketQueue {
        BucketQueue {
            buckets: Vec::new(),
            cursor: 0,
            len: 0,
            overflow: BinaryHeap::new(),
        }
    }

    #[inline]
    fn push(&mut self, key: u32, fact: u32) {
        if key >= BUCKETS {
            self.overflow.push(Reverse((key, Reverse(fact))));
            return;
        }
        let k = key as usize;
        if k >= self.buckets.len() {
            self.buckets.resize_with(k + 1, BinaryHeap::new);
        }
        self.buckets[k].push(fact);
        self.len += 1;
        self.cursor = self.cursor.min(k);
    }

    #[inline]
    fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len > 0 {
            while self.buckets[self.cursor].is_empty() {
                self.cursor += 1;
            }
            let f = self.buckets[self.cursor].pop()?;
            self.len -= 1;
            return Some((self.cursor as u32, f));
        }
        self.overflow.pop().map(|Reverse((k, Reverse(f)))| (k, f))
    }

    fn clear(&mut self) {
        if self.len > 0 {
            for b in &mut self.buckets[self.cursor..] {
                b.clear();
            }
            self.len = 0;
        }
        self.cursor = 0;
        self.overflow.clear();
    }
}

/// Per relaxed operator, during an evaluation.
#[derive(Clone, Copy)]
struct OpState {
    /// A precondition of maximal h_max (`NONE` while unreached).
    supporter: u32,
    /// The supporter's h_max (`INF` while unreached).
    supp_cost: u32,
    /// Preconditions not yet reached in the first exploration.
    unsat: u32,
}

pub struct LmCut {
    num_facts: usize,
    /// Relaxed operators: the task's plus an artificial goal operator (last). Ids are plain
    /// `u32` here: the fact space extends the task's by the two artificial facts.
    pre: Csr,
    add: Csr,
    /// Per relaxed operator: whose cost it pays (its task operator's index; the goal
    /// operator its own, which is 0, as are axioms: `Task::axiom_origin` is that index). The effects of one conditional operator share its cost, so a cut
    /// through several of them counts it once: the cut is an action landmark of the task.
    owner: Vec<u32>,
    /// Per owner.
    base_cost: Vec<u32>,
    pre_of: Csr,
    /// Per owner: its relaxed operators (a cut lowers all of them).
    ops_of_owner: Csr,
    achievers: Csr,
    /// Per relaxed operator: its number of preconditions.
    num_pre: Vec<u32>,
    art_pre: u32,
    art_goal: u32,
    // Scratch.
    cost: Vec<u32>,
    hmax: Vec<u32>,
    ops: Vec<OpState>,
    zone: Vec<u8>,
    queue: BucketQueue,
    stack: Vec<u32>,
    cut: Vec<u32>,
    init: Vec<u32>,
    /// Per round: the operators each fact supports, ascending (offsets per fact, then ids),
    /// so that the cut's search visits only supported operators.
    supported_start: Vec<u32>,
    supported: Vec<u32>,
}

impl LmCut {
    pub fn new(task: &Task) -> LmCut {
        let nf = task.num_facts();
        let art_pre = nf as u32;
        let art_goal = nf as u32 + 1;
        let mut pre: Vec<Vec<u32>> = Vec::with_capacity(task.num_operators() + 1);
        let mut add: Vec<Vec<u32>> = Vec::with_capacity(task.num_operators() + 1);
        let mut base_cost: Vec<u32> = task.operators.iter().map(|o| o.cost).collect();
        let split = task.split_conditional();
        let (relaxed, owner): (&Task, Vec<u32>) = match &split {
            Some((t, parent)) => (t, parent.iter().map(|p| p.get()).collect()),
            None => (task, (0..task.num_operators() as u32).collect()),
        };
        let mut owner = owner;
        owner.push(task.num_operators() as u32);
        for o in &relaxed.operators {
            pre.push(if o.pre.is_empty() {
                vec![art_pre]
            } else {
                o.pre.iter().map(|f| f.get()).collect()
            });
            add.push(o.add.iter().map(|f| f.get()).collect());
        }
        pre.push(if task.goal.is_empty() {
            vec![art_pre]
        } else {
            task.goal.iter().map(|f| f.get()).collect()
        });
        add.push(vec![art_goal]);
        base_cost.push(0);
        let nfa = nf + 2;
        let pre = Csr::from_lists(pre.iter().map(Vec::as_slice));
        let add = Csr::from_lists(add.iter().map(Vec::as_slice));
        let pre_of = Csr::inverse(&pre, nfa);
        let achievers = Csr::inverse(&add, nfa);
        let no = pre.len();
        let owners = Csr::from_lists(owner.iter().map(std::slice::from_ref));
        let ops_of_owner = Csr::inverse(&owners, base_cost.len());
        let num_pre = (0..no).map(|op| pre.get(op).len() as u32).collect();
        LmCut {
            num_facts: nf,
            pre,
            add,
            cost: vec![0; base_cost.len()],
            owner,
            base_cost,
            pre_of,
            achievers,
            num_pre,
            art_pre,
            art_goal,
            hmax: vec![INF; nfa],
            ops: vec![
                OpState {
                    supporter: NONE,
                    supp_cost: INF,
                    unsat: 0
                };
                no
            ],
            ops_of_owner,
            zone: vec![UNREACHED; nfa],
            queue: BucketQueue::new(),
            stack: Vec::new(),
            cut: Vec::new(),
            init: Vec::new(),
            supported_start: vec![0; nfa + 1],
            supported: vec![0; no],
        }
    }

    fn state_facts(&self, state: &[u64], out: &mut Vec<u32>) {
        out.clear();
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = (w as u32) * 64 + bits.trailing_zeros();
                bits &= bits - 1;
                if (f as usize) < self.num_facts {
                    out.push(f);
                }
            }
        }
        out.push(self.art_pre);
    }

    /// Lowers the h_max of `op`'s effects to what `op` now offers (its supporter's h_max plus
    /// its cost), queueing each lowered fact.
    #[inline]
    fn relax_effects(&mut self, op: usize) {
        let target = self.ops[op]
            .supp_cost
            .saturating_add(self.cost[self.owner[op] as usize]);
        for &e in self.add.get(op) {
            let h = &mut self.hmax[e as usize];
            if target < *h {
                *h = target;
                self.queue.push(target, e);
            }
        }
    }

    /// h_max under the current costs from scratch, recording each operator's supporter (a
    /// precondition with maximal h_max) and that supporter's h_max.
    fn hmax_exploration(&mut self, init: &[u32]) {
        self.hmax.fill(INF);
        for (s, &n) in self.ops.iter_mut().zip(&self.num_pre) {
            *s = OpState {
                supporter: NONE,
                supp_cost: INF,
                unsat: n,
            };
        }
        self.queue.clear();
        for &f in init {
            self.hmax[f as usize] = 0;
            self.queue.push(0, f);
        }
        while let Some((c, f)) = self.queue.pop() {
            if c > self.hmax[f as usize] {
                continue;
            }
            let (a, b) = (
                self.pre_of.start[f as usize] as usize,
                self.pre_of.start[f as usize + 1] as usize,
            );
            for k in a..b {
                let op = self.pre_of.items[k] as usize;
                let s = &mut self.ops[op];
                s.unsat -= 1;
                if s.unsat == 0 {
                    // Popped in nondecreasing order, so f has the maximal h_max.
                    s.supporter = f;
                    s.supp_cost = c;
                    self.relax_effects(op);
                }
            }
        }
    }

    /// h_max again after the costs of the operators of `owners` went down (Fast Downward's
    /// `first_exploration_incremental`): h_max values only fall, so only the effects of those
    /// operators and whatever their lowered values support are visited.
    fn hmax_incremental(&mut self, owners: &[u32]) {
        self.queue.clear();
        for &o in owners {
            let (a, b) = (
                self.ops_of_owner.start[o as usize] as usize,
                self.ops_of_owner.start[o as usize + 1] as usize,
            );
            for k in a..b {
                let op = self.ops_of_owner.items[k] as usize;
                if self.ops[op].supporter != NONE {
                    self.relax_effects(op);
                }
            }
        }
        while let Some((c, f)) = self.queue.pop() {
            if c > self.hmax[f as usize] {
                continue;
            }
            let (a, b) = (
                self.pre_of.start[f as usize] as usize,
                self.pre_of.start[f as usize + 1] as usize,
            );
            for k in a..b {
                let op = self.pre_of.items[k] as usize;
                let s = self.ops[op];
                if s.supporter != f || s.supp_cost <= c {
                    continue;
                }
                // The supporter got cheaper: the maximum over the preconditions again.
                let (mut best, mut best_cost) = (f, c);
                for &p in self.pre.get(op) {
                    let h = self.hmax[p as usize];
                    if h > best_cost {
                        best = p;
                        best_cost = h;
                    }
                }
                self.ops[op].supporter = best;
                self.ops[op].supp_cost = best_cost;
                if best_cost < s.supp_cost {
                    self.relax_effects(op);
                }
            }
        }
    }

    fn mark_goal_zone(&mut self) {
        self.stack.clear();
        self.stack.push(self.art_goal);
        while let Some(f) = self.stack.pop() {
            if self.zone[f as usize] == GOAL {
                continue;
            }
            self.zone[f as usize] = GOAL;
            for &op in self.achievers.get(f as usize) {
                let s = self.ops[op as usize].supporter;
                if self.cost[self.owner[op as usize] as usize] == 0 && s != NONE {
                    self.stack.push(s);
                }
            }
        }
    }

    /// Groups the reached operators by supporter (a counting sort, ascending ids).
    fn index_supported(&mut self) {
        let start = &mut self.supported_start;
        start.fill(0);
        for s in &self.ops {
            if s.supporter != NONE {
                start[s.supporter as usize + 1] += 1;
            }
        }
        for i in 1..start.len() {
            start[i] += start[i - 1];
        }
        for (op, s) in self.ops.iter().enumerate() {
            if s.supporter != NONE {
                let slot = &mut start[s.supporter as usize];
                self.supported[*slot as usize] = op as u32;
                *slot += 1;
            }
        }
        // The fill moved each start to the next fact's: shift back.
        for i in (1..start.len()).rev() {
            start[i] = start[i - 1];
        }
        start[0] = 0;
    }

    fn find_cut(&mut self, init: &[u32]) {
        self.index_supported();
        self.cut.clear();
        self.stack.clear();
        for &f in init {
            if self.zone[f as usize] != GOAL {
                self.zone[f as usize] = BEFORE_GOAL;
                self.stack.push(f);
            }
        }
        while let Some(f) = self.stack.pop() {
            let (a, b) = (
                self.supported_start[f as usize] as usize,
                self.supported_start[f as usize + 1] as usize,
            );
            for k in a..b {
                let op = self.supported[k];
                let effects = self.add.get(op as usize);
                if effects.iter().any(|&e| self.zone[e as usize] == GOAL) {
                    self.cut.push(op);
                } else {
                    for &e in effects {
                        let z = &mut self.zone[e as usize];
                        if *z != BEFORE_GOAL {
                            *z = BEFORE_GOAL;
                            self.stack.push(e);
                        }
                    }
                }
            }
        }
    }

    /// Test support: h_max and the supporters agree with a fresh exploration under the
    /// current costs (the incremental update's invariant).
    #[cfg(test)]
    fn check_hmax(&mut self, init: &[u32]) {
        let hmax = self.hmax.clone();
        let ops = self.ops.clone();
        self.hmax_exploration(init);
        assert_eq!(
            hmax, self.hmax,
            "incremental h_max differs from a fresh one"
        );
        for (op, (old, new)) in ops.iter().zip(&self.ops).enumerate() {
            assert_eq!(old.supp_cost, new.supp_cost, "supporter costs differ");
            if old.supporter != NONE {
                assert_eq!(
                    self.hmax[old.supporter as usize], old.supp_cost,
                    "supporter not maximal"
                );
                assert!(
                    self.pre.get(op).contains(&old.supporter),
                    "supporter not a precondition"
                );
            }
        }
        // Keep the incremental supporters: the cut that follows must be the one they give.
        self.ops = ops;
    }
}

impl Heuristic for LmCut {
    fn name(&self) -> &'static str {
        HeuristicKind::LmCut.name()
    }

    fn admissible(&self) -> bool {
        true
    }

    fn evaluate(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> Option<u32> {
        if let Some(p) = preferred {
            p.clear();
        }
        self.cost.copy_from_slice(&self.base_cost);
        let mut init = std::mem::take(&mut self.init);
        self.state_facts(state, &mut init);
        self.hmax_exploration(&init);
        if self.hmax[self.art_goal as usize] == INF {
            self.init = init;
            return None;
        }
        let mut h: u32 = 0;
        while self.hmax[self.art_goal as usize] != 0 {
            for (z, &hm) in self.zone.iter_mut().zip(&self.hmax) {
                *z = if hm == INF { UNREACHED } else { REACHED };
            }
            self.mark_goal_zone();
            self.find_cut(&init);
            for op in &mut self.cut {
                *op = self.owner[*op as usize];
            }
            self.cut.sort_unstable();
            self.cut.dedup();
            let Some(min) = self.cut.iter().map(|&o| self.cost[o as usize]).min() else {
                break; // cannot happen with a finite positive h_max; stay safe
            };
            if min == 0 {
                break;
            }
            for &o in &self.cut {
                self.cost[o as usize] -= min;
            }
            h = h.saturating_add(min);
            let cut = std::mem::take(&mut self.cut);
            self.hmax_incremental(&cut);
            self.cut = cut;
            #[cfg(test)]
            self.check_hmax(&init);
        }
        self.init = init;
        Some(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{is_goal, pack, successor_into, words_for};
    use crate::task::{CondEffect, Fact, FactId, Operator};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeMap;

    /// A random task over at most 7 facts, with costs 0..=4 and some conditional effects.
    fn random_task(seed: u64) -> Task {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let nf = rng.random_range(2..=7);
        let facts = |rng: &mut ChaCha8Rng, p: f64| -> Vec<FactId> {
            (0..nf)
                .filter(|_| rng.random_bool(p))
                .map(FactId::from_index)
                .collect()
        };
        let mut operators = Vec::new();
        for _ in 0..rng.random_range(1..=8) {
            let pre = facts(&mut rng, 0.3);
            let add = facts(&mut rng, 0.3);
            let del: Vec<FactId> = facts(&mut rng, 0.3)
                .into_iter()
                .filter(|f| !add.contains(f))
                .collect();
            let cond = if rng.random_bool(0.3) {
                let add = facts(&mut rng, 0.2);
                vec![CondEffect {
                    cond: facts(&mut rng, 0.3),
                    del: Vec::new(),
                    add,
                }]
            } else {
                Vec::new()
            };
            operators.push(Operator {
                action: 0,
                args: Vec::new(),
                pre,
                add,
                del,
                cost: rng.random_range(0..=4),
                cond,
                complements: Vec::new(),
            });
        }
        Task {
            predicate_names: vec!["p".into()],
            object_names: (0..nf).map(|i| format!("o{i}")).collect(),
            action_names: vec!["a".into()],
            facts: (0..nf)
                .map(|i| Fact {
                    predicate: 0,
                    args: vec![i as u32],
                    negated: false,
                })
                .collect(),
            operators,
            init: facts(&mut rng, 0.4),
            goal: facts(&mut rng, 0.4),
            metric: true,
            axioms: Default::default(),
        }
    }

    /// h* of every reachable state: the explicit state space, then the cheapest goal cost
    /// from each by value iteration (Bellman-Ford; at most 128 states here).
    fn optimal_costs(task: &Task) -> BTreeMap<Vec<u64>, Option<u64>> {
        let words = words_for(task.num_facts());
        let init = pack(&task.init, words);
        let mut states = vec![init.clone()];
        let mut index = BTreeMap::from([(init, 0usize)]);
        let mut edges: Vec<Vec<(usize, u64)>> = Vec::new();
        let mut next = Vec::new();
        let mut i = 0;
        while i < states.len() {
            let s = states[i].clone();
            let mut out = Vec::new();
            for op in task.op_ids() {
                if task.applicable(op, |f| crate::state::test(&s, f)) {
                    successor_into(task, &s, op, &mut next);
                    let j = *index.entry(next.clone()).or_insert_with(|| {
                        states.push(next.clone());
                        states.len() - 1
                    });
                    out.push((j, u64::from(task.operators[op.index()].cost)));
                }
            }
            edges.push(out);
            i += 1;
        }
        let mut h: Vec<Option<u64>> = states
            .iter()
            .map(|s| is_goal(task, s).then_some(0))
            .collect();
        loop {
            let mut changed = false;
            for (i, out) in edges.iter().enumerate() {
                for &(j, c) in out {
                    if let Some(hj) = h[j] {
                        if h[i].is_none_or(|hi| hj + c < hi) {
                            h[i] = Some(hj + c);
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        states.into_iter().zip(h).collect()
    }

    #[test]
    fn lmcut_is_admissible_and_its_incremental_hmax_exact_on_random_tasks() {
        let mut informative = 0;
        for seed in 0..600 {
            let task = random_task(seed);
            let mut lmcut = LmCut::new(&task);
            // `evaluate` checks after every cut that the incremental h_max equals a fresh one.
            for (state, hstar) in optimal_costs(&task) {
                let h = lmcut.evaluate(&state, None);
                match (h, hstar) {
                    (Some(h), Some(hstar)) => {
                        assert!(u64::from(h) <= hstar, "seed {seed}: h {h} > h* {hstar}");
                        if h >= 2 {
                            informative += 1; // usually several cuts: the incremental update ran
                        }
                    }
                    (None, Some(hstar)) => panic!("seed {seed}: dead end claimed, h* {hstar}"),
                    (_, None) => {}
                }
            }
        }
        // The property proves little if LM-cut were mostly 0 or 1.
        assert!(informative > 200, "only {informative} states with h >= 2");
    }
}
