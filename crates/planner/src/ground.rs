//! Grounding: from a lifted PDDL domain and problem to a dense STRIPS `Task`.
//!
//! Like Fast Downward's translator: normalise (types, objects, constants, equality), then a
//! relaxed-reachability fixpoint over lifted atoms. An action is instantiated only when a newly
//! reached atom matches one of its preconditions, by a join over the atoms reached so far
//! (greedy join order: fully bound checks first, then the smallest index list). Static
//! predicates (in no effect) are folded away. Negative preconditions and goals on fluents become
//! complementary facts, then a grounded reachability pass prunes what the complements rule out.
//! A goal atom that relaxed reachability rules out yields an `Explanation` at once (the chain
//! behind it is built in `ground/unreachable.rs`). A deadline stops grounding part-way.

mod unreachable;

use std::collections::VecDeque;

use pddl::{Atom, Domain, Literal, Problem, Term, Type};

use crate::error::Error;
pub use crate::explain::Explanation;
use crate::explain::{AtomRef, Cause, Reason, Why};
use crate::fxhash::{FxHashMap, FxHashSet};
use crate::search::{Deadline, Ticker};
use crate::task::{Fact, FactId, Operator, Task};

const UNBOUND: u32 = u32::MAX;

/// The result of grounding: a task to search, or a proof by relaxed reachability that none is
/// needed.
#[derive(Debug, Clone, PartialEq, Eq)]
#[allow(clippy::large_enum_variant)]
pub enum Grounded {
    Task(Task),
    Unsolvable(Explanation),
}

/// Grounds `problem` against `domain`. Errors are bad input (unknown names, wrong arities).
pub fn ground(domain: &Domain, problem: &Problem) -> Result<Grounded, Error> {
    match ground_by(domain, problem, Deadline::NONE)? {
        Some(grounded) => Ok(grounded),
        None => unreachable!("grounding stops only at a deadline"),
    }
}

/// [`ground`] until `deadline`: `None` if it passed first (nothing else is left behind).
pub fn ground_by(
    domain: &Domain,
    problem: &Problem,
    deadline: Deadline,
) -> Result<Option<Grounded>, Error> {
    let norm = Normalised::new(domain, problem)?;
    let ticker = Ticker::new(deadline);
    let mut explorer = Explorer::new(&norm, &ticker);
    explorer.run();
    if ticker.passed() {
        return Ok(None);
    }
    build_task(&norm, &explorer, &ticker)
}

// ---------------------------------------------------------------------------------------------
// Normalisation

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum STerm {
    Var(u32),
    Obj(u32),
}

#[derive(Debug, Clone)]
struct SAtom {
    pred: u32,
    args: Vec<STerm>,
}

/// An action schema with names resolved to ids.
struct Schema {
    name: String,
    param_names: Vec<String>,
    /// Per parameter: allowed objects as a membership table and as a list.
    param_allowed: Vec<Vec<bool>>,
    param_objects: Vec<Vec<u32>>,
    /// Positive non-equality preconditions (static and fluent).
    pos: Vec<SAtom>,
    neg: Vec<SAtom>,
    eq: Vec<(STerm, STerm)>,
    neq: Vec<(STerm, STerm)>,
    add: Vec<SAtom>,
    del: Vec<SAtom>,
}

struct Normalised {
    predicate_names: Vec<String>,
    predicate_arity: Vec<usize>,
    is_static: Vec<bool>,
    object_names: Vec<String>,
    type_names: Vec<String>,
    /// Per object: its declared type names (for explanations).
    object_types: Vec<Vec<u32>>,
    schemas: Vec<Schema>,
    init: Vec<(u32, Vec<u32>)>,
    /// Ground goal literals: (positive, predicate, args).
    goal: Vec<(bool, u32, Vec<u32>)>,
    /// Goal equalities decided at normalisation: false means the goal is unsatisfiable.
    goal_equalities_hold: Option<String>,
}

struct TypeTable {
    names: Vec<String>,
    index: FxHashMap<String, u32>,
    parents: Vec<Vec<u32>>,
}

impl TypeTable {
    fn new(domain: &Domain) -> Result<TypeTable, Error> {
        let mut t = TypeTable {
            names: vec!["object".to_string()],
            index: FxHashMap::default(),
            parents: vec![Vec::new()],
        };
        t.index.insert("object".to_string(), 0);
        for decl in &domain.types {
            t.intern(&decl.name);
        }
        for decl in &domain.types {
            let id = t.index[&decl.name];
            let parents: Vec<String> = match &decl.ty {
                Type::Name(p) => vec![p.clone()],
                Type::Either(ps) => ps.clone(),
            };
            for p in parents {
                // A parent never declared itself is implicitly a subtype of object (IPC
                // domains do this, e.g. `(:types a b - c)` without declaring c).
                let pid = t.intern(&p);
                if pid != id && !t.parents[id as usize].contains(&pid) {
                    t.parents[id as usize].push(pid);
                }
            }
        }
        Ok(t)
    }

