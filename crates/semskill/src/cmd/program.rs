//! `semskill program`: a plan checked against a scene → one task program (DRL, or the
//! language skills.json records or --target names) with world poses bound, under a header
//! that says what it was made from.

use crate::config;
use crate::exit::{CmdResult, Code, Failure, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use exec::program::{Input, PlanCheck};
use exec::robot_config::{Choice, Source};
use skill::OrderedJson;
use std::path::Path;

// One argument per command-line option, as the other commands take them.
#[allow(clippy::too_many_arguments)]
pub fn run(
    skills_path: &Path,
    plan_path: &Path,
    scene_path: &Path,
    config_path: Option<&Path>,
    output: Option<&Path>,
    goal_path: Option<&Path>,
    override_config: bool,
    target: Option<robotcode::Target>,
) -> CmdResult {
    if let Some(path) = output {
        check_output_file(path)?;
    }
    let config = config::load(config_path).or_bad_input()?;
    let skills_text = super::read_text(skills_path)?;
    let library = skill::Library::from_json_str(&skills_text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", skills_path.display()))
        .or_bad_input()?;
    let recorded_target = exec::robot_config::recorded_target(&library)
        .map_err(|e| anyhow::anyhow!("{}: {e}", skills_path.display()))
        .or_bad_input()?;
    let target = target.unwrap_or(recorded_target);
    let (stem, data_file) = output_files(target, output)?;
    let explicit_drl = match config_path {
        Some(path) => explicit_section(path, target)?,
        None => None,
    };
    // The record is the recorded language's section: another language starts from its
    // defaults.
    let recorded = if target == recorded_target {
        exec::robot_config::recorded(&library)
            .map_err(|e| anyhow::anyhow!("{}: {e}", skills_path.display()))
            .or_bad_input()?
    } else {
        None
    };
    let choice = exec::robot_config::choose_for(
        target,
        recorded.as_ref(),
        explicit_drl.as_ref(),
        override_config,
    )
    .map_err(|e| {
        let config = config_path.map_or_else(String::new, |p| format!("{}: ", p.display()));
        let hint = match e {
            exec::Error::ConfigContradictsRecord(_) => {
                "; --override-config uses the --config values"
            }
            _ => "",
        };
        anyhow::anyhow!(
            "{config}{e} ({} records the configuration `learn` used{hint})",
            skills_path.display()
        )
    })
    .or_bad_input()?;
    for difference in &choice.overridden {
        eprintln!(
            "semskill: warning: --override-config: {difference}; the program uses {}",
            difference.given
        );
    }

    let plan_text = super::read_text(plan_path)?;
    let plan =
        planner::plan::parse_plan(&plan_text, &plan_path.display().to_string()).or_bad_input()?;
    let scene_bytes = super::read_bytes(scene_path)?;
    let (scene, vocabulary) = super::ground_scene_bytes(scene_path, &scene_bytes, &config)?;
    let goal = match goal_path {
        Some(path) => {
            let bytes = super::read_bytes(path)?;
            let (snapshot, _) = super::ground_scene_bytes(path, &bytes, &config)?;
            Some((path, bytes, snapshot))
        }
        None => None,
    };
    let check = match &goal {
        Some((_, _, snapshot)) => PlanCheck::Reaches {
            goal: snapshot,
            goal_predicates: &config.problem.goal_predicates,
        },
        None => PlanCheck::Executable,
    };
    exec::program::check_plan(&plan, &library, &vocabulary, &scene, check).map_err(|e| {
        let against = match &goal {
            Some((path, _, _)) => format!(
                "checked from the scene {} to the goal {}",
                scene_path.display(),
                path.display()
            ),
            None => format!("checked from the scene {}", scene_path.display()),
        };
        let code = match e {
            exec::Error::PlanNotExecutable { .. } | exec::Error::GoalNotReached { .. } => {
                Code::InvalidPlan
            }
            _ => Code::BadInput,
        };
        Failure {
            code,
            error: anyhow::anyhow!(
                "{}: {e} ({against}); no program written",
                plan_path.display()
            ),
        }
    })?;

    let calls = exec::bind_plan_predicting(&plan, &library, &scene)
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_path.display()))
        .or_bad_input()?;
    let programs = exec::skill_programs(&library).or_bad_input()?;
    let goal_name = goal
        .as_ref()
        .map_or_else(String::new, |(p, _, _)| file_name(p));
    let scene_name = file_name(scene_path);
    let mut inputs = vec![Input {
        role: "Scene",
        file: &scene_name,
        bytes: &scene_bytes,
    }];
    if let Some((_, bytes, _)) = &goal {
        inputs.push(Input {
            role: "Goal",
            file: &goal_name,
            bytes,
        });
    }
    let skills_name = file_name(skills_path);
    inputs.push(Input {
        role: "Skills",
        file: &skills_name,
        bytes: skills_text.as_bytes(),
    });
    let mut source = configuration_source(&choice, config_path);
    if target != recorded_target && library.drl.is_some() {
        source = format!(
            "{source}; the {} defaults: skills.json records a {} configuration",
            target.language(),
            recorded_target.language()
        )
        .replace("(skills.json records no configuration); ", "");
    }
    let header = exec::program::task_header(
        &file_name(plan_path),
        &plan,
        check.describe(),
        &inputs,
        &source,
    );
    let code = target
        .emit_task_program(&programs, &calls, &choice.config, Some(&header), &stem)
        .map_err(|e| {
            // A skill or parameter name the language cannot write is the library's; the rest
            // (reach, calls) is the plan's.
            let file = match e {
                robotcode::Error::Identifier { .. } | robotcode::Error::Skill { .. } => skills_path,
                _ => plan_path,
            };
            anyhow::anyhow!("{}: {e}", file.display())
        })
        .or_bad_input()?;
    let text = code.main();
    match output {
        Some(path) => {
            // KRL's .dat first: the .src that needs it appears last.
            if let (Some(dat), Some(data)) = (&data_file, code.file("dat")) {
                write_file_atomically(dat, data.as_bytes())?;
            }
            write_file_atomically(path, text.as_bytes())?;
            let also = data_file
                .as_ref()
                .map_or_else(String::new, |d| format!(" and {}", d.display()));
            crate::fsutil::print(&format!(
                "wrote {}{also}: {} skill call(s)\n",
                path.display(),
                calls.len()
            ))?;
        }
        None => crate::fsutil::print(text)?,
    }
    Ok(Code::Success)
}

