//! The PDDL domain of a skill library and problems from two network snapshots (docs/method.md §10).
//!
//! Types: one per node kind (`gripper`, `spot`, `item` for objects, `world`; `object` is
//! PDDL's root and so cannot name the object kind), and one per class below its kind
//! (`cube - item`). A class named like its kind (`gripper`, `spot`) or `object` is the kind
//! itself. With the type hierarchy (a container class or a merged parameter in the library,
//! docs/method.md §6.1) the classes sit below `part` or `container`, and these below `item`
//! (`cube cylinder - part tray - container`); a merged parameter is typed by its supertype.
//! Parameters are typed with their class; predicates are declared with, per argument,
//! the kind type shared by every use (else `object`), so problems with classes unseen in the
//! demonstrations still type-check.
//!
//! Symmetric predicates: preconditions keep the canonical order (the smaller id first, as
//! learned); every add, delete and init atom of a symmetric predicate is emitted in both
//! orders, so the state always holds both and either order in a precondition or goal is met.
//!
//! Opt-in beyond typed STRIPS ([`DomainOptions`], `semskill learn --costs --inequality`):
//! action costs (each action increases `total-cost` by its skill's demonstrated gripper path in
//! millimetres, [`skill_cost`]) and inequality between parameters that could bind one object.
//! Off by default, so the domain stays readable by STRIPS-only tools such as pyperplan.

use crate::effects::canonical;
use crate::error::Error;
use crate::library::{Library, Skill, CONTAINER_TYPE, PART_TYPE};
use crate::lift::{class_predicates_of, LiftedAtom, Parameter};
use pddl::{Action, Atom, Cost, Domain, Literal, PredicateDecl, Problem, Term, Type, Typed};
use semnet::{NodeKind, Snapshot, Triplet, Vocabulary};
use sensing::ids::{is_safe_identifier, safe_identifier};
use std::collections::{BTreeMap, BTreeSet};

/// The type of the object node kind (`object` is PDDL's root type).
pub const ITEM_TYPE: &str = "item";

/// Words a type or object name must not be: PDDL parsers read them as syntax (ids from
/// perception never are: `safe_identifier` appends `_` to them).
const RESERVED: [&str; 10] = sensing::ids::PDDL_WORDS;

/// The PDDL type of a node kind.
pub fn kind_type(kind: NodeKind) -> &'static str {
    match kind {
        NodeKind::Gripper => "gripper",
        NodeKind::Spot => "spot",
        NodeKind::Object => ITEM_TYPE,
        NodeKind::World => "world",
    }
}

/// The PDDL type of a node of `kind` and `class`.
pub fn class_type(kind: NodeKind, class: &str) -> String {
    let safe = safe_identifier(class);
    // A class named `object` is the kind itself, as PDDL's root type would be.
    if safe == safe_identifier("object") || safe == kind_type(kind) {
        kind_type(kind).to_string()
    } else {
        safe
    }
}

const KINDS: [NodeKind; 4] = [
    NodeKind::Gripper,
    NodeKind::Spot,
    NodeKind::Object,
    NodeKind::World,
];

/// The PDDL name of a node id in problems and plans: its safe identifier, with `_` appended
/// when that is the name of a node kind's type (the gripper `gripper` is `gripper_`). PDDL
/// keeps objects and types apart, but unified-planning and other tools refuse an object named
/// like a type, and every semskill domain declares the kind types.
pub fn object_name(id: &str) -> String {
    let mut name = safe_identifier(id);
    if KINDS.iter().any(|k| kind_type(*k) == name) {
        name.push('_');
    }
    name
}

