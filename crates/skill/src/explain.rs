//! The skill vocabulary of explanations: what each atomic skill kind does to the semantic
//! network (the predicates of Table 3), and the one phrase table with which `semskill plan`
//! and the study say what to demonstrate ("no skill takes a cube off another cube:
//! demonstrate unstack"). Knows nothing of the planner: callers hand it the effects no action
//! provides as plain [`Lack`]s.

use crate::library::SkillKind;
use std::fmt;

/// The atomic kinds, in the order messages list them.
pub const ATOMIC: [SkillKind; 4] = [
    SkillKind::Pick,
    SkillKind::Place,
    SkillKind::Stack,
    SkillKind::Unstack,
];

const HOLDING: &str = "is_holding";
const GRIPPER_EMPTY: &str = "is_gripper_empty";
const OCCUPYING: &str = "is_occupying_spot";
const SPOT_EMPTY: &str = "is_spot_empty";
const STACKED: &str = "is_stacked_on";
const CLEAR: &str = "is_clear_from_top";

/// The semantic network's predicates that skills change (Table 3 names).
pub const PREDICATES: [&str; 6] = [
    HOLDING,
    GRIPPER_EMPTY,
    OCCUPYING,
    SPOT_EMPTY,
    STACKED,
    CLEAR,
];

/// What a skill of each atomic kind makes true and false, as every teacher demonstrates it.
fn effects(kind: SkillKind) -> (&'static [&'static str], &'static [&'static str]) {
    match kind {
        SkillKind::Pick => (&[HOLDING, SPOT_EMPTY], &[GRIPPER_EMPTY, OCCUPYING]),
        SkillKind::Place => (&[GRIPPER_EMPTY, OCCUPYING], &[HOLDING, SPOT_EMPTY]),
        SkillKind::Stack => (&[GRIPPER_EMPTY, STACKED], &[HOLDING, CLEAR]),
        SkillKind::Unstack => (&[HOLDING, CLEAR], &[GRIPPER_EMPTY, STACKED]),
        SkillKind::PickAndPlace | SkillKind::PickFrom | SkillKind::PlaceInto | SkillKind::Other => {
            (&[], &[])
        }
    }
}

/// What a skill of `kind` does, after "no skill": `takes a cube off another cube`.
pub fn what_it_does(kind: SkillKind, noun: &str) -> String {
    let a = article(noun);
    match kind {
        SkillKind::Pick => format!("lifts {a} {noun} off a spot"),
        SkillKind::Place => format!("puts a held {noun} down on a spot"),
        SkillKind::Stack => format!("puts a held {noun} on another {noun}"),
        SkillKind::Unstack => format!("takes {a} {noun} off another {noun}"),
        SkillKind::PickAndPlace => format!("carries {a} {noun} from one spot to another"),
        SkillKind::PickFrom => format!("takes {a} {noun} out of a container"),
        SkillKind::PlaceInto => format!("puts a held {noun} into a container"),
        SkillKind::Other => "does what is needed".to_string(),
    }
}

fn article(noun: &str) -> &'static str {
    if noun.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// The kind a skills.json kind name stands for (`pick`, …, `pick_and_place`).
pub fn kind_named(name: &str) -> Option<SkillKind> {
    [
        SkillKind::Pick,
        SkillKind::Place,
        SkillKind::Stack,
        SkillKind::Unstack,
        SkillKind::PickAndPlace,
    ]
    .into_iter()
    .find(|k| k.base_name() == Some(name))
}

/// A skill to demonstrate by its name's parts: the kind and, for the kinds named by a
/// container's class ([`SkillKind::named_by_class`]), that class (`place_into_tray`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct SkillRole {
    pub kind: SkillKind,
    pub class: Option<String>,
    /// The part class the skill must take, when the domain has the role for other classes
    /// only (`place` learned for cylinders, needed for a cube): written `place[cube]`.
    pub part: Option<String>,
}

impl SkillRole {
    /// The skill's name base: `pick`, `place_into_tray`.
    pub fn name(&self) -> String {
        let base = self.kind.base_name().unwrap_or("skill");
        match &self.class {
            Some(class) if self.kind.named_by_class() => format!("{base}_{class}"),
            _ => base.to_string(),
        }
    }

