//! Brute-force oracle: breadth-first search over the explicit lifted state space agrees with
//! the planner on solvability (every configuration) and on plan cost (optimal ones).
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

mod common;

use common::{
    check_plan, lifted_bfs, lifted_dijkstra, plan_cost, random_cost_task, random_task,
    reachable_states, Oracle,
};
use planner::{Planner, SearchLimits, Status};
use proptest::prelude::*;

const MAX_STATES: usize = 4000;

fn check(seed: u64) -> Result<(), TestCaseError> {
    let (domain, problem) = random_task(seed);
    let oracle = lifted_bfs(&domain, &problem, MAX_STATES);
    if oracle == Oracle::TooBig {
        return Ok(());
    }
    for config in planner::solve::CONFIGS {
        let planner = Planner::from_config(config).expect("known config");
        let solution = planner
            .solve(&domain, &problem, SearchLimits::default())
            .map_err(|e| TestCaseError::fail(format!("seed {seed} {config}: error {e}")))?;
        match (&solution.status, oracle) {
            (Status::Solved(plan), Oracle::Solvable(n)) => {
                let s = plan_steps!(plan);
                check_plan(&domain, &problem, plan).map_err(|e| {
                    TestCaseError::fail(format!("seed {seed} {config}: invalid plan: {e}"))
                })?;
                // lama-first improves plans of tasks with at most 100 operators by A* within
                // 1,000 evaluations: where no more states are reachable, that A* is complete,
                // so the plan must be optimal too.
                let improved = *config == "lama-first"
                    && solution.num_operators <= 100
                    && reachable_states(&domain, &problem, 1000).is_some();
                if planner.is_optimal() || improved {
                    prop_assert_eq!(s.len(), n, "seed {} {}: not optimal", seed, config);
                } else {
                    prop_assert!(s.len() >= n, "seed {} {}: shorter than optimal", seed, config);
                }
            }
            (Status::Unsolvable(_), Oracle::Unsolvable) => {}
            (status, oracle) => {
                return Err(TestCaseError::fail(format!(
                    "seed {seed} {config}: planner {status:?}, oracle {oracle:?}\n{domain:#?}\n{problem:#?}"
                )))
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn planner_agrees_with_breadth_first_oracle(seed in any::<u64>()) {
        check(seed)?;
    }
}

/// The generator must produce a healthy mix, or the property above proves little.
#[test]
fn random_tasks_cover_solvable_and_unsolvable_cases() {
    let mut solvable = 0;
    let mut unsolvable = 0;
    let mut long = 0;
    let mut lengths = std::collections::BTreeMap::new();
    for seed in 0..300 {
        let (d, p) = random_task(seed);
        match lifted_bfs(&d, &p, MAX_STATES) {
            Oracle::Solvable(n) => {
                solvable += 1;
                *lengths.entry(n).or_insert(0) += 1;
                if n >= 2 {
                    long += 1;
                }
            }
            Oracle::Unsolvable => unsolvable += 1,
            Oracle::TooBig => {}
        }
    }
    eprintln!("solvable {solvable} unsolvable {unsolvable} lengths {lengths:?}");
    assert!(solvable >= 50, "solvable {solvable}");
    assert!(unsolvable >= 30, "unsolvable {unsolvable}");
    assert!(long >= 20, "plans of length ≥ 2: {long}");
}

#[test]
fn fixed_seeds_agree() {
    for seed in 0..200 {
        check(seed).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// With action costs: optimal configurations and the anytime mode (which, without a
/// deadline, stops only on a proof that nothing is cheaper) find the cheapest plan's cost;
/// every other configuration a valid plan no cheaper.
fn check_costs(seed: u64) -> Result<(), TestCaseError> {
    let (domain, problem) = random_cost_task(seed);
    let oracle = lifted_dijkstra(&domain, &problem, MAX_STATES);
    if oracle == Oracle::TooBig {
        return Ok(());
    }
    for config in planner::solve::CONFIGS {
        let planner = Planner::from_config(config).expect("known config");
        let solution = planner
            .solve(&domain, &problem, SearchLimits::default())
            .map_err(|e| TestCaseError::fail(format!("seed {seed} {config}: error {e}")))?;
        match (&solution.status, oracle) {
            (Status::Solved(plan), Oracle::Solvable(best)) => {
                check_plan(&domain, &problem, plan).map_err(|e| {
                    TestCaseError::fail(format!("seed {seed} {config}: invalid plan: {e}"))
                })?;
                let cost = plan_cost(&domain, &problem, plan);
                prop_assert_eq!(solution.cost as usize, cost, "seed {} {}", seed, config);
                prop_assert!(solution.general_cost);
                if planner.is_optimal() || planner.is_anytime() {
                    prop_assert_eq!(cost, best, "seed {} {}: not optimal", seed, config);
                } else {
                    prop_assert!(cost >= best, "seed {} {}: cheaper than optimal", seed, config);
                }
            }
            (Status::Unsolvable(_), Oracle::Unsolvable) => {}
            (status, oracle) => {
                return Err(TestCaseError::fail(format!(
                    "seed {seed} {config}: planner {status:?}, oracle {oracle:?}\n{domain:#?}\n{problem:#?}"
                )))
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn planner_agrees_with_the_uniform_cost_oracle(seed in any::<u64>()) {
        check_costs(seed)?;
    }
}

#[test]
fn fixed_seeds_agree_with_costs() {
    let mut differ = 0;
    for seed in 0..200 {
        check_costs(seed).unwrap_or_else(|e| panic!("{e}"));
        // The generator must make costs matter: the cheapest plan is not always the shortest.
        let (d, p) = random_cost_task(seed);
        if let (Oracle::Solvable(c), Oracle::Solvable(n)) = (
            lifted_dijkstra(&d, &p, MAX_STATES),
            lifted_bfs(&d, &p, MAX_STATES),
        ) {
            differ += usize::from(c != n);
        }
    }
    assert!(differ >= 20, "costs differ from lengths on {differ} tasks");
}

/// Seeds the random property once failed on, kept so that they are checked on every run.
/// 8687485814001145861: h_max counted a zero-cost operator as a step, so A* with it returned
/// a plan of cost 6 where one of cost 5 exists.
const REGRESSION_SEEDS_WITH_COSTS: &[u64] = &[8687485814001145861];

#[test]
fn seeds_that_once_failed_agree_with_costs() {
    for &seed in REGRESSION_SEEDS_WITH_COSTS {
        check_costs(seed).unwrap_or_else(|e| panic!("{e}"));
    }
}
