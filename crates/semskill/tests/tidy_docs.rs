//! The project stands alone: no file cites the background spec that is not in the repository,
//! every section cited in `docs/method.md` or `docs/robot-conventions.md` lands on a heading
//! of that document, and every `docs/….md` a file names exists. Each rule is shown failing on
//! a planted violation.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Documents outside the repository that nothing in it may cite, spelled in pieces so that
/// this file does not cite them either.
fn outside() -> [String; 4] {
    [
        ["MET", "HOD.md"].concat(),
        ["ROBOT-", "LANGUAGES.md"].concat(),
        ["FOR", "MATS.md"].concat(),
        ["../", "shared"].concat(),
    ]
}

/// The section numbers (`7b`, `2.4`) of a Markdown document's `##`/`###` headings.
fn sections(markdown: &str) -> BTreeSet<String> {
    markdown
        .lines()
        .filter_map(|l| l.strip_prefix("### ").or_else(|| l.strip_prefix("## ")))
        .filter_map(|title| title.split_whitespace().next())
        .map(|n| n.trim_end_matches('.').to_string())
        .filter(|n| n.starts_with(|c: char| c.is_ascii_digit()))
        .collect()
}

/// Every section a text cites in `doc` (`method.md §4–6` cites 4, 5 and 6; `§1–2` 1 and 2).
fn citations(text: &str, doc: &str) -> Vec<String> {
    let needle = format!("{doc} §");
    let mut out = Vec::new();
    for (i, _) in text.match_indices(&needle) {
        let rest = &text[i + needle.len()..];
        let cited: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '–' | '-'))
            .collect();
        let cited = cited.trim_end_matches(['.', '-', '–']);
        match cited.split_once(['–', '-']) {
            Some((a, b)) => match (a.parse::<u32>(), b.parse::<u32>()) {
                (Ok(a), Ok(b)) if a <= b => out.extend((a..=b).map(|n| n.to_string())),
                _ => out.push(cited.to_string()),
            },
            None => out.push(cited.to_string()),
        }
    }
    out
}

/// What `text` (the file `place`) breaks, given the two documents' sections and whether a
/// `docs/` path exists.
fn violations(
    place: &str,
    text: &str,
    method: &BTreeSet<String>,
    conventions: &BTreeSet<String>,
    doc_exists: &dyn Fn(&str) -> bool,
) -> Vec<String> {
    let mut found = Vec::new();
    for outside in outside() {
        if text.contains(&outside) {
            found.push(format!(
                "{place}: cites `{outside}`, which is not in the repository"
            ));
        }
    }
    for (doc, known) in [("method.md", method), ("robot-conventions.md", conventions)] {
        for cited in citations(text, doc) {
            if !known.contains(&cited) {
                found.push(format!(
                    "{place}: cites {doc} §{cited}, which has no such section"
                ));
            }
        }
    }
    for (i, _) in text.match_indices("docs/") {
        let name: String = text[i..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '/' | '-' | '_' | '.'))
            .collect();
        let name = name.trim_end_matches('.');
        if name.ends_with(".md") && !doc_exists(name) {
            found.push(format!("{place}: names `{name}`, which does not exist"));
        }
    }
    found
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !name.starts_with('.') && !matches!(name.as_str(), "target" | "corpus" | "artifacts")
            {
                files(&path, out);
            }
        } else if [".rs", ".md", ".toml", ".sh"]
            .iter()
            .any(|e| name.ends_with(e))
            && name != "Cargo.lock"
        {
            out.push(path);
        }
    }
}

#[test]
fn no_file_cites_what_the_repository_lacks() {
    let root = common::root();
    let read = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
    let method = sections(&read("docs/method.md"));
    let conventions = sections(&read("docs/robot-conventions.md"));
    assert!(
        method.contains("7b") && conventions.contains("2.4"),
        "headings read"
    );
    let exists = |name: &str| root.join(name).is_file();
    let mut all = Vec::new();
    for top in ["crates", "docs", "examples", "fuzz"] {
        files(&root.join(top), &mut all);
    }
    for top in ["README.md", "ARCHITECTURE.md", "Cargo.toml", ".ci/run"] {
        all.push(root.join(top));
    }
    let mut found = Vec::new();
    for path in &all {
        let place = path
            .strip_prefix(&root)
            .unwrap_or(path)
            .display()
            .to_string();
        let text = std::fs::read_to_string(path).unwrap();
        found.extend(violations(&place, &text, &method, &conventions, &exists));
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn a_planted_violation_of_each_rule_is_caught() {
    let method: BTreeSet<String> = ["1", "2", "7b", "8"].map(String::from).into();
    let conventions: BTreeSet<String> = ["2", "2.4"].map(String::from).into();
    let exists = |name: &str| name == "docs/method.md";
    let check = |text: &str| violations("x.rs", text, &method, &conventions, &exists);
    let [method_spec, .., shared] = outside();
    let planted = format!("// see {shared}/spec");
    assert!(check(&planted).iter().any(|v| v.contains(&shared)));
    let planted = format!("// {method_spec} §8");
    assert!(check(&planted).iter().any(|v| v.contains(&method_spec)));
    assert!(check("// docs/method.md §9")
        .iter()
        .any(|v| v.contains("§9")));
    assert!(check("// docs/method.md §1–3")
        .iter()
        .any(|v| v.contains("§3")));
    assert!(check("// robot-conventions.md §2.5")
        .iter()
        .any(|v| v.contains("§2.5")));
    let missing = ["docs/", "formats.md"].concat();
    assert!(check(&format!("// {missing}"))
        .iter()
        .any(|v| v.contains(&missing)));
    let fine = "// docs/method.md §7b, §8. method.md §1–2; robot-conventions.md §2.4.";
    assert_eq!(check(fine), Vec::<String>::new());
}
