//! `semskill bench`: measured speed of the core (network update, learning) and of the embedded
//! planner on PDDL suites, optionally against another planner's command line run alternately.
//!
//! Every planner run (ours and theirs) is a child process in its own process group, so both are
//! timed end to end the same way, killed the same way at the time limit, and their peak memory
//! is the kernel's figure (`wait4` maximum resident set size, which covers reaped descendants).

// Process and thread clocks, signals and wait4 through libc: Unix only (cmd/mod.rs).
#![cfg(unix)]
#![allow(unsafe_code)]

use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use anyhow::Context;
use planner::bench::{median, run_problem, suite_problems, SuiteProblem};
use planner::search::SearchLimits;
use planner::solve::Planner;
use semnet::{NetworkConfig, SemanticNetwork};
use sensing::{Event, Frame, Header};
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::fs::File;
use std::hint::black_box;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Network sizes of `bench core` by default.
const DEFAULT_SIZES: &str = "10,100,1000";
/// Frames of the learning benchmark's demonstration.
const LEARN_FRAMES: usize = 300;
/// Targets printed beside the figures (issue 2).
const TARGET_UPDATES_PER_S_AT_1000: f64 = 1_000.0;
const TARGET_LEARN_US: f64 = 1_000.0;

#[derive(clap::Subcommand, Debug)]
pub enum BenchCommand {
    /// Network update time per frame for 10, 100 and 1,000 objects; learning time.
    Core {
        /// Object counts of the synthetic scenes (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = DEFAULT_SIZES)]
        sizes: Vec<usize>,
        /// Minimum measuring time per figure, seconds (after a warm-up).
        #[arg(long, default_value_t = 0.3)]
        min_seconds: f64,
    },
    /// Solve every problem of PDDL suite folders; with --vs, also run another planner.
    Planner {
        /// Suite folders: a domain.pddl beside problem files (or an instances/ folder).
        #[arg(required = true)]
        suites: Vec<PathBuf>,
        /// Seconds per problem and planner (wall clock; the process is killed after).
        #[arg(long, default_value_t = 60.0)]
        time_limit: f64,
        /// Another planner's command line (a shell command); the domain and problem paths are
        /// appended. Its plan is read from `sas_plan` (or the `--plan-file` in the command) in
        /// a fresh working directory.
        #[arg(long)]
        vs: Option<String>,
        /// Our cost-optimal configuration (A* with LM-cut) instead of lama-first.
        #[arg(long)]
        optimal: bool,
        /// Take only every N-th problem of each suite (1 = all).
        #[arg(long, default_value_t = 1)]
        every: usize,
        /// At most this many problems per suite (after --every).
        #[arg(long)]
        max_problems: Option<usize>,
    },
    /// The whole study, phase by phase, on one thread and then on every core (speed-ups).
    Study {
        /// Only the first N teachers (1..=8).
        #[arg(long, default_value_t = 8)]
        teachers: usize,
        /// Seed of the study (as `semskill study --seed`).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Threads of the parallel run (default: the cores available).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// One problem in this process, its figures as one JSON line (used by `bench planner`).
    #[command(hide = true)]
    PlannerOne {
        domain: PathBuf,
        problem: PathBuf,
        #[arg(long, default_value = "lama-first")]
        config: String,
        #[arg(long)]
        time_limit: Option<f64>,
    },
}

pub fn run(which: BenchCommand) -> CmdResult {
    match which {
        BenchCommand::Core { sizes, min_seconds } => core(&sizes, min_seconds),
        BenchCommand::Planner {
            suites,
            time_limit,
            vs,
            optimal,
            every,
            max_problems,
        } => {
            let options = PlannerBench {
                time_limit: seconds(time_limit, "--time-limit")?,
                vs,
                config: if optimal { "astar-lmcut" } else { "lama-first" }.to_string(),
                every,
                max_problems,
            };
            planner_bench(&suites, &options)
        }
        BenchCommand::Study {
            teachers,
            seed,
            threads,
        } => super::bench_study::run(teachers, seed, threads),
        BenchCommand::PlannerOne {
            domain,
            problem,
            config,
            time_limit,
        } => planner_one(&domain, &problem, &config, time_limit),
    }
}

fn seconds(value: f64, flag: &str) -> CmdResult<Duration> {
    Duration::try_from_secs_f64(value)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| bad_input(format!("{flag}: expected a positive number of seconds")))
}

/// The 1-minute load average (the machine is shared: the report says how busy it was).
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".to_string())
}

// ---------------------------------------------------------------------------------------------
// bench core
// ---------------------------------------------------------------------------------------------

