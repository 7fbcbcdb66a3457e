//! The grounded task that search works on: dense fact and operator ids, STRIPS with costs.
//!
//! Negative preconditions and goals are compiled into complementary facts at grounding, so
//! every consumer here sees STRIPS with conditional effects (an operator's `cond`: each fires
//! when its condition holds in the state before the operator; deletes then adds, so an add
//! wins over a delete of the same atom, and a complement follows its atom). Each operator has a cost: 1 without a `:metric`,
//! else its `(increase (total-cost) …)` (0 without one), as Fast Downward counts. Names are
//! kept only for output.

use std::fmt::Write as _;

macro_rules! dense_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[repr(transparent)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(u32);

        impl $name {
            #[inline]
            pub const fn new(id: u32) -> $name {
                $name(id)
            }

            /// The id of the `index`-th item; grounding keeps counts below `u32::MAX`.
            #[inline]
            pub const fn from_index(index: usize) -> $name {
                $name(index as u32)
            }

            /// The position in per-item slices.
            #[inline]
            pub const fn index(self) -> usize {
                self.0 as usize
            }

            #[inline]
            pub const fn get(self) -> u32 {
                self.0
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

dense_id!(
    /// Dense id of a grounded fact (an atom, or the complement of one).
    FactId
);
dense_id!(
    /// Dense id of a grounded operator.
    OpId
);

/// A grounded atom: predicate and object ids into the task's name tables.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Fact {
    pub predicate: u32,
    pub args: Vec<u32>,
    /// True for the complement fact `(not (p …))` introduced for negative conditions.
    pub negated: bool,
}

/// A grounded action: sorted, duplicate-free id lists; `add` and `del` are disjoint.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Operator {
    /// Index into `Task::action_names`.
    pub action: u32,
    /// Object ids of the action's parameters, in declaration order.
    pub args: Vec<u32>,
    pub pre: Vec<FactId>,
    pub add: Vec<FactId>,
    pub del: Vec<FactId>,
    /// 1 under unit costs.
    pub cost: u32,
    /// Conditional effects, grounded (`forall` effects one per binding); empty for STRIPS.
    pub cond: Vec<CondEffect>,
    /// (atom, its complement) for atoms that some effects add and others delete: when both
    /// fire the atom ends true (adds win), so the complement, added with the delete, must not.
    pub complements: Vec<(FactId, FactId)>,
}

/// One grounded conditional effect: `add` and `del` happen when every fact of `cond` holds in
/// the state the operator is applied in. Sorted, duplicate-free lists.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct CondEffect {
    pub cond: Vec<FactId>,
    pub add: Vec<FactId>,
    pub del: Vec<FactId>,
}

impl Operator {
    /// The facts this operator deletes and adds in the state given by `holds` (its
    /// conditional effects evaluated there), as (del, add). Applied deletes first, then adds,
    /// except that a complement whose atom is added ends false (`complements`).
    pub fn effects_in(&self, holds: impl Fn(FactId) -> bool) -> (Vec<FactId>, Vec<FactId>) {
        let mut del = self.del.clone();
        let mut add = self.add.clone();
        for e in &self.cond {
            if e.cond.iter().all(|&f| holds(f)) {
                del.extend_from_slice(&e.del);
                add.extend_from_slice(&e.add);
            }
        }
        for &(atom, complement) in &self.complements {
            if add.contains(&atom) {
                add.retain(|&a| a != complement);
            }
        }
        (del, add)
    }
}

/// One grounded axiom rule: `head` holds once every fact of `body` does (a body fact may be
/// the complement of a derived atom of an earlier layer).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AxiomRule {
    pub body: Vec<FactId>,
    pub head: FactId,
}

/// One derived atom: its fact, its complement fact if some condition needs it negated, and
/// its layer (stratum).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DerivedFact {
    pub layer: u32,
    pub atom: FactId,
    pub complement: Option<FactId>,
}

/// The grounded derived predicates: rules sorted by layer, evaluated layer by layer to a
/// fixpoint after every state change (as Fast Downward's axiom evaluator). A layer's rules use
/// derived atoms of their own layer positively and of earlier layers in either polarity, so
/// each layer's negated atoms are final before later layers read them (stratification).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Axioms {
    /// Sorted by (layer of the head, head, body).
    pub rules: Vec<AxiomRule>,
    /// Per layer: its rules are `rules[layer_start[l]..layer_start[l + 1]]`.
    pub layer_start: Vec<u32>,
    /// Every derived atom, sorted by (layer, atom).
    pub derived: Vec<DerivedFact>,
}

impl Axioms {
    pub fn is_empty(&self) -> bool {
        self.derived.is_empty()
    }

