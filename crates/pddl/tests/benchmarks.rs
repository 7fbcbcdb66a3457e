//! Parses every domain and problem of the IPC benchmarks in `$SEMSKILL_BENCHMARKS` and checks
//! that printing then re-parsing gives the same syntax tree.
//!
//! The suites are not redistributed with semskill, so the test is ignored (the crate's own
//! tests carry their own fixtures): `SEMSKILL_BENCHMARKS=DIR cargo test -p pddl --test
//! benchmarks -- --ignored`. Without the variable it fails, never passes silently.
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

use std::path::{Path, PathBuf};

fn benchmarks_dir() -> PathBuf {
    let dir = PathBuf::from(
        std::env::var_os("SEMSKILL_BENCHMARKS")
            .expect("SEMSKILL_BENCHMARKS must name a folder of IPC benchmark suites"),
    );
    assert!(
        dir.is_dir(),
        "SEMSKILL_BENCHMARKS={}: not a folder",
        dir.display()
    );
    dir
}

fn pddl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            pddl_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "pddl") {
            out.push(p);
        }
    }
}

#[test]
#[ignore = "needs SEMSKILL_BENCHMARKS (IPC suites are not redistributed)"]
fn every_benchmark_parses_and_round_trips() {
    let root = benchmarks_dir();
    let mut files = Vec::new();
    pddl_files(&root, &mut files);
    let mut domains = 0;
    let mut problems = 0;
    let mut failures = Vec::new();
    for domain_path in files
        .iter()
        .filter(|p| p.file_name().is_some_and(|n| n == "domain.pddl"))
    {
        let text = std::fs::read_to_string(domain_path).expect("readable domain");
        let name = domain_path.display().to_string();
        let domain = match pddl::parse_domain(&text, &name) {
            Ok(d) => d,
            Err(e) => {
                failures.push(e.to_string());
                continue;
            }
        };
        domains += 1;
        let printed = pddl::print_domain(&domain);
        match pddl::parse_domain(&printed, "printed") {
            Ok(again) if again == domain => {}
            Ok(_) => failures.push(format!("{name}: printed domain parses differently")),
            Err(e) => failures.push(format!("{name}: printed domain does not parse: {e}")),
        }
        let folder = domain_path.parent().expect("domain has a folder");
        for problem_path in files
            .iter()
            .filter(|p| p.starts_with(folder) && *p != domain_path)
        {
            let text = std::fs::read_to_string(problem_path).expect("readable problem");
            let pname = problem_path.display().to_string();
            let problem = match pddl::parse_problem_for_domain(&text, &pname, &domain) {
                Ok(p) => p,
                Err(e) => {
                    failures.push(e.to_string());
                    continue;
                }
            };
            problems += 1;
            assert_eq!(
                pddl::parse_problem(&text, &pname).as_ref(),
                Ok(&problem),
                "{pname}: checked and unchecked parses differ"
            );
            let printed = pddl::print_problem(&problem);
            match pddl::parse_problem_for_domain(&printed, "printed", &domain) {
                Ok(again) if again == problem => {}
                Ok(_) => failures.push(format!("{pname}: printed problem parses differently")),
                Err(e) => failures.push(format!("{pname}: printed problem does not parse: {e}")),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(
        domains >= 1,
        "no domain.pddl found under {}",
        root.display()
    );
    eprintln!("{domains} domains, {problems} problems parsed and round-tripped");
}
