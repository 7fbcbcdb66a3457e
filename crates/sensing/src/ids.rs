//! Safe identifiers for names that come from perception or configuration.
//!
//! Ids in recordings are arbitrary strings (`cube-Red #2`, or hostile: `a"); import os #`).
//! The PDDL and robot-code generators never emit them raw: they call [`safe_identifier`],
//! whose result matches `[a-z][a-z0-9_]*`, valid as a PDDL name and as a Python/DRL
//! identifier. The mapping is lossy (`cube-a` and `cube_a` collide), so callers that need
//! distinct names must check for collisions. Words that PDDL reads as syntax (`and`, `not`, …,
//! [`PDDL_WORDS`]) get a trailing `_`, so an object called `and` works; robot-language keywords
//! are the backends' concern (ids never become robot-code identifiers, only PDDL names).

/// Words a PDDL name must not be: parsers read them as syntax (or, `object`, as the root type).
pub const PDDL_WORDS: [&str; 10] = [
    "and", "not", "or", "either", "forall", "exists", "when", "imply", "define", "object",
];

/// Maps any string to `[a-z][a-z0-9_]*`: ASCII letters are lower-cased, ASCII digits and
/// lower-case letters kept, anything else becomes `_`, runs of `_` collapse to one, a result
/// not starting with a letter gets the prefix `n_`, the empty string becomes `n`, and a
/// result that is one of the [`PDDL_WORDS`] gets the suffix `_` (`And` becomes `and_`).
pub fn safe_identifier(raw: &str) -> String {
    let mut out = charset_identifier(raw);
    if PDDL_WORDS.contains(&out.as_str()) {
        out.push('_');
    }
    out
}

fn charset_identifier(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len() + 2);
    for c in raw.chars() {
        let c = c.to_ascii_lowercase();
        let mapped = if c.is_ascii_lowercase() || c.is_ascii_digit() {
            c
        } else {
            '_'
        };
        if !(mapped == '_' && out.ends_with('_')) {
            out.push(mapped);
        }
    }
    if out.is_empty() {
        return "n".to_string();
    }
    if !out.starts_with(|c: char| c.is_ascii_lowercase()) {
        // "_x" becomes "n_x", not "n__x": the prefix's `_` absorbs a leading one.
        let rest = out.strip_prefix('_').unwrap_or(&out);
        return format!("n_{rest}");
    }
    out
}

/// True when `name` matches `[a-z][a-z0-9_]*`, the character set of [`safe_identifier`]'s
/// results. It does not refuse the [`PDDL_WORDS`], nor the words a robot language reserves
/// (that is `robotcode::is_emittable_name`).
pub fn is_safe_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('a'..='z'))
        && chars.all(|c| matches!(c, 'a'..='z' | '0'..='9' | '_'))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn maps_examples() {
        assert_eq!(safe_identifier("cube_red"), "cube_red");
        assert_eq!(safe_identifier("Cube-Red"), "cube_red");
        assert_eq!(safe_identifier("a\"); import os #"), "a_import_os_");
        assert_eq!(safe_identifier(""), "n");
        assert_eq!(safe_identifier("9lives"), "n_9lives");
        assert_eq!(safe_identifier("_x"), "n_x");
        assert_eq!(safe_identifier("__x"), "n_x");
        assert_eq!(safe_identifier("!!!"), "n_");
        assert_eq!(safe_identifier("a  --  b"), "a_b");
        assert_eq!(safe_identifier("ünï"), "n_n_");
        assert_eq!(safe_identifier("spot\nA"), "spot_a");
        assert_eq!(safe_identifier("and"), "and_");
        assert_eq!(safe_identifier("NOT"), "not_");
        assert_eq!(safe_identifier("object"), "object_");
        assert_eq!(safe_identifier("def"), "def");
        assert_eq!(safe_identifier("and_"), "and_");
        assert_eq!(safe_identifier("android"), "android");
    }

    #[test]
    fn recognises_safe_names() {
        assert!(is_safe_identifier("cube_red2"));
        assert!(is_safe_identifier("n_"));
        assert!(!is_safe_identifier(""));
        assert!(!is_safe_identifier("_a"));
        assert!(!is_safe_identifier("2a"));
        assert!(!is_safe_identifier("Cube"));
        assert!(!is_safe_identifier("a b"));
        assert!(!is_safe_identifier("a\"); import os #"));
        assert!(!is_safe_identifier("é"));
    }

    proptest! {
        #[test]
        fn any_string_becomes_safe_and_stays_put(raw in any::<String>()) {
            let safe = safe_identifier(&raw);
            prop_assert!(is_safe_identifier(&safe), "{:?} -> {:?}", raw, safe);
            prop_assert!(!safe.contains("__"));
            // Idempotent: a safe name maps to itself.
            prop_assert_eq!(safe_identifier(&safe), safe.clone());
        }

        #[test]
        fn safe_names_without_double_underscores_are_kept(raw in "[a-z][a-z0-9]{0,5}(_[a-z0-9]{1,5}){0,3}") {
            prop_assume!(!PDDL_WORDS.contains(&raw.as_str()));
            prop_assert_eq!(safe_identifier(&raw), raw);
        }
    }
}