    fn intern(&mut self, name: &str) -> u32 {
        if let Some(&id) = self.index.get(name) {
            return id;
        }
        let id = self.names.len() as u32;
        self.names.push(name.to_string());
        self.parents.push(Vec::new());
        self.index.insert(name.to_string(), id);
        id
    }

    fn lookup(&self, name: &str, context: &str) -> Result<u32, Error> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownType {
                ty: name.to_string(),
                context: context.to_string(),
            })
    }

    /// The type itself, its ancestors and `object`, without repeats (cycles tolerated).
    fn ancestors(&self, t: u32) -> Vec<u32> {
        let mut seen = vec![false; self.names.len()];
        let mut stack = vec![t, 0];
        let mut out = Vec::new();
        while let Some(x) = stack.pop() {
            if seen[x as usize] {
                continue;
            }
            seen[x as usize] = true;
            out.push(x);
            stack.extend(self.parents[x as usize].iter().copied());
        }
        out.sort_unstable();
        out
    }
}

fn type_names(ty: &Type) -> Vec<&str> {
    match ty {
        Type::Name(n) => vec![n.as_str()],
        Type::Either(ns) => ns.iter().map(String::as_str).collect(),
    }
}

impl Normalised {
    fn new(domain: &Domain, problem: &Problem) -> Result<Normalised, Error> {
        let types = TypeTable::new(domain)?;

        // Objects: constants first, then problem objects; a name declared twice gets the union
        // of its types (some IPC problems repeat domain constants).
        let mut object_names: Vec<String> = Vec::new();
        let mut object_index: FxHashMap<String, u32> = FxHashMap::default();
        let mut object_types: Vec<Vec<u32>> = Vec::new();
        let decls = domain
            .constants
            .iter()
            .map(|c| (c, "constant"))
            .chain(problem.objects.iter().map(|o| (o, "object")));
        for (decl, what) in decls {
            let context = format!("{what} `{}`", decl.name);
            let id = match object_index.get(&decl.name) {
                Some(&id) => id,
                None => {
                    let id = object_names.len() as u32;
                    object_names.push(decl.name.clone());
                    object_index.insert(decl.name.clone(), id);
                    object_types.push(Vec::new());
                    id
                }
            };
            for tn in type_names(&decl.ty) {
                let t = types.lookup(tn, &context)?;
                if !object_types[id as usize].contains(&t) {
                    object_types[id as usize].push(t);
                }
            }
        }
        if object_names.len() >= u32::MAX as usize / 2 {
            return Err(Error::TooLarge("too many objects".into()));
        }
        // Members of each type, closed under the hierarchy.
        let mut type_members: Vec<Vec<bool>> =
            vec![vec![false; object_names.len()]; types.names.len()];
        for (o, ts) in object_types.iter().enumerate() {
            for &t in ts {
                for a in types.ancestors(t) {
                    type_members[a as usize][o] = true;
                }
            }
            type_members[0][o] = true;
        }

        // Predicates.
        let mut predicate_names = Vec::new();
        let mut predicate_arity = Vec::new();
        let mut pred_index: FxHashMap<String, u32> = FxHashMap::default();
        for p in &domain.predicates {
            if let Some(&old) = pred_index.get(&p.name) {
                if predicate_arity[old as usize] != p.params.len() {
                    return Err(Error::Duplicate {
                        name: p.name.clone(),
                        context: "predicate declaration".into(),
                    });
                }
                continue;
            }
            for param in &p.params {
                for tn in type_names(&param.ty) {
                    types.lookup(tn, &format!("predicate `{}`", p.name))?;
                }
            }
            pred_index.insert(p.name.clone(), predicate_names.len() as u32);
            predicate_names.push(p.name.clone());
            predicate_arity.push(p.params.len());
        }

        let lookup_pred = |atom: &Atom, context: &str| -> Result<u32, Error> {
            let id = pred_index.get(&atom.predicate).copied().ok_or_else(|| {
                Error::UnknownPredicate {
                    predicate: atom.predicate.clone(),
                    context: context.to_string(),
                }
            })?;
            let expected = predicate_arity[id as usize];
            if expected != atom.args.len() {
                return Err(Error::Arity {
                    predicate: atom.predicate.clone(),
                    expected,
                    found: atom.args.len(),
                    context: context.to_string(),
                });
            }
            Ok(id)
        };
        let lookup_obj = |name: &str, context: &str| -> Result<u32, Error> {
            object_index
                .get(name)
                .copied()
                .ok_or_else(|| Error::UnknownObject {
                    object: name.to_string(),
                    context: context.to_string(),
                })
        };
        let ground_args = |atom: &Atom, context: &str| -> Result<Vec<u32>, Error> {
            atom.args
                .iter()
                .map(|t| match t {
                    Term::Name(n) => lookup_obj(n, context),
                    Term::Var(v) => Err(Error::VariableInGround {
                        variable: v.clone(),
                        context: context.to_string(),
                    }),
                })
                .collect()
        };

        // Fluent predicates are those in some effect.
        let mut is_static = vec![true; predicate_names.len()];
        let mut action_seen: FxHashSet<&str> = FxHashSet::default();
        for a in &domain.actions {
            if !action_seen.insert(a.name.as_str()) {
                return Err(Error::Duplicate {
                    name: a.name.clone(),
                    context: "action declaration".into(),
                });
            }
            for l in &a.effect {
                if l.atom.predicate == "=" {
                    continue;
                }
                let ctx = format!("action `{}` effect", a.name);
                let id = lookup_pred(&l.atom, &ctx)?;
                is_static[id as usize] = false;
            }
        }

        // Action schemas.
        let mut schemas = Vec::new();
        for a in &domain.actions {
            let mut var_index: FxHashMap<&str, u32> = FxHashMap::default();
            let mut param_allowed = Vec::new();
            let mut param_objects = Vec::new();
            for (i, p) in a.params.iter().enumerate() {
                let ctx = format!("action `{}` parameter `?{}`", a.name, p.name);
                if var_index.insert(p.name.as_str(), i as u32).is_some() {
                    return Err(Error::Duplicate {
                        name: format!("?{}", p.name),
                        context: format!("action `{}` parameters", a.name),
                    });
                }
                let mut allowed = vec![false; object_names.len()];
                for tn in type_names(&p.ty) {
                    let t = types.lookup(tn, &ctx)?;
                    for (o, m) in type_members[t as usize].iter().enumerate() {
                        allowed[o] |= *m;
                    }
                }
                let list: Vec<u32> = (0..object_names.len() as u32)
                    .filter(|&o| allowed[o as usize])
                    .collect();
                param_allowed.push(allowed);
                param_objects.push(list);
            }
            let term = |t: &Term, ctx: &str| -> Result<STerm, Error> {
                match t {
                    Term::Var(v) => var_index
                        .get(v.as_str())
                        .map(|&i| STerm::Var(i))
                        .ok_or_else(|| Error::UnboundVariable {
                            variable: v.clone(),
                            context: ctx.to_string(),
                        }),
                    Term::Name(n) => lookup_obj(n, ctx).map(STerm::Obj),
                }
            };
            let satom = |atom: &Atom, ctx: &str| -> Result<SAtom, Error> {
                let pred = lookup_pred(atom, ctx)?;
                let args = atom
                    .args
                    .iter()
                    .map(|t| term(t, ctx))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(SAtom { pred, args })
            };
            let mut schema = Schema {
                name: a.name.clone(),
                param_names: a.params.iter().map(|p| p.name.clone()).collect(),
                param_allowed,
                param_objects,
                pos: Vec::new(),
                neg: Vec::new(),
                eq: Vec::new(),
                neq: Vec::new(),
                add: Vec::new(),
                del: Vec::new(),
            };
            let pctx = format!("action `{}` precondition", a.name);
            for l in &a.precondition {
                if l.atom.predicate == "=" {
                    if l.atom.args.len() != 2 {
                        return Err(Error::Arity {
                            predicate: "=".into(),
                            expected: 2,
                            found: l.atom.args.len(),
                            context: pctx.clone(),
                        });
                    }
                    let x = term(&l.atom.args[0], &pctx)?;
                    let y = term(&l.atom.args[1], &pctx)?;
                    if l.positive {
                        schema.eq.push((x, y));
                    } else {
                        schema.neq.push((x, y));
                    }
                    continue;
                }
                let s = satom(&l.atom, &pctx)?;
                if l.positive {
                    schema.pos.push(s);
                } else {
                    schema.neg.push(s);
                }
            }
            let ectx = format!("action `{}` effect", a.name);
            for l in &a.effect {
                if l.atom.predicate == "=" {
                    return Err(Error::UnknownPredicate {
                        predicate: "=".into(),
                        context: ectx.clone(),
                    });
                }
                let s = satom(&l.atom, &ectx)?;
                if l.positive {
                    schema.add.push(s);
                } else {
                    schema.del.push(s);
                }
            }
            schemas.push(schema);
        }

        let mut init = Vec::new();
        for atom in &problem.init {
            if atom.predicate == "=" {
                continue; // equality is built in; an explicit `(= a a)` adds nothing
            }
            let ctx = "initial state";
            let pred = lookup_pred(atom, ctx)?;
            init.push((pred, ground_args(atom, ctx)?));
        }
        let mut goal = Vec::new();
        let mut goal_equalities_hold = None;
        for Literal { positive, atom } in &problem.goal {
            let ctx = "goal";
            if atom.predicate == "=" {
                let args = ground_args(atom, ctx)?;
                if args.len() != 2 {
                    return Err(Error::Arity {
                        predicate: "=".into(),
                        expected: 2,
                        found: args.len(),
                        context: ctx.into(),
                    });
                }
                if (args[0] == args[1]) != *positive {
                    goal_equalities_hold = Some(format!(
                        "goal {}(= {} {}){} is false in every state",
                        if *positive { "" } else { "(not " },
                        object_names[args[0] as usize],
                        object_names[args[1] as usize],
                        if *positive { "" } else { ")" },
                    ));
                }
                continue;
            }
            let pred = lookup_pred(atom, ctx)?;
            goal.push((*positive, pred, ground_args(atom, ctx)?));
        }

        Ok(Normalised {
            predicate_names,
            predicate_arity,
            is_static,
            object_names,
            type_names: types.names,
            object_types,
            schemas,
            init,
            goal,
            goal_equalities_hold,
        })
    }

