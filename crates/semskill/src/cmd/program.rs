//! `semskill program`: a plan and a scene → one DRL task program with world poses bound.

use crate::config;
use crate::exit::{CmdResult, Code, OrBadInput};
use crate::fsutil::write_file_atomically;
use std::path::Path;

pub fn run(
    skills_path: &Path,
    plan_path: &Path,
    scene_path: &Path,
    config_path: Option<&Path>,
    output: Option<&Path>,
) -> CmdResult {
    let config = config::load(config_path).or_bad_input()?;
    let skills_text = super::read_text(skills_path)?;
    let library = skill::Library::from_json_str(&skills_text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", skills_path.display()))
        .or_bad_input()?;
    let plan_text = super::read_text(plan_path)?;
    let plan =
        planner::plan::parse_plan(&plan_text, &plan_path.display().to_string()).or_bad_input()?;
    let (scene, _) = super::ground_scene(scene_path, &config)?;
    let calls = exec::bind_plan_predicting(&plan, &library, &scene)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_path.display()))
        .or_bad_input()?;
    let programs = exec::skill_programs(&library).or_bad_input()?;
    let text = robotcode::drl::emit_task_program(&programs, &calls, &config.drl)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_path.display()))
        .or_bad_input()?;
    match output {
        Some(path) => write_file_atomically(path, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(Code::Success)
}