/// The program's file stem (KRL names its first DEF after it) and, for KRL, the `.dat` written
/// beside `-o FILE.src`. KRL writes two files, so it needs `-o`; the stem must be a KRL name.
fn output_files(
    target: robotcode::Target,
    output: Option<&Path>,
) -> CmdResult<(String, Option<std::path::PathBuf>)> {
    let stem = output.and_then(|p| p.file_stem()).map_or_else(
        || "semskill_task".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    if target != robotcode::Target::Krl {
        return Ok((stem, None));
    }
    let Some(path) = output else {
        return Err(crate::exit::bad_input(
            "--target krl writes a .src/.dat pair: give -o FILE.src",
        ));
    };
    if path.extension().is_none_or(|e| e != "src") {
        return Err(crate::exit::bad_input(format!(
            "{}: -o/--out: a KRL program is FILE.src (its FILE.dat is written beside it)",
            path.display()
        )));
    }
    target
        .check_stem(&stem)
        .map_err(|e| anyhow::anyhow!("{}: -o/--out: {e}", path.display()))
        .or_bad_input()?;
    let dat = path.with_extension("dat");
    check_output_file(&dat)?;
    Ok((stem, Some(dat)))
}

/// The `[target.NAME]` table of a configuration file as written (for DRL, `[drl]` when that
/// is the one given): only the keys it sets, so that the defaults behind them never
/// contradict what the skills record.
fn explicit_section(path: &Path, target: robotcode::Target) -> CmdResult<Option<OrderedJson>> {
    let text = super::read_text(path)?;
    // `config::load` has read this file already; an error here names it all the same.
    let table: toml::Table = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))
        .or_bad_input()?;
    let section = table
        .get("target")
        .and_then(|t| t.get(target.name()))
        .or_else(|| {
            (target == robotcode::Target::Drl)
                .then(|| table.get("drl"))
                .flatten()
        });
    section
        .map(|drl| {
            OrderedJson::from_serialize(drl)
                .map_err(|e| anyhow::anyhow!("{}: drl: {e}", path.display()))
                .or_bad_input()
        })
        .transpose()
}

/// Reads a file's bytes, naming it in the error (a missing input is bad input).
/// The last component of `path`: what the header names (a directory would make the same
/// program differ between machines).
fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// For the header: where the motion and gripper configuration came from.
fn configuration_source(choice: &Choice, config_path: Option<&Path>) -> String {
    let file = config_path.map_or_else(String::new, file_name);
    match choice.source {
        Source::Recorded { with_file: false } => "as recorded in skills.json".to_string(),
        Source::Recorded { with_file: true } if choice.overridden.is_empty() => {
            format!("as recorded in skills.json (--config {file} agrees)")
        }
        Source::Recorded { with_file: true } => format!(
            "as recorded in skills.json, overridden by --config {file} (--override-config): {}",
            choice
                .overridden
                .iter()
                .map(|d| d.field.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Source::Defaults { with_file: false } => {
            "the defaults (skills.json records no configuration)".to_string()
        }
        Source::Defaults { with_file: true } => {
            format!("the defaults and --config {file} (skills.json records no configuration)")
        }
    }
}
