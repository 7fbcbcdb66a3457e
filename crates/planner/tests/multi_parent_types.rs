//! A type listed under two parents has both (IPC's storage declares `area` under `object` and
//! `surface`): it parses, prints and parses back the same, and its objects fill parameters of
//! either parent in grounding and in the validator.

use planner::validate::{validate, Validation};
use planner::{Engine, Options, SearchLimits, Status};

/// After storage (IPC 2006): `area` is an object and a surface; crates may be dropped on
/// surfaces only.
const DOMAIN: &str = "(define (domain two-parents)
  (:requirements :strips :typing)
  (:types hoist surface place area - object
          container depot - place
          storearea transitarea - area
          area crate - surface)
  (:predicates (holding ?h - hoist ?c - crate) (on ?c - crate ?s - surface)
               (free ?h - hoist) (in ?a - area ?p - place))
  (:action drop
    :parameters (?h - hoist ?c - crate ?s - surface)
    :precondition (holding ?h ?c)
    :effect (and (on ?c ?s) (free ?h) (not (holding ?h ?c)))))";

const PROBLEM: &str = "(define (problem p) (:domain two-parents)
  (:objects h - hoist c - crate s - storearea d - depot)
  (:init (holding h c) (in s d))
  (:goal (on c s)))";

#[test]
fn a_type_under_two_parents_parses_and_prints_back_the_same() {
    let domain = pddl::parse_domain(DOMAIN, "domain.pddl").expect("two parents are allowed");
    let area_parents: Vec<String> = domain
        .types
        .iter()
        .filter(|t| t.name == "area")
        .map(|t| format!("{:?}", t.ty))
        .collect();
    assert_eq!(area_parents.len(), 2, "{area_parents:?}");
    let printed = pddl::print_domain(&domain);
    let again = pddl::parse_domain(&printed, "printed").expect("printed domain parses");
    assert_eq!(again, domain, "{printed}");
}

#[test]
fn an_object_of_a_two_parent_type_fills_either_parent() {
    let domain = pddl::parse_domain(DOMAIN, "domain.pddl").unwrap();
    let problem = pddl::parse_problem_for_domain(PROBLEM, "problem.pddl", &domain).unwrap();
    let options = Options {
        engine: Engine::Satisficing,
        limits: SearchLimits::default(),
    };
    let solution = planner::solve(&domain, &problem, &options).expect("grounds");
    let Status::Solved(plan) = &solution.status else {
        panic!("a storearea is a surface: {:?}", solution.status)
    };
    assert_eq!(
        planner::plan::format_plan(plan).lines().next(),
        Some("(drop h c s)")
    );
    assert_eq!(
        validate(&domain, &problem, plan).expect("names the task"),
        Validation::Valid { cost: 1 }
    );
}

#[test]
fn a_cycle_through_a_second_parent_is_refused() {
    let cyclic = "(define (domain d) (:requirements :typing)
      (:types a - object b - a a - b))";
    let err = pddl::parse_domain(cyclic, "d.pddl")
        .unwrap_err()
        .to_string();
    assert!(err.contains("is its own ancestor"), "{err}");
}
