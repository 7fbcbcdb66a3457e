//! Fact landmarks of the initial state and LAMA's path-dependent landmark-count heuristic h_LM.
//!
//! Landmarks come from backchaining propagation over the relaxed planning graph (Zhu & Givan;
//! Keyder, Richter & Helmert): `LM(f) = {f}` for initial facts, otherwise
//! `LM(f) = {f} ∪ ⋂_{a adds f} ⋃_{p ∈ pre(a)} LM(p)` over relaxed-reachable `a`, as a greatest
//! fixpoint. The landmarks of the task are the union of `LM(g)` over goal facts. Orderings are
//! necessary ones: `l → l'` when every achiever of `l'` needs `l` (so `l` must hold right before
//! `l'` is first achieved).
//!
//! Status is path-dependent as in LAMA: a state's *reached* set is its parent's plus the
//! landmarks true in it (intersected over all paths seen). A reached landmark is *needed again*
//! when it is false and it is a goal or ordered before a landmark not yet reached.
//! `h_LM = |not reached| + |needed again|`, 0 exactly at goal states.

use crate::state::{is_goal, test};
use crate::task::{FactId, OpId, Task};

/// The landmark set and orderings of a task, computed from its initial state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Landmarks {
    /// Landmark facts, ascending.
    pub facts: Vec<FactId>,
    /// Whether landmark `i` is a goal fact.
    pub is_goal: Vec<bool>,
    /// Necessary orderings: `before[i]` lists landmarks `j` (indices, ascending) that must hold
    /// immediately before landmark `i` is first achieved.
    pub before: Vec<Vec<usize>>,
    /// `LM(g)` per goal fact, in `task.goal` order (landmark facts, ascending), for inspection.
    pub goal_landmarks: Vec<Vec<FactId>>,
}

/// Sorted union of two ascending lists.
fn union(a: &[FactId], b: &[FactId], out: &mut Vec<FactId>) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
}

/// Sorted intersection of two ascending lists.
fn intersect(a: &[FactId], b: &[FactId]) -> Vec<FactId> {
    let mut out = Vec::with_capacity(a.len().min(b.len()));
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out
}

