//! Delete-relaxation heuristics h_add, h_max and h_FF (relaxed plan from h_add best
//! supporters, as in Fast Downward's `ff`), plus blind search's heuristic. Conditional
//! effects are relaxed as Fast Downward does: each is an operator of its own with the effect's
//! condition added to the precondition (`Task::split_conditional`); preferred operators and
//! the relaxed plan's cost are the task's operators, each counted once.

use super::{Heuristic, HeuristicKind};
use crate::state::{is_goal, test};
use std::borrow::Cow;

use crate::task::{FactId, OpId, Task};

const INF: u32 = u32::MAX;
const NONE: OpId = OpId::new(u32::MAX);
const MAX_COST: u32 = 1 << 20;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelaxedKind {
    Add,
    Max,
    Ff,
}

#[derive(Clone, Copy, Default)]
struct OpProgress {
    unsat: u32,
    cost: u32,
}

/// Shared delete-relaxation structure: preconditions as CSR, per-fact consumers.
pub struct RelaxedHeuristic<'t> {
    /// The relaxed operators: the task's own, or split at conditional effects.
    task: Cow<'t, Task>,
    /// Per relaxed operator, the task's operator it comes from (empty: the same ids).
    parent: Vec<OpId>,
    /// The task as given: helpful actions look at its operators.
    original: &'t Task,
    /// Per task operator: the stamp of the relaxed plan that last counted it.
    counted: Vec<u32>,
    kind: RelaxedKind,
    /// CSR: operators with fact f as precondition.
    pre_of_start: Vec<u32>,
    pre_of: Vec<OpId>,
    pre_count: Vec<u32>,
    no_pre_ops: Vec<OpId>,
    /// CSR per relaxed operator: its add effects and its preconditions, in one array each.
    /// The exploration touches every reached operator's effects once per evaluation; read
    /// from each `Operator` (its own heap vectors) that costs a cache miss per operator on
    /// tasks of thousands of operators, most of an evaluation's time.
    add_start: Vec<u32>,
    adds: Vec<FactId>,
    pre_start: Vec<u32>,
    pres: Vec<FactId>,
    // Per-evaluation scratch.
    fact_cost: Vec<u32>,
    supporter: Vec<OpId>,
    /// Per relaxed operator: its preconditions not yet reached and its cost so far, side by
    /// side (one cache line for both, touched together for every precondition reached).
    ops: Vec<OpProgress>,
    /// What reaching through each operator adds to a fact's cost: 1 (unit), its cost, or its
    /// cost + 1; 0 for axioms.
    weight: Vec<u32>,
    /// Bucket queue on integer costs (unit operator costs): bucket c holds facts at cost c.
    buckets: Vec<Vec<FactId>>,
    marked_fact: Vec<u32>,
    marked_op: Vec<u32>,
    stamp: u32,
    goal_flag: Vec<bool>,
    stack: Vec<FactId>,
}