/// Refuses a domain in which two of its types, predicates and actions share a name: the
/// planning tools people use refuse such a domain, though PDDL keeps them apart.
fn check_distinct_names(domain: &Domain) -> Result<(), Error> {
    let mut seen: BTreeMap<&str, &'static str> = BTreeMap::new();
    let named = domain
        .types
        .iter()
        .map(|t| ("type", t.name.as_str()))
        .chain(
            domain
                .predicates
                .iter()
                .map(|p| ("predicate", p.name.as_str())),
        )
        .chain(domain.actions.iter().map(|a| ("action", a.name.as_str())));
    for (what, name) in named {
        if let Some(first) = seen.insert(name, what) {
            if first == what && what == "type" {
                continue;
            }
            return Err(Error::IdentifierCollision {
                what: "domain name",
                first: format!("the {first} `{name}`"),
                second: format!("the {what} `{name}`"),
                identifier: name.to_string(),
            });
        }
    }
    Ok(())
}

fn check_name(what: &'static str, name: &str) -> Result<(), Error> {
    if is_safe_identifier(name) && !RESERVED.contains(&name) {
        Ok(())
    } else {
        Err(Error::UnsafeName {
            what,
            name: name.to_string(),
        })
    }
}

/// Type declarations for the classes used, checking that no two classes share a type name.
///
/// With `containers` (the type hierarchy, docs/method.md §6.1) object classes sit below
/// `part`, or `container` for the container classes, and these two below `item`.
fn declare_types(
    classes: &BTreeSet<(NodeKind, String)>,
    always: &[NodeKind],
    containers: Option<&BTreeSet<String>>,
) -> Result<Vec<Typed>, Error> {
    let mut kinds: BTreeSet<NodeKind> = always.iter().copied().collect();
    let mut by_type: BTreeMap<String, (NodeKind, &str)> = BTreeMap::new();
    let supertype = |kind: NodeKind, class: &str| -> Option<&'static str> {
        let containers = containers?;
        (kind == NodeKind::Object).then(|| {
            if containers.contains(class) {
                CONTAINER_TYPE
            } else {
                PART_TYPE
            }
        })
    };
    let mut supertypes: BTreeSet<&'static str> = BTreeSet::new();
    for (kind, class) in classes {
        kinds.insert(*kind);
        let ty = class_type(*kind, class);
        if let Some(sup) = supertype(*kind, class) {
            supertypes.insert(sup);
            // A class named like a supertype is that type itself.
            if ty == PART_TYPE || ty == CONTAINER_TYPE {
                continue;
            }
        }
        if ty == kind_type(*kind) {
            continue;
        }
        if let Some(k) = KINDS.iter().find(|k| kind_type(**k) == ty) {
            return Err(Error::IdentifierCollision {
                what: "class",
                first: class.clone(),
                second: format!("the {} node kind", kind_type(*k)),
                identifier: ty,
            });
        }
        check_name("class", &ty)?;
        if let Some((other_kind, other)) = by_type.insert(ty.clone(), (*kind, class)) {
            if other != class.as_str() || other_kind != *kind {
                return Err(Error::IdentifierCollision {
                    what: "class",
                    first: other.to_string(),
                    second: class.clone(),
                    identifier: ty,
                });
            }
        }
    }
    let mut types: Vec<Typed> = KINDS
        .iter()
        .filter(|k| kinds.contains(k))
        .map(|k| Typed {
            name: kind_type(*k).to_string(),
            ty: Type::object(),
        })
        .collect();
    if containers.is_some() {
        // `part` before `container`, as the hierarchy reads: parts go into containers.
        let order = [PART_TYPE, CONTAINER_TYPE];
        types.extend(
            order
                .iter()
                .filter(|t| supertypes.contains(*t))
                .map(|t| Typed {
                    name: t.to_string(),
                    ty: Type::Name(ITEM_TYPE.to_string()),
                }),
        );
        let mut below: Vec<(usize, String, String)> = by_type
            .into_iter()
            .map(|(name, (kind, class))| {
                let parent = supertype(kind, class).unwrap_or(kind_type(kind));
                let rank = order
                    .iter()
                    .position(|t| *t == parent)
                    .unwrap_or(order.len());
                (rank, name, parent.to_string())
            })
            .collect();
        below.sort();
        types.extend(below.into_iter().map(|(_, name, parent)| Typed {
            name,
            ty: Type::Name(parent),
        }));
    } else {
        types.extend(by_type.into_iter().map(|(name, (kind, _))| Typed {
            name,
            ty: Type::Name(kind_type(kind).to_string()),
        }));
    }
    Ok(types)
}