/// CPU time of the calling thread (unaffected by other processes sharing the cores).
fn thread_cpu_time() -> Duration {
    // SAFETY: timespec is plain old data; clock_gettime writes only into it.
    let mut now: libc::timespec = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) };
    if r != 0 {
        return Duration::ZERO;
    }
    Duration::new(
        u64::try_from(now.tv_sec).unwrap_or(0),
        u32::try_from(now.tv_nsec).unwrap_or(0),
    )
}

/// Mean cost of one call: wall-clock time and this thread's CPU time. On a loaded machine the
/// wall time includes waiting for a core; the CPU time is the cost on one core.
#[derive(Debug, Clone, Copy)]
struct PerCall {
    wall: Duration,
    cpu: Duration,
}

/// Runs `step` repeatedly (after a warm-up of a tenth of the time) until at least `min` of CPU
/// time has passed; returns the mean cost per call.
fn time_per_call(min: Duration, mut step: impl FnMut()) -> PerCall {
    let warm_up = thread_cpu_time();
    while thread_cpu_time().saturating_sub(warm_up) < min / 10 {
        step();
    }
    let mut calls: u32 = 0;
    let mut batch: u32 = 1;
    let start = Instant::now();
    let cpu_start = thread_cpu_time();
    loop {
        for _ in 0..batch {
            step();
        }
        calls = calls.saturating_add(batch);
        let cpu = thread_cpu_time().saturating_sub(cpu_start);
        if cpu >= min {
            let calls = calls.max(1);
            return PerCall {
                wall: start.elapsed() / calls,
                cpu: cpu / calls,
            };
        }
        // Read the clock rarely for fast steps, often enough to stop near `min`.
        batch = batch.saturating_mul(2).min(1 << 16);
    }
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

fn core(sizes: &[usize], min_seconds: f64) -> CmdResult {
    let min = seconds(min_seconds, "--min-seconds")?;
    if sizes.is_empty() || sizes.contains(&0) {
        return Err(bad_input("--sizes: expected positive object counts"));
    }
    println!(
        "semskill bench core (release build expected; load average {} at start)",
        load_average()
    );
    println!();
    println!("network update, synthetic grid scene (one frame per update, t advancing);");
    println!(
        "cpu = this thread's CPU time (one core), wall = clock time (includes waiting for a core):"
    );
    println!(
        "{:>8} {:>8} {:>12} {:>12} {:>14}",
        "objects", "nodes", "cpu_us/upd", "wall_us/upd", "updates/s(cpu)"
    );
    let mut measured: Vec<(usize, Duration)> = Vec::new();
    for &objects in sizes {
        let (header, mut frame) = semnet::synthetic_grid_scene(objects);
        let nodes = 1 + header.spots.len() + objects;
        let mut network = SemanticNetwork::new(&header, &NetworkConfig::default());
        let per_update = time_per_call(min, || {
            frame.t += 1.0 / 30.0;
            network.update(black_box(&frame));
        });
        black_box(network.snapshot());
        println!(
            "{:>8} {:>8} {:>12.2} {:>12.2} {:>14.0}",
            objects,
            nodes,
            micros(per_update.cpu),
            micros(per_update.wall),
            1.0 / per_update.cpu.as_secs_f64()
        );
        measured.push((objects, per_update.cpu));
    }
    println!();
    println!("growth of the update time (cpu) between sizes:");
    for pair in measured.windows(2) {
        let [(n1, t1), (n2, t2)] = pair else { continue };
        let size_ratio = *n2 as f64 / *n1 as f64;
        let time_ratio = t2.as_secs_f64() / t1.as_secs_f64();
        println!(
            "  {n1} -> {n2} objects: x{time_ratio:.1} (linear x{size_ratio:.0}, quadratic x{:.0}; exponent {:.2})",
            size_ratio * size_ratio,
            time_ratio.ln() / size_ratio.ln()
        );
    }
    if let Some((_, t)) = measured.iter().find(|(n, _)| *n == 1000) {
        let rate = 1.0 / t.as_secs_f64();
        println!(
            "  target: >= {TARGET_UPDATES_PER_S_AT_1000:.0} updates/s at 1000 objects on one core: {rate:.0} ({})",
            if rate >= TARGET_UPDATES_PER_S_AT_1000 { "met" } else { "NOT met" }
        );
    }
    println!();
    learn_bench(min)?;
    Ok(Code::Success)
}

/// The demonstration of the learning benchmark: the paper's cell (three cubes on three spots),
/// one pick of the yellow cube, padded before it to about `LEARN_FRAMES` frames.
fn learn_demo_frames() -> anyhow::Result<(Header, Vec<Frame>)> {
    use sensing::synth::{paper_cell_header, Script, DEFAULT_RATE_HZ, PAPER_CUBE_SIZE_M};
    let header = paper_cell_header();
    let objects: Vec<(String, String, geom::Pose)> = ["cube_yellow", "cube_red", "cube_green"]
        .iter()
        .zip(&header.spots)
        .map(|(id, spot)| {
            let mut pose = spot.world_from_spot;
            pose.translation.vector.z += PAPER_CUBE_SIZE_M / 2.0;
            (id.to_string(), "cube".to_string(), pose)
        })
        .collect();
    let frames_with_pad = |pad_s: f64| -> anyhow::Result<Vec<Frame>> {
        let mut script = Script::new(header.clone(), objects.clone(), 7);
        if pad_s > 0.0 {
            script.pause(pad_s)?;
        }
        script.demo_pick_from_spot("cube_yellow")?;
        Ok(script.frames())
    };
    let mut frames = frames_with_pad(0.0)?;
    if frames.len() < LEARN_FRAMES {
        let missing = (LEARN_FRAMES - frames.len()) as f64;
        frames = frames_with_pad(missing / DEFAULT_RATE_HZ)?;
    }
    // Trimming keeps the whole skill (start .. stop) and the frames after it.
    let start = frames
        .iter()
        .position(|f| f.event == Some(Event::Start))
        .context("the scripted demonstration has no start")?;
    let excess = frames.len().saturating_sub(LEARN_FRAMES).min(start);
    frames.drain(..excess);
    Ok((header, frames))
}

/// Segments `frames` through a fresh network: the demonstration and the vocabulary.
fn segment_in_memory(
    header: &Header,
    frames: &[Frame],
) -> anyhow::Result<(skill::Demonstration, semnet::Vocabulary)> {
    let mut network = SemanticNetwork::new(header, &NetworkConfig::default());
    let mut segmenter = skill::Segmenter::new("bench");
    let mut demonstration = None;
    for (index, frame) in frames.iter().enumerate() {
        let line = index + 2;
        segmenter.before_update(line, frame, || network.snapshot())?;
        network.update(frame);
        if let Some(demo) = segmenter.after_update(line, frame, || network.snapshot())? {
            demonstration.get_or_insert(demo);
        }
    }
    let demo = demonstration.context("the demonstration produced no complete skill")?;
    Ok((demo, network.vocabulary()))
}

fn learn_bench(min: Duration) -> CmdResult<()> {
    let (header, frames) = learn_demo_frames()?;
    let (demo, vocabulary) = segment_in_memory(&header, &frames)?;
    let learned =
        skill::learn_skill(&demo, &vocabulary).context("learning the benchmark demonstration")?;
    let network_only = time_per_call(min, || {
        let mut network = SemanticNetwork::new(&header, &NetworkConfig::default());
        for frame in &frames {
            network.update(frame);
        }
        black_box(network.snapshot());
    });
    let segmentation = time_per_call(min, || {
        black_box(segment_in_memory(&header, &frames).ok());
    });
    let learning = time_per_call(min, || {
        black_box(skill::learn_skill(&demo, &vocabulary).ok());
    });
    let total = segmentation.cpu + learning.cpu;
    let total_wall = segmentation.wall + learning.wall;
    let share = |part: Duration| 100.0 * part.as_secs_f64() / total.as_secs_f64();
    let (network_only, segmentation, learning) = (network_only.cpu, segmentation.cpu, learning.cpu);
    println!(
        "learning one demonstration ({} frames, paper cell, pick of cube_yellow -> skill `{}`, {} waypoints), cpu time:",
        frames.len(),
        learned.kind.base_name().unwrap_or("other"),
        demo.waypoints.len()
    );
    println!(
        "  network updates       {:>9.1} us  ({:>4.1} %)",
        micros(network_only),
        share(network_only)
    );
    let segmenting = segmentation.saturating_sub(network_only);
    println!(
        "  segmentation+snapshots{:>9.1} us  ({:>4.1} %)",
        micros(segmenting),
        share(segmenting)
    );
    println!(
        "  learner (learn_skill) {:>9.1} us  ({:>4.1} %)",
        micros(learning),
        share(learning)
    );
    println!(
        "  total per demonstration {:>7.1} us (wall {:.1} us); target <= {TARGET_LEARN_US:.0} us on one core: {}",
        micros(total),
        micros(total_wall),
        if micros(total) <= TARGET_LEARN_US {
            "met"
        } else {
            "NOT met"
        }
    );
    println!("load average {} at end", load_average());
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// bench planner
// ---------------------------------------------------------------------------------------------

struct PlannerBench {
    time_limit: Duration,
    vs: Option<String>,
    config: String,
    every: usize,
    max_problems: Option<usize>,
}

/// What `planner-one` prints: one problem's figures, measured inside the process.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct OneLine {
    status: String,
    solved: bool,
    wall_us: u64,
    parse_us: u64,
    ground_us: u64,
    search_us: u64,
    plan_length: Option<usize>,
    expanded: u64,
    evaluated: u64,
    search_bytes: u64,
}

fn duration_us(d: Duration) -> u64 {
    u64::try_from(d.as_micros()).unwrap_or(u64::MAX)
}

fn planner_one(domain: &Path, problem: &Path, config: &str, time_limit: Option<f64>) -> CmdResult {
    let planner = Planner::from_config(config).or_bad_input()?;
    let limits = SearchLimits {
        time_limit: time_limit.map(|s| seconds(s, "--time-limit")).transpose()?,
        memory_limit_bytes: None,
    };
    let entry = SuiteProblem {
        domain: domain.to_path_buf(),
        problem: problem.to_path_buf(),
    };
    let row = run_problem(&entry, &planner, limits);
    let line = OneLine {
        status: row.status,
        solved: row.solved,
        wall_us: duration_us(row.wall),
        parse_us: duration_us(row.parse),
        ground_us: duration_us(row.ground),
        search_us: duration_us(row.search),
        plan_length: row.plan_length,
        expanded: row.expanded,
        evaluated: row.evaluated,
        search_bytes: row.peak_bytes,
    };
    println!(
        "{}",
        serde_json::to_string(&line).context("encoding the row")?
    );
    Ok(Code::Success)
}

/// How a measured child process ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    Exited(i32),
    Signalled(i32),
    /// Killed by us at the time limit.
    TimedOut,
}

