//! `bench study`: the whole study timed phase by phase, on one thread (the baseline) and then on
//! every core, in the same process, with the speed-up of each phase.
//!
//! The two runs must produce the same files byte for byte (rayon maps keep their order); the
//! benchmark checks it, so a parallel speed-up never comes at the price of determinism.

use crate::{load_average, Error};
use cpu_time::ProcessTime;
use exec::report::Timings;
use std::io::Write;
use std::time::{Duration, Instant};

/// The study's speed targets, printed beside the figures: learning + planning of the whole
/// study, and the whole study with execution, in seconds.
const TARGET_LEARN_PLAN_S: f64 = 1.0;
const TARGET_TOTAL_S: f64 = 60.0;

/// What `bench study` runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyBenchOptions {
    /// The first N teachers (1..=8).
    pub teachers: usize,
    pub seed: u64,
    /// Threads of the parallel run (None: the cores available).
    pub threads: Option<usize>,
}

/// CPU time of the whole process (every thread), for the cores actually used.
fn process_cpu_time() -> Result<Duration, Error> {
    ProcessTime::try_now()
        .map(|t| t.as_duration())
        .map_err(|e| Error::Clock {
            clock: "the process CPU clock",
            message: e.to_string(),
        })
}

struct Measured {
    timings: Timings,
    cpu: Duration,
    wall: Duration,
    files: Vec<(std::path::PathBuf, Vec<u8>)>,
    executed: usize,
    planned: usize,
}

fn measure(config: &exec::StudyConfig, threads: usize) -> Result<Measured, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Study(format!("building the thread pool: {e}")))?;
    let cpu0 = process_cpu_time()?;
    let t0 = Instant::now();
    let output = pool
        .install(|| exec::run_study(config, &|_| {}))
        .map_err(|e| Error::Study(e.to_string()))?;
    let wall = t0.elapsed();
    let cpu = process_cpu_time()?.saturating_sub(cpu0);
    let report = output.report;
    // report.json and report.txt carry the timings: the only bytes allowed to differ.
    let files = output
        .files
        .into_iter()
        .filter(|(path, _)| !path.starts_with("report.json") && !path.starts_with("report.txt"))
        .collect();
    Ok(Measured {
        timings: report.timings.clone(),
        cpu,
        wall,
        files,
        executed: report.totals.executed,
        planned: report.totals.planned,
    })
}

/// Runs `bench study`, writing its report to `out` and telling `progress` which run starts;
/// [`Error::Nondeterministic`] (after the report) when the two runs wrote different files.
pub fn run(
    options: &StudyBenchOptions,
    out: &mut dyn Write,
    progress: &dyn Fn(&str),
) -> Result<(), Error> {
    let teachers = options.teachers;
    let seed = options.seed;
    if !(1..=8).contains(&teachers) {
        return Err(Error::Option {
            option: "--teachers",
            message: format!("{teachers} is not in 1..=8 (the study has eight teachers)"),
        });
    }
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let threads = options.threads.unwrap_or(cores);
    if threads == 0 {
        return Err(Error::Option {
            option: "--threads",
            message: "expected at least 1".into(),
        });
    }
    let config = exec::StudyConfig {
        seed,
        teachers,
        ..exec::StudyConfig::default()
    };
    say!(
        out,
        "semskill bench study (release build expected; {teachers} teacher(s), seed {seed}; {cores} core(s) available; load average {} at start)",
        load_average()
    );
    out.flush().map_err(Error::output)?;
    progress("baseline run on 1 thread");
    let one = measure(&config, 1)?;
    progress(&format!("run on {threads} threads"));
    let many = measure(&config, threads)?;

    say!(out);
    say!(
        out,
        "{:<10} {:>12} {:>12} {:>9}",
        "phase",
        "1 thread s",
        format!("{threads} threads s"),
        "speed-up"
    );
    let rows = [
        ("record", one.timings.record_s, many.timings.record_s),
        ("learn", one.timings.learn_s, many.timings.learn_s),
        ("problems", one.timings.problems_s, many.timings.problems_s),
        ("plan", one.timings.plan_s, many.timings.plan_s),
        ("execute", one.timings.execute_s, many.timings.execute_s),
        ("total", one.timings.total_s, many.timings.total_s),
    ];
    for (phase, a, b) in rows {
        say!(
            out,
            "{phase:<10} {a:>12.3} {b:>12.3} {:>8.2}x",
            a / b.max(1e-9)
        );
    }
    let utilisation = |m: &Measured| m.cpu.as_secs_f64() / m.wall.as_secs_f64().max(1e-9);
    say!(out);
    say!(
        out,
        "cpu time: {:.1} s on 1 thread, {:.1} s on {threads} ({:.2} and {:.2} cores busy on average;\n  fewer than {threads} busy on {threads} threads means other processes held the cores)",
        one.cpu.as_secs_f64(),
        many.cpu.as_secs_f64(),
        utilisation(&one),
        utilisation(&many)
    );
    let identical = one.files == many.files;
    say!(
        out,
        "outputs of the two runs: {} ({} files: recordings, domains, problems, plans, programs)",
        if identical {
            "byte-identical"
        } else {
            "DIFFERENT"
        },
        many.files.len()
    );
    say!(
        out,
        "result: planned {}, executed {} (as `semskill study` reports)",
        many.planned,
        many.executed
    );
    let learn_plan = many.timings.learn_s + many.timings.plan_s;
    say!(out);
    say!(
        out,
        "  target: learning + planning of the whole study <= {TARGET_LEARN_PLAN_S:.0} s: {learn_plan:.3} s ({})",
        if learn_plan <= TARGET_LEARN_PLAN_S { "met" } else { "NOT met" }
    );
    say!(
        out,
        "  target: the whole study with execution <= {TARGET_TOTAL_S:.0} s: {:.1} s ({})",
        many.timings.total_s,
        if many.timings.total_s <= TARGET_TOTAL_S {
            "met"
        } else {
            "NOT met"
        }
    );
    if !identical {
        return Err(Error::Nondeterministic { threads });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_out_of_range_are_refused_before_the_study_runs() {
        let mut out = Vec::new();
        let options = |teachers, threads| StudyBenchOptions {
            teachers,
            seed: 1,
            threads,
        };
        for (bad, option) in [
            (options(0, None), "--teachers"),
            (options(9, None), "--teachers"),
            (options(2, Some(0)), "--threads"),
        ] {
            let error = run(&bad, &mut out, &|_| {}).unwrap_err().to_string();
            assert!(error.starts_with(&format!("{option}: ")), "{error}");
        }
        assert!(out.is_empty());
    }
}