/// The PDDL type of a skill parameter: the type it is lifted to after a merge, else its class.
pub fn parameter_type(p: &Parameter) -> String {
    match &p.lifted {
        Some(l) => l.ty.clone(),
        None => class_type(p.kind, &p.class),
    }
}

fn atom(a: &LiftedAtom) -> Atom {
    Atom {
        predicate: a.predicate.clone(),
        args: a.args.iter().map(|n| Term::Var(n.clone())).collect(),
    }
}

fn mirrored(a: &Atom) -> Option<Atom> {
    match a.args.as_slice() {
        [x, y] if x != y => Some(Atom {
            predicate: a.predicate.clone(),
            args: vec![y.clone(), x.clone()],
        }),
        _ => None,
    }
}

fn is_symmetric(vocab: &Vocabulary, predicate: &str) -> bool {
    vocab.get(predicate).is_some_and(|p| p.symmetric)
}

/// What a learned domain declares beyond typed STRIPS; both off by default (STRIPS-only tools,
/// pyperplan among them, read neither `:action-costs` nor `=`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DomainOptions {
    /// `:action-costs`: every action ends with `(increase (total-cost) N)`, N its skill's
    /// [`skill_cost`], so a cost-aware planner minimises the robot's travel; problems built for
    /// such a domain say `(= (total-cost) 0)` and `(:metric minimize (total-cost))`.
    pub action_costs: bool,
    /// `:equality`: `(not (= ?a ?b))` for every two parameters whose types may hold one object
    /// (`stack ?x ?y - cube`), as every demonstration bound them to two distinct nodes.
    pub inequality: bool,
}

/// The name of the cost fluent (PDDL's `:action-costs`).
pub const TOTAL_COST: &str = "total-cost";

/// A skill's action cost: the gripper's path through its demonstrated waypoints, in whole
/// millimetres (rounded half away from zero), at least 1.
///
/// Path length rather than the demonstration's duration: the robot replays the waypoints at its
/// configured speed, so its time grows with the path, while the teacher's pauses do not reach
/// the robot. The waypoints are in one frame (a rigid change of frame keeps distances), so the
/// figure is the same wherever the skill is applied. The transit moves the program adds (up to
/// the transit height and across the cell) depend on where the previous skill ended, not on
/// this skill, and are left out. The floor of 1 keeps every action's cost positive (a skill
/// with one waypoint would cost 0, and zero-cost actions make cost-optimal plans arbitrary in
/// their length). Only the kept demonstration counts: a duplicate the library pruned is never
/// run by the robot, so its motion says nothing of the robot's time.
pub fn skill_cost(skill: &Skill) -> u64 {
    let metres: f64 = skill
        .waypoints
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].frame_from_gripper.p, w[1].frame_from_gripper.p);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
        })
        .sum();
    let mm = (metres * 1000.0).round();
    // Finite and non-negative (skills.json refuses non-finite poses); far below u64::MAX.
    if mm.is_finite() && mm >= 1.0 {
        mm as u64
    } else {
        1
    }
}

/// Whether two parameter types may hold one object: equal, or one below the other.
fn types_overlap(parents: &BTreeMap<&str, &str>, a: &str, b: &str) -> bool {
    is_subtype(parents, a, &Type::Name(b.to_string()))
        || is_subtype(parents, b, &Type::Name(a.to_string()))
}

/// The PDDL domain: every vocabulary predicate and every predicate the skills use, declared
/// with typed parameters, and one action per skill with the skill's parameters in order.
pub fn domain_from_library(lib: &Library, vocab: &Vocabulary, name: &str) -> Result<Domain, Error> {
    domain_from_library_with(lib, vocab, name, DomainOptions::default())
}

