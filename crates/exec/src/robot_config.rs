//! The robot-side configuration a library was learned with (`drl` in skills.json, for the
//! language `target` names), typed.
//!
//! `skill` comes before `robotcode` in the crate order, so it keeps the record as ordered JSON
//! it does not interpret; this crate knows both and gives the record its type,
//! [`robotcode::DrlConfig`]. A task program is generated with the recorded configuration; a
//! `--config` file may only repeat what was recorded, unless the caller allows overriding.

use crate::error::Error;
use robotcode::{DrlConfig, Target};
use skill::{Library, OrderedJson};

/// The robot language `library`'s record is for (`target` in skills.json; DRL without one).
pub fn recorded_target(library: &Library) -> Result<Target, Error> {
    match &library.target {
        None => Ok(Target::Drl),
        Some(name) => Target::from_name(name, "target").map_err(|e| config_error(e, "")),
    }
}

/// The record `learn` writes into skills.json: every field of `config`, in its declaration
/// order (unset optional fields, such as no park pose, are left out).
pub fn record_of(config: &DrlConfig) -> Result<OrderedJson, Error> {
    OrderedJson::from_serialize(config).map_err(|e| Error::RobotConfig {
        field: "drl".to_string(),
        message: format!("cannot be recorded: {e}"),
    })
}

/// The configuration recorded in `library`, checked as a configuration file's `[drl]` is
/// (unknown fields, types, ranges in the recorded target's language); `None` for a library
/// that records none (written before the record existed). Errors name the field
/// (`drl.gripper.output`).
pub fn recorded(library: &Library) -> Result<Option<DrlConfig>, Error> {
    let target = recorded_target(library)?;
    let Some(record) = &library.drl else {
        return Ok(None);
    };
    let config: DrlConfig = record.deserialize_into().map_err(|e| Error::RobotConfig {
        field: "drl".to_string(),
        message: format!("the recorded configuration does not read: {e}"),
    })?;
    target
        .validate(&config)
        .map_err(|e| config_error(e, "the recorded value"))?;
    Ok(Some(config))
}

fn config_error(e: robotcode::Error, what: &str) -> Error {
    match e {
        robotcode::Error::Config(e) => Error::RobotConfig {
            message: format!("{what} {}", e.message).trim_start().to_string(),
            field: e.within("drl").field,
        },
        other => Error::RobotConfig {
            field: "drl".to_string(),
            message: other.to_string(),
        },
    }
}

/// One field whose value a `--config` file gives differently from the record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// Dotted, from the `[drl]` table: `drl.gripper.output`.
    pub field: String,
    /// JSON text of the recorded value (`none` when the record leaves the field unset).
    pub recorded: String,
    /// JSON text of the value the file gives.
    pub given: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: the skills were learned with {}, --config gives {}",
            self.field, self.recorded, self.given
        )
    }
}

/// Where the configuration of a task program came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The library records none: the defaults, with the fields the file sets.
    Defaults { with_file: bool },
    /// The record, with the fields the file sets (that agree with it, or override it).
    Recorded { with_file: bool },
}

/// The configuration a task program is generated with.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub config: DrlConfig,
    pub source: Source,
    /// Fields the file set differently from the record (only when overriding was allowed).
    pub overridden: Vec<Difference>,
}

/// The record (or the defaults for a library without one), with the fields that `explicit`
/// sets on top. `explicit` is the `[drl]` table of a configuration file as written (only the
/// keys it sets, not the defaults behind them), as JSON.
///
/// A field the file sets to another value than the record is refused naming the field,
/// unless `allow_override` (then it is listed in [`Choice::overridden`]). The result is
/// checked as a whole: recorded and given fields must also make sense together.
pub fn choose(
    recorded: Option<&DrlConfig>,
    explicit: Option<&OrderedJson>,
    allow_override: bool,
) -> Result<Choice, Error> {
    choose_for(Target::Drl, recorded, explicit, allow_override)
}