    fn atom_ref(&self, pred: u32, args: &[u32]) -> AtomRef {
        AtomRef {
            predicate: self.predicate_names[pred as usize].clone(),
            args: args
                .iter()
                .map(|&a| crate::explain::Arg::Object(self.object_names[a as usize].clone()))
                .collect(),
            negated: false,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Relaxed exploration

/// Atoms of one predicate in the order they were reached, indexed by argument value.
struct Relation {
    arity: usize,
    flat: Vec<u32>,
    set: FxHashMap<Box<[u32]>, u32>,
    /// Per argument position: object → ascending tuple indices.
    index: Vec<FxHashMap<u32, Vec<u32>>>,
    /// Tuples `0..processed` take part in joins (the queue popped them already).
    processed: u32,
}

impl Relation {
    fn new(arity: usize) -> Relation {
        Relation {
            arity,
            flat: Vec::new(),
            set: FxHashMap::default(),
            index: (0..arity).map(|_| FxHashMap::default()).collect(),
            processed: 0,
        }
    }

    fn len(&self) -> u32 {
        self.set.len() as u32
    }

    fn tuple(&self, i: u32) -> &[u32] {
        let s = i as usize * self.arity;
        &self.flat[s..s + self.arity]
    }

    /// Inserts a tuple; returns its index if it is new.
    fn insert(&mut self, args: &[u32]) -> Option<u32> {
        if self.set.contains_key(args) {
            return None;
        }
        let id = self.len();
        self.set.insert(args.into(), id);
        self.flat.extend_from_slice(args);
        for (pos, &o) in args.iter().enumerate() {
            self.index[pos].entry(o).or_default().push(id);
        }
        Some(id)
    }

    fn get(&self, args: &[u32]) -> Option<u32> {
        self.set.get(args).copied()
    }
}

struct Explorer<'n> {
    norm: &'n Normalised,
    /// Checked in the fixpoint and in every join: a huge task stops at the deadline.
    ticker: &'n Ticker,
    relations: Vec<Relation>,
    queue: VecDeque<(u32, u32)>,
    /// Per fluent predicate: (schema, precondition index) pairs it triggers.
    triggers: Vec<Vec<(u32, u32)>>,
    /// Ground actions found, in order: (schema, args).
    ops: Vec<(u32, Box<[u32]>)>,
    op_set: FxHashSet<(u32, Box<[u32]>)>,
}

impl<'n> Explorer<'n> {
    fn new(norm: &'n Normalised, ticker: &'n Ticker) -> Explorer<'n> {
        let relations = norm
            .predicate_arity
            .iter()
            .map(|&a| Relation::new(a))
            .collect();
        let mut triggers = vec![Vec::new(); norm.predicate_names.len()];
        for (s, schema) in norm.schemas.iter().enumerate() {
            for (i, a) in schema.pos.iter().enumerate() {
                if !norm.is_static[a.pred as usize] {
                    triggers[a.pred as usize].push((s as u32, i as u32));
                }
            }
        }
        Explorer {
            norm,
            ticker,
            relations,
            queue: VecDeque::new(),
            triggers,
            ops: Vec::new(),
            op_set: FxHashSet::default(),
        }
    }

    fn add_atom(&mut self, pred: u32, args: &[u32]) {
        let rel = &mut self.relations[pred as usize];
        if let Some(id) = rel.insert(args) {
            if self.norm.is_static[pred as usize] {
                rel.processed = rel.len();
            } else {
                self.queue.push_back((pred, id));
            }
        }
    }

    fn run(&mut self) {
        let norm = self.norm;
        for (pred, args) in &norm.init {
            self.add_atom(*pred, args);
        }
        let mut found: Vec<u32> = Vec::new();
        // Actions without fluent positive preconditions are instantiated once, up front.
        for (s, schema) in norm.schemas.iter().enumerate() {
            if schema.pos.iter().all(|a| norm.is_static[a.pred as usize]) {
                let mut binding = vec![UNBOUND; schema.param_names.len()];
                let mut remaining: Vec<usize> = (0..schema.pos.len()).collect();
                self.join(schema, &mut binding, &mut remaining, &mut found);
                self.emit(s as u32, &found);
                found.clear();
            }
        }
        while let Some((pred, id)) = self.queue.pop_front() {
            if self.ticker.passed() {
                return;
            }
            let rel = &mut self.relations[pred as usize];
            debug_assert_eq!(rel.processed, id);
            rel.processed = id + 1;
            for t in 0..self.triggers[pred as usize].len() {
                let (s, i) = self.triggers[pred as usize][t];
                let schema = &norm.schemas[s as usize];
                let mut binding = vec![UNBOUND; schema.param_names.len()];
                let tuple: Vec<u32> = self.relations[pred as usize].tuple(id).to_vec();
                if !bind_atom(schema, &schema.pos[i as usize], &tuple, &mut binding) {
                    continue;
                }
                let mut remaining: Vec<usize> =
                    (0..schema.pos.len()).filter(|&j| j != i as usize).collect();
                self.join(schema, &mut binding, &mut remaining, &mut found);
                self.emit(s, &found);
                found.clear();
            }
        }
    }

    /// Records new ground actions (flat bindings in `found`) and reaches their add effects.
    fn emit(&mut self, s: u32, found: &[u32]) {
        let norm = self.norm;
        let schema = &norm.schemas[s as usize];
        let n = schema.param_names.len();
        let count = found.len().checked_div(n).unwrap_or(found.len());
        let mut args_buf = Vec::new();
        for k in 0..count {
            let binding: &[u32] = if n == 0 {
                &[]
            } else {
                &found[k * n..(k + 1) * n]
            };
            let key = (s, Box::<[u32]>::from(binding));
            if self.op_set.contains(&key) {
                continue;
            }
            self.op_set.insert(key.clone());
            self.ops.push(key);
            for e in &schema.add {
                args_buf.clear();
                args_buf.extend(e.args.iter().map(|t| resolve(*t, binding)));
                self.add_atom(e.pred, &args_buf);
            }
        }
    }

    /// Extends `binding` over the `remaining` positive preconditions against processed atoms,
    /// then over unconstrained parameters; pushes every complete binding onto `out` (nullary
    /// schemas push a single 0 marker).
    fn join(
        &self,
        schema: &Schema,
        binding: &mut [u32],
        remaining: &mut Vec<usize>,
        out: &mut Vec<u32>,
    ) {
        if self.ticker.passed() {
            return;
        }
        if remaining.is_empty() {
            self.enumerate_free(schema, binding, 0, out);
            return;
        }
        // Choose the cheapest precondition to join next.
        let mut best = 0usize;
        let mut best_cost = u64::MAX;
        for (k, &r) in remaining.iter().enumerate() {
            let atom = &schema.pos[r];
            let rel = &self.relations[atom.pred as usize];
            let mut cost = u64::from(rel.processed);
            let mut all_bound = true;
            for (pos, t) in atom.args.iter().enumerate() {
                match bound_value(*t, binding) {
                    Some(o) => {
                        let len = rel.index[pos].get(&o).map_or(0, |l| l.len()) as u64;
                        cost = cost.min(len);
                    }
                    None => all_bound = false,
                }
            }
            if all_bound {
                cost = 0;
            }
            if cost < best_cost {
                best_cost = cost;
                best = k;
                if cost == 0 {
                    break;
                }
            }
        }
        let r = remaining.swap_remove(best);
        let atom = &schema.pos[r];
        let rel = &self.relations[atom.pred as usize];

        // Fully bound: a membership test.
        let mut key = Vec::with_capacity(atom.args.len());
        let mut all_bound = true;
        let mut best_pos: Option<(usize, u32, usize)> = None;
        for (pos, t) in atom.args.iter().enumerate() {
            match bound_value(*t, binding) {
                Some(o) => {
                    key.push(o);
                    let len = rel.index[pos].get(&o).map_or(0, |l| l.len());
                    if best_pos.is_none_or(|(_, _, l)| len < l) {
                        best_pos = Some((pos, o, len));
                    }
                }
                None => all_bound = false,
            }
        }
        if all_bound {
            if let Some(id) = rel.get(&key) {
                if id < rel.processed {
                    self.join(schema, binding, remaining, out);
                }
            }
        } else {
            let saved: Vec<u32> = binding.to_vec();
            let mut try_tuple = |id: u32, binding: &mut [u32], remaining: &mut Vec<usize>| {
                if bind_atom(schema, atom, rel.tuple(id), binding) {
                    self.join(schema, binding, remaining, out);
                }
                binding.copy_from_slice(&saved);
            };
            match best_pos {
                Some((pos, o, _)) => {
                    if let Some(list) = rel.index[pos].get(&o) {
                        for &id in list {
                            if id >= rel.processed {
                                break;
                            }
                            try_tuple(id, binding, remaining);
                        }
                    }
                }
                None => {
                    for id in 0..rel.processed {
                        try_tuple(id, binding, remaining);
                    }
                }
            }
        }
        // Restore `remaining` for the caller (order does not matter for correctness, but
        // restore it exactly so that join choices are deterministic).
        remaining.push(r);
        let last = remaining.len() - 1;
        remaining.swap(best, last);
    }

    fn enumerate_free(
        &self,
        schema: &Schema,
        binding: &mut [u32],
        from: usize,
        out: &mut Vec<u32>,
    ) {
        if self.ticker.passed() {
            return;
        }
        let Some(v) = (from..binding.len()).find(|&v| binding[v] == UNBOUND) else {
            if self.constraints_hold(schema, binding) {
                if binding.is_empty() {
                    out.push(0);
                } else {
                    out.extend_from_slice(binding);
                }
            }
            return;
        };
        for &o in &schema.param_objects[v] {
            binding[v] = o;
            self.enumerate_free(schema, binding, v + 1, out);
        }
        binding[v] = UNBOUND;
    }

    /// Equalities and negative static preconditions, on a complete binding.
    fn constraints_hold(&self, schema: &Schema, binding: &[u32]) -> bool {
        for &(x, y) in &schema.eq {
            if resolve(x, binding) != resolve(y, binding) {
                return false;
            }
        }
        for &(x, y) in &schema.neq {
            if resolve(x, binding) == resolve(y, binding) {
                return false;
            }
        }
        let mut key = Vec::new();
        for a in &schema.neg {
            if self.norm.is_static[a.pred as usize] {
                key.clear();
                key.extend(a.args.iter().map(|t| resolve(*t, binding)));
                if self.relations[a.pred as usize].get(&key).is_some() {
                    return false;
                }
            }
        }
        true
    }
}

#[inline]
fn bound_value(t: STerm, binding: &[u32]) -> Option<u32> {
    match t {
        STerm::Obj(o) => Some(o),
        STerm::Var(v) => {
            let b = binding[v as usize];
            (b != UNBOUND).then_some(b)
        }
    }
}

#[inline]
fn resolve(t: STerm, binding: &[u32]) -> u32 {
    match t {
        STerm::Obj(o) => o,
        STerm::Var(v) => binding[v as usize],
    }
}

/// Unifies a schema atom with a ground tuple, extending `binding` (types checked). On failure
/// `binding` may be partly extended; callers restore it.
fn bind_atom(schema: &Schema, atom: &SAtom, tuple: &[u32], binding: &mut [u32]) -> bool {
    for (t, &o) in atom.args.iter().zip(tuple) {
        match *t {
            STerm::Obj(c) => {
                if c != o {
                    return false;
                }
            }
            STerm::Var(v) => {
                let b = &mut binding[v as usize];
                if *b == UNBOUND {
                    if !schema.param_allowed[v as usize][o as usize] {
                        return false;
                    }
                    *b = o;
                } else if *b != o {
                    return false;
                }
            }
        }
    }
    true
}

// ---------------------------------------------------------------------------------------------
// From reached atoms and actions to the dense task

/// `None` when the deadline passed.
fn build_task(
    norm: &Normalised,
    ex: &Explorer<'_>,
    ticker: &Ticker,
) -> Result<Option<Grounded>, Error> {
    if let Some(text) = &norm.goal_equalities_hold {
        return Ok(Some(Grounded::Unsolvable(Explanation {
            causes: vec![Cause::FalseEquality(text.clone())],
        })));
    }
    // Lifted goal check first: it gives the best explanations.
    let mut causes = Vec::new();
    for (positive, pred, args) in &norm.goal {
        let reached = ex.relations[*pred as usize].get(args).is_some();
        if *positive && !reached {
            causes.push(Cause::Unreachable(unreachable::explain_goal(
                norm, ex, *pred, args,
            )));
        } else if !*positive && norm.is_static[*pred as usize] && reached {
            causes.push(Cause::Unreachable(Why {
                atom: AtomRef {
                    negated: true,
                    ..norm.atom_ref(*pred, args)
                },
                reason: Reason::NeverDeleted,
            }));
        }
    }
    if !causes.is_empty() {
        return Ok(Some(Grounded::Unsolvable(Explanation { causes })));
    }

    // Dense ids for reached fluent atoms: offset per predicate plus tuple index.
    let npred = norm.predicate_names.len();
    let mut offset = vec![0u32; npred + 1];
    for p in 0..npred {
        let n = if norm.is_static[p] {
            0
        } else {
            ex.relations[p].len()
        };
        offset[p + 1] = offset[p]
            .checked_add(n)
            .ok_or_else(|| Error::TooLarge("too many facts".into()))?;
    }
    let num_atoms = offset[npred] as usize;
    let atom_id = |pred: u32, args: &[u32]| -> Option<u32> {
        if norm.is_static[pred as usize] {
            return None;
        }
        ex.relations[pred as usize]
            .get(args)
            .map(|i| offset[pred as usize] + i)
    };
    // Complement fact ids are allocated on demand after the atoms.
    let mut complement: Vec<u32> = vec![UNBOUND; num_atoms];
    let mut num_facts = num_atoms as u32;
    let mut need_complement = |a: u32, num_facts: &mut u32| -> u32 {
        if complement[a as usize] == UNBOUND {
            complement[a as usize] = *num_facts;
            *num_facts += 1;
        }
        complement[a as usize]
    };

    struct RawOp {
        schema: u32,
        args: Box<[u32]>,
        pre: Vec<u32>,
        neg: Vec<u32>,
        add: Vec<u32>,
        del: Vec<u32>,
    }
    let mut raw_ops = Vec::with_capacity(ex.ops.len());
    let mut buf = Vec::new();
    'ops: for (s, binding) in &ex.ops {
        if ticker.passed() {
            return Ok(None);
        }
        let schema = &norm.schemas[*s as usize];
        let mut op = RawOp {
            schema: *s,
            args: binding.clone(),
            pre: Vec::new(),
            neg: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
        };
        for a in &schema.pos {
            if norm.is_static[a.pred as usize] {
                continue;
            }
            buf.clear();
            buf.extend(a.args.iter().map(|t| resolve(*t, binding)));
            match atom_id(a.pred, &buf) {
                Some(id) => op.pre.push(id),
                None => continue 'ops,
            }
        }
        for a in &schema.neg {
            if norm.is_static[a.pred as usize] {
                continue; // checked during the join
            }
            buf.clear();
            buf.extend(a.args.iter().map(|t| resolve(*t, binding)));
            if let Some(id) = atom_id(a.pred, &buf) {
                op.neg.push(id);
            }
        }
        for a in &schema.add {
            buf.clear();
            buf.extend(a.args.iter().map(|t| resolve(*t, binding)));
            if let Some(id) = atom_id(a.pred, &buf) {
                op.add.push(id);
            }
        }
        for a in &schema.del {
            buf.clear();
            buf.extend(a.args.iter().map(|t| resolve(*t, binding)));
            if let Some(id) = atom_id(a.pred, &buf) {
                op.del.push(id);
            }
        }
        for v in [&mut op.pre, &mut op.neg, &mut op.add, &mut op.del] {
            v.sort_unstable();
            v.dedup();
        }
        // Add wins over delete for the same atom (delete-then-add semantics).
        op.del.retain(|d| op.add.binary_search(d).is_err());
        // A positive and a negative precondition on the same atom: never applicable.
        if op.pre.iter().any(|p| op.neg.binary_search(p).is_ok()) {
            continue;
        }
        raw_ops.push(op);
    }