/// [`domain_from_library`] with the additions `options` asks for (action costs, inequality).
pub fn domain_from_library_with(
    lib: &Library,
    vocab: &Vocabulary,
    name: &str,
    options: DomainOptions,
) -> Result<Domain, Error> {
    check_name("domain name", name)?;
    lib.validate()?;
    let all_params = || lib.skills.iter().flat_map(|s| s.parameters.iter());
    // A merged parameter's classes are declared too, so problems type their objects by class.
    let classes: BTreeSet<(NodeKind, String)> = all_params()
        .flat_map(|p| {
            let merged = p.lifted.iter().flat_map(|l| l.classes.iter());
            std::iter::once(&p.class)
                .chain(merged)
                .map(move |c| (p.kind, c.clone()))
        })
        .collect();
    let containers: BTreeSet<String> = all_params()
        .filter(|p| p.container)
        .map(|p| p.class.clone())
        .collect();
    for skill in &lib.skills {
        for p in &skill.parameters {
            match &p.lifted {
                Some(l) if p.kind != NodeKind::Object || l.ty != PART_TYPE => {
                    return Err(Error::InvalidSkill {
                        skill: skill.name.clone(),
                        message: format!(
                            "parameters: `{}` is lifted to `{}`; only objects lift, to `{PART_TYPE}`",
                            p.name, l.ty
                        ),
                    })
                }
                _ => {}
            }
        }
    }
    let types = declare_types(
        &classes,
        &[NodeKind::Gripper, NodeKind::Spot, NodeKind::Object],
        lib.has_type_hierarchy().then_some(&containers),
    )?;

    // Per predicate: arity and, per argument, the kind types of its uses.
    let mut uses: BTreeMap<String, (usize, Vec<BTreeSet<&'static str>>)> = BTreeMap::new();
    for skill in &lib.skills {
        let kinds: BTreeMap<&str, NodeKind> = skill
            .parameters
            .iter()
            .map(|p| (p.name.as_str(), p.kind))
            .collect();
        for a in skill
            .precondition
            .iter()
            .chain(&skill.add)
            .chain(&skill.delete)
        {
            let entry = uses
                .entry(a.predicate.clone())
                .or_insert_with(|| (a.args.len(), vec![BTreeSet::new(); a.args.len()]));
            if entry.0 != a.args.len() {
                return Err(Error::InvalidSkill {
                    skill: skill.name.clone(),
                    message: format!(
                        "predicate `{}` used with {} and {} arguments",
                        a.predicate,
                        entry.0,
                        a.args.len()
                    ),
                });
            }
            for (slot, arg) in entry.1.iter_mut().zip(&a.args) {
                if let Some(k) = kinds.get(arg.as_str()) {
                    slot.insert(kind_type(*k));
                }
            }
        }
    }
    let declare = |name: &str, arity: usize| -> PredicateDecl {
        let slots = uses.get(name).map(|(_, s)| s.clone()).unwrap_or_default();
        let params = (0..arity)
            .map(|i| {
                let ty = match slots.get(i) {
                    Some(set) if set.len() == 1 => set.iter().next().copied().unwrap_or("object"),
                    _ => "object",
                };
                let var = ["a", "b"]
                    .get(i)
                    .map_or_else(|| format!("a{i}"), std::string::ToString::to_string);
                Typed {
                    name: var,
                    ty: Type::Name(ty.to_string()),
                }
            })
            .collect();
        PredicateDecl {
            name: name.to_string(),
            params,
        }
    };
    let mut predicates = Vec::new();
    for p in &vocab.predicates {
        check_name("predicate", &p.name)?;
        if let Some((arity, _)) = uses.get(&p.name) {
            if *arity != usize::from(p.arity) {
                return Err(Error::Library {
                    message: format!(
                        "predicate `{}` has arity {} in the vocabulary but {arity} in the skills",
                        p.name, p.arity
                    ),
                });
            }
        }
        predicates.push(declare(&p.name, usize::from(p.arity)));
    }
    for (name, (arity, _)) in &uses {
        if vocab.get(name).is_none() {
            predicates.push(declare(name, *arity));
        }
    }

    let parents: BTreeMap<&str, &str> = types
        .iter()
        .filter_map(|t| match &t.ty {
            Type::Name(parent) => Some((t.name.as_str(), parent.as_str())),
            Type::Either(_) => None,
        })
        .collect();
    let mut actions = Vec::with_capacity(lib.skills.len());
    for skill in &lib.skills {
        let params: Vec<Typed> = skill
            .parameters
            .iter()
            .map(|p: &Parameter| Typed {
                name: p.name.clone(),
                ty: Type::Name(parameter_type(p)),
            })
            .collect();
        let mut precondition: Vec<Literal> = skill
            .precondition
            .iter()
            .map(|a| Literal {
                positive: true,
                atom: atom(a),
            })
            .collect();
        if options.inequality {
            for (i, a) in params.iter().enumerate() {
                for b in &params[i + 1..] {
                    let (Type::Name(ta), Type::Name(tb)) = (&a.ty, &b.ty) else {
                        continue;
                    };
                    if types_overlap(&parents, ta, tb) {
                        precondition.push(Literal {
                            positive: false,
                            atom: Atom {
                                predicate: "=".to_string(),
                                args: vec![Term::Var(a.name.clone()), Term::Var(b.name.clone())],
                            },
                        });
                    }
                }
            }
        }
        let mut effect = Vec::new();
        for (positive, atoms) in [(true, &skill.add), (false, &skill.delete)] {
            for a in atoms {
                let lit = atom(a);
                let mirror = if is_symmetric(vocab, &a.predicate) {
                    mirrored(&lit)
                } else {
                    None
                };
                effect.push(Literal {
                    positive,
                    atom: lit,
                });
                if let Some(m) = mirror {
                    effect.push(Literal { positive, atom: m });
                }
            }
        }
        actions.push(Action {
            name: skill.name.clone(),
            params,
            precondition,
            effect,
            cost: options
                .action_costs
                .then(|| Cost::Constant(skill_cost(skill))),
            ..Action::default()
        });
    }
    let mut requirements = vec!["strips".to_string(), "typing".to_string()];
    let preconditions = || actions.iter().flat_map(|a| &a.precondition);
    if preconditions().any(|l| !l.positive) {
        requirements.push("negative-preconditions".to_string());
    }
    if preconditions().any(|l| l.atom.predicate == "=") {
        requirements.push("equality".to_string());
    }
    let mut functions = Vec::new();
    if options.action_costs {
        requirements.push("action-costs".to_string());
        functions.push(PredicateDecl {
            name: TOTAL_COST.to_string(),
            params: Vec::new(),
        });
    }
    let domain = Domain {
        name: name.to_string(),
        requirements,
        types,
        constants: Vec::new(),
        predicates,
        actions,
        functions,
        ..Domain::default()
    };
    check_distinct_names(&domain)?;
    Ok(domain)
}

/// Parent of each declared type.
fn type_parents(domain: &Domain) -> BTreeMap<&str, &str> {
    domain
        .types
        .iter()
        .filter_map(|t| match &t.ty {
            Type::Name(parent) => Some((t.name.as_str(), parent.as_str())),
            Type::Either(_) => None,
        })
        .collect()
}

fn is_subtype<'a>(parents: &BTreeMap<&'a str, &'a str>, mut ty: &'a str, target: &Type) -> bool {
    let targets: Vec<&str> = match target {
        Type::Name(n) => vec![n.as_str()],
        Type::Either(ns) => ns.iter().map(String::as_str).collect(),
    };
    for _ in 0..=parents.len() {
        if targets.contains(&ty) || targets.contains(&"object") {
            return true;
        }
        match parents.get(ty) {
            Some(p) if *p != ty => ty = p,
            _ => return false,
        }
    }
    false
}