/// One measured child process.
#[derive(Debug, Clone, Copy)]
struct ProcessRun {
    wall: Duration,
    /// User + system CPU time of the child and its reaped descendants.
    cpu: Duration,
    ending: Ending,
    /// Peak resident set size of the child and its reaped descendants, kilobytes.
    max_rss_kb: u64,
}

/// The process group of the child being measured (0: none), for the interrupt handler.
static RUNNING_GROUP: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// On Ctrl-C or SIGTERM, kill the measured child's group too: it is in its own process group
/// (so that a limit kills the whole tree), which the terminal's Ctrl-C does not reach.
extern "C" fn on_interrupt(signal: libc::c_int) {
    let group = RUNNING_GROUP.load(std::sync::atomic::Ordering::SeqCst);
    // SAFETY: kill and _exit are async-signal-safe.
    unsafe {
        if group > 0 {
            libc::kill(-group, libc::SIGKILL);
        }
        libc::_exit(128 + signal);
    }
}

fn install_interrupt_handler() {
    let handler = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: installs a handler that only calls async-signal-safe functions.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
        libc::signal(libc::SIGHUP, handler);
    }
}

/// Runs `program args` in `cwd` as the leader of a new process group, with stdout and stderr
/// to files in `cwd`; kills the whole group at `limit`.
fn run_measured(
    program: &Path,
    args: &[OsString],
    cwd: &Path,
    limit: Duration,
) -> std::io::Result<ProcessRun> {
    use std::os::unix::process::CommandExt;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{mpsc, Arc};

    let stdout = File::create(cwd.join("stdout.txt"))?;
    let stderr = File::create(cwd.join("stderr.txt"))?;
    let mut command = Command::new(program);
    command
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .process_group(0);
    let start = Instant::now();
    let child = command.spawn()?;
    let pid = libc::pid_t::try_from(child.id())
        .map_err(|_| std::io::Error::other("child pid out of range"))?;
    RUNNING_GROUP.store(pid, Ordering::SeqCst);
    let timed_out = Arc::new(AtomicBool::new(false));
    let (done, finished) = mpsc::channel::<()>();
    let watchdog = {
        let timed_out = Arc::clone(&timed_out);
        std::thread::spawn(move || {
            if let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(limit) {
                timed_out.store(true, Ordering::SeqCst);
                // SAFETY: kill(2) on the child's own process group; no memory is involved.
                unsafe {
                    libc::kill(-pid, libc::SIGKILL);
                }
            }
        })
    };
    let mut status: libc::c_int = 0;
    // SAFETY: rusage is plain old data; all-zero is a valid value.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = loop {
        // SAFETY: wait4 writes only into the two locals passed by pointer.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break Ok(());
        }
        let error = std::io::Error::last_os_error();
        if error.kind() != std::io::ErrorKind::Interrupted {
            break Err(error);
        }
    };
    let wall = start.elapsed();
    RUNNING_GROUP.store(0, Ordering::SeqCst);
    let _ = done.send(());
    let _ = watchdog.join();
    // The child was reaped by wait4, not through `child`; dropping it does not wait again.
    drop(child);
    waited?;
    let ending = if timed_out.load(Ordering::SeqCst) {
        Ending::TimedOut
    } else if libc::WIFEXITED(status) {
        Ending::Exited(libc::WEXITSTATUS(status))
    } else if libc::WIFSIGNALED(status) {
        Ending::Signalled(libc::WTERMSIG(status))
    } else {
        Ending::Exited(-1)
    };
    let timeval = |t: libc::timeval| {
        Duration::from_secs(u64::try_from(t.tv_sec).unwrap_or(0))
            + Duration::from_micros(u64::try_from(t.tv_usec).unwrap_or(0))
    };
    Ok(ProcessRun {
        wall,
        cpu: timeval(usage.ru_utime) + timeval(usage.ru_stime),
        ending,
        max_rss_kb: u64::try_from(usage.ru_maxrss).unwrap_or(0),
    })
}