    /// What to demonstrate: the name, and the part class if any (`place with a cube`).
    pub fn label(&self) -> String {
        match &self.part {
            Some(part) => format!("{} with {} {part}", self.name(), article(part)),
            None => self.name(),
        }
    }

    /// What it does, after "no skill": `puts a held part into a tray` (the part class, if
    /// any, for `noun`).
    pub fn does(&self, noun: &str) -> String {
        let noun = self.part.as_deref().unwrap_or(noun);
        match (&self.class, self.kind) {
            (Some(class), SkillKind::PickFrom) => {
                format!(
                    "takes {} {noun} out of {} {class}",
                    article(noun),
                    article(class)
                )
            }
            (Some(class), SkillKind::PlaceInto) => {
                format!("puts a held {noun} into {} {class}", article(class))
            }
            _ => what_it_does(self.kind, noun),
        }
    }
}

/// The role a skill name base stands for: `unstack`, `pick_from_tray` (class `tray`);
/// `None` for a name no kind has.
pub fn role_named(name: &str) -> Option<SkillRole> {
    if let Some((role, part)) = name.strip_suffix(']').and_then(|n| n.split_once('[')) {
        return role_named(role)
            .filter(|r| r.part.is_none())
            .map(|r| SkillRole {
                part: Some(part.to_string()),
                ..r
            });
    }
    if let Some(kind) = kind_named(name) {
        return Some(SkillRole {
            kind,
            class: None,
            part: None,
        });
    }
    [SkillKind::PickFrom, SkillKind::PlaceInto]
        .into_iter()
        .find_map(|kind| {
            let class = name.strip_prefix(kind.base_name()?)?.strip_prefix('_')?;
            (!class.is_empty()).then(|| SkillRole {
                kind,
                class: Some(class.to_string()),
                part: None,
            })
        })
}

/// What to demonstrate so that a task gets a plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Need {
    /// A skill of each of these kinds.
    All { kinds: Vec<SkillKind>, noun: String },
    /// A skill of any one of these kinds.
    AnyOf { kinds: Vec<SkillKind>, noun: String },
    /// A skill of each of these roles (kinds with their containers' classes), in the
    /// order of [`Need::roles`].
    Roles { roles: Vec<SkillRole>, noun: String },
    /// `object` rests on no spot and on no other object in the initial scene, so no skill
    /// can grasp it: the scene, not the skills, is at fault.
    Ungraspable { object: String, noun: String },
}

impl Need {
    /// Skills of all `kinds` (sorted, without repeats), objects called `noun` (`cube`).
    pub fn all(kinds: &[SkillKind], noun: &str) -> Need {
        Need::All {
            kinds: sorted(kinds),
            noun: noun.to_string(),
        }
    }
}

impl Need {
    /// Skills of all `roles`, listed as [`Need::all`] lists kinds (atomic kinds first), then
    /// the container kinds by class; without repeats.
    pub fn roles(roles: &[SkillRole], noun: &str) -> Need {
        let order = |r: &SkillRole| {
            ORDER
                .iter()
                .position(|k| *k == r.kind)
                .unwrap_or(ORDER.len())
        };
        let mut roles = roles.to_vec();
        roles.sort_by(|a, b| {
            order(a)
                .cmp(&order(b))
                .then_with(|| a.class.cmp(&b.class))
                .then_with(|| a.part.cmp(&b.part))
        });
        roles.dedup();
        Need::Roles {
            roles,
            noun: noun.to_string(),
        }
    }
}

/// Kinds in the order messages list them.
const ORDER: [SkillKind; 8] = [
    SkillKind::Pick,
    SkillKind::Place,
    SkillKind::Stack,
    SkillKind::Unstack,
    SkillKind::PickFrom,
    SkillKind::PlaceInto,
    SkillKind::PickAndPlace,
    SkillKind::Other,
];

fn sorted(kinds: &[SkillKind]) -> Vec<SkillKind> {
    ATOMIC
        .into_iter()
        .chain([SkillKind::PickAndPlace, SkillKind::Other])
        .filter(|k| kinds.contains(k))
        .collect()
}

