//! Profiling aid: solves one PDDL problem in this process with a configuration by name and
//! prints the plan cost, search counters and phase times (no child process, no plan file).
//!
//! `cargo run --release -p planner --example solve -- DOMAIN PROBLEM [CONFIG] [SECONDS]`
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

use std::time::{Duration, Instant};

use planner::{Planner, SearchLimits, Status};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: solve DOMAIN PROBLEM [CONFIG] [SECONDS]");
        std::process::exit(2);
    }
    let read = |p: &str| {
        std::fs::read_to_string(p).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(2)
        })
    };
    let config = args.get(2).map_or("astar-lmcut", String::as_str);
    let seconds: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let t0 = Instant::now();
    let domain = pddl::parse_domain(&read(&args[0]), &args[0]).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let problem = pddl::parse_problem_for_domain(&read(&args[1]), &args[1], &domain)
        .unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
    let planner = Planner::from_config(config).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let limits = SearchLimits {
        time_limit: Some(Duration::from_secs_f64(seconds)),
        memory_limit_bytes: None,
    };
    let s = planner
        .solve(&domain, &problem, limits)
        .unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
    let status = match &s.status {
        Status::Solved(p) => format!("solved len {} cost {}", p.steps.len(), s.cost),
        Status::Unsolvable(_) => "unsolvable".to_string(),
        Status::LimitReached(l) => format!("limit {l:?}"),
    };
    println!(
        "{status} costs_found {:?} expanded {} evaluated {} generated {} facts {} ops {} ground {:.3}s search {:.3}s post {:.3}s total {:.3}s",
        s.costs_found,
        s.stats.expanded,
        s.stats.evaluated,
        s.stats.generated,
        s.num_facts,
        s.num_operators,
        s.timings.ground.as_secs_f64(),
        s.timings.search.as_secs_f64(),
        s.timings.postprocess.as_secs_f64(),
        t0.elapsed().as_secs_f64()
    );
}
