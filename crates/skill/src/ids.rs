//! Safe identifiers for names from recordings (private stand-in for `sensing::ids` until it lands).
//!
//! Contract (shared with `sensing::ids`): the result matches `[a-z][a-z0-9_]*`; lower-case
//! ASCII letters and digits are kept, every other character becomes `_`, and a name that does
//! not start with a letter gets the prefix `n_`.

/// True when `name` matches `[a-z][a-z0-9_]*`.
pub fn is_safe_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('a'..='z'))
        && chars.all(|c| matches!(c, 'a'..='z' | '0'..='9' | '_'))
}

/// Maps any string to a safe identifier (see the module contract).
pub fn safe_identifier(name: &str) -> String {
    let mapped: String = name
        .chars()
        .map(|c| {
            let c = c.to_ascii_lowercase();
            if c.is_ascii_lowercase() || c.is_ascii_digit() {
                c
            } else {
                '_'
            }
        })
        .collect();
    if mapped.starts_with(|c: char| c.is_ascii_lowercase()) {
        mapped
    } else {
        format!("n_{mapped}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_names_become_safe() {
        for raw in ["a\"); import os #", "", "9lives", "Cube-Red", "ünï", "_x"] {
            let safe = safe_identifier(raw);
            assert!(is_safe_identifier(&safe), "{raw:?} -> {safe:?}");
        }
        assert_eq!(safe_identifier("cube_red"), "cube_red");
        assert_eq!(safe_identifier("Cube-Red"), "cube_red");
        assert!(!is_safe_identifier("a b"));
        assert!(!is_safe_identifier("_a"));
    }
}