/// One planner's result on one problem.
#[derive(Debug, Clone)]
struct Outcome {
    status: String,
    solved: bool,
    /// End-to-end wall time of the process (what a user waits for).
    wall: Duration,
    /// CPU time (None when unknown, as for memory).
    cpu: Option<Duration>,
    plan_length: Option<usize>,
    /// None when unknown: a shell command killed at the limit leaves its descendants unreaped,
    /// so their memory never reaches the figure.
    max_rss_kb: Option<u64>,
    /// Ours only: the in-process figures.
    inner: Option<OneLine>,
}

fn ending_status(ending: Ending) -> String {
    match ending {
        Ending::TimedOut => "time limit".to_string(),
        Ending::Exited(code) => format!("exit {code}"),
        Ending::Signalled(signal) => format!("signal {signal}"),
    }
}

/// A fresh working directory for one run (removed when dropped).
fn work_dir() -> CmdResult<tempfile::TempDir> {
    Ok(tempfile::Builder::new()
        .prefix("semskill-bench-")
        .tempdir()
        .context("creating a temporary working directory")?)
}

fn run_ours(entry: &SuiteProblem, options: &PlannerBench) -> CmdResult<Outcome> {
    let exe = std::env::current_exe().context("locating the semskill binary")?;
    let dir = work_dir()?;
    let args: Vec<OsString> = vec![
        "bench".into(),
        "planner-one".into(),
        entry.domain.clone().into(),
        entry.problem.clone().into(),
        "--config".into(),
        options.config.clone().into(),
        "--time-limit".into(),
        options.time_limit.as_secs_f64().to_string().into(),
    ];
    let run =
        run_measured(&exe, &args, dir.path(), options.time_limit).context("running our planner")?;
    let stdout = std::fs::read_to_string(dir.path().join("stdout.txt")).unwrap_or_default();
    let inner: Option<OneLine> = stdout
        .lines()
        .find_map(|line| serde_json::from_str(line).ok());
    let (status, solved, plan_length) = match (&run.ending, &inner) {
        (Ending::Exited(0), Some(one)) => (one.status.clone(), one.solved, one.plan_length),
        (ending, _) => {
            let stderr = std::fs::read_to_string(dir.path().join("stderr.txt")).unwrap_or_default();
            let last = stderr.lines().last().unwrap_or("").trim().to_string();
            let status = ending_status(*ending);
            (
                if last.is_empty() {
                    status
                } else {
                    format!("{status}: {last}")
                },
                false,
                None,
            )
        }
    };
    Ok(Outcome {
        status,
        solved,
        wall: run.wall,
        cpu: Some(run.cpu),
        plan_length,
        max_rss_kb: Some(run.max_rss_kb),
        inner,
    })
}

