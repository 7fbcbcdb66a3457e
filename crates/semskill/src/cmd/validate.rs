//! `semskill validate`: checks a plan from any planner, step by step.

use crate::exit::{CmdResult, Code, OrBadInput};
use planner::validate::Validation;
use std::path::Path;

pub fn run(domain_path: &Path, problem_path: &Path, plan_path: &Path) -> CmdResult {
    let (domain, problem) = super::plan::read_task(domain_path, problem_path)?;
    let plan_text = super::read_text(plan_path)?;
    let plan =
        planner::plan::parse_plan(&plan_text, &plan_path.display().to_string()).or_bad_input()?;
    let validation = planner::validate::validate(&domain, &problem, &plan)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_path.display()))
        .or_bad_input()?;
    crate::fsutil::print(&format!("{validation}\n"))?;
    Ok(match validation {
        Validation::Valid { .. } => Code::Success,
        Validation::Invalid { .. } => Code::InvalidPlan,
    })
}