impl<'t> RelaxedHeuristic<'t> {
    pub fn new(original: &'t Task, kind: RelaxedKind) -> RelaxedHeuristic<'t> {
        let (task, parent) = match original.split_conditional() {
            Some((t, parent)) => (Cow::Owned(t), parent),
            None => (Cow::Borrowed(original), Vec::new()),
        };
        let nf = task.num_facts();
        let no = task.num_operators();
        let mut count = vec![0u32; nf + 1];
        for o in &task.operators {
            for &p in &o.pre {
                count[p.index() + 1] += 1;
            }
        }
        for f in 0..nf {
            count[f + 1] += count[f];
        }
        let pre_of_start = count.clone();
        let mut fill = count;
        let mut pre_of = vec![OpId::new(0); pre_of_start[nf] as usize];
        for (i, o) in task.operators.iter().enumerate() {
            for &p in &o.pre {
                pre_of[fill[p.index()] as usize] = OpId::from_index(i);
                fill[p.index()] += 1;
            }
        }
        let flat = |lists: &mut dyn Iterator<Item = &Vec<FactId>>| {
            let mut start = vec![0u32];
            let mut items = Vec::new();
            for l in lists {
                items.extend_from_slice(l);
                start.push(items.len() as u32);
            }
            (start, items)
        };
        let (add_start, adds) = flat(&mut task.operators.iter().map(|o| &o.add));
        let (pre_start, pres) = flat(&mut task.operators.iter().map(|o| &o.pre));
        let mut goal_flag = vec![false; nf];
        for &g in &task.goal {
            goal_flag[g.index()] = true;
        }
        // Axioms (relaxed operators with no task operator behind them) are free.
        let origin = original.axiom_origin();
        let weight = (0..no)
            .map(|i| u32::from(parent.get(i) != Some(&origin)))
            .collect();
        RelaxedHeuristic {
            kind,
            pre_of_start,
            pre_of,
            pre_count: task.operators.iter().map(|o| o.pre.len() as u32).collect(),
            no_pre_ops: (0..no)
                .filter(|&i| task.operators[i].pre.is_empty())
                .map(OpId::from_index)
                .collect(),
            add_start,
            adds,
            pre_start,
            pres,
            fact_cost: vec![INF; nf],
            supporter: vec![NONE; nf],
            ops: vec![OpProgress::default(); no],
            weight,
            counted: vec![0; original.num_operators()],
            task,
            parent,
            original,
            buckets: Vec::new(),
            marked_fact: vec![0; nf],
            marked_op: vec![0; no],
            stamp: 0,
            goal_flag,
            stack: Vec::new(),
        }
    }

    /// The same heuristic over each operator's cost + 1 (LAMA's `plusone` costs: costs
    /// count, and zero-cost operators still cost a step).
    pub fn plus_one(task: &'t Task, kind: RelaxedKind) -> RelaxedHeuristic<'t> {
        RelaxedHeuristic::new(task, kind).reweighted(|cost| cost.saturating_add(1))
    }

    /// The same heuristic over the operators' own costs. h_max must be built so to be
    /// admissible: over unit costs it counts a zero-cost operator as a step, and so
    /// overestimates the cheapest plan of a task with free operators.
    pub fn with_operator_costs(task: &'t Task, kind: RelaxedKind) -> RelaxedHeuristic<'t> {
        RelaxedHeuristic::new(task, kind).reweighted(|cost| cost)
    }

    /// Each task operator's weight from its cost by `weight_of`; axioms stay free.
    fn reweighted(mut self, weight_of: impl Fn(u32) -> u32) -> RelaxedHeuristic<'t> {
        self.weight = self
            .task
            .operators
            .iter()
            .zip(self.weight.iter())
            .map(|(o, &w)| {
                if w == 0 {
                    0
                } else {
                    weight_of(o.cost).min(MAX_COST)
                }
            })
            .collect();
        self
    }

    #[inline]
    fn reach(&mut self, op: OpId, cost: u32) {
        // h_add sums can blow up on contrived tasks; capping keeps the bucket queue small and
        // the pop order monotone (capped values only lose precision, never soundness of h_max).
        let c = cost.saturating_add(self.weight[op.index()]).min(MAX_COST);
        let (a, b) = (
            self.add_start[op.index()] as usize,
            self.add_start[op.index() + 1] as usize,
        );
        for k in a..b {
            let f = self.adds[k];
            if c < self.fact_cost[f.index()] {
                self.fact_cost[f.index()] = c;
                self.supporter[f.index()] = op;
                self.push(c, f);
            }
        }
    }

    #[inline]
    fn push(&mut self, c: u32, f: FactId) {
        let c = c as usize;
        if c >= self.buckets.len() {
            self.buckets.resize_with(c + 1, Vec::new);
        }
        self.buckets[c].push(f);
    }

    /// Relaxed exploration from `state`; returns false if some goal is relaxed-unreachable.
    fn explore(&mut self, state: &[u64]) -> bool {
        self.fact_cost.fill(INF);
        self.supporter.fill(NONE);
        for (o, &n) in self.ops.iter_mut().zip(&self.pre_count) {
            *o = OpProgress { unsat: n, cost: 0 };
        }
        for b in &mut self.buckets {
            b.clear();
        }
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = FactId::new((w as u32) * 64 + bits.trailing_zeros());
                bits &= bits - 1;
                if f.index() < self.fact_cost.len() {
                    self.fact_cost[f.index()] = 0;
                    self.push(0, f);
                }
            }
        }
        for i in 0..self.no_pre_ops.len() {
            let op = self.no_pre_ops[i];
            self.reach(op, 0);
        }
        let mut goals_left = self.task.goal.iter().filter(|&&g| !test(state, g)).count();
        if goals_left == 0 {
            return true;
        }
        // Each bucket is a stack: the fact reached last is explored first (Fast Downward's
        // bucket queue does the same). Costs do not depend on it, but best supporters, and
        // so h_FF's relaxed plans and preferred operators, do: the last-in order keeps a
        // relaxed plan on the chain it is building. Against first-in (release build,
        // lama-first's expansions): parking 59, 137 and 390 against 4,608, 10,329 and
        // 18,694; barman about 3x fewer; depot p03 3,272 against 174 and pegsol p02 1.7x
        // more (docs/benchmarks.md, "Fifth round"). A free operator (an axiom, or one of
        // cost 0 under `with_operator_costs`) pushes onto the bucket being read, to be
        // popped next.
        let mut cur = 0usize;
        while cur < self.buckets.len() {
            let Some(f) = self.buckets[cur].pop() else {
                cur += 1;
                continue;
            };
            let c = cur as u32;
            if c > self.fact_cost[f.index()] {
                continue;
            }
            // A goal reached through free axioms has cost 0 but was not in the state.
            if self.goal_flag[f.index()] && (c > 0 || !test(state, f)) {
                goals_left -= 1;
                if goals_left == 0 {
                    return true;
                }
            }
            let (a, b) = (
                self.pre_of_start[f.index()] as usize,
                self.pre_of_start[f.index() + 1] as usize,
            );
            for k in a..b {
                let op = self.pre_of[k];
                let o = &mut self.ops[op.index()];
                o.cost = match self.kind {
                    RelaxedKind::Max => o.cost.max(c),
                    _ => o.cost.saturating_add(c),
                };
                o.unsat -= 1;
                if o.unsat == 0 {
                    let cost = o.cost;
                    self.reach(op, cost);
                }
            }
        }
        false
    }