/// The plan file a command writes: the path after `--plan-file`, else `sas_plan`.
fn plan_file_of(command: &str) -> String {
    let mut tokens = command.split_whitespace();
    while let Some(token) = tokens.next() {
        if token == "--plan-file" {
            if let Some(path) = tokens.next() {
                return path.trim_matches(|c| c == '\'' || c == '"').to_string();
            }
        }
        if let Some(path) = token.strip_prefix("--plan-file=") {
            return path.trim_matches(|c| c == '\'' || c == '"').to_string();
        }
    }
    "sas_plan".to_string()
}

/// Steps of a plan file in the IPC format: its lines that open with `(`.
fn plan_steps(text: &str) -> usize {
    text.lines()
        .filter(|line| line.trim_start().starts_with('('))
        .count()
}

/// The plan an anytime planner wrote last (`sas_plan.N` with the highest N), or the plain one.
fn read_plan(dir: &Path, name: &str) -> Option<String> {
    if let Ok(text) = std::fs::read_to_string(dir.join(name)) {
        return Some(text);
    }
    let prefix = format!("{name}.");
    let last = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let file = e.file_name().to_string_lossy().to_string();
            file.strip_prefix(&prefix)?.parse::<u64>().ok()
        })
        .max()?;
    std::fs::read_to_string(dir.join(format!("{name}.{last}"))).ok()
}