/// [`choose`] for `target`'s language: the result is checked with its ranges.
pub fn choose_for(
    target: Target,
    recorded: Option<&DrlConfig>,
    explicit: Option<&OrderedJson>,
    allow_override: bool,
) -> Result<Choice, Error> {
    let with_file = explicit.is_some();
    let base = recorded.cloned().unwrap_or_default();
    let source = if recorded.is_some() {
        Source::Recorded { with_file }
    } else {
        Source::Defaults { with_file }
    };
    let Some(explicit) = explicit else {
        target
            .validate(&base)
            .map_err(|e| config_error(e, "the defaults:"))?;
        return Ok(Choice {
            config: base,
            source,
            overridden: Vec::new(),
        });
    };
    let base_tree = record_of(&base)?;
    let merged = merge(&base_tree, explicit);
    let config: DrlConfig = merged.deserialize_into().map_err(|e| Error::RobotConfig {
        field: "drl".to_string(),
        message: format!("--config: {e}"),
    })?;
    let what = if recorded.is_some() {
        "recorded in skills.json and set by --config together:"
    } else {
        "--config:"
    };
    target
        .validate(&config)
        .map_err(|e| config_error(e, what))?;
    // Compare the typed values, reprinted: `250` in TOML and `250.0` in the record agree.
    let mut differences = Vec::new();
    if recorded.is_some() {
        leaf_differences("drl", &base_tree, &record_of(&config)?, &mut differences);
    }
    if !differences.is_empty() && !allow_override {
        return Err(Error::ConfigContradictsRecord(differences));
    }
    Ok(Choice {
        config,
        source,
        overridden: differences,
    })
}

/// `base` with every field of `over` replaced (objects merged field by field, in `base`'s
/// order; fields only in `over` appended).
fn merge(base: &OrderedJson, over: &OrderedJson) -> OrderedJson {
    match (base, over) {
        (OrderedJson::Object(base_fields), OrderedJson::Object(over_fields)) => {
            let mut fields: Vec<(String, OrderedJson)> = base_fields
                .iter()
                .map(|(k, v)| match over.get(k) {
                    Some(o) => (k.clone(), merge(v, o)),
                    None => (k.clone(), v.clone()),
                })
                .collect();
            for (k, v) in over_fields {
                if base.get(k).is_none() {
                    fields.push((k.clone(), v.clone()));
                }
            }
            OrderedJson::Object(fields)
        }
        _ => over.clone(),
    }
}

