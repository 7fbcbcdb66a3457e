//! The semskill command line: a thin layer of subcommands over the library crates.

mod cmd;
mod config;
mod exit;
mod fsutil;

use clap::{Parser, Subcommand};
use exit::Code;
use std::path::PathBuf;
use std::process::ExitCode;

/// Teach robots by demonstration: learn PDDL skills and Doosan DRL code from kinaesthetic
/// demonstrations, plan with them, and run the plans.
#[derive(Parser, Debug)]
#[command(name = "semskill", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Learn skills from recordings: writes DIR/domain.pddl, DIR/skills.drl, DIR/skills.json.
    Learn {
        /// Recordings in the semskill-demo v1 format (JSON Lines).
        #[arg(required = true)]
        recordings: Vec<PathBuf>,
        /// Output directory (replaced atomically; nothing is written when an input is bad).
        #[arg(long)]
        out: PathBuf,
        /// Configuration file (TOML) overriding the embedded defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Name of the PDDL domain.
        #[arg(long, default_value = "semskill")]
        domain_name: String,
        /// Learn a demonstration that grasps and releases in one start/stop as one action, as
        /// the paper did (by default it is split at the top of the carry into its atomic skills).
        #[arg(long)]
        keep_non_atomic: bool,
    },
    /// Print a snapshot of the semantic network as Graphviz DOT.
    Graph {
        recording: PathBuf,
        /// Frame index (0 = the first frame after the header).
        #[arg(long)]
        at: usize,
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write to this file instead of stdout.
        #[arg(short = 'o', long)]
        output: Option<PathBuf>,
    },
    /// Build a PDDL problem from two scenes (initial and goal arrangement).
    Problem {
        #[arg(long)]
        init: PathBuf,
        #[arg(long)]
        goal: PathBuf,
        /// A directory written by `learn` (for the domain's name and types).
        #[arg(long)]
        domain: Option<PathBuf>,
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Solve a planning task with the embedded planner; prints the plan in the IPC format.
    Plan {
        domain: PathBuf,
        problem: PathBuf,
        /// Also write the plan to this file.
        #[arg(long)]
        plan_file: Option<PathBuf>,
        /// Cost-optimal search (A* with an admissible heuristic).
        #[arg(long)]
        optimal: bool,
        /// Seconds before giving up (exit 12).
        #[arg(long)]
        time_limit: Option<f64>,
        /// Megabytes of search memory before giving up (exit 12).
        #[arg(long)]
        memory_limit: Option<u64>,
    },
    /// Check a plan step by step: VALID with its cost, or INVALID with the first failing step.
    Validate {
        domain: PathBuf,
        problem: PathBuf,
        plan: PathBuf,
    },
    /// Turn a plan into one DRL task program using the poses of a scene.
    Program {
        #[arg(long)]
        skills: PathBuf,
        #[arg(long)]
        plan: PathBuf,
        #[arg(long)]
        scene: PathBuf,
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(short = 'o', long)]
        output: Option<PathBuf>,
    },
    /// Run the simulated study of the paper: eight virtual teachers, 448 plans, executed.
    Study {
        #[arg(long, default_value = "study")]
        out: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Only the first N teachers (1..=8).
        #[arg(long, default_value_t = 8)]
        teachers: usize,
        /// Simulated cell (TOML, docs/simulator.md); the paper's cell by default.
        #[arg(long)]
        cell: Option<PathBuf>,
        /// Configuration file (TOML): its [network], [drl] and [problem] sections apply.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Print the embedded default configuration (TOML).
    Config,
    /// Benchmarks: `core` (network update, learning), `planner` (a PDDL suite), `study` (the whole study).
    Bench {
        #[command(subcommand)]
        which: cmd::bench::BenchCommand,
    },
}

fn main() -> ExitCode {
    restore_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Learn {
            recordings,
            out,
            config,
            domain_name,
            keep_non_atomic,
        } => cmd::learn::run(
            &recordings,
            &out,
            config.as_deref(),
            &domain_name,
            keep_non_atomic,
        ),
        Command::Graph {
            recording,
            at,
            config,
            output,
        } => cmd::graph::run(&recording, at, config.as_deref(), output.as_deref()),
        Command::Problem {
            init,
            goal,
            domain,
            config,
            output,
        } => cmd::problem::run(&init, &goal, domain.as_deref(), config.as_deref(), &output),
        Command::Plan {
            domain,
            problem,
            plan_file,
            optimal,
            time_limit,
            memory_limit,
        } => cmd::plan::run(
            &domain,
            &problem,
            plan_file.as_deref(),
            optimal,
            time_limit,
            memory_limit,
        ),
        Command::Validate {
            domain,
            problem,
            plan,
        } => cmd::validate::run(&domain, &problem, &plan),
        Command::Program {
            skills,
            plan,
            scene,
            config,
            output,
        } => cmd::program::run(&skills, &plan, &scene, config.as_deref(), output.as_deref()),
        Command::Study {
            out,
            seed,
            teachers,
            cell,
            config,
        } => cmd::study::run(&out, seed, teachers, cell.as_deref(), config.as_deref()),
        Command::Config => {
            print!("{}", config::DEFAULT_TOML);
            Ok(Code::Success)
        }
        Command::Bench { which } => cmd::bench::run(which),
    };
    match result {
        Ok(code) => ExitCode::from(code as u8),
        Err(failure) => {
            eprintln!("semskill: error: {:#}", failure.error);
            ExitCode::from(failure.code as u8)
        }
    }
}

/// `semskill … | head` must end quietly, as Unix tools do, not panic on a closed pipe.
#[allow(unsafe_code)]
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