impl Landmarks {
    /// Computes landmarks and orderings of `task` from its initial state.
    pub fn compute(task: &Task) -> Landmarks {
        let nf = task.num_facts();
        let no = task.num_operators();
        let mut consumers: Vec<Vec<OpId>> = vec![Vec::new(); nf];
        for (i, o) in task.operators.iter().enumerate() {
            for &p in &o.pre {
                consumers[p.index()].push(OpId::from_index(i));
            }
        }
        let mut is_init = vec![false; nf];
        for &f in &task.init {
            is_init[f.index()] = true;
        }
        // `None` = not (yet) relaxed-reachable, the top of the lattice.
        let mut lm: Vec<Option<Vec<FactId>>> = vec![None; nf];
        let mut unsat: Vec<u32> = task.operators.iter().map(|o| o.pre.len() as u32).collect();
        let mut op_queue = std::collections::VecDeque::new();
        let mut op_queued = vec![false; no];
        for &f in &task.init {
            lm[f.index()] = Some(vec![f]);
        }
        for (i, o) in task.operators.iter().enumerate() {
            for &p in &o.pre {
                if is_init[p.index()] {
                    unsat[i] -= 1;
                }
            }
            if unsat[i] == 0 {
                op_queue.push_back(OpId::from_index(i));
                op_queued[i] = true;
            }
        }
        let mut acc = Vec::new();
        let mut tmp = Vec::new();
        // FIFO worklist of operators whose precondition landmarks changed; sets only shrink
        // once defined, so this terminates.
        while let Some(op) = op_queue.pop_front() {
            op_queued[op.index()] = false;
            let o = &task.operators[op.index()];
            acc.clear();
            for &p in &o.pre {
                let Some(set) = lm[p.index()].as_ref() else {
                    unreachable!("operators are queued only once all preconditions are reached")
                };
                union(&acc, set, &mut tmp);
                std::mem::swap(&mut acc, &mut tmp);
            }
            for &f in &o.add {
                if is_init[f.index()] {
                    continue;
                }
                union(&acc, &[f], &mut tmp);
                let (changed, newly) = match lm[f.index()].as_mut() {
                    None => {
                        lm[f.index()] = Some(tmp.clone());
                        (true, true)
                    }
                    Some(old) => {
                        let next = intersect(old, &tmp);
                        let changed = next.len() != old.len();
                        *old = next;
                        (changed, false)
                    }
                };
                if !changed {
                    continue;
                }
                for &c in &consumers[f.index()] {
                    if newly {
                        unsat[c.index()] -= 1;
                    }
                    if unsat[c.index()] == 0 && !op_queued[c.index()] {
                        op_queued[c.index()] = true;
                        op_queue.push_back(c);
                    }
                }
            }
        }
        let mut goal_landmarks = Vec::new();
        let mut facts: Vec<FactId> = Vec::new();
        for &g in &task.goal {
            let set = lm[g.index()].clone().unwrap_or_else(|| vec![g]);
            union(&facts, &set, &mut tmp);
            std::mem::swap(&mut facts, &mut tmp);
            goal_landmarks.push(set);
        }
        let mut index = vec![usize::MAX; nf];
        for (i, &f) in facts.iter().enumerate() {
            index[f.index()] = i;
        }
        let mut is_goal = vec![false; facts.len()];
        for &g in &task.goal {
            is_goal[index[g.index()]] = true;
        }
        // Shared preconditions of all reachable achievers, restricted to landmarks.
        let mut shared: Vec<Option<Vec<FactId>>> = vec![None; facts.len()];
        for (i, o) in task.operators.iter().enumerate() {
            if unsat[i] != 0 {
                continue;
            }
            for &f in &o.add {
                let li = index[f.index()];
                if li == usize::MAX || is_init[f.index()] {
                    continue;
                }
                let pre: Vec<FactId> = o
                    .pre
                    .iter()
                    .copied()
                    .filter(|&p| index[p.index()] != usize::MAX && p != f)
                    .collect();
                shared[li] = Some(match shared[li].take() {
                    None => pre,
                    Some(s) => intersect(&s, &pre),
                });
            }
        }
        let before = shared
            .into_iter()
            .map(|s| {
                s.unwrap_or_default()
                    .into_iter()
                    .map(|p| index[p.index()])
                    .collect()
            })
            .collect();
        Landmarks {
            facts,
            is_goal,
            before,
            goal_landmarks,
        }
    }

    pub fn len(&self) -> usize {
        self.facts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.facts.is_empty()
    }
}

/// LAMA's landmark-count heuristic with per-state reached sets, keyed by the search's
/// `StateId`s (one bitset of `⌈|L|/64⌉` words per state, in an arena).
pub struct LandmarkCount<'t> {
    task: &'t Task,
    landmarks: Landmarks,
    /// Landmark indices added by each operator (for preferred operators).
    op_adds: Vec<Vec<usize>>,
    /// For each landmark, the landmarks it is ordered before (inverse of `before`).
    after: Vec<Vec<usize>>,
    words: usize,
    reached: Vec<u64>,
    scratch: Vec<u64>,
    needed: Vec<bool>,
}