    // Goals as facts.
    let mut goal_pos = Vec::new();
    let mut goal_neg = Vec::new();
    for (positive, pred, args) in &norm.goal {
        if norm.is_static[*pred as usize] {
            continue; // static goals were decided above
        }
        match (atom_id(*pred, args), positive) {
            (Some(id), true) => goal_pos.push(id),
            (Some(id), false) => goal_neg.push(id),
            (None, false) => {} // never reachable, so always false: satisfied
            (None, true) => {}  // handled by the lifted check
        }
    }
    // Complement facts for atoms in negative conditions.
    for op in &raw_ops {
        for &a in &op.neg {
            need_complement(a, &mut num_facts);
        }
    }
    for &a in &goal_neg {
        need_complement(a, &mut num_facts);
    }
    let mut init_true = vec![false; num_facts as usize];
    for (pred, args) in &norm.init {
        if let Some(id) = atom_id(*pred, args) {
            init_true[id as usize] = true;
        }
    }
    for a in 0..num_atoms {
        let c = complement[a];
        if c != UNBOUND && !init_true[a] {
            init_true[c as usize] = true;
        }
    }
    // (schema, args, pre, add, del)
    type StripsOp = (u32, Box<[u32]>, Vec<u32>, Vec<u32>, Vec<u32>);
    let mut operators: Vec<StripsOp> = Vec::new();
    for op in raw_ops {
        let mut pre = op.pre;
        let mut add = op.add;
        let mut del = op.del;
        pre.extend(op.neg.iter().map(|&a| complement[a as usize]));
        let mut extra_add = Vec::new();
        let mut extra_del = Vec::new();
        for &a in &add {
            let c = complement[a as usize];
            if c != UNBOUND {
                extra_del.push(c);
            }
        }
        for &d in &del {
            let c = complement[d as usize];
            if c != UNBOUND {
                extra_add.push(c);
            }
        }
        add.extend(extra_add);
        del.extend(extra_del);
        for v in [&mut pre, &mut add, &mut del] {
            v.sort_unstable();
            v.dedup();
        }
        operators.push((op.schema, op.args, pre, add, del));
    }
    let mut goal: Vec<u32> = goal_pos;
    goal.extend(goal_neg.iter().map(|&a| complement[a as usize]));
    goal.sort_unstable();
    goal.dedup();

