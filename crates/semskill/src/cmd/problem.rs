//! `semskill problem`: two scenes grounded through the semantic network → a PDDL problem.

use crate::config;
use crate::exit::{CmdResult, Code, OrBadInput};
use crate::fsutil::write_file_atomically;
use std::path::Path;

pub fn run(
    init: &Path,
    goal: &Path,
    domain_dir: Option<&Path>,
    config_path: Option<&Path>,
    output: &Path,
) -> CmdResult {
    let config = config::load(config_path).or_bad_input()?;
    let (init_snapshot, vocabulary) = super::ground_scene(init, &config)?;
    let (goal_snapshot, _) = super::ground_scene(goal, &config)?;
    let domain = match domain_dir {
        Some(dir) => {
            let path = dir.join("domain.pddl");
            let text = super::read_text(&path)?;
            pddl::parse_domain(&text, &path.display().to_string()).or_bad_input()?
        }
        None => {
            // No learned domain: the predicates of the vocabulary, and a type for every class
            // seen, named as `learn` names them so the problem fits a domain learned later.
            let mut domain =
                skill::domain_from_library(&skill::Library::new(), &vocabulary, "semskill")
                    .or_bad_input()?;
            for node in init_snapshot
                .nodes
                .values()
                .chain(goal_snapshot.nodes.values())
            {
                let name = skill::domain::class_type(node.kind, &node.class);
                let parent = skill::domain::kind_type(node.kind);
                if name != parent && !domain.types.iter().any(|t| t.name == name) {
                    domain.types.push(pddl::Typed {
                        name: name.clone(),
                        ty: pddl::Type::Name(parent.to_string()),
                    });
                }
                // The finest class predicate only, as learned preconditions use.
                for predicate in skill::lift::class_predicates_of(node.kind, &node.class)
                    .into_iter()
                    .take(1)
                {
                    if !domain.predicates.iter().any(|p| p.name == predicate) {
                        domain.predicates.push(pddl::PredicateDecl {
                            name: predicate,
                            params: vec![pddl::Typed {
                                name: "a".to_string(),
                                ty: pddl::Type::Name(name.clone()),
                            }],
                        });
                    }
                }
            }
            domain
        }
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
    .or_bad_input()?;
    write_file_atomically(output, pddl::print_problem(&problem).as_bytes())?;
    println!(
        "wrote {}: {} objects, {} initial atoms, {} goal atoms",
        output.display(),
        problem.objects.len(),
        problem.init.len(),
        problem.goal.len()
    );
    Ok(Code::Success)
}

fn stem_identifier(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    sensing::safe_identifier(&stem)
}
