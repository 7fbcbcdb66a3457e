//! Solves the first problems of each IPC benchmark suite in `$SEMSKILL_BENCHMARKS` (a folder of
//! suites, one folder each with `domain.pddl` and problems) and validates the plans. The suites
//! are not redistributed with semskill, so these tests are ignored: run them with
//! `SEMSKILL_BENCHMARKS=DIR cargo test -p bench --test benchmarks -- --ignored`; without the
//! variable they fail, never pass silently.

use std::path::PathBuf;
use std::time::Duration;

use bench::suite::suite_problems;
use planner::validate::{validate, Validation};
use planner::{Engine, Options, SearchLimits, Status};

fn benchmarks_dir() -> PathBuf {
    let dir = PathBuf::from(
        std::env::var_os("SEMSKILL_BENCHMARKS")
            .expect("SEMSKILL_BENCHMARKS must name a folder of IPC benchmark suites"),
    );
    assert!(
        dir.is_dir(),
        "SEMSKILL_BENCHMARKS={}: not a folder",
        dir.display()
    );
    dir
}

fn run(engine: Engine, per_suite: usize) {
    let root = benchmarks_dir();
    let mut suites: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("readable benchmarks folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    suites.sort();
    assert!(!suites.is_empty());
    for suite in suites {
        let problems = suite_problems(&suite).expect("suite layout");
        for entry in problems.iter().take(per_suite) {
            let dtext = std::fs::read_to_string(&entry.domain).expect("domain");
            let ptext = std::fs::read_to_string(&entry.problem).expect("problem");
            let domain = pddl::parse_domain(&dtext, "domain").expect("parses");
            let problem = pddl::parse_problem(&ptext, "problem").expect("parses");
            let options = Options {
                engine,
                limits: SearchLimits {
                    time_limit: Some(Duration::from_secs(60)),
                    memory_limit_bytes: None,
                },
            };
            let solution = planner::solve(&domain, &problem, &options).expect("grounds");
            let Status::Solved(plan) = &solution.status else {
                panic!("{}: {:?}", entry.problem.display(), solution.status)
            };
            let verdict = validate(&domain, &problem, plan).expect("plan names the task");
            assert_eq!(
                verdict,
                Validation::Valid {
                    cost: plan.steps.len()
                },
                "{}",
                entry.problem.display()
            );
        }
    }
}

#[test]
#[ignore = "needs SEMSKILL_BENCHMARKS (IPC suites are not redistributed)"]
fn first_problems_of_each_suite_are_solved_with_valid_plans() {
    run(Engine::Satisficing, 3);
}

#[test]
#[ignore = "needs SEMSKILL_BENCHMARKS (IPC suites are not redistributed)"]
fn first_problems_of_each_suite_are_solved_optimally() {
    run(Engine::Optimal, 1);
}