    // Grounded relaxed reachability: prunes operators needing unreachable complements.
    let nf = num_facts as usize;
    let mut reached = init_true.clone();
    let mut op_reached = vec![false; operators.len()];
    let mut unsat: Vec<u32> = operators.iter().map(|o| o.2.len() as u32).collect();
    let mut pre_of: Vec<Vec<u32>> = vec![Vec::new(); nf];
    for (i, o) in operators.iter().enumerate() {
        for &p in &o.2 {
            pre_of[p as usize].push(i as u32);
        }
    }
    let mut stack: Vec<u32> = (0..nf as u32).filter(|&f| reached[f as usize]).collect();
    let mut ready: Vec<u32> = (0..operators.len() as u32)
        .filter(|&i| unsat[i as usize] == 0)
        .collect();
    loop {
        if let Some(i) = ready.pop() {
            if op_reached[i as usize] {
                continue;
            }
            op_reached[i as usize] = true;
            for &f in &operators[i as usize].3 {
                if !reached[f as usize] {
                    reached[f as usize] = true;
                    stack.push(f);
                }
            }
        } else if let Some(f) = stack.pop() {
            for &i in &pre_of[f as usize] {
                unsat[i as usize] -= 1;
                if unsat[i as usize] == 0 {
                    ready.push(i);
                }
            }
        } else {
            break;
        }
    }
    // Names for all facts (atoms and complements), for explanations and the task.
    let mut fact_of: Vec<Fact> = vec![
        Fact {
            predicate: 0,
            args: Vec::new(),
            negated: false
        };
        nf
    ];
    for (p, rel) in ex.relations.iter().enumerate() {
        if norm.is_static[p] {
            continue;
        }
        for i in 0..rel.len() {
            let a = (offset[p] + i) as usize;
            let args = rel.tuple(i).to_vec();
            if complement[a] != UNBOUND {
                fact_of[complement[a] as usize] = Fact {
                    predicate: p as u32,
                    args: args.clone(),
                    negated: true,
                };
            }
            fact_of[a] = Fact {
                predicate: p as u32,
                args,
                negated: false,
            };
        }
    }
    let unreached_goals: Vec<u32> = goal
        .iter()
        .copied()
        .filter(|&g| !reached[g as usize])
        .collect();
    if !unreached_goals.is_empty() {
        let causes = unreached_goals
            .into_iter()
            .map(|g| {
                let f = &fact_of[g as usize];
                Cause::Unreachable(Why {
                    atom: AtomRef {
                        negated: f.negated,
                        ..norm.atom_ref(f.predicate, &f.args)
                    },
                    reason: if f.negated {
                        Reason::NeverDeleted
                    } else {
                        Reason::NegativeNeverHolds
                    },
                })
            })
            .collect();
        return Ok(Some(Grounded::Unsolvable(Explanation { causes })));
    }
    if ticker.passed() {
        return Ok(None);
    }

