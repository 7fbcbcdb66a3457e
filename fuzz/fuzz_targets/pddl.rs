#![no_main]
//! Fuzz target: the PDDL parser must never panic, on domains, problems, or a problem checked
//! against a domain; whatever parses must print and parse back to the same tree.

use std::sync::OnceLock;

const DOMAIN: &str = "(define (domain cell) (:requirements :strips :typing :negative-preconditions :equality)
  (:types cube spot - thing) (:constants table - spot)
  (:predicates (on ?x - cube ?y - thing) (clear ?x - thing) (holding ?x - cube) (free))
  (:action pick :parameters (?x - cube ?y - thing)
    :precondition (and (free) (on ?x ?y) (clear ?x) (not (= ?x ?y)))
    :effect (and (holding ?x) (not (free)) (not (on ?x ?y)) (clear ?y))))";

fn cell() -> Option<&'static pddl::Domain> {
    static CELL: OnceLock<Option<pddl::Domain>> = OnceLock::new();
    CELL.get_or_init(|| pddl::parse_domain(DOMAIN, "cell.pddl").ok())
        .as_ref()
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(domain) = pddl::parse_domain(text, "fuzz.pddl") {
        let printed = pddl::print_domain(&domain);
        let again = pddl::parse_domain(&printed, "printed.pddl");
        assert_eq!(again.as_ref(), Ok(&domain), "domain round trip:\n{printed}");
    }
    if let Ok(problem) = pddl::parse_problem(text, "fuzz.pddl") {
        let printed = pddl::print_problem(&problem);
        let again = pddl::parse_problem(&printed, "printed.pddl");
        assert_eq!(again.as_ref(), Ok(&problem), "problem round trip:\n{printed}");
    }
    if let Some(domain) = cell() {
        let _ = pddl::parse_problem_for_domain(text, "fuzz.pddl", domain);
    }
});
