//! `semskill problem`: two scenes grounded through the semantic network → a PDDL problem.

use crate::config;
use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use std::path::Path;

pub fn run(
    init: &Path,
    goal: &Path,
    domain_dir: Option<&Path>,
    config_path: Option<&Path>,
    output: &Path,
    allow_missing: bool,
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
    let options = skill::ProblemOptions { allow_missing };
    let built = skill::problem_from_scenes(
        &init_snapshot,
        &goal_snapshot,
        &config.problem.goal_predicates,
        &domain,
        &vocabulary,
        &name,
        options,
    )
    .map_err(|e| match e {
        skill::Error::MissingInGoal { object } => bad_input(format!(
            "{}: object `{object}` of the initial scene {} is not in the goal scene (a camera \
             dropout?): its goal would be lost; perceive the goal again, or pass \
             --allow-missing to leave it free",
            goal.display(),
            init.display()
        )),
        skill::Error::MovesFixed { .. } => bad_input(format!("{}: {e}", goal.display())),
        other => super::name_scenes(other, init, goal),
    })?;
    write_file_atomically(output, built.to_pddl().as_bytes())?;
    for note in &built.notes {
        eprintln!("semskill: note: {note}");
    }
    let problem = &built.problem;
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