fn run_theirs(entry: &SuiteProblem, command: &str, limit: Duration) -> CmdResult<Outcome> {
    let dir = work_dir()?;
    // The command is a shell command line; the two paths are its last arguments.
    let args: Vec<OsString> = vec![
        "-c".into(),
        format!("{command} \"$@\"").into(),
        "sh".into(),
        entry.domain.clone().into(),
        entry.problem.clone().into(),
    ];
    let run = run_measured(Path::new("/bin/sh"), &args, dir.path(), limit)
        .context("running the --vs command")?;
    let plan = match run.ending {
        Ending::Exited(0) => read_plan(dir.path(), &plan_file_of(command)),
        _ => None,
    };
    let (status, solved, plan_length) = match (&run.ending, &plan) {
        (Ending::Exited(0), Some(text)) => ("solved".to_string(), true, Some(plan_steps(text))),
        (Ending::Exited(0), None) => ("no plan file".to_string(), false, None),
        (ending, _) => (ending_status(*ending), false, None),
    };
    Ok(Outcome {
        status,
        solved,
        wall: run.wall,
        cpu: (run.ending != Ending::TimedOut).then_some(run.cpu),
        plan_length,
        max_rss_kb: (run.ending != Ending::TimedOut).then_some(run.max_rss_kb),
        inner: None,
    })
}

/// One problem's results.
struct Row {
    name: String,
    ours: Outcome,
    theirs: Option<Outcome>,
}

impl Row {
    fn both_solved(&self) -> bool {
        self.ours.solved && self.theirs.as_ref().is_some_and(|t| t.solved)
    }

    /// Their end-to-end time over ours.
    fn ratio(&self) -> Option<f64> {
        let theirs = self.theirs.as_ref()?;
        let ours = self.ours.wall.as_secs_f64();
        (ours > 0.0).then(|| theirs.wall.as_secs_f64() / ours)
    }

    /// Their CPU time over ours.
    fn cpu_ratio(&self) -> Option<f64> {
        let theirs = self.theirs.as_ref()?.cpu?.as_secs_f64();
        let ours = self.ours.cpu?.as_secs_f64();
        (ours > 0.0).then(|| theirs / ours)
    }
}

fn mb(kb: Option<u64>) -> String {
    kb.map_or("-".to_string(), |kb| format!("{:.1}", kb as f64 / 1024.0))
}

fn short(status: &str, width: usize) -> String {
    let mut s: String = status.chars().take(width).collect();
    if status.chars().count() > width {
        s.pop();
        s.push('~');
    }
    s
}

fn print_table_header(name_width: usize, vs: bool) {
    print!(
        "{:<name_width$} {:<12} {:>9} {:>8} {:>9} {:>9} {:>7} {:>10} {:>8}",
        "problem", "ours", "time_s", "cpu_s", "pgs_s", "search_s", "length", "expanded", "peak_MB"
    );
    if vs {
        print!(
            " | {:<12} {:>9} {:>8} {:>7} {:>8} | {:>8} {:>8}",
            "theirs", "time_s", "cpu_s", "length", "peak_MB", "ratio", "cpu_rat"
        );
    }
    println!();
}

