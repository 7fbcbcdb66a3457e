//! The PDDL syntax tree: STRIPS with typing, negative preconditions, equality and constants.
//!
//! Names are stored lower-cased (PDDL is case-insensitive), variables without their `?`.
//! Preconditions, goals and effects are flat conjunctions of literals: that is all the
//! supported fragment can express, and it keeps every consumer simple.

/// A type expression in a typed list: a single type or `(either t1 t2 …)`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Type {
    Name(String),
    Either(Vec<String>),
}

impl Type {
    /// The implicit type of untyped names.
    pub fn object() -> Type {
        Type::Name("object".to_string())
    }
}

/// A name with its type: a typed variable (`?x - block`), object, constant or type.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Typed {
    pub name: String,
    pub ty: Type,
}

/// An argument of an atom.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Term {
    /// A variable, without the leading `?`.
    Var(String),
    /// An object or constant name.
    Name(String),
}

/// `(predicate arg …)`; the predicate `=` is equality.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Atom {
    pub predicate: String,
    pub args: Vec<Term>,
}

/// An atom or its negation.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Literal {
    pub positive: bool,
    pub atom: Atom,
}

/// `(:predicates (name ?a - t …) …)`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PredicateDecl {
    pub name: String,
    pub params: Vec<Typed>,
}

/// `(:action name :parameters (…) :precondition (and …) :effect (and …))`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Action {
    pub name: String,
    pub params: Vec<Typed>,
    /// Conjunction of literals (empty = true).
    pub precondition: Vec<Literal>,
    /// Positive literals are adds, negative ones deletes.
    pub effect: Vec<Literal>,
}

/// A domain file.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Domain {
    pub name: String,
    /// Requirement keywords without the colon, as declared (`strips`, `typing`, …).
    pub requirements: Vec<String>,
    /// Declared types with their parent (`object` when none is given).
    pub types: Vec<Typed>,
    pub constants: Vec<Typed>,
    pub predicates: Vec<PredicateDecl>,
    pub actions: Vec<Action>,
}

/// A problem file.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Problem {
    pub name: String,
    pub domain: String,
    pub requirements: Vec<String>,
    pub objects: Vec<Typed>,
    /// Ground atoms true initially (closed world: everything else is false).
    pub init: Vec<Atom>,
    /// Conjunction of ground literals.
    pub goal: Vec<Literal>,
}
