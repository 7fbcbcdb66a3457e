//! The backend seam: the four robot languages behind one enum (emit a skill module, emit a task
//! program, check a name, file extensions, run the text through the language's interpreter).
//!
//! Every backend takes the same IR and the same [`RobotConfig`] (speeds, transit height, park
//! pose, gripper wiring with outputs numbered from 1); each writes them in its own units and
//! numbering and refuses what its language cannot express before any text exists.

use crate::drl::interp::RunStats;
use crate::drl::{TaskHeader, DRL_BANKS};
use crate::ir::{SkillProgram, TaskCall};
use crate::{Controller, DrlConfig, Error, GripperWiring, OutputBanks};

/// The robot configuration every backend reads (the `[target.NAME]` section; `[drl]` is the
/// alias of `[target.drl]`).
pub type RobotConfig = DrlConfig;

/// The template of a non-DRL language's configuration section ([`Target::config_toml`]).
const TARGET_TOML: &str = include_str!("../config/target.toml");

/// A robot language semskill writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Target {
    /// Doosan Robotics DRL (Python-like), the default.
    Drl,
    /// Universal Robots URScript.
    Urscript,
    /// ABB RAPID.
    Rapid,
    /// KUKA KRL (a `.src`/`.dat` pair).
    Krl,
}

/// One file of generated code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeFile {
    /// The file's extension without the dot (`drl`, `script`, `mod`, `src`, `dat`).
    pub extension: &'static str,
    /// The text: ASCII, LF line ends.
    pub text: String,
}

/// What one emission produced: one file, or KRL's `.src` then `.dat`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Code {
    /// The files, the one that runs first.
    pub files: Vec<CodeFile>,
}

impl Code {
    pub(crate) fn one(extension: &'static str, text: String) -> Code {
        Code {
            files: vec![CodeFile { extension, text }],
        }
    }

    /// The text of the file that runs (DRL, URScript, RAPID module, KRL `.src`).
    pub fn main(&self) -> &str {
        self.files.first().map_or("", |f| f.text.as_str())
    }

