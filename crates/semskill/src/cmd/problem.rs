//! `semskill problem`: two scenes grounded through the semantic network → a PDDL problem.

use crate::config;
use crate::exit::{CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use std::path::Path;

pub fn run(
    init: &Path,
    goal: &Path,
    domain_dir: Option<&Path>,
    config_path: Option<&Path>,
    output: &Path,
) -> CmdResult {
    check_output_file(output)?;
    let config = config::load(config_path).or_bad_input()?;
    let (init_snapshot, vocabulary) = super::ground_scene(init, &config)?;
    let (goal_snapshot, _) = super::ground_scene(goal, &config)?;
    let domain = match domain_dir {
        Some(dir) => {
            let path = dir.join("domain.pddl");
            let text = super::read_text(&path)?;
            pddl::parse_domain(&text, &path.display().to_string()).or_bad_input()?
        }
        // No learned domain: the vocabulary's predicates and a type and class predicate for
        // every class seen, named as `learn` names them, so the problem fits a learned domain.
        None => exec::study::reference_domain(&vocabulary, &[&init_snapshot, &goal_snapshot])
            .or_bad_input()?,
    };
    let name = format!("{}_to_{}", stem_identifier(init), stem_identifier(goal));
    let problem = skill::problem_from_snapshots(
        &init_snapshot,
        &goal_snapshot,
        &config.problem.goal_predicates,
        &domain,
        &vocabulary,
        &name,
    )
    .map_err(|e| super::name_scenes(e, init, goal))?;
    write_file_atomically(output, pddl::print_problem(&problem).as_bytes())?;
    crate::fsutil::print(&format!(
        "wrote {}: {} objects, {} initial atoms, {} goal atoms\n",
        output.display(),
        problem.objects.len(),
        problem.init.len(),
        problem.goal.len()
    ))?;
    Ok(Code::Success)
}

fn stem_identifier(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    sensing::safe_identifier(&stem)
}