fn names(kinds: &[SkillKind], conjunction: &str) -> String {
    let names: Vec<&str> = kinds.iter().filter_map(|k| k.base_name()).collect();
    match names.as_slice() {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} {conjunction} {last}", init.join(", ")),
    }
}

/// `no skill takes a cube off another cube: demonstrate unstack`; several kinds:
/// `no skill lifts a cube off a spot, and none takes a cube off another cube: demonstrate
/// pick and unstack` (all needed) or `no skill puts a held cube down on a spot or puts a held
/// cube on another cube: demonstrate place or stack` (any one).
impl fmt::Display for Need {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Need::All { kinds, noun } => {
                let does: Vec<String> = kinds.iter().map(|k| what_it_does(*k, noun)).collect();
                write!(
                    f,
                    "no skill {}: demonstrate {}",
                    does.join(", and none "),
                    names(kinds, "and")
                )
            }
            Need::AnyOf { kinds, noun } => {
                let does: Vec<String> = kinds.iter().map(|k| what_it_does(*k, noun)).collect();
                write!(
                    f,
                    "no skill {}: demonstrate {}",
                    does.join(" or "),
                    names(kinds, "or")
                )
            }
            Need::Roles { roles, noun } => {
                let does: Vec<String> = roles.iter().map(|r| r.does(noun)).collect();
                let names: Vec<String> = roles.iter().map(SkillRole::label).collect();
                let names = match names.as_slice() {
                    [] => String::new(),
                    [one] => one.clone(),
                    [init @ .., last] => format!("{} and {last}", init.join(", ")),
                };
                write!(
                    f,
                    "no skill {}: demonstrate {names}",
                    does.join(", and none ")
                )
            }
            Need::Ungraspable { object, noun } => write!(
                f,
                "no skill can grasp {object}: in the initial scene it rests on no spot and on no other {noun} (check the scene)"
            ),
        }
    }
}

/// An effect no action of a domain provides: make `predicate(args)` true (`adds`) or false;
/// `None` arguments are open (any object).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lack {
    pub predicate: String,
    pub args: Vec<Option<String>>,
    pub adds: bool,
}

/// Whether a domain's predicates are the semantic network's, so that its explanations can be
/// phrased in skills: every predicate skills change is declared.
pub fn speaks_skills<'a>(predicates: impl IntoIterator<Item = &'a str>) -> bool {
    let declared: Vec<&str> = predicates.into_iter().collect();
    PREDICATES.iter().all(|p| declared.contains(p))
}

/// The argument position of the object a predicate is about (`is_holding ?g ?x`: 1).
fn object_position(predicate: &str) -> Option<usize> {
    match predicate {
        HOLDING => Some(1),
        OCCUPYING | STACKED | CLEAR => Some(0),
        _ => None,
    }
}

/// What to demonstrate so that no effect in `lacks` is missing, or `None` when some lack is
/// not a skill's effect (the caller then keeps the planner's own words).
///
/// `init` is the initial state as `(predicate, arguments)`: an object a missing grasp is
/// about is taken by the kind that fits where it rests (`pick` from a spot, `unstack` from
/// another object; resting on neither, the scene is at fault). `type_of` names an object's
/// type, for the noun of the message (`cube`; `object` when unknown).
pub fn need_for(
    lacks: &[Lack],
    init: &[(String, Vec<String>)],
    type_of: impl Fn(&str) -> Option<String>,
) -> Option<Need> {
    let mut sets: Vec<Vec<SkillKind>> = Vec::new();
    let mut noun: Option<String> = None;
    for lack in lacks {
        let object = object_position(&lack.predicate)
            .and_then(|i| lack.args.get(i))
            .and_then(|a| a.as_deref());
        if noun.is_none() {
            noun = object.and_then(&type_of);
        }
        let mut kinds: Vec<SkillKind> = ATOMIC
            .into_iter()
            .filter(|k| {
                let (adds, deletes) = effects(*k);
                let list = if lack.adds { adds } else { deletes };
                list.contains(&lack.predicate.as_str())
            })
            .collect();
        if kinds.is_empty() {
            return None;
        }
        if lack.adds && lack.predicate == HOLDING {
            if let Some(o) = object {
                let rests_on = |p: &str| {
                    init.iter()
                        .any(|(q, args)| q == p && args.first().is_some_and(|a| a == o))
                };
                kinds = match (rests_on(OCCUPYING), rests_on(STACKED)) {
                    (true, _) => vec![SkillKind::Pick],
                    (false, true) => vec![SkillKind::Unstack],
                    (false, false) => {
                        return Some(Need::Ungraspable {
                            object: o.to_string(),
                            noun: noun.unwrap_or_else(|| "object".into()),
                        })
                    }
                };
            }
        }
        if !sets.contains(&kinds) {
            sets.push(kinds);
        }
    }
    let noun = noun.unwrap_or_else(|| "object".into());
    match sets.as_slice() {
        [] => None,
        [one] if one.len() == 1 => Some(Need::all(one, &noun)),
        [one] => Some(Need::AnyOf {
            kinds: sorted(one),
            noun,
        }),
        many => {
            let all: Vec<SkillKind> = many.iter().flatten().copied().collect();
            Some(Need::all(&all, &noun))
        }
    }
}

