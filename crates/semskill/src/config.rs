//! The configuration file: one TOML file with a table per stage, embedded defaults, located errors.

use anyhow::{anyhow, Result};
use serde::Deserialize;
use std::path::Path;

/// Everything a user may configure. Missing keys keep their defaults; unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Thresholds of the semantic network's predicates (hysteresis, dwell, filtering).
    pub network: semnet::config::NetworkConfig,
    /// Speeds and gripper wiring of the generated DRL.
    pub drl: robotcode::DrlConfig,
    /// How scenes become planning problems.
    pub problem: ProblemConfig,
    /// Tolerances of the physical plausibility checks of scenes.
    pub plausibility: semnet::PlausibilityConfig,
}

/// `[problem]`: which triplets of the goal scene become the goal.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProblemConfig {
    /// Predicates of the goal scene kept as goal atoms (the spatial ones by default).
    pub goal_predicates: Vec<String>,
}

impl Default for ProblemConfig {
    fn default() -> ProblemConfig {
        ProblemConfig {
            goal_predicates: vec!["is_occupying_spot".to_string(), "is_stacked_on".to_string()],
        }
    }
}

/// The embedded defaults, as printed by `semskill config` (documented in docs/configuration.md).
pub const DEFAULT_TOML: &str = include_str!("../config/default.toml");

/// The defaults, or the defaults overridden by `path`.
pub fn load(path: Option<&Path>) -> Result<Config> {
    match path {
        None => Ok(Config::default()),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow!("{}: cannot read: {e}", path.display()))?;
            parse(&text, &path.display().to_string())
        }
    }
}

/// Parses a configuration file's text; errors read `FILE:LINE: field: message`.
pub fn parse(text: &str, source: &str) -> Result<Config> {
    let config: Config = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of_offset(text, s.start)).unwrap_or(1);
        let field = field_at_line(text, line);
        anyhow!("{source}:{line}: {field}: {}", e.message().trim())
    })?;
    config.network.validate().map_err(|(table, key, message)| {
        let field = if table.is_empty() {
            format!("network.{key}")
        } else {
            format!("network.{table}.{key}")
        };
        located(text, source, &field, &message)
    })?;
    config.drl.validate().map_err(|e| match e {
        robotcode::Error::Config { field, message } => {
            located(text, source, &format!("drl.{field}"), &message)
        }
        other => located(text, source, "drl", &other.to_string()),
    })?;
    config.plausibility.validate().map_err(|(key, message)| {
        located(text, source, &format!("plausibility.{key}"), &message)
    })?;
    if let Some(unknown) = config
        .problem
        .goal_predicates
        .iter()
        .find(|p| semnet::Vocabulary::table3().get(p).is_none())
    {
        return Err(located(
            text,
            source,
            "problem.goal_predicates",
            &format!("`{unknown}` is not a predicate of the vocabulary"),
        ));
    }
    Ok(config)
}

fn located(text: &str, source: &str, field: &str, message: &str) -> anyhow::Error {
    let line = find_field_line(text, field).unwrap_or(1);
    anyhow!("{source}:{line}: {field}: {message}")
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// The dotted name of the key on `line` (or of the table it is in).
fn field_at_line(text: &str, line: usize) -> String {
    let mut table = String::new();
    for (index, raw) in text.lines().enumerate() {
        let trimmed = raw.trim();
        if let Some(name) = trimmed.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
            table = name.trim().to_string();
        }
        if index + 1 == line {
            let key = trimmed.split('=').next().unwrap_or("").trim();
            return match (table.is_empty(), key.is_empty() || trimmed.starts_with('[')) {
                (true, true) => "(file)".to_string(),
                (false, true) => table,
                (true, false) => key.to_string(),
                (false, false) => format!("{table}.{key}"),
            };
        }
    }
    table
}

/// The line where the dotted `field` (or its longest prefix that is a table) is set.
fn find_field_line(text: &str, field: &str) -> Option<usize> {
    let mut table = String::new();
    let mut best = None;
    for (index, raw) in text.lines().enumerate() {
        let trimmed = raw.trim();
        if let Some(name) = trimmed.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
            table = name.trim().to_string();
            if field.starts_with(&table) && best.is_none() {
                best = Some(index + 1);
            }
            continue;
        }
        let key = trimmed.split('=').next().unwrap_or("").trim();
        if !key.is_empty() && !trimmed.starts_with('#') {
            let dotted = if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            };
            if dotted == field {
                return Some(index + 1);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_parse_to_the_built_in_defaults() {
        assert_eq!(
            parse(DEFAULT_TOML, "default.toml").unwrap(),
            Config::default()
        );
    }

    #[test]
    fn an_unknown_key_names_file_line_and_field() {
        let err = parse(
            "[network]\nhysteresis = true\n[drl]\nspeed = 3\n",
            "site.toml",
        )
        .unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("site.toml:4: drl.speed:"), "{text}");
    }

    #[test]
    fn a_bad_threshold_is_located() {
        let err = parse("[network.is_stacked_on]\ndwell_s = -1.0\n", "c.toml").unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with("c.toml:2: network.is_stacked_on.dwell_s:"),
            "{text}"
        );
    }

    #[test]
    fn an_unknown_goal_predicate_is_refused() {
        let err = parse("[problem]\ngoal_predicates = [\"nope\"]\n", "c.toml").unwrap_err();
        assert!(err.to_string().contains("problem.goal_predicates"), "{err}");
    }
}