fn print_row(row: &Row, name_width: usize) {
    let ours = &row.ours;
    let inner = ours.inner.as_ref();
    let secs = |us: Option<u64>| us.map_or("-".to_string(), |us| format!("{:.4}", us as f64 / 1e6));
    let cpu =
        |d: Option<Duration>| d.map_or("-".to_string(), |d| format!("{:.3}", d.as_secs_f64()));
    let ratio = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.2}"));
    print!(
        "{:<name_width$} {:<12} {:>9.4} {:>8} {:>9} {:>9} {:>7} {:>10} {:>8}",
        row.name,
        short(&ours.status, 12),
        ours.wall.as_secs_f64(),
        cpu(ours.cpu),
        secs(inner.map(|i| i.wall_us)),
        secs(inner.map(|i| i.search_us)),
        ours.plan_length.map_or("-".to_string(), |l| l.to_string()),
        inner.map_or("-".to_string(), |i| i.expanded.to_string()),
        mb(ours.max_rss_kb),
    );
    if let Some(theirs) = &row.theirs {
        print!(
            " | {:<12} {:>9.4} {:>8} {:>7} {:>8} | {:>8} {:>8}",
            short(&theirs.status, 12),
            theirs.wall.as_secs_f64(),
            cpu(theirs.cpu),
            theirs
                .plan_length
                .map_or("-".to_string(), |l| l.to_string()),
            mb(theirs.max_rss_kb),
            ratio(row.ratio()),
            ratio(row.cpu_ratio()),
        );
    }
    println!();
    let _ = std::io::stdout().flush();
}

/// Median of positive ratios (the lower middle for even counts).
fn median_f64(mut values: Vec<f64>) -> Option<f64> {
    values.retain(|v| v.is_finite());
    values.sort_by(f64::total_cmp);
    values.get(values.len().checked_sub(1)? / 2).copied()
}

fn print_summary(label: &str, rows: &[Row]) {
    let n = rows.len();
    let ours_solved = rows.iter().filter(|r| r.ours.solved).count();
    let ours_median = median(rows.iter().map(|r| r.ours.wall).collect());
    let ours_length: usize = rows.iter().filter_map(|r| r.ours.plan_length).sum();
    println!(
        "summary {label}: ours {ours_solved}/{n} solved, median time {:.4} s, total plan length {ours_length}",
        ours_median.as_secs_f64()
    );
    if rows.iter().all(|r| r.theirs.is_none()) {
        return;
    }
    let theirs: Vec<&Outcome> = rows.iter().filter_map(|r| r.theirs.as_ref()).collect();
    let theirs_solved = theirs.iter().filter(|t| t.solved).count();
    let theirs_median = median(theirs.iter().map(|t| t.wall).collect());
    let theirs_length: usize = theirs.iter().filter_map(|t| t.plan_length).sum();
    println!(
        "summary {label}: theirs {theirs_solved}/{n} solved, median time {:.4} s, total plan length {theirs_length}",
        theirs_median.as_secs_f64()
    );
    let both: Vec<&Row> = rows.iter().filter(|r| r.both_solved()).collect();
    let ratio_all = median_f64(rows.iter().filter_map(Row::ratio).collect());
    let ratio_both = median_f64(both.iter().filter_map(|r| r.ratio()).collect());
    let cpu_ratio_both = median_f64(both.iter().filter_map(|r| r.cpu_ratio()).collect());
    let length_ours: usize = both.iter().filter_map(|r| r.ours.plan_length).sum();
    let length_theirs: usize = both
        .iter()
        .filter_map(|r| r.theirs.as_ref().and_then(|t| t.plan_length))
        .sum();
    let fmt = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.2}"));
    let length_ratio = (length_theirs > 0).then(|| length_ours as f64 / length_theirs as f64);
    println!(
        "summary {label}: both solve {}/{n}; median time ratio theirs/ours {} on those ({} over all), cpu {}; plan length ours/theirs {} ({length_ours}/{length_theirs}) on those",
        both.len(),
        fmt(ratio_both),
        fmt(ratio_all),
        fmt(cpu_ratio_both),
        fmt(length_ratio),
    );
}

fn suite_label(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| dir.display().to_string())
}

