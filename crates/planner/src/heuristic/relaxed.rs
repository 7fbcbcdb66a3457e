//! Delete-relaxation heuristics h_add, h_max and h_FF (relaxed plan from h_add best
//! supporters, as in Fast Downward's `ff`), plus blind search's heuristic.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::Heuristic;
use crate::state::{is_goal, test};
use crate::task::{FactId, OpId, Task};

const INF: u32 = u32::MAX;
const NONE: u32 = u32::MAX;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelaxedKind {
    Add,
    Max,
    Ff,
}

/// Shared delete-relaxation structure: preconditions as CSR, per-fact consumers.
pub struct RelaxedHeuristic<'t> {
    task: &'t Task,
    kind: RelaxedKind,
    /// CSR: operators with fact f as precondition.
    pre_of_start: Vec<u32>,
    pre_of: Vec<OpId>,
    pre_count: Vec<u32>,
    no_pre_ops: Vec<OpId>,
    // Per-evaluation scratch.
    fact_cost: Vec<u32>,
    supporter: Vec<OpId>,
    unsat: Vec<u32>,
    op_cost: Vec<u32>,
    heap: BinaryHeap<Reverse<(u32, FactId)>>,
    marked_fact: Vec<u32>,
    marked_op: Vec<u32>,
    stamp: u32,
    goal_flag: Vec<bool>,
    stack: Vec<FactId>,
}

impl<'t> RelaxedHeuristic<'t> {
    pub fn new(task: &'t Task, kind: RelaxedKind) -> RelaxedHeuristic<'t> {
        let nf = task.num_facts();
        let no = task.num_operators();
        let mut count = vec![0u32; nf + 1];
        for o in &task.operators {
            for &p in &o.pre {
                count[p as usize + 1] += 1;
            }
        }
        for f in 0..nf {
            count[f + 1] += count[f];
        }
        let pre_of_start = count.clone();
        let mut fill = count;
        let mut pre_of = vec![0; pre_of_start[nf] as usize];
        for (i, o) in task.operators.iter().enumerate() {
            for &p in &o.pre {
                pre_of[fill[p as usize] as usize] = i as OpId;
                fill[p as usize] += 1;
            }
        }
        let mut goal_flag = vec![false; nf];
        for &g in &task.goal {
            goal_flag[g as usize] = true;
        }
        RelaxedHeuristic {
            task,
            kind,
            pre_of_start,
            pre_of,
            pre_count: task.operators.iter().map(|o| o.pre.len() as u32).collect(),
            no_pre_ops: (0..no as u32)
                .filter(|&i| task.operators[i as usize].pre.is_empty())
                .collect(),
            fact_cost: vec![INF; nf],
            supporter: vec![NONE; nf],
            unsat: vec![0; no],
            op_cost: vec![0; no],
            heap: BinaryHeap::new(),
            marked_fact: vec![0; nf],
            marked_op: vec![0; no],
            stamp: 0,
            goal_flag,
            stack: Vec::new(),
        }
    }

    #[inline]
    fn reach(&mut self, op: OpId, cost: u32) {
        let c = cost.saturating_add(1);
        for &f in &self.task.operators[op as usize].add {
            if c < self.fact_cost[f as usize] {
                self.fact_cost[f as usize] = c;
                self.supporter[f as usize] = op;
                self.heap.push(Reverse((c, f)));
            }
        }
    }

    /// Relaxed exploration from `state`; returns false if some goal is relaxed-unreachable.
    fn explore(&mut self, state: &[u64]) -> bool {
        self.fact_cost.fill(INF);
        self.supporter.fill(NONE);
        self.unsat.copy_from_slice(&self.pre_count);
        self.op_cost.fill(0);
        self.heap.clear();
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = (w as u32) * 64 + bits.trailing_zeros();
                bits &= bits - 1;
                if (f as usize) < self.fact_cost.len() {
                    self.fact_cost[f as usize] = 0;
                    self.heap.push(Reverse((0, f)));
                }
            }
        }
        for i in 0..self.no_pre_ops.len() {
            let op = self.no_pre_ops[i];
            self.reach(op, 0);
        }
        let mut goals_left = self
            .task
            .goal
            .iter()
            .filter(|&&g| self.fact_cost[g as usize] != 0)
            .count();
        if goals_left == 0 {
            return true;
        }
        while let Some(Reverse((c, f))) = self.heap.pop() {
            if c > self.fact_cost[f as usize] {
                continue;
            }
            if self.goal_flag[f as usize] && c > 0 {
                goals_left -= 1;
                if goals_left == 0 {
                    return true;
                }
            }
            let (a, b) = (
                self.pre_of_start[f as usize] as usize,
                self.pre_of_start[f as usize + 1] as usize,
            );
            for k in a..b {
                let op = self.pre_of[k];
                let oc = &mut self.op_cost[op as usize];
                *oc = match self.kind {
                    RelaxedKind::Max => (*oc).max(c),
                    _ => oc.saturating_add(c),
                };
                self.unsat[op as usize] -= 1;
                if self.unsat[op as usize] == 0 {
                    let cost = self.op_cost[op as usize];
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
            self.stamp = 1;
        }
        let stamp = self.stamp;
        let mut count = 0;
        self.stack.clear();
        self.stack.extend(self.task.goal.iter().copied());
        let mut pref = preferred;
        if let Some(p) = pref.as_deref_mut() {
            p.clear();
        }
        while let Some(f) = self.stack.pop() {
            if self.marked_fact[f as usize] == stamp || test(state, f) {
                continue;
            }
            self.marked_fact[f as usize] = stamp;
            let op = self.supporter[f as usize];
            if op == NONE || self.marked_op[op as usize] == stamp {
                continue;
            }
            self.marked_op[op as usize] = stamp;
            count += 1;
            let o = &self.task.operators[op as usize];
            if let Some(p) = pref.as_deref_mut() {
                if self.op_cost[op as usize] == 0 {
                    p.push(op);
                }
            }
            self.stack.extend(o.pre.iter().copied());
        }
        if let Some(p) = pref {
            p.sort_unstable();
        }
        count
    }
}

impl Heuristic for RelaxedHeuristic<'_> {
    fn name(&self) -> &'static str {
        match self.kind {
            RelaxedKind::Add => "add",
            RelaxedKind::Max => "hmax",
            RelaxedKind::Ff => "ff",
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
                        .fold(0u32, |s, &g| s.saturating_add(self.fact_cost[g as usize])),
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
                        .map(|&g| self.fact_cost[g as usize])
                        .max()
                        .unwrap_or(0),
                )
            }
        }
    }
}

/// 0 on goal states, 1 elsewhere: admissible under unit costs.
pub struct Blind<'t> {
    task: &'t Task,
}

impl<'t> Blind<'t> {
    pub fn new(task: &'t Task) -> Blind<'t> {
        Blind { task }
    }
}

impl Heuristic for Blind<'_> {
    fn name(&self) -> &'static str {
        "blind"
    }
    fn admissible(&self) -> bool {
        true
    }
    fn evaluate(&mut self, state: &[u64], preferred: Option<&mut Vec<OpId>>) -> Option<u32> {
        if let Some(p) = preferred {
            p.clear();
        }
        Some(u32::from(!is_goal(self.task, state)))
    }
}