/// [`need_for`] on a PDDL task: `None` unless the domain [`speaks_skills`].
pub fn need_in_task(
    domain: &pddl::Domain,
    problem: &pddl::Problem,
    lacks: &[Lack],
) -> Option<Need> {
    if !speaks_skills(domain.predicates.iter().map(|p| p.name.as_str())) {
        return None;
    }
    let name = |t: &pddl::Term| match t {
        pddl::Term::Name(n) | pddl::Term::Var(n) => n.clone(),
    };
    let init: Vec<(String, Vec<String>)> = problem
        .init
        .iter()
        .map(|a| (a.predicate.clone(), a.args.iter().map(name).collect()))
        .collect();
    let type_of = |object: &str| {
        problem
            .objects
            .iter()
            .chain(&domain.constants)
            .find(|o| o.name == object)
            .and_then(|o| match &o.ty {
                pddl::Type::Name(t) => Some(t.clone()),
                pddl::Type::Either(_) => None,
            })
    };
    need_for(lacks, &init, type_of)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lack(predicate: &str, args: &[Option<&str>], adds: bool) -> Lack {
        Lack {
            predicate: predicate.into(),
            args: args.iter().map(|a| a.map(str::to_string)).collect(),
            adds,
        }
    }

    fn init(atoms: &[(&str, &[&str])]) -> Vec<(String, Vec<String>)> {
        atoms
            .iter()
            .map(|(p, a)| {
                (
                    p.to_string(),
                    a.iter().map(std::string::ToString::to_string).collect(),
                )
            })
            .collect()
    }

    fn cube(_: &str) -> Option<String> {
        Some("cube".into())
    }

    #[test]
    fn the_phrase_table_says_what_each_kind_does_and_what_to_demonstrate() {
        assert_eq!(
            Need::all(&[SkillKind::Unstack], "cube").to_string(),
            "no skill takes a cube off another cube: demonstrate unstack"
        );
        assert_eq!(
            Need::all(&[SkillKind::Unstack, SkillKind::Pick], "cube").to_string(),
            "no skill lifts a cube off a spot, and none takes a cube off another cube: demonstrate pick and unstack"
        );
        assert_eq!(
            Need::AnyOf {
                kinds: vec![SkillKind::Place, SkillKind::Stack],
                noun: "block".into()
            }
            .to_string(),
            "no skill puts a held block down on a spot or puts a held block on another block: demonstrate place or stack"
        );
        assert_eq!(
            what_it_does(SkillKind::Pick, "object"),
            "lifts an object off a spot"
        );
        for k in ATOMIC {
            assert_eq!(kind_named(k.base_name().unwrap()), Some(k));
        }
        assert_eq!(kind_named("teleport"), None);
    }

    #[test]
    fn roles_named_by_a_container_read_with_its_class_and_atomic_ones_as_kinds() {
        let role = |name: &str| role_named(name).expect(name);
        assert_eq!(
            role("pick_from_tray"),
            SkillRole {
                kind: SkillKind::PickFrom,
                class: Some("tray".into()),
                part: None,
            }
        );
        assert_eq!(
            Need::roles(&[role("place[cube]")], "part").to_string(),
            "no skill puts a held cube down on a spot: demonstrate place with a cube"
        );
        assert_eq!(
            role("pick_from_tray[cylinder]").label(),
            "pick_from_tray with a cylinder"
        );
        assert_eq!(role("place_into_bin").name(), "place_into_bin");
        assert_eq!(role("unstack").class, None);
        assert_eq!(role_named("pick_from"), None);
        assert_eq!(role_named("teleport"), None);
        assert_eq!(
            Need::roles(&[role("place_into_tray"), role("pick_from_tray")], "part").to_string(),
            "no skill takes a part out of a tray, and none puts a held part into a tray: demonstrate pick_from_tray and place_into_tray"
        );
        // Atomic roles alone read exactly as the kinds do.
        for kinds in [
            vec![SkillKind::Unstack],
            vec![SkillKind::Stack, SkillKind::Pick],
        ] {
            let roles: Vec<SkillRole> = kinds
                .iter()
                .map(|k| SkillRole {
                    kind: *k,
                    class: None,
                    part: None,
                })
                .collect();
            assert_eq!(
                Need::roles(&roles, "cube").to_string(),
                Need::all(&kinds, "cube").to_string()
            );
        }
        assert_eq!(
            Need::roles(&[role("pick"), role("place_into_tray")], "part").to_string(),
            "no skill lifts a part off a spot, and none puts a held part into a tray: demonstrate pick and place_into_tray"
        );
    }

    #[test]
    fn the_table_speaks_the_networks_vocabulary() {
        let table3 = semnet::Vocabulary::table3();
        for p in PREDICATES {
            assert!(table3.get(p).is_some(), "{p}");
        }
        assert!(speaks_skills(
            table3.predicates.iter().map(|p| p.name.as_str())
        ));
        assert!(!speaks_skills(["on", "clear", "holding", "handempty"]));
        // Each predicate a skill changes is changed both ways by some kind.
        for p in PREDICATES {
            assert!(ATOMIC.iter().any(|k| effects(*k).0.contains(&p)), "{p}");
            assert!(ATOMIC.iter().any(|k| effects(*k).1.contains(&p)), "{p}");
        }
    }

    #[test]
    fn a_cube_that_can_never_be_cleared_again_needs_unstack() {
        let lacks = [
            lack(CLEAR, &[Some("cube_green")], true),
            lack(CLEAR, &[Some("cube_red")], true),
        ];
        assert_eq!(
            need_for(&lacks, &[], cube),
            Some(Need::all(&[SkillKind::Unstack], "cube"))
        );
    }

    #[test]
    fn a_grasp_is_asked_of_the_kind_that_fits_where_the_object_rests() {
        let holding = [lack(HOLDING, &[None, Some("cube_yellow")], true)];
        let on_spot = init(&[(OCCUPYING, &["cube_yellow", "spot_a"])]);
        let on_cube = init(&[(STACKED, &["cube_yellow", "cube_red"])]);
        assert_eq!(
            need_for(&holding, &on_spot, cube),
            Some(Need::all(&[SkillKind::Pick], "cube"))
        );
        assert_eq!(
            need_for(&holding, &on_cube, cube),
            Some(Need::all(&[SkillKind::Unstack], "cube"))
        );
        let floating = need_for(&holding, &[], cube).unwrap();
        assert_eq!(
            floating.to_string(),
            "no skill can grasp cube_yellow: in the initial scene it rests on no spot and on no other cube (check the scene)"
        );
    }

    #[test]
    fn effects_several_kinds_provide_ask_for_any_one_and_unknown_ones_for_nothing() {
        let empty_gripper = [lack(GRIPPER_EMPTY, &[Some("gripper")], true)];
        assert_eq!(
            need_for(&empty_gripper, &[], |_| None),
            Some(Need::AnyOf {
                kinds: vec![SkillKind::Place, SkillKind::Stack],
                noun: "object".into()
            })
        );
        assert_eq!(
            need_for(&[lack(STACKED, &[Some("a"), Some("b")], true)], &[], cube),
            Some(Need::all(&[SkillKind::Stack], "cube"))
        );
        assert_eq!(need_for(&[lack("is_painted", &[], true)], &[], cube), None);
        assert_eq!(need_for(&[], &[], cube), None);
    }
}