fn planner_bench(suites: &[PathBuf], options: &PlannerBench) -> CmdResult {
    if options.every == 0 {
        return Err(bad_input("--every: expected 1 or more"));
    }
    install_interrupt_handler();
    // List every suite first: a bad folder fails before anything is measured.
    let mut listed = Vec::new();
    for dir in suites {
        let mut problems = suite_problems(dir).or_bad_input()?;
        problems = problems.into_iter().step_by(options.every).collect();
        if let Some(max) = options.max_problems {
            problems.truncate(max);
        }
        for p in &mut problems {
            let absolute = |path: &Path| -> CmdResult<PathBuf> {
                std::fs::canonicalize(path)
                    .with_context(|| format!("{}: cannot resolve", path.display()))
                    .or_bad_input()
            };
            p.domain = absolute(&p.domain)?;
            p.problem = absolute(&p.problem)?;
        }
        listed.push((dir, problems));
    }
    println!(
        "semskill bench planner: ours = {} (child process per problem), time limit {} s{}",
        options.config,
        options.time_limit.as_secs_f64(),
        options.vs.as_ref().map_or(String::new(), |c| format!(
            ", theirs = `{c}` (run alternately with ours)"
        )),
    );
    println!(
        "columns: time_s = end-to-end process wall time; cpu_s = user + system CPU time (wait4); pgs_s = parse + ground + search inside our process; peak_MB = max resident set (wait4){}",
        if options.vs.is_some() { "; ratio = theirs/ours time_s; cpu_rat = theirs/ours cpu_s" } else { "" }
    );
    let mut all_rows: Vec<Row> = Vec::new();
    for (dir, problems) in &listed {
        let label = suite_label(dir);
        println!();
        println!(
            "suite {label}: {} problems (every {}), load average {} at start",
            problems.len(),
            options.every,
            load_average()
        );
        let name_width = problems
            .iter()
            .map(|p| p.problem.file_name().map_or(0, |n| n.len()))
            .max()
            .unwrap_or(7)
            .max(7);
        print_table_header(name_width, options.vs.is_some());
        let mut rows = Vec::new();
        for entry in problems {
            let ours = run_ours(entry, options)?;
            let theirs = match &options.vs {
                Some(command) => Some(run_theirs(entry, command, options.time_limit)?),
                None => None,
            };
            let row = Row {
                name: entry
                    .problem
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().to_string()),
                ours,
                theirs,
            };
            print_row(&row, name_width);
            rows.push(row);
        }
        print_summary(&label, &rows);
        println!("load average {} at end of {label}", load_average());
        all_rows.extend(rows);
    }
    if listed.len() > 1 {
        println!();
        print_summary("all suites", &all_rows);
    }
    Ok(Code::Success)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_steps_count_action_lines_only() {
        let text = "(pick a b)\n  (move b c)\n; cost = 2 (unit cost)\n\n";
        assert_eq!(plan_steps(text), 2);
        assert_eq!(plan_steps("; cost = 0 (unit cost)\n"), 0);
    }

    #[test]
    fn plan_file_comes_from_the_command_or_defaults_to_sas_plan() {
        assert_eq!(plan_file_of("python3 fd.py --alias lama-first"), "sas_plan");
        assert_eq!(plan_file_of("semskill plan --plan-file out.txt"), "out.txt");
        assert_eq!(plan_file_of("x --plan-file=p.txt y"), "p.txt");
    }

    #[test]
    fn the_last_anytime_plan_is_read() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("sas_plan.1"), "(a)\n(b)\n(c)\n").unwrap();
        std::fs::write(dir.path().join("sas_plan.2"), "(a)\n").unwrap();
        assert_eq!(
            read_plan(dir.path(), "sas_plan").map(|t| plan_steps(&t)),
            Some(1)
        );
        assert_eq!(read_plan(dir.path(), "missing"), None);
    }

    #[test]
    fn median_of_ratios_takes_the_lower_middle_and_skips_nan() {
        assert_eq!(median_f64(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median_f64(vec![4.0, f64::NAN, 1.0]), Some(1.0));
        assert_eq!(median_f64(Vec::new()), None);
    }

    #[test]
    fn a_child_past_its_limit_is_killed_and_reported() {
        let dir = tempfile::tempdir().unwrap();
        let args: Vec<OsString> = vec!["-c".into(), "sleep 5".into()];
        let run = run_measured(
            Path::new("/bin/sh"),
            &args,
            dir.path(),
            Duration::from_millis(200),
        )
        .unwrap();
        assert_eq!(run.ending, Ending::TimedOut);
        assert!(run.wall < Duration::from_secs(4));
        let args: Vec<OsString> = vec!["-c".into(), "exit 3".into()];
        let run = run_measured(
            Path::new("/bin/sh"),
            &args,
            dir.path(),
            Duration::from_secs(5),
        )
        .unwrap();
        assert_eq!(run.ending, Ending::Exited(3));
        assert!(run.max_rss_kb > 0);
    }

    #[test]
    fn the_learning_demonstration_has_about_300_frames_and_one_skill() {
        let (header, frames) = learn_demo_frames().unwrap();
        assert!(
            (LEARN_FRAMES - 5..=LEARN_FRAMES + 5).contains(&frames.len()),
            "{}",
            frames.len()
        );
        let (demo, vocabulary) = segment_in_memory(&header, &frames).unwrap();
        assert!(!demo.waypoints.is_empty());
        let learned = skill::learn_skill(&demo, &vocabulary).unwrap();
        assert_eq!(learned.kind, skill::SkillKind::Pick);
    }
}