/// The leaves (non-object values; an array is one leaf) where `a` and `b` differ, in `a`'s
/// field order, then `b`'s extra fields.
fn leaf_differences(path: &str, a: &OrderedJson, b: &OrderedJson, out: &mut Vec<Difference>) {
    match (a, b) {
        (OrderedJson::Object(a_fields), OrderedJson::Object(b_fields)) => {
            for (k, v) in a_fields {
                let field = format!("{path}.{k}");
                match b.get(k) {
                    Some(w) => leaf_differences(&field, v, w, out),
                    None => out.push(Difference {
                        field,
                        recorded: v.compact(),
                        given: "none".to_string(),
                    }),
                }
            }
            for (k, w) in b_fields {
                if a.get(k).is_none() {
                    out.push(Difference {
                        field: format!("{path}.{k}"),
                        recorded: "none".to_string(),
                        given: w.compact(),
                    });
                }
            }
        }
        _ if a != b => out.push(Difference {
            field: path.to_string(),
            recorded: a.compact(),
            given: b.compact(),
        }),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robotcode::Valve;

    fn json(text: &str) -> OrderedJson {
        serde_json::from_str(text).expect("JSON")
    }

    fn bistable_on_box_output_3() -> DrlConfig {
        let mut config = DrlConfig::default();
        config.gripper.tool_output = false;
        config.gripper.output = 3;
        config.gripper.valve = Valve::Bistable;
        config.gripper.open_output = 4;
        config.transit_height_mm = 180.0;
        config
    }

    #[test]
    fn a_record_reads_back_as_the_configuration_it_records() {
        let config = DrlConfig {
            park: Some([300.0, -400.0, 300.0, 0.0, 180.0, 0.0]),
            ..bistable_on_box_output_3()
        };
        let mut library = Library::new();
        assert_eq!(recorded(&library).expect("no record"), None);
        library.drl = Some(record_of(&config).expect("record"));
        // Fields in the struct's order, not sorted.
        let text = library.drl.as_ref().expect("record").compact();
        assert!(
            text.starts_with("{\"linear_speed_mm_s\": 100.0,") && text.contains("\"park\": ["),
            "{text}"
        );
        assert_eq!(recorded(&library).expect("reads"), Some(config));
    }

    #[test]
    fn a_bad_record_is_refused_naming_the_field() {
        let mut library = Library::new();
        library.drl = Some(json(r#"{"gripper": {"output": 9}}"#));
        let err = recorded(&library).expect_err("tool output 9").to_string();
        assert!(
            err.starts_with("drl.gripper.output: the recorded value"),
            "{err}"
        );
        library.drl = Some(json(r#"{"gripper": {"polarity": 1}}"#));
        let err = recorded(&library).expect_err("unknown field").to_string();
        assert!(err.contains("polarity"), "{err}");
    }

    #[test]
    fn without_a_file_the_record_is_used_and_without_a_record_the_defaults() {
        let config = bistable_on_box_output_3();
        let choice = choose(Some(&config), None, false).expect("record");
        assert_eq!(choice.config, config);
        assert_eq!(choice.source, Source::Recorded { with_file: false });
        let choice = choose(None, None, false).expect("defaults");
        assert_eq!(choice.config, DrlConfig::default());
        // No record: whatever the file says applies, nothing can contradict.
        let choice = choose(None, Some(&json(r#"{"gripper": {"output": 5}}"#)), false)
            .expect("file over defaults");
        assert_eq!(choice.config.gripper.output, 5);
        assert_eq!(choice.source, Source::Defaults { with_file: true });
    }

    #[test]
    fn a_file_that_repeats_the_record_is_accepted() {
        let config = bistable_on_box_output_3();
        // The recorded values, an integer where the record has a float.
        let same =
            json(r#"{"transit_height_mm": 180, "gripper": {"output": 3, "valve": "bistable"}}"#);
        let choice = choose(Some(&config), Some(&same), false).expect("agrees");
        assert_eq!(choice.config, config);
        assert!(choice.overridden.is_empty());
        // A file that sets only other tables' keys has an empty [drl]: the record stands.
        let choice = choose(Some(&config), Some(&json("{}")), false).expect("empty");
        assert_eq!(choice.config, config);
    }

    #[test]
    fn a_contradicting_field_is_refused_unless_overriding_is_allowed() {
        let config = bistable_on_box_output_3();
        let other = json(r#"{"gripper": {"tool_output": true, "output": 1}}"#);
        let err = choose(Some(&config), Some(&other), false)
            .expect_err("contradicts")
            .to_string();
        assert!(
            err.starts_with(
                "drl.gripper.tool_output: the skills were learned with false, --config gives true"
            ),
            "{err}"
        );
        assert!(
            err.contains("drl.gripper.output: the skills were learned with 3, --config gives 1"),
            "{err}"
        );
        let choice = choose(Some(&config), Some(&other), true).expect("overridden");
        assert_eq!(choice.config.gripper.output, 1);
        assert!(choice.config.gripper.tool_output);
        // Fields the file does not set keep the recorded values.
        assert_eq!(choice.config.gripper.valve, Valve::Bistable);
        assert_eq!(choice.config.transit_height_mm, 180.0);
        let fields: Vec<&str> = choice.overridden.iter().map(|d| d.field.as_str()).collect();
        assert_eq!(fields, ["drl.gripper.tool_output", "drl.gripper.output"]);
        // An optional field the record leaves unset.
        let park = json(r#"{"park": [1, 2, 3, 0, 180, 0]}"#);
        let err = choose(Some(&config), Some(&park), false)
            .expect_err("park")
            .to_string();
        assert!(
            err.starts_with("drl.park: the skills were learned with none, --config gives [1.0, 2.0, 3.0, 0.0, 180.0, 0.0]"),
            "{err}"
        );
    }

    #[test]
    fn record_and_file_must_make_sense_together() {
        // Control-box output 12 is recorded; a file switching to the flange (1..=6) alone
        // would leave output 12 on a bank that has no such output.
        let mut config = DrlConfig::default();
        config.gripper.tool_output = false;
        config.gripper.output = 12;
        let err = choose(
            Some(&config),
            Some(&json(r#"{"gripper": {"tool_output": true}}"#)),
            true,
        )
        .expect_err("invalid together")
        .to_string();
        assert!(
            err.starts_with(
                "drl.gripper.output: recorded in skills.json and set by --config together"
            ),
            "{err}"
        );
    }
}