    // Canonical dense ids: reached facts sorted by (predicate, args, negated); operators sorted
    // by (action, args). Independent of exploration order.
    let mut kept: Vec<u32> = (0..nf as u32).filter(|&f| reached[f as usize]).collect();
    kept.sort_by(|&a, &b| fact_of[a as usize].cmp(&fact_of[b as usize]));
    let mut remap = vec![UNBOUND; nf];
    for (new, &old) in kept.iter().enumerate() {
        remap[old as usize] = new as u32;
    }
    let map_list = |v: &[u32]| -> Vec<FactId> {
        let mut out: Vec<FactId> = v
            .iter()
            .map(|&f| remap[f as usize])
            .filter(|&f| f != UNBOUND)
            .collect();
        out.sort_unstable();
        out
    };
    let mut ops: Vec<Operator> = operators
        .iter()
        .zip(&op_reached)
        .filter(|(_, &r)| r)
        .map(|((s, args, pre, add, del), _)| Operator {
            action: *s,
            args: args.to_vec(),
            pre: map_list(pre),
            add: map_list(add),
            del: map_list(del),
        })
        .collect();
    ops.sort_by(|a, b| (a.action, &a.args).cmp(&(b.action, &b.args)));
    if ops.len() >= u32::MAX as usize {
        return Err(Error::TooLarge("too many operators".into()));
    }
    let facts: Vec<Fact> = kept.iter().map(|&f| fact_of[f as usize].clone()).collect();
    let init: Vec<FactId> = map_list(
        &(0..nf as u32)
            .filter(|&f| init_true[f as usize])
            .collect::<Vec<_>>(),
    );
    let task = Task {
        predicate_names: norm.predicate_names.clone(),
        object_names: norm.object_names.clone(),
        action_names: norm.schemas.iter().map(|s| s.name.clone()).collect(),
        facts,
        operators: ops,
        init,
        goal: map_list(&goal),
    };
    Ok(Some(Grounded::Task(task)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_grounding_stops_at_the_deadline() {
        // The transitive closure of a 60-cycle: 3,600 atoms and 216,000 joins to ground.
        let domain = pddl::parse_domain(
            "(define (domain closure) (:requirements :strips)
              (:predicates (r ?x ?y) (never))
              (:action link :parameters (?x ?y ?z) :precondition (and (r ?x ?y) (r ?y ?z))
                :effect (r ?x ?z)))",
            "closure.pddl",
        )
        .unwrap();
        let n = 60;
        let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
        let init: Vec<String> = (0..n)
            .map(|i| format!("(r o{i} o{})", (i + 1) % n))
            .collect();
        let problem = pddl::parse_problem_for_domain(
            &format!(
                "(define (problem p) (:domain closure) (:objects {}) (:init {}) (:goal (never)))",
                objects.join(" "),
                init.join(" ")
            ),
            "p.pddl",
            &domain,
        )
        .unwrap();
        let passed = Deadline::at(std::time::Instant::now());
        assert_eq!(ground_by(&domain, &problem, passed).unwrap(), None);
        // Without one: grounding finishes and proves the goal unreachable.
        let Some(Grounded::Unsolvable(e)) = ground_by(&domain, &problem, Deadline::NONE).unwrap()
        else {
            panic!("unsolvable")
        };
        assert_eq!(
            e.to_string(),
            "goal atom (never) is unreachable: it is false initially and no action changes `never`"
        );
    }
}