    fn relaxed_plan(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> u32 {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.marked_fact.fill(0);
            self.marked_op.fill(0);
            self.counted.fill(0);
            self.stamp = 1;
        }
        let stamp = self.stamp;
        let mut count: u32 = 0;
        self.stack.clear();
        self.stack.extend(self.task.goal.iter().copied());
        let mut pref = preferred;
        if let Some(p) = pref.as_deref_mut() {
            p.clear();
        }
        while let Some(f) = self.stack.pop() {
            if self.marked_fact[f.index()] == stamp || test(state, f) {
                continue;
            }
            self.marked_fact[f.index()] = stamp;
            let op = self.supporter[f.index()];
            if op == NONE || self.marked_op[op.index()] == stamp {
                continue;
            }
            self.marked_op[op.index()] = stamp;
            let task_op = self.parent.get(op.index()).copied().unwrap_or(op);
            let pre = &self.pres
                [self.pre_start[op.index()] as usize..self.pre_start[op.index() + 1] as usize];
            if task_op.index() >= self.original.num_operators() {
                // An axiom: free, and not an operator to prefer.
                self.stack.extend_from_slice(pre);
                continue;
            }
            // Several effects of one operator in the relaxed plan: it is applied once.
            if self.counted[task_op.index()] != stamp {
                self.counted[task_op.index()] = stamp;
                count = count.saturating_add(self.weight[op.index()]);
            }
            if let Some(p) = pref.as_deref_mut() {
                // Cost 0 means applicable, except through a free negated derived atom.
                if self.ops[op.index()].cost == 0
                    && self.original.applicable(task_op, |f| test(state, f))
                {
                    p.push(task_op);
                }
            }
            let pre = &self.pres
                [self.pre_start[op.index()] as usize..self.pre_start[op.index() + 1] as usize];
            self.stack.extend_from_slice(pre);
        }
        if let Some(p) = pref {
            p.sort_unstable();
            p.dedup();
        }
        count
    }
}

impl RelaxedHeuristic<'_> {
    /// FF's helpful actions for the state last evaluated with kind `Ff`: the operators of
    /// `applicable` that add a subgoal of the relaxed plan's first layer (a marked fact one
    /// step away). A superset of the preferred operators.
    pub fn helpful_actions(&self, applicable: &[OpId], out: &mut Vec<OpId>) {
        out.clear();
        let stamp = self.stamp;
        for &op in applicable {
            let o = &self.original.operators[op.index()];
            let adds_subgoal = o
                .add
                .iter()
                .chain(o.cond.iter().flat_map(|e| &e.add))
                .any(|&f| self.marked_fact[f.index()] == stamp && self.fact_cost[f.index()] == 1);
            if adds_subgoal {
                out.push(op);
            }
        }
    }
}

impl Heuristic for RelaxedHeuristic<'_> {
    fn name(&self) -> &'static str {
        match self.kind {
            RelaxedKind::Add => HeuristicKind::Add.name(),
            RelaxedKind::Max => HeuristicKind::Max.name(),
            RelaxedKind::Ff => HeuristicKind::Ff.name(),
        }
    }

    fn admissible(&self) -> bool {
        self.kind == RelaxedKind::Max
    }

    fn evaluate(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> Option<u32> {
        if !self.explore(state) {
            return None;
        }
        match self.kind {
            RelaxedKind::Ff => Some(self.relaxed_plan(state, preferred)),
            RelaxedKind::Add => {
                if let Some(p) = preferred {
                    p.clear();
                }
                Some(
                    self.task
                        .goal
                        .iter()
                        .fold(0u32, |s, &g| s.saturating_add(self.fact_cost[g.index()])),
                )
            }
            RelaxedKind::Max => {
                if let Some(p) = preferred {
                    p.clear();
                }
                Some(
                    self.task
                        .goal
                        .iter()
                        .map(|&g| self.fact_cost[g.index()])
                        .max()
                        .unwrap_or(0),
                )
            }
        }
    }
}

/// 0 on goal states, the cheapest operator's cost elsewhere: admissible.
pub struct Blind<'t> {
    task: &'t Task,
    min_cost: u32,
}

impl<'t> Blind<'t> {
    pub fn new(task: &'t Task) -> Blind<'t> {
        let min_cost = task.operators.iter().map(|o| o.cost).min().unwrap_or(1);
        Blind { task, min_cost }
    }
}

impl Heuristic for Blind<'_> {
    fn name(&self) -> &'static str {
        HeuristicKind::Blind.name()
    }
    fn admissible(&self) -> bool {
        true
    }
    fn evaluate(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> Option<u32> {
        if let Some(p) = preferred {
            p.clear();
        }
        Some(if is_goal(self.task, state) {
            0
        } else {
            self.min_cost
        })
    }
}
