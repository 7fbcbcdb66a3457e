//! `semskill plan`: parse, ground and search in process; the plan in the IPC format.

use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, remove_stale_plan, write_file_atomically};
use planner::{Engine, Limit, Options, SearchLimits, Status};
use std::path::Path;
use std::time::Duration;

/// Reads a domain and a problem checked against it (positions in every error).
pub fn read_task(
    domain_path: &Path,
    problem_path: &Path,
) -> CmdResult<(pddl::Domain, pddl::Problem)> {
    let domain_text = super::read_text(domain_path)?;
    let domain =
        pddl::parse_domain(&domain_text, &domain_path.display().to_string()).or_bad_input()?;
    let problem_text = super::read_text(problem_path)?;
    let problem =
        pddl::parse_problem_for_domain(&problem_text, &problem_path.display().to_string(), &domain)
            .or_bad_input()?;
    Ok((domain, problem))
}

pub fn run(
    domain_path: &Path,
    problem_path: &Path,
    plan_file: Option<&Path>,
    optimal: bool,
    time_limit_s: Option<f64>,
    memory_limit_mb: Option<u64>,
) -> CmdResult {
    let time_limit = match time_limit_s {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            return Err(bad_input(format!(
                "--time-limit: must be a positive number of seconds, got {s}"
            )))
        }
        Some(s) => Some(Duration::from_secs_f64(s)),
        None => None,
    };
    let memory_limit_bytes = match memory_limit_mb {
        Some(0) => return Err(bad_input("--memory-limit: must be at least 1 (MB)")),
        Some(mb) => Some(usize::try_from(mb.saturating_mul(1 << 20)).unwrap_or(usize::MAX)),
        None => None,
    };
    if let Some(path) = plan_file {
        check_output_file(path)?;
    }
    let (domain, problem) = read_task(domain_path, problem_path)?;
    let options = Options {
        engine: if optimal {
            Engine::Optimal
        } else {
            Engine::Satisficing
        },
        limits: SearchLimits {
            time_limit,
            memory_limit_bytes,
        },
    };
    let solution = planner::solve(&domain, &problem, &options).or_bad_input()?;
    match &solution.status {
        Status::Solved(plan) => {
            let text = planner::plan::format_plan(plan);
            if let Some(path) = plan_file {
                write_file_atomically(path, text.as_bytes())?;
            }
            crate::fsutil::print(&text)?;
            if let Some(path) = plan_file {
                eprintln!("semskill: wrote {}", path.display());
            }
            eprintln!(
                "semskill: plan found: {} step(s), {} state(s) expanded, {:.3} ms (ground {:.3} ms, search {:.3} ms)",
                plan.steps.len(),
                solution.stats.expanded,
                solution.timings.total().as_secs_f64() * 1e3,
                solution.timings.ground.as_secs_f64() * 1e3,
                solution.timings.search.as_secs_f64() * 1e3,
            );
            Ok(Code::Success)
        }
        Status::Unsolvable(explanation) => {
            eprintln!("semskill: unsolvable: {explanation}");
            if let Some(path) = plan_file {
                remove_stale_plan(path);
            }
            Ok(Code::Unsolvable)
        }
        Status::LimitReached(limit) => {
            let which = match limit {
                Limit::Time => "time limit",
                Limit::Memory => "memory limit",
            };
            eprintln!(
                "semskill: stopped by the {which} after {} state(s) expanded",
                solution.stats.expanded
            );
            if let Some(path) = plan_file {
                remove_stale_plan(path);
            }
            Ok(Code::LimitReached)
        }
    }
}
