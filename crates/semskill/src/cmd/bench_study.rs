//! `semskill bench study`: the whole study timed phase by phase, on one thread (the baseline)
//! and then on every core, in the same process, with the speed-up of each phase.
//!
//! The two runs must produce the same files byte for byte (rayon maps keep their order); the
//! benchmark checks it, so a parallel speed-up never comes at the price of determinism.

// Process and thread clocks, signals and wait4 through libc: Unix only (cmd/mod.rs).
#![cfg(unix)]
#![allow(unsafe_code)]

use crate::exit::{bad_input, CmdResult, Code};
use anyhow::Context;
use exec::report::Timings;
use std::time::{Duration, Instant};

/// Targets of issue 4, printed beside the figures.
const TARGET_LEARN_PLAN_S: f64 = 1.0;
const TARGET_TOTAL_S: f64 = 60.0;

/// CPU time of the whole process (every thread), for the cores actually used.
fn process_cpu_time() -> Duration {
    // SAFETY: rusage is plain old data; getrusage writes only into it.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return Duration::ZERO;
    }
    let tv = |t: libc::timeval| {
        Duration::new(
            u64::try_from(t.tv_sec).unwrap_or(0),
            u32::try_from(t.tv_usec).unwrap_or(0) * 1000,
        )
    };
    tv(usage.ru_utime) + tv(usage.ru_stime)
}

struct Measured {
    timings: Timings,
    cpu: Duration,
    wall: Duration,
    files: Vec<(std::path::PathBuf, Vec<u8>)>,
    executed: usize,
    planned: usize,
}

fn measure(config: &exec::StudyConfig, threads: usize) -> anyhow::Result<Measured> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("building the thread pool")?;
    let cpu0 = process_cpu_time();
    let t0 = Instant::now();
    let output = pool.install(|| exec::run_study(config, &|_| {}))?;
    let wall = t0.elapsed();
    let cpu = process_cpu_time().saturating_sub(cpu0);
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

pub fn run(teachers: usize, seed: u64, threads: Option<usize>) -> CmdResult {
    if !(1..=8).contains(&teachers) {
        return Err(bad_input(format!(
            "--teachers: {teachers} is not in 1..=8 (the study has eight teachers)"
        )));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.unwrap_or(cores);
    if threads == 0 {
        return Err(bad_input("--threads: expected at least 1"));
    }
    let config = exec::StudyConfig {
        seed,
        teachers,
        ..exec::StudyConfig::default()
    };
    println!(
        "semskill bench study (release build expected; {teachers} teacher(s), seed {seed}; {cores} core(s) available; load average {} at start)",
        super::bench::load_average()
    );
    eprintln!("semskill: bench study: baseline run on 1 thread");
    let one = measure(&config, 1)?;
    eprintln!("semskill: bench study: run on {threads} threads");
    let many = measure(&config, threads)?;

    println!();
    println!(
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
        println!("{phase:<10} {a:>12.3} {b:>12.3} {:>8.2}x", a / b.max(1e-9));
    }
    let utilisation = |m: &Measured| m.cpu.as_secs_f64() / m.wall.as_secs_f64().max(1e-9);
    println!();
    println!(
        "cpu time: {:.1} s on 1 thread, {:.1} s on {threads} ({:.2} and {:.2} cores busy on average;\n  fewer than {threads} busy on {threads} threads means other processes held the cores)",
        one.cpu.as_secs_f64(),
        many.cpu.as_secs_f64(),
        utilisation(&one),
        utilisation(&many)
    );
    let identical = one.files == many.files;
    println!(
        "outputs of the two runs: {} ({} files: recordings, domains, problems, plans, programs)",
        if identical {
            "byte-identical"
        } else {
            "DIFFERENT"
        },
        many.files.len()
    );
    println!(
        "result: planned {}, executed {} (as `semskill study` reports)",
        many.planned, many.executed
    );
    let learn_plan = many.timings.learn_s + many.timings.plan_s;
    println!();
    println!(
        "  target: learning + planning of the whole study <= {TARGET_LEARN_PLAN_S:.0} s: {learn_plan:.3} s ({})",
        if learn_plan <= TARGET_LEARN_PLAN_S { "met" } else { "NOT met" }
    );
    println!(
        "  target: the whole study with execution <= {TARGET_TOTAL_S:.0} s: {:.1} s ({})",
        many.timings.total_s,
        if many.timings.total_s <= TARGET_TOTAL_S {
            "met"
        } else {
            "NOT met"
        }
    );
    if !identical {
        return Err(anyhow::anyhow!(
            "the 1-thread and {threads}-thread studies wrote different files: parallelism broke determinism"
        )
        .into());
    }
    Ok(Code::Success)
}
