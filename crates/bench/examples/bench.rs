//! Runs the planner over benchmark suite folders in this process and prints per-problem rows
//! and a summary (`semskill bench planner` runs each problem in a child process instead).
//!
//! `cargo run --release -p bench --example bench -- [--config NAME] [--time-limit S]
//!  [--max N] [--quiet] DIR…`
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

use std::path::PathBuf;
use std::time::Duration;

use bench::suite::{run_suite, summarize, BenchOptions};

fn main() {
    let mut options = BenchOptions::default();
    let mut dirs = Vec::new();
    let mut quiet = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--config" => options.config = args.next().unwrap_or_default(),
            "--time-limit" => {
                let s: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(60.0);
                options.limits.time_limit = Some(Duration::from_secs_f64(s));
            }
            "--max" => options.max_problems = args.next().and_then(|s| s.parse().ok()),
            "--quiet" => quiet = true,
            _ => dirs.push(PathBuf::from(a)),
        }
    }
    for dir in dirs {
        let rows = match run_suite(&dir, &options) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        if !quiet {
            println!(
                "{:<24} {:<11} {:>9} {:>8} {:>8} {:>9} {:>5} {:>9} {:>9} {:>6} {:>7}",
                "problem",
                "status",
                "wall_ms",
                "parse",
                "ground",
                "search",
                "len",
                "expanded",
                "kbytes",
                "facts",
                "ops"
            );
            for r in &rows {
                println!(
                    "{:<24} {:<11} {:>9.3} {:>8.3} {:>8.3} {:>9.3} {:>5} {:>9} {:>9} {:>6} {:>7}",
                    r.problem,
                    r.status.chars().take(60).collect::<String>(),
                    r.wall.as_secs_f64() * 1e3,
                    r.parse.as_secs_f64() * 1e3,
                    r.ground.as_secs_f64() * 1e3,
                    r.search.as_secs_f64() * 1e3,
                    r.plan_length.map_or("-".to_string(), |l| l.to_string()),
                    r.expanded,
                    r.peak_bytes / 1024,
                    r.facts,
                    r.operators
                );
            }
        }
        let s = summarize(&rows);
        println!(
            "SUMMARY {}: solved {}/{}  median {:.3} ms  total {:.3} s  total plan length {}",
            dir.display(),
            s.solved,
            s.problems,
            s.median_wall.as_secs_f64() * 1e3,
            s.total_wall.as_secs_f64(),
            s.total_plan_length
        );
    }
}