    pub fn num_layers(&self) -> usize {
        self.layer_start.len().saturating_sub(1)
    }

    /// Recomputes every derived atom (and complement) of `state` from its basic facts:
    /// clears them, then per layer applies the rules until nothing changes and sets the
    /// complements of the layer's atoms that stayed false.
    pub fn evaluate(&self, state: &mut [u64]) {
        if self.derived.is_empty() {
            return;
        }
        for d in &self.derived {
            crate::state::clear(state, d.atom);
            if let Some(c) = d.complement {
                crate::state::clear(state, c);
            }
        }
        let mut next_derived = 0;
        for l in 0..self.num_layers() {
            let rules = &self.rules[self.layer_start[l] as usize..self.layer_start[l + 1] as usize];
            // Naive fixpoint: a pass adds every head whose body holds; layers are small and
            // a pass with no change ends it.
            loop {
                let mut changed = false;
                for r in rules {
                    if !crate::state::test(state, r.head)
                        && r.body.iter().all(|&f| crate::state::test(state, f))
                    {
                        crate::state::set(state, r.head);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            while let Some(d) = self.derived.get(next_derived) {
                if d.layer as usize != l {
                    break;
                }
                if let Some(c) = d.complement {
                    if !crate::state::test(state, d.atom) {
                        crate::state::set(state, c);
                    }
                }
                next_derived += 1;
            }
        }
        // Derived atoms of layers without rules (never derivable) still get complements.
        for d in &self.derived[next_derived..] {
            if let Some(c) = d.complement {
                crate::state::set(state, c);
            }
        }
    }

    /// Whether `fact` is a derived atom or the complement of one.
    pub fn is_derived(&self, fact: FactId) -> bool {
        self.derived
            .iter()
            .any(|d| d.atom == fact || d.complement == Some(fact))
    }
}

/// A grounded STRIPS task with operator costs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Task {
    pub predicate_names: Vec<String>,
    pub object_names: Vec<String>,
    pub action_names: Vec<String>,
    pub facts: Vec<Fact>,
    pub operators: Vec<Operator>,
    /// Facts true initially, sorted.
    pub init: Vec<FactId>,
    /// Facts that must hold in a goal state, sorted.
    pub goal: Vec<FactId>,
    /// Whether costs come from the problem's `:metric` (general costs) rather than being 1.
    pub metric: bool,
    /// Derived predicates, grounded; empty without `:derived`. `init` is closed under them,
    /// and so is every state the search makes (`state::successor_into`).
    pub axioms: Axioms,
}

impl Task {
    pub fn num_facts(&self) -> usize {
        self.facts.len()
    }

    pub fn num_operators(&self) -> usize {
        self.operators.len()
    }

    /// Whether some operator has a conditional effect.
    pub fn has_conditional_effects(&self) -> bool {
        self.operators.iter().any(|o| !o.cond.is_empty())
    }

    /// The operators of the delete relaxation as Fast Downward builds them for conditional
    /// effects: each operator's unconditional part, then per conditional effect an operator
    /// with the effect's condition added to the precondition, at the operator's cost; with the
    /// operator each comes from. Axioms follow as zero-cost operators (their body the
    /// precondition, their head the add) whose origin is [`Task::axiom_origin`], then one
    /// zero-cost operator without precondition adding every derived atom's complement: a
    /// negated derived atom counts as reachable for free (Fast Downward's over-approximation
    /// of negated axioms), so every real plan stays a relaxed plan and admissible heuristics
    /// stay admissible. `None` when no operator has a conditional effect and there are no
    /// axioms.
    pub fn split_conditional(&self) -> Option<(Task, Vec<OpId>)> {
        if !self.has_conditional_effects() && self.axioms.is_empty() {
            return None;
        }
        let mut ops = Vec::new();
        let mut parent = Vec::new();
        for (i, o) in self.operators.iter().enumerate() {
            ops.push(Operator {
                cond: Vec::new(),
                complements: Vec::new(),
                ..o.clone()
            });
            parent.push(OpId::from_index(i));
            for e in &o.cond {
                let mut pre = o.pre.clone();
                pre.extend_from_slice(&e.cond);
                pre.sort_unstable();
                pre.dedup();
                ops.push(Operator {
                    action: o.action,
                    args: o.args.clone(),
                    pre,
                    add: e.add.clone(),
                    del: e.del.clone(),
                    cost: o.cost,
                    cond: Vec::new(),
                    complements: Vec::new(),
                });
                parent.push(OpId::from_index(i));
            }
        }
        if !self.axioms.is_empty() {
            let origin = self.axiom_origin();
            let relaxed_op = |pre: Vec<FactId>, add: Vec<FactId>| Operator {
                action: u32::MAX,
                args: Vec::new(),
                pre,
                add,
                del: Vec::new(),
                cost: 0,
                cond: Vec::new(),
                complements: Vec::new(),
            };
            for r in &self.axioms.rules {
                ops.push(relaxed_op(r.body.clone(), vec![r.head]));
                parent.push(origin);
            }
            let mut complements: Vec<FactId> = self
                .axioms
                .derived
                .iter()
                .filter_map(|d| d.complement)
                .collect();
            complements.sort_unstable();
            if !complements.is_empty() {
                ops.push(relaxed_op(Vec::new(), complements));
                parent.push(origin);
            }
        }
        let task = Task {
            operators: ops,
            ..self.clone()
        };
        Some((task, parent))
    }

    /// The task restricted to what can matter for the goal, as Fast Downward's translator
    /// drops what the goal does not depend on: a fact is relevant if it is a goal or a
    /// precondition of a relevant operator, an operator if it adds a relevant fact; the
    /// others go, and kept operators lose their effects on irrelevant facts. With the ids of
    /// the kept operators in the full task. A plan of the restriction is a plan of the task
    /// (the relevant facts evolve alike), and dropping the irrelevant operators of any plan
    /// leaves a plan at most as costly (they only delete relevant facts, and preconditions
    /// are positive), so optimal costs agree. `None` when nothing is irrelevant, or with
    /// conditional effects, complements or axioms (where a fact's truth can hurt).
    pub fn relevant_subtask(&self) -> Option<(Task, Vec<OpId>)> {
        if !self.axioms.is_empty()
            || self
                .operators
                .iter()
                .any(|o| !o.cond.is_empty() || !o.complements.is_empty())
        {
            return None;
        }
        let nf = self.num_facts();
        let mut achievers: Vec<Vec<u32>> = vec![Vec::new(); nf];
        for (i, o) in self.operators.iter().enumerate() {
            for &f in &o.add {
                achievers[f.index()].push(i as u32);
            }
        }
        let mut fact_relevant = vec![false; nf];
        let mut op_relevant = vec![false; self.num_operators()];
        let mut stack: Vec<FactId> = Vec::new();
        for &g in &self.goal {
            if !fact_relevant[g.index()] {
                fact_relevant[g.index()] = true;
                stack.push(g);
            }
        }
        while let Some(f) = stack.pop() {
            for &op in &achievers[f.index()] {
                if std::mem::replace(&mut op_relevant[op as usize], true) {
                    continue;
                }
                for &p in &self.operators[op as usize].pre {
                    if !fact_relevant[p.index()] {
                        fact_relevant[p.index()] = true;
                        stack.push(p);
                    }
                }
            }
        }
        if fact_relevant.iter().all(|&r| r) && op_relevant.iter().all(|&r| r) {
            return None;
        }
        let mut new_id = vec![u32::MAX; nf];
        let mut facts = Vec::new();
        for (i, f) in self.facts.iter().enumerate() {
            if fact_relevant[i] {
                new_id[i] = facts.len() as u32;
                facts.push(f.clone());
            }
        }
        let map = |list: &[FactId]| -> Vec<FactId> {
            list.iter()
                .filter(|f| fact_relevant[f.index()])
                .map(|f| FactId::new(new_id[f.index()]))
                .collect()
        };
        let mut operators = Vec::new();
        let mut kept = Vec::new();
        for (i, o) in self.operators.iter().enumerate() {
            if op_relevant[i] {
                operators.push(Operator {
                    action: o.action,
                    args: o.args.clone(),
                    pre: map(&o.pre),
                    add: map(&o.add),
                    del: map(&o.del),
                    cost: o.cost,
                    cond: Vec::new(),
                    complements: Vec::new(),
                });
                kept.push(OpId::from_index(i));
            }
        }
        let task = Task {
            predicate_names: self.predicate_names.clone(),
            object_names: self.object_names.clone(),
            action_names: self.action_names.clone(),
            facts,
            operators,
            init: map(&self.init),
            goal: map(&self.goal),
            metric: self.metric,
            axioms: Axioms::default(),
        };
        Some((task, kept))
    }

    /// The origin [`Task::split_conditional`] gives the relaxed operators of axioms: one past
    /// the last operator (no task operator, cost 0).
    pub fn axiom_origin(&self) -> OpId {
        OpId::from_index(self.operators.len())
    }

    /// Whether every operator costs 1 (then a plan's cost is its length).
    pub fn is_unit_cost(&self) -> bool {
        self.operators.iter().all(|o| o.cost == 1)
    }

    /// The sum of the operators' costs.
    pub fn plan_cost(&self, plan: &[OpId]) -> u64 {
        plan.iter()
            .map(|op| u64::from(self.operators[op.index()].cost))
            .sum()
    }

    /// Every fact id, ascending.
    pub fn fact_ids(&self) -> impl Iterator<Item = FactId> + Clone {
        (0..self.facts.len()).map(FactId::from_index)
    }

    /// Every operator id, ascending.
    pub fn op_ids(&self) -> impl Iterator<Item = OpId> + Clone {
        (0..self.operators.len()).map(OpId::from_index)
    }

    /// `(pred a b)`, or `(not (pred a b))` for a complement fact.
    pub fn fact_name(&self, fact: FactId) -> String {
        let f = &self.facts[fact.index()];
        let mut s = String::new();
        if f.negated {
            s.push_str("(not ");
        }
        s.push('(');
        s.push_str(&self.predicate_names[f.predicate as usize]);
        for &a in &f.args {
            s.push(' ');
            s.push_str(&self.object_names[a as usize]);
        }
        s.push(')');
        if f.negated {
            s.push(')');
        }
        s
    }

    /// `(action a b)` as in IPC plan files.
    pub fn operator_name(&self, op: OpId) -> String {
        let o = &self.operators[op.index()];
        let mut s = String::new();
        let _ = write!(s, "({}", self.action_names[o.action as usize]);
        for &a in &o.args {
            s.push(' ');
            s.push_str(&self.object_names[a as usize]);
        }
        s.push(')');
        s
    }

    /// Whether `op` is applicable in the state given as a fact membership test.
    pub fn applicable(&self, op: OpId, holds: impl Fn(FactId) -> bool) -> bool {
        self.operators[op.index()].pre.iter().all(|&f| holds(f))
    }

    /// Replays `plan` from the initial state on sets of facts; returns whether every step
    /// applies and the goal holds at the end. Used by post-processing and tests.
    pub fn plan_reaches_goal(&self, plan: &[OpId]) -> bool {
        let mut state = vec![false; self.facts.len()];
        for &f in &self.init {
            state[f.index()] = true;
        }
        for &op in plan {
            let o = &self.operators[op.index()];
            if !o.pre.iter().all(|&f| state[f.index()]) {
                return false;
            }
            let (del, add) = o.effects_in(|f| state[f.index()]);
            for f in del {
                state[f.index()] = false;
            }
            for f in add {
                state[f.index()] = true;
            }
            if !self.axioms.is_empty() {
                let mut packed = crate::state::pack(
                    &state
                        .iter()
                        .enumerate()
                        .filter(|(_, &t)| t)
                        .map(|(i, _)| FactId::from_index(i))
                        .collect::<Vec<_>>(),
                    crate::state::words_for(self.facts.len()),
                );
                self.axioms.evaluate(&mut packed);
                for (i, t) in state.iter_mut().enumerate() {
                    *t = crate::state::test(&packed, FactId::from_index(i));
                }
            }
        }
        self.goal.iter().all(|&f| state[f.index()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn op(pre: &[u32], add: &[u32], del: &[u32]) -> Operator {
        let ids = |l: &[u32]| l.iter().map(|&f| FactId::new(f)).collect();
        Operator {
            action: 0,
            args: Vec::new(),
            pre: ids(pre),
            add: ids(add),
            del: ids(del),
            cost: 1,
            cond: Vec::new(),
            complements: Vec::new(),
        }
    }

    #[test]
    fn the_relevant_subtask_keeps_what_the_goal_depends_on() {
        // Facts 0 → 1 is the goal's chain; 2 → 3 is a side task; op 2 needs the side fact 3
        // and deletes the goal's precondition 0 without adding anything relevant.
        let task = Task {
            predicate_names: vec!["p".into()],
            object_names: (0..4).map(|i| format!("o{i}")).collect(),
            action_names: vec!["a".into()],
            facts: (0..4)
                .map(|i| Fact {
                    predicate: 0,
                    args: vec![i],
                    negated: false,
                })
                .collect(),
            operators: vec![
                op(&[0], &[1], &[]),
                op(&[2], &[3], &[2]),
                op(&[3], &[2], &[0]),
            ],
            init: vec![FactId::new(0), FactId::new(2)],
            goal: vec![FactId::new(1)],
            metric: false,
            axioms: Axioms::default(),
        };
        let (sub, kept) = task
            .relevant_subtask()
            .expect("facts 2 and 3 are irrelevant");
        assert_eq!(kept, vec![OpId::new(0)]);
        assert_eq!(sub.facts, task.facts[..2].to_vec());
        assert_eq!(sub.init, vec![FactId::new(0)]);
        assert_eq!(sub.goal, vec![FactId::new(1)]);
        assert_eq!(sub.operators[0].add, vec![FactId::new(1)]);
        // Everything relevant: nothing to drop.
        assert_eq!(sub.relevant_subtask(), None);
    }
}