impl<'t> LandmarkCount<'t> {
    pub fn new(task: &'t Task) -> LandmarkCount<'t> {
        let landmarks = Landmarks::compute(task);
        let mut index = vec![usize::MAX; task.num_facts()];
        for (i, &f) in landmarks.facts.iter().enumerate() {
            index[f.index()] = i;
        }
        let op_adds = task
            .operators
            .iter()
            .map(|o| {
                o.add
                    .iter()
                    .map(|&f| index[f.index()])
                    .filter(|&i| i != usize::MAX)
                    .collect()
            })
            .collect();
        let mut after = vec![Vec::new(); landmarks.len()];
        for (i, b) in landmarks.before.iter().enumerate() {
            for &j in b {
                after[j].push(i);
            }
        }
        let words = landmarks.len().div_ceil(64).max(1);
        LandmarkCount {
            task,
            needed: vec![false; landmarks.len()],
            landmarks,
            op_adds,
            after,
            words,
            reached: Vec::new(),
            scratch: vec![0; words],
        }
    }

    pub fn landmarks(&self) -> &Landmarks {
        &self.landmarks
    }

    /// Approximate heap bytes of the per-state status.
    pub fn bytes(&self) -> usize {
        self.reached.capacity() * 8
    }

    fn status_of(&self, sid: u32) -> &[u64] {
        let s = sid as usize * self.words;
        &self.reached[s..s + self.words]
    }

    /// Landmarks true in `state` or reached at `parent` (none for the initial state).
    fn progress(&mut self, parent: Option<u32>, state: &[u64]) {
        match parent {
            Some(p) => {
                let s = p as usize * self.words;
                self.scratch
                    .copy_from_slice(&self.reached[s..s + self.words]);
            }
            None => self.scratch.fill(0),
        }
        for (i, &f) in self.landmarks.facts.iter().enumerate() {
            if test(state, f) {
                self.scratch[i >> 6] |= 1 << (i & 63);
            }
        }
    }

    /// Records the status of a newly registered state `sid` (ids must arrive densely, in
    /// order: 0 for the initial state with `parent = None`).
    pub fn record_new(&mut self, sid: u32, parent: Option<u32>, state: &[u64]) {
        self.progress(parent, state);
        let end = (sid as usize + 1) * self.words;
        if self.reached.len() < end {
            self.reached.resize(end, 0);
        }
        let s = sid as usize * self.words;
        self.reached[s..end].copy_from_slice(&self.scratch);
    }

    /// A further path to the already recorded `sid` via `parent`: keeps only landmarks reached
    /// on every path.
    pub fn record_revisit(&mut self, sid: u32, parent: u32, state: &[u64]) {
        self.progress(Some(parent), state);
        let s = sid as usize * self.words;
        for (r, &n) in self.reached[s..s + self.words]
            .iter_mut()
            .zip(&self.scratch)
        {
            *r &= n;
        }
    }

    /// h_LM of recorded state `sid`; with `preferred`, fills it with the operators of
    /// `applicable` that add a landmark not reached or needed again (ascending).
    pub fn evaluate(
        &mut self,
        sid: u32,
        state: &[u64],
        applicable: &[OpId],
        preferred: Option<&mut Vec<OpId>>,
    ) -> u32 {
        if let Some(p) = preferred.as_deref() {
            debug_assert!(p.is_empty() || p.windows(2).all(|w| w[0] < w[1]));
        }
        let mut pref = preferred;
        if let Some(p) = pref.as_deref_mut() {
            p.clear();
        }
        if is_goal(self.task, state) {
            return 0;
        }
        let reached = self.status_of(sid).to_vec();
        let is_reached = |i: usize| (reached[i >> 6] >> (i & 63)) & 1 == 1;
        let mut h = 0u32;
        for i in 0..self.landmarks.len() {
            let need = if !is_reached(i) {
                true
            } else if test(state, self.landmarks.facts[i]) {
                false
            } else {
                self.landmarks.is_goal[i] || self.after[i].iter().any(|&j| !is_reached(j))
            };
            self.needed[i] = need;
            h += u32::from(need);
        }
        if let Some(p) = pref {
            for &op in applicable {
                if self.op_adds[op.index()].iter().any(|&i| self.needed[i]) {
                    p.push(op);
                }
            }
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::{ground, Grounded};

    const DOMAIN: &str = include_str!("../../tests/fixtures/blocks-domain.pddl");

    fn task(problem: &str) -> Task {
        let d = pddl::parse_domain(DOMAIN, "blocks-domain.pddl").expect("fixture parses");
        let p = pddl::parse_problem(problem, "p.pddl").expect("problem parses");
        match ground(&d, &p).expect("grounds") {
            Grounded::Task(t) => t,
            Grounded::Unsolvable(e) => panic!("fixture unsolvable: {e}"),
        }
    }

    fn names(t: &Task, facts: &[FactId]) -> Vec<String> {
        let mut v: Vec<String> = facts.iter().map(|&f| t.fact_name(f)).collect();
        v.sort();
        v
    }

    const SUSSMAN: &str = include_str!("../../tests/fixtures/blocks-problem.pddl");

    #[test]
    fn sussman_landmarks_are_the_expected_facts() {
        let t = task(SUSSMAN);
        let lms = Landmarks::compute(&t);
        // C on A, B on table; goal (on a b) (on b c). Every plan must hold a and b, clear c
        // (already true), clear a (after unstacking c) and thus hold c first.
        let got = names(&t, &lms.facts);
        for must in [
            "(on a b)",
            "(on b c)",
            "(holding a)",
            "(holding b)",
            "(clear a)",
            "(clear b)",
            "(clear c)",
            "(handempty)",
            "(on c a)",
            "(ontable a)",
            "(ontable b)",
        ] {
            assert!(
                got.contains(&must.to_string()),
                "{must} missing from {got:?}"
            );
        }
        // Not landmarks: c may go on the table or onto b (before b moves)... (on c b) is avoidable.
        assert!(!got.contains(&"(on c b)".to_string()), "{got:?}");
        assert!(!got.contains(&"(ontable c)".to_string()), "{got:?}");
        assert_eq!(got.len(), 11, "{got:?}");
        // holding a is ordered before on a b.
        let idx = |n: &str| {
            lms.facts
                .iter()
                .position(|&f| t.fact_name(f) == n)
                .expect("landmark")
        };
        assert!(lms.before[idx("(on a b)")].contains(&idx("(holding a)")));
        assert!(lms.before[idx("(on a b)")].contains(&idx("(clear b)")));
        assert!(lms.is_goal[idx("(on b c)")]);
        assert!(!lms.is_goal[idx("(holding a)")]);
    }

    /// Every landmark holds at some point of every plan: check on all plans of a small task
    /// by breadth-first enumeration of bounded-length action sequences.
    #[test]
    fn landmarks_hold_on_every_short_plan() {
        let t = task(SUSSMAN);
        let lms = Landmarks::compute(&t);
        let words = crate::state::words_for(t.num_facts());
        let init = crate::state::pack(&t.init, words);
        // (state, landmarks seen) frontier up to depth 8 (optimal is 6).
        let mut frontier = vec![(init.clone(), lm_seen(&lms, &init, vec![false; lms.len()]))];
        let mut plans = 0;
        for _ in 0..8 {
            let mut next = Vec::new();
            for (s, seen) in &frontier {
                for op in t.op_ids() {
                    if !t.applicable(op, |f| test(s, f)) {
                        continue;
                    }
                    let mut succ = Vec::new();
                    crate::state::apply_into(s, &t.operators[op.index()], &mut succ);
                    let seen = lm_seen(&lms, &succ, seen.clone());
                    if is_goal(&t, &succ) {
                        plans += 1;
                        assert!(seen.iter().all(|&b| b), "a plan misses a landmark");
                    }
                    next.push((succ, seen));
                }
            }
            frontier = next;
        }
        assert!(plans > 0);
    }

    fn lm_seen(lms: &Landmarks, s: &[u64], mut seen: Vec<bool>) -> Vec<bool> {
        for (i, &f) in lms.facts.iter().enumerate() {
            seen[i] |= test(s, f);
        }
        seen
    }

    #[test]
    fn h_lm_is_zero_exactly_at_goal_states_and_path_dependent() {
        let t = task(SUSSMAN);
        let mut h = LandmarkCount::new(&t);
        let words = crate::state::words_for(t.num_facts());
        let init = crate::state::pack(&t.init, words);
        h.record_new(0, None, &init);
        let n = h.landmarks().len() as u32;
        let true_init = h
            .landmarks()
            .facts
            .iter()
            .filter(|&&f| test(&init, f))
            .count() as u32;
        // Initially: landmarks false in init are unreached; none needed again yet except
        // those ordered before unreached ones and false (none: reached = true here).
        assert_eq!(h.evaluate(0, &init, &[], None), n - true_init);
        // Follow an optimal plan: unstack c a, put-down c, pick-up b, stack b c, pick-up a,
        // stack a b. h never 0 before the end, 0 at the goal.
        let plan = [
            "(unstack c a)",
            "(put-down c)",
            "(pick-up b)",
            "(stack b c)",
            "(pick-up a)",
            "(stack a b)",
        ];
        let mut s = init.clone();
        let mut prev_h = h.evaluate(0, &init, &[], None);
        for (k, name) in plan.iter().enumerate() {
            let op = t
                .op_ids()
                .find(|&o| t.operator_name(o) == *name)
                .expect("operator exists");
            let mut succ = Vec::new();
            crate::state::apply_into(&s, &t.operators[op.index()], &mut succ);
            let sid = k as u32 + 1;
            h.record_new(sid, Some(sid - 1), &succ);
            let hv = h.evaluate(sid, &succ, &[], None);
            assert_eq!(hv == 0, is_goal(&t, &succ), "step {k}: h = {hv}");
            assert!(hv <= prev_h + 1, "step {k}");
            prev_h = hv;
            s = succ;
        }
        assert_eq!(prev_h, 0);
        // Path dependence: the state after (unstack c a) (put-down c) recorded without history
        // counts (on c a), true initially and false now, as not reached.
        let op = t
            .op_ids()
            .find(|&o| t.operator_name(o) == "(unstack c a)")
            .expect("operator");
        let mut after_unstack = Vec::new();
        crate::state::apply_into(&init, &t.operators[op.index()], &mut after_unstack);
        let op = t
            .op_ids()
            .find(|&o| t.operator_name(o) == "(put-down c)")
            .expect("operator");
        let mut after_putdown = Vec::new();
        crate::state::apply_into(&after_unstack, &t.operators[op.index()], &mut after_putdown);
        // State 2 above is after_putdown reached from init; a record without a parent status
        // has one more landmark to reach.
        h.record_new(7, None, &after_putdown);
        let via_path = h.evaluate(2, &after_putdown, &[], None);
        let jumped = h.evaluate(7, &after_putdown, &[], None);
        assert_eq!(jumped, via_path + 1);
        // Intersection over paths: revisiting state 2 from that status forgets (on c a).
        h.record_revisit(2, 7, &after_putdown);
        assert_eq!(h.evaluate(2, &after_putdown, &[], None), jumped);
    }

    #[test]
    fn preferred_operators_achieve_needed_landmarks() {
        let t = task(SUSSMAN);
        let mut h = LandmarkCount::new(&t);
        let words = crate::state::words_for(t.num_facts());
        let init = crate::state::pack(&t.init, words);
        h.record_new(0, None, &init);
        let applicable: Vec<OpId> = t
            .op_ids()
            .filter(|&o| t.applicable(o, |f| test(&init, f)))
            .collect();
        let mut pref = Vec::new();
        h.evaluate(0, &init, &applicable, Some(&mut pref));
        let names: Vec<String> = pref.iter().map(|&o| t.operator_name(o)).collect();
        // unstack c a (holding c, clear a) and pick-up b (holding b) are useful; nothing else
        // is applicable but both are.
        assert!(names.contains(&"(unstack c a)".to_string()), "{names:?}");
        assert!(names.contains(&"(pick-up b)".to_string()), "{names:?}");
    }
}