/// How two scenes become a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ProblemOptions {
    /// An object of the initial scene that the goal scene lacks is left free (with a note)
    /// instead of refused ([`Error::MissingInGoal`]).
    pub allow_missing: bool,
}

/// A problem built from scenes, and the notes its PDDL text carries as comments.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenesProblem {
    pub problem: Problem,
    /// One line each, without the leading `; ` (objects left free, fixtures).
    pub notes: Vec<String>,
}

impl ScenesProblem {
    /// The problem's PDDL text, the notes first as `; ` comments.
    pub fn to_pddl(&self) -> String {
        let mut text = String::new();
        for note in &self.notes {
            text.push_str("; ");
            text.push_str(note);
            text.push('\n');
        }
        text.push_str(&pddl::print_problem(&self.problem));
        text
    }
}

/// The predicate whose absence keeps skills off a fixed object: no learned pick, unstack or
/// stack applies to an object that is not clear from the top.
pub const CLEAR_PREDICATE: &str = "is_clear_from_top";

/// [`problem_from_scenes`] with the default options: a goal scene that lacks an object of the
/// initial scene is refused.
pub fn problem_from_snapshots(
    init: &Snapshot,
    goal: &Snapshot,
    goal_predicates: &[String],
    domain: &Domain,
    vocab: &Vocabulary,
    name: &str,
) -> Result<Problem, Error> {
    problem_from_scenes(
        init,
        goal,
        goal_predicates,
        domain,
        vocab,
        name,
        ProblemOptions::default(),
    )
    .map(|p| p.problem)
}