    /// The text of the file with this extension, if any.
    pub fn file(&self, extension: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|f| f.extension == extension)
            .map(|f| f.text.as_str())
    }

    /// Total bytes of every file.
    pub fn len(&self) -> usize {
        self.files.iter().map(|f| f.text.len()).sum()
    }

    /// True when no file has any text.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Target {
    /// Every target, the default first.
    pub const ALL: [Target; 4] = [Target::Drl, Target::Urscript, Target::Rapid, Target::Krl];

    /// The name on the command line and in `[target.NAME]`.
    pub fn name(self) -> &'static str {
        match self {
            Target::Drl => "drl",
            Target::Urscript => "urscript",
            Target::Rapid => "rapid",
            Target::Krl => "krl",
        }
    }

    /// The language and maker, for messages and headers.
    pub fn language(self) -> &'static str {
        match self {
            Target::Drl => "Doosan DRL",
            Target::Urscript => "Universal Robots URScript",
            Target::Rapid => "ABB RAPID",
            Target::Krl => "KUKA KRL",
        }
    }

    /// The target of a name, or an error naming `field` and the known targets.
    pub fn from_name(name: &str, field: &str) -> Result<Target, Error> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == name)
            .ok_or_else(|| {
                Error::Config(diag::FieldError::new(
                    field,
                    format!(
                        "unknown target `{name}`; known: {}",
                        Target::ALL.map(Target::name).join(", ")
                    ),
                ))
            })
    }

    /// The extensions of the files one emission writes, the running one first.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Target::Drl => &["drl"],
            Target::Urscript => &["script"],
            Target::Rapid => &["mod"],
            Target::Krl => &["src", "dat"],
        }
    }

    /// The extension of the file that runs.
    pub fn extension(self) -> &'static str {
        self.extensions()[0]
    }

    /// The outputs the language addresses, numbered from 1 as in the configuration.
    pub fn output_banks(self) -> OutputBanks {
        match self {
            Target::Drl => DRL_BANKS,
            Target::Urscript => crate::urscript::BANKS,
            Target::Rapid => crate::rapid::BANKS,
            Target::Krl => crate::krl::BANKS,
        }
    }

    /// The language's configuration section with its defaults and comments, as `semskill
    /// config` prints it: `[drl]` for DRL (its alias), `[target.NAME]` for the others. The
    /// values are the defaults of every language (a test holds them to [`RobotConfig`]'s).
    pub fn config_toml(self) -> String {
        if self == Target::Drl {
            return crate::drl::config::DRL_TOML.to_string();
        }
        let banks = self.output_banks();
        let range = |r: &std::ops::RangeInclusive<u8>| format!("{}..{}", r.start(), r.end());
        TARGET_TOML
            .replace("{name}", self.name())
            .replace("{language}", self.language())
            .replace(
                "{tool_outputs}",
                &format!("{}, {}", banks.tool_name, range(&banks.tool)),
            )
            .replace(
                "{cabinet_outputs}",
                &format!("{}, {}", banks.cabinet_name, range(&banks.cabinet)),
            )
    }

    /// Longest name the language accepts.
    pub fn max_name_len(self) -> usize {
        match self {
            Target::Drl | Target::Urscript => crate::ident::MAX_IDENTIFIER_LEN,
            Target::Rapid => crate::rapid::MAX_NAME_LEN,
            Target::Krl => crate::krl::MAX_NAME_LEN,
        }
    }

    /// The name `name` is written as in this language: a safe identifier (`[a-z][a-z0-9_]*`)
    /// kept as it is, or with `_` appended when it is one of the language's reserved words,
    /// built-ins or data types (case-insensitively in RAPID and KRL). DRL renames nothing: it
    /// refuses what [`crate::is_emittable_name`] refuses, as it always has. Refused: anything
    /// else, a name starting with `semskill` (the helpers' prefix), and a name longer than
    /// the language allows after renaming. `context` says where the name is used.
    pub fn sanitise(self, name: &str, context: &str) -> Result<String, Error> {
        let refuse = |reason: String| Error::Identifier {
            context: context.to_string(),
            name: name.to_string(),
            reason,
        };
        if self == Target::Drl {
            crate::ident::check_emittable_name(name, context)?;
            return Ok(name.to_string());
        }
        let mut chars = name.chars();
        let charset_ok = chars.next().is_some_and(|c| c.is_ascii_lowercase())
            && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !charset_ok {
            return Err(refuse(
                "a name must start with a lower-case ASCII letter and contain only a-z, 0-9 and '_'"
                    .to_string(),
            ));
        }
        if name.starts_with("semskill") {
            return Err(refuse(format!(
                "names starting with `semskill` are reserved for the generated {} helpers",
                self.language()
            )));
        }
        let reserved = match self {
            Target::Drl => false,
            Target::Urscript => crate::urscript::is_reserved(name),
            Target::Rapid => crate::rapid::is_reserved(name),
            Target::Krl => crate::krl::is_reserved(name),
        };
        let written = if reserved {
            format!("{name}_")
        } else {
            name.to_string()
        };
        if written.len() > self.max_name_len() {
            return Err(refuse(format!(
                "it is {} characters long{}; {} allows at most {}",
                written.len(),
                if reserved {
                    format!(" as `{written}` (renamed: a reserved word)")
                } else {
                    String::new()
                },
                self.language(),
                self.max_name_len()
            )));
        }
        Ok(written)
    }

    /// Checks `config` as this language can express it: the motion fields as for every
    /// target, the gripper's outputs against [`Target::output_banks`]. Fields are dotted
    /// within the section (`gripper.output`).
    pub fn validate(self, config: &RobotConfig) -> Result<(), Error> {
        config.validate_motion()?;
        if self == Target::Rapid {
            crate::rapid::check_config(config)?;
        }
        config.gripper.validate_within(&self.output_banks())
    }

    /// Checks the name a module's file is given (its stem): KRL requires the first `DEF` of a
    /// `.src` to be named as the file, so the stem must be a KRL name; other languages take
    /// any file name.
    pub fn check_stem(self, stem: &str) -> Result<(), Error> {
        match self {
            Target::Krl => crate::krl::check_stem(stem),
            _ => Ok(()),
        }
    }

    /// One module defining every skill. `stem` is the file name without extension (KRL
    /// names its first `DEF` after it).
    pub fn emit_module(
        self,
        skills: &[SkillProgram],
        config: &RobotConfig,
        stem: &str,
    ) -> Result<Code, Error> {
        self.validate(config)?;
        match self {
            Target::Drl => Ok(Code::one("drl", crate::drl::emit_module(skills, config)?)),
            Target::Urscript => Ok(Code::one(
                "script",
                crate::urscript::emit_module(skills, config)?,
            )),
            Target::Rapid => Ok(Code::one("mod", crate::rapid::emit_module(skills, config)?)),
            Target::Krl => crate::krl::emit_module(skills, config, stem),
        }
    }

    /// A complete program running `calls` in order, with `header` (if any) as comments at its
    /// top. `stem` as for [`Target::emit_module`].
    pub fn emit_task_program(
        self,
        skills: &[SkillProgram],
        calls: &[TaskCall],
        config: &RobotConfig,
        header: Option<&TaskHeader>,
        stem: &str,
    ) -> Result<Code, Error> {
        self.validate(config)?;
        match self {
            Target::Drl => {
                let text = match header {
                    Some(h) => crate::drl::emit_task_program_with_header(skills, calls, config, h)?,
                    None => crate::drl::emit_task_program(skills, calls, config)?,
                };
                Ok(Code::one("drl", text))
            }
            Target::Urscript => Ok(Code::one(
                "script",
                crate::urscript::emit_task_program(skills, calls, config, header)?,
            )),
            Target::Rapid => Ok(Code::one(
                "mod",
                crate::rapid::emit_task_program(skills, calls, config, header)?,
            )),
            Target::Krl => crate::krl::emit_task_program(skills, calls, config, header, stem),
        }
    }

    /// Runs `code` through this language's strict interpreter on `controller`. `io` is what
    /// the controller's I/O configuration maps the program's outputs to (RAPID signals and
    /// KRL's `$OUT` do not say whether an output is on the flange): its `tool_output`.
    pub fn run(
        self,
        code: &Code,
        io: &GripperWiring,
        controller: &mut dyn Controller,
    ) -> Result<RunStats, Error> {
        match self {
            Target::Drl => crate::drl::interp::run(code.main(), controller),
            Target::Urscript => crate::urscript::interp::run(code.main(), controller),
            Target::Rapid => crate::rapid::interp::run(code.main(), controller),
            Target::Krl => crate::krl::interp::run(
                code.main(),
                code.file("dat").unwrap_or(""),
                io.tool_output,
                controller,
            ),
        }
    }

    /// Parses and checks `code` without running it.
    pub fn check(self, code: &Code) -> Result<(), Error> {
        match self {
            Target::Drl => crate::drl::interp::check(code.main()),
            Target::Urscript => crate::urscript::interp::check(code.main()),
            Target::Rapid => crate::rapid::interp::check(code.main()),
            Target::Krl => crate::krl::interp::check(code.main(), code.file("dat").unwrap_or("")),
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `skills` and `calls` with every skill and parameter name written as `target` writes it
/// ([`Target::sanitise`]); two names that become one are refused.
pub(crate) fn sanitised(
    target: Target,
    skills: &[SkillProgram],
    calls: &[TaskCall],
) -> Result<(Vec<SkillProgram>, Vec<TaskCall>), Error> {
    let mut renamed = Vec::with_capacity(skills.len());
    let mut names = std::collections::BTreeMap::new();
    for skill in skills {
        let name = target.sanitise(&skill.name, "skill name")?;
        if let Some(other) = names.insert(name.clone(), skill.name.clone()) {
            return Err(Error::Skill {
                skill: skill.name.clone(),
                message: if other == skill.name {
                    "defined twice".to_string()
                } else {
                    format!("written `{name}` in {}, as `{other}` is", target.language())
                },
            });
        }
        let params = skill
            .params
            .iter()
            .enumerate()
            .map(|(index, p)| {
                target.sanitise(p, &format!("parameter {index} of skill `{}`", skill.name))
            })
            .collect::<Result<Vec<_>, _>>()?;
        renamed.push(SkillProgram {
            name,
            params,
            ..skill.clone()
        });
    }
    let calls = calls
        .iter()
        .map(|call| {
            let skill = match skills.iter().position(|s| s.name == call.skill) {
                Some(i) => renamed[i].name.clone(),
                None => call.skill.clone(),
            };
            TaskCall {
                skill,
                args: call.args.clone(),
            }
        })
        .collect();
    Ok((renamed, calls))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_printed_section_holds_the_defaults_and_is_valid_in_its_language() {
        #[derive(serde::Deserialize)]
        struct File {
            drl: Option<RobotConfig>,
            target: Option<std::collections::BTreeMap<String, RobotConfig>>,
        }
        for target in Target::ALL {
            let text = target.config_toml();
            assert!(!text.contains('{'), "{target}: a placeholder left: {text}");
            let file: File = toml::from_str(&text).unwrap_or_else(|e| panic!("{target}: {e}"));
            let config = match target {
                Target::Drl => file.drl.expect("[drl]"),
                _ => file.target.expect("[target]")[target.name()].clone(),
            };
            assert_eq!(config, RobotConfig::default(), "{target}");
            target.validate(&config).unwrap();
            if target != Target::Drl {
                let banks = target.output_banks();
                assert!(text.contains(banks.tool_name), "{target}");
                assert!(text.contains(banks.cabinet_name), "{target}");
            }
        }
    }

    #[test]
    fn names_are_renamed_within_each_language_and_refused_when_too_long() {
        assert_eq!(Target::Rapid.sanitise("pick", "s").unwrap(), "pick");
        // Case-insensitive reserved words.
        assert_eq!(Target::Rapid.sanitise("movel", "s").unwrap(), "movel_");
        assert_eq!(Target::Rapid.sanitise("pose", "s").unwrap(), "pose_");
        assert_eq!(Target::Krl.sanitise("lin", "s").unwrap(), "lin_");
        assert_eq!(Target::Krl.sanitise("frame", "s").unwrap(), "frame_");
        assert_eq!(Target::Urscript.sanitise("p", "s").unwrap(), "p_");
        assert_eq!(Target::Urscript.sanitise("pick", "s").unwrap(), "pick");
        let long = "a".repeat(25);
        let err = Target::Krl
            .sanitise(&long, "skill name")
            .unwrap_err()
            .to_string();
        assert!(err.contains("25 characters") && err.contains("24"), "{err}");
        assert!(Target::Krl.sanitise(&"a".repeat(24), "s").is_ok());
        assert!(Target::Rapid.sanitise(&"a".repeat(32), "s").is_ok());
        let err = Target::Rapid
            .sanitise(&"b".repeat(33), "s")
            .unwrap_err()
            .to_string();
        assert!(err.contains("33 characters") && err.contains("32"), "{err}");
        assert!(Target::Rapid.sanitise("semskill_x", "s").is_err());
        assert!(Target::Krl.sanitise("Pick", "s").is_err());
        // DRL renames nothing.
        assert!(Target::Drl.sanitise("print", "s").is_err());
    }

    #[test]
    fn a_krl_file_name_must_be_a_krl_name() {
        for ok in ["skills", "semskill_task", "Plan_1_2", &"a".repeat(24)] {
            Target::Krl.check_stem(ok).unwrap();
        }
        for bad in [
            "1_2",
            "lin",
            "semskill_grip_open",
            "a-b",
            "",
            &"a".repeat(25),
        ] {
            assert!(Target::Krl.check_stem(bad).is_err(), "{bad}");
        }
        // Any file name in the other languages.
        assert!(Target::Rapid.check_stem("1_2").is_ok());
    }

    #[test]
    fn an_unknown_target_is_named_with_the_known_ones() {
        let err = Target::from_name("abb", "target").unwrap_err().to_string();
        assert_eq!(
            err,
            "configuration: target: unknown target `abb`; known: drl, urscript, rapid, krl"
        );
        for t in Target::ALL {
            assert_eq!(Target::from_name(t.name(), "target").unwrap(), t);
        }
    }

    #[test]
    fn output_numbers_are_checked_in_each_language() {
        let mut config = RobotConfig::default();
        for t in Target::ALL {
            t.validate(&config).unwrap();
        }
        config.gripper.output = 3;
        assert!(Target::Drl.validate(&config).is_ok());
        let err = Target::Urscript.validate(&config).unwrap_err().to_string();
        assert!(
            err.contains("gripper.output") && err.contains("1..=2"),
            "{err}"
        );
        config.gripper.tool_output = false;
        config.gripper.output = 9;
        assert!(Target::Urscript.validate(&config).is_err());
        assert!(Target::Rapid.validate(&config).is_ok());
        config.gripper.output = 0;
        for t in Target::ALL {
            assert!(t.validate(&config).is_err(), "{t}");
        }
    }
}
