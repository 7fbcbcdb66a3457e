//! Unit tests of `landmarks`.

use super::*;
use crate::ground::{ground, Grounded};

const DOMAIN: &str = include_str!("../../../tests/fixtures/blocks-domain.pddl");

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

const SUSSMAN: &str = include_str!("../../../tests/fixtures/blocks-problem.pddl");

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