/// A problem: `:init` = every triplet of `init` (plus each node's class predicates), `:goal` =
/// the triplets of `goal` whose predicate is in `goal_predicates`.
///
/// Objects are the nodes of `init`, named by their safe identifier and typed with their class
/// type when the domain declares it, else their supertype (`part`, or `container` for a class
/// in a container slot of either scene) when the domain declares it, else their kind type. Init atoms the domain cannot use (an
/// undeclared predicate, or arguments of the wrong type) are left out: no action can test
/// them. A goal that mentions a node absent from `init`, an undeclared predicate or a wrong
/// type is an error.
///
/// An object of `init` that `goal` lacks is an error ([`Error::MissingInGoal`]) unless
/// `options.allow_missing`, which leaves it free and says so in a note. A fixed object
/// (`Snapshot::fixed` of either scene) loses its `is_clear_from_top` init atom, so no skill
/// picks it or stacks on it (a note says so), and a goal atom about it that the initial scene
/// does not already hold is refused ([`Error::MovesFixed`]).
pub fn problem_from_scenes(
    init: &Snapshot,
    goal: &Snapshot,
    goal_predicates: &[String],
    domain: &Domain,
    vocab: &Vocabulary,
    name: &str,
    options: ProblemOptions,
) -> Result<ScenesProblem, Error> {
    check_name("problem name", name)?;
    let problem_err = |message: String| Error::Problem { message };
    let parents = type_parents(domain);
    let declared_types: BTreeSet<&str> = domain.types.iter().map(|t| t.name.as_str()).collect();
    let declared: BTreeMap<&str, &PredicateDecl> = domain
        .predicates
        .iter()
        .map(|p| (p.name.as_str(), p))
        .collect();

    let containers = crate::naming::container_classes([init, goal]);
    let mut objects = Vec::with_capacity(init.nodes.len());
    let mut names: BTreeMap<&str, String> = BTreeMap::new();
    let mut owners: BTreeMap<String, &str> = BTreeMap::new();
    let mut types: BTreeMap<&str, String> = BTreeMap::new();
    // What an object must not be named after (see `object_name`).
    let domain_names: BTreeMap<&str, &'static str> = domain
        .types
        .iter()
        .map(|t| (t.name.as_str(), "type"))
        .chain(
            domain
                .constants
                .iter()
                .map(|c| (c.name.as_str(), "constant")),
        )
        .chain(
            domain
                .predicates
                .iter()
                .map(|p| (p.name.as_str(), "predicate")),
        )
        .chain(domain.actions.iter().map(|a| (a.name.as_str(), "action")))
        .collect();
    // Renamed nodes are noted after the notes on what the problem leaves out.
    let mut renamed = Vec::new();
    for (id, info) in &init.nodes {
        let safe = object_name(id);
        check_name("node", &safe)?;
        if let Some(what) = domain_names.get(safe.as_str()) {
            return Err(Error::NameTaken {
                node: id.clone(),
                name: safe,
                what,
                domain: domain.name.clone(),
            });
        }
        if safe != safe_identifier(id) {
            renamed.push(format!(
                "{safe}: the node `{id}` (`{}` is the name of a type)",
                safe_identifier(id)
            ));
        }
        if let Some(first) = owners.insert(safe.clone(), id) {
            return Err(Error::IdentifierCollision {
                what: "node",
                first: first.to_string(),
                second: id.clone(),
                identifier: safe,
            });
        }
        let class_ty = class_type(info.kind, &info.class);
        // A class the domain does not declare is typed by its supertype when the domain has
        // the hierarchy: a merged skill over `part` applies to a part of any class.
        let super_ty = (info.kind == NodeKind::Object).then(|| {
            if containers.contains(&info.class) {
                CONTAINER_TYPE
            } else {
                PART_TYPE
            }
        });
        let ty = [
            Some(class_ty.as_str()),
            super_ty,
            Some(kind_type(info.kind)),
        ]
        .into_iter()
        .flatten()
        .find(|t| declared_types.contains(t))
        .unwrap_or("object")
        .to_string();
        objects.push(Typed {
            name: safe.clone(),
            ty: Type::Name(ty.clone()),
        });
        names.insert(id, safe);
        types.insert(id, ty);
    }
    objects.sort_by(|a, b| a.name.cmp(&b.name));

    let mut notes = Vec::new();
    for (id, info) in &init.nodes {
        if info.kind == NodeKind::Object && !goal.nodes.contains_key(id) {
            if !options.allow_missing {
                return Err(Error::MissingInGoal { object: id.clone() });
            }
            notes.push(format!(
                "{}: not in the goal scene, left free",
                names[id.as_str()]
            ));
        }
    }
    let fixed: BTreeSet<&str> = init
        .fixed
        .iter()
        .chain(&goal.fixed)
        .map(String::as_str)
        .filter(|id| init.nodes.contains_key(*id))
        .collect();
    // A fixed container keeps its clear atom: no skill stacks on a container's type, and
    // the skills that put parts into it ask for it.
    let is_container = |id: &str| {
        init.nodes
            .get(id)
            .is_some_and(|info| containers.contains(&info.class))
    };
    for id in &fixed {
        notes.push(if is_container(id) {
            format!("{}: fixed, never moved (parts go into it)", names[id])
        } else {
            format!(
                "{}: fixed, never moved and nothing put on it ({CLEAR_PREDICATE} left out)",
                names[id]
            )
        });
    }
    notes.extend(renamed);

    // Ground atom of a triplet if every node is an object; Err(node) otherwise.
    let ground = |t: &Triplet| -> Result<(Atom, Vec<&str>), String> {
        let mut args = Vec::new();
        let mut tys = Vec::new();
        for n in t.nodes() {
            let safe = names.get(n).ok_or_else(|| n.to_string())?;
            args.push(Term::Name(safe.clone()));
            tys.push(types.get(n).map_or("object", String::as_str));
        }
        Ok((
            Atom {
                predicate: t.predicate.clone(),
                args,
            },
            tys,
        ))
    };
    let type_checks = |atom: &Atom, tys: &[&str]| -> bool {
        declared.get(atom.predicate.as_str()).is_some_and(|d| {
            d.params.len() == tys.len()
                && d.params
                    .iter()
                    .zip(tys)
                    .all(|(p, t)| is_subtype(&parents, t, &p.ty))
        })
    };

    let mut init_atoms: BTreeSet<Atom> = BTreeSet::new();
    let mut facts: Vec<Triplet> = init.triplets.iter().cloned().collect();
    for (id, info) in &init.nodes {
        facts.extend(
            class_predicates_of(info.kind, &info.class)
                .iter()
                .map(|p| Triplet::unary(p, id)),
        );
    }
    for t in &facts {
        if t.predicate == CLEAR_PREDICATE
            && fixed.contains(t.from.as_str())
            && !is_container(&t.from)
        {
            continue;
        }
        let (atom, tys) = ground(t).map_err(|n| {
            problem_err(format!(
                "init: triplet {}({}, {}) mentions `{n}`, which is not a node of the scene",
                t.predicate, t.from, t.to
            ))
        })?;
        if !type_checks(&atom, &tys) {
            continue;
        }
        if is_symmetric(vocab, &atom.predicate) {
            if let Some(m) = mirrored(&atom) {
                init_atoms.insert(m);
            }
        }
        init_atoms.insert(atom);
    }

    let mut goal_atoms: BTreeSet<Atom> = BTreeSet::new();
    for t in goal
        .triplets
        .iter()
        .filter(|t| goal_predicates.contains(&t.predicate))
    {
        let t = canonical(t, vocab);
        let (atom, tys) = ground(&t)
            .map_err(|n| problem_err(format!("goal: node `{n}` is not in the initial scene")))?;
        if !declared.contains_key(atom.predicate.as_str()) {
            return Err(problem_err(format!(
                "goal: predicate `{}` is not declared in domain `{}`",
                atom.predicate, domain.name
            )));
        }
        if !type_checks(&atom, &tys) {
            return Err(problem_err(format!(
                "goal: {}({}) does not match the declaration of `{}` in domain `{}`",
                t.predicate,
                t.nodes().collect::<Vec<_>>().join(", "),
                atom.predicate,
                domain.name
            )));
        }
        // A fixed container stays where it is, but parts go into it: its container slot
        // (`is_inside(o, c)`'s c) is no move of it.
        let container_slot = |n: &str| {
            crate::naming::CONTAINER_SLOTS
                .iter()
                .any(|(p, slot)| *p == t.predicate && t.nodes().nth(*slot) == Some(n))
        };
        if let Some(object) = t.nodes().find(|n| fixed.contains(*n) && !container_slot(n)) {
            if !init_atoms.contains(&atom) {
                return Err(Error::MovesFixed {
                    object: object.to_string(),
                    atom: format!(
                        "{}({})",
                        t.predicate,
                        t.nodes().collect::<Vec<_>>().join(", ")
                    ),
                });
            }
        }
        goal_atoms.insert(atom);
    }
    // A domain with action costs: plans are measured by them, from 0.
    let costed = domain
        .functions
        .iter()
        .any(|f| f.name == TOTAL_COST && f.params.is_empty());
    let problem = Problem {
        name: name.to_string(),
        domain: domain.name.clone(),
        requirements: Vec::new(),
        objects,
        init: init_atoms.into_iter().collect(),
        goal: goal_atoms
            .into_iter()
            .map(|atom| Literal {
                positive: true,
                atom,
            })
            .collect(),
        numeric_init: if costed {
            vec![(
                Atom {
                    predicate: TOTAL_COST.to_string(),
                    args: Vec::new(),
                },
                0,
            )]
        } else {
            Vec::new()
        },
        metric: costed,
        ..Problem::default()
    };
    Ok(ScenesProblem { problem, notes })
}

#[cfg(test)]
mod tests;
