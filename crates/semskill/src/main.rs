//! The semskill command line: a thin layer of subcommands over the library crates.
#![allow(clippy::print_stdout, clippy::print_stderr)] // a command-line program prints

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
    /// Learn skills from recordings: writes DIR/domain.pddl, DIR/skills.drl (or --target's
    /// module: skills.script, skills.mod, skills.src + skills.dat), DIR/skills.json.
    Learn {
        /// Recordings in the semskill-demo v1 format (JSON Lines).
        #[arg(required_unless_present = "follow", conflicts_with = "follow")]
        recordings: Vec<PathBuf>,
        /// Output directory. semskill replaces only the files its manifest there lists; a
        /// directory holding anything else is refused unless --force. Nothing is written when an
        /// input is bad.
        #[arg(short = 'o', long, value_name = "DIR")]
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
        /// Write into an output directory that holds files semskill did not write (they are
        /// left untouched: never deleted, never overwritten).
        #[arg(long)]
        force: bool,
        /// Learn live from a stream instead of files: `-` (stdin), a FIFO's path, or
        /// tcp://127.0.0.1:PORT (loopback only). Each skill is written the moment its
        /// demonstration stops (docs/live.md).
        #[arg(long, value_name = "SOURCE")]
        follow: Option<String>,
        /// Robot language of the code: drl (Doosan, the default), urscript (Universal Robots),
        /// rapid (ABB), krl (KUKA); its [target.NAME] section of --config applies.
        #[arg(long, value_name = "LANG", value_parser = parse_target)]
        target: Option<robotcode::Target>,
        /// Give every action a cost, its demonstrated gripper path in mm (`:action-costs`), so
        /// plans minimise the robot's travel (docs/method.md §11).
        #[arg(long)]
        costs: bool,
        /// Forbid binding two same-typed parameters to one object (`(not (= ?x ?y))`,
        /// `:equality`): `stack x on x` is excluded by the domain.
        #[arg(long)]
        inequality: bool,
    },
    /// Print the semantic network at one frame as Graphviz DOT (towers upright), or as SVG.
    Graph {
        #[command(flatten)]
        frame: FrameArgs,
        /// Write the drawing to this file instead of stdout (replaced atomically).
        #[arg(
            short = 'o',
            long = "out",
            visible_alias = "output",
            value_name = "FILE"
        )]
        out: Option<PathBuf>,
        /// Draw an SVG picture (spots along the bottom, towers upright) instead of DOT: no
        /// Graphviz needed.
        #[arg(long)]
        svg: bool,
    },
    /// Build a PDDL problem from two scenes (initial and goal arrangement).
    Problem {
        /// Scene of the initial arrangement (a one-frame recording).
        #[arg(long)]
        init: PathBuf,
        /// Scene of the goal arrangement (a one-frame recording with the same objects).
        #[arg(long)]
        goal: PathBuf,
        /// A directory written by `learn` (for the domain's name and types).
        #[arg(long)]
        domain: Option<PathBuf>,
        /// Configuration file (TOML): its [network] and [problem] sections apply.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The PDDL problem file to write (replaced atomically).
        #[arg(
            short = 'o',
            long = "out",
            visible_alias = "output",
            value_name = "FILE"
        )]
        output: PathBuf,
        /// Leave an object of the initial scene that the goal scene lacks free (noted in a
        /// PDDL comment) instead of refusing the goal scene.
        #[arg(long)]
        allow_missing: bool,
    },
    /// Solve a planning task with the embedded planner; prints the plan in the IPC format.
    Plan {
        /// PDDL domain file.
        domain: PathBuf,
        /// PDDL problem file of that domain.
        problem: PathBuf,
        /// Also write the plan to this file (replaced atomically; a plan an earlier run wrote
        /// there is removed when this task has none).
        #[arg(
            short = 'o',
            long = "out",
            visible_alias = "plan-file",
            value_name = "FILE"
        )]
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
        /// After the first plan, keep looking for cheaper ones until the time limit (or a
        /// proof that none is cheaper); prints the cheapest.
        #[arg(long, conflicts_with = "optimal")]
        anytime: bool,
    },
    /// Check a plan step by step: VALID with its cost, or INVALID with the first failing step.
    Validate {
        /// PDDL domain file.
        domain: PathBuf,
        /// PDDL problem file of that domain.
        problem: PathBuf,
        /// Plan file in the IPC format, from any planner.
        plan: PathBuf,
    },
    /// Turn a plan into one task program (DRL, or --target's language) using the poses of a
    /// scene; the plan is checked against the scene first (exit 3 when a step cannot run).
    Program {
        /// The skill library (skills.json, written by `learn`).
        #[arg(long)]
        skills: PathBuf,
        /// Plan file in the IPC format over those skills.
        #[arg(long)]
        plan: PathBuf,
        /// Scene of the arrangement the plan starts from (its poses are bound to the calls).
        #[arg(long)]
        scene: PathBuf,
        /// Configuration file (TOML): its [network] section and the language's ([drl], or
        /// [target.NAME] for --target NAME) apply.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write the task program to this file instead of stdout (replaced atomically).
        #[arg(
            short = 'o',
            long = "out",
            visible_alias = "output",
            value_name = "FILE"
        )]
        output: Option<PathBuf>,
        /// A goal scene: the plan must also reach it (by default it must only be executable
        /// from --scene: every precondition holds, step by step).
        #[arg(long)]
        goal: Option<PathBuf>,
        /// Use the --config file's [drl] (or [target.NAME]) values where they contradict the configuration the
        /// skills were learned with (recorded in skills.json), with a warning per field.
        #[arg(long)]
        override_config: bool,
        /// Robot language of the code: drl (Doosan, the default), urscript (Universal Robots),
        /// rapid (ABB), krl (KUKA); by default the one skills.json records. Another language
        /// than the recorded one takes its [target.NAME] section of --config, or its defaults.
        #[arg(long, value_name = "LANG", value_parser = parse_target)]
        target: Option<robotcode::Target>,
    },
    /// Run the simulated study of the paper: eight virtual teachers, 448 runs, every plan executed.
    Study {
        /// Output directory (checked before any work). semskill replaces only the files its
        /// manifest there lists; a directory holding anything else is refused unless --force.
        #[arg(short = 'o', long, value_name = "DIR", default_value = "study")]
        out: PathBuf,
        /// Seed of the teachers' and camera's randomness (the same seed, the same study).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Only the first N teachers (1..=8; 1..=3 in a cell with containers, the kitting
        /// study); all of them by default.
        #[arg(long)]
        teachers: Option<usize>,
        /// Simulated cell (TOML, docs/simulator.md); the paper's cell by default. A cell with a
        /// container class runs the kitting study (docs/study.md).
        #[arg(long)]
        cell: Option<PathBuf>,
        /// Configuration file (TOML): its [network], [problem] and the language's ([drl], or
        /// [target.NAME] for --target NAME) sections apply.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write into an output directory that holds files semskill did not write (they are
        /// left untouched: never deleted, never overwritten).
        #[arg(long)]
        force: bool,
        /// Robot language of the code: drl (Doosan, the default), urscript (Universal Robots),
        /// rapid (ABB), krl (KUKA); its [target.NAME] section of --config applies.
        #[arg(long, value_name = "LANG", value_parser = parse_target)]
        target: Option<robotcode::Target>,
        /// Also write runs/N/I_J/ for every executed run: its camera frames (a recording),
        /// run.json (outcome, step times), problem, plan and program, for `export mcap`.
        #[arg(long)]
        runs: bool,
    },
    /// Print the embedded default configuration (TOML).
    Config,
    /// Benchmarks: `core` (network update, learning), `planner` (a PDDL suite), `study` (the whole study).
    Bench {
        #[command(subcommand)]
        which: cmd::bench::BenchCommand,
    },
    /// Cut a scene (the header and one frame) out of a recording: what the semantic network
    /// believes at that frame, occluded objects included, ready for `problem` and `program`.
    Scene {
        #[command(flatten)]
        frame: FrameArgs,
        /// The scene file to write (replaced atomically).
        #[arg(
            short = 'o',
            long = "out",
            visible_alias = "output",
            value_name = "FILE"
        )]
        out: PathBuf,
    },
    /// Serve semskill studio: the cell in 3D, teaching in the simulated cell, the learned
    /// skills, in the browser (docs/studio.md); every asset embedded, nothing fetched.
    Studio {
        /// Workspace folder (recordings, the learned library); created if absent.
        #[arg(default_value = ".")]
        dir: PathBuf,
        /// Simulated cell (TOML, docs/simulator.md); the paper's cell by default.
        #[arg(long)]
        cell: Option<PathBuf>,
        /// Configuration file (TOML): its [network] section and the language's ([drl], or
        /// [target.NAME] for --target NAME) apply.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Port to listen on (0: any free port; the URL printed names it).
        #[arg(long, default_value_t = 8470)]
        port: u16,
        /// Address to listen on; another than the loopback is warned about.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// Robot language of the skills and task programs: drl (Doosan, the default), urscript
        /// (Universal Robots), rapid (ABB), krl (KUKA); its [target.NAME] section of --config applies.
        #[arg(long, value_name = "LANG", value_parser = parse_target)]
        target: Option<robotcode::Target>,
    },
    /// Render a simulated teacher's session as camera images (docs/rendering.md): DIR gets
    /// images/ with times.csv, robot.jsonl, events.jsonl, markers.toml, camera.yaml (what
    /// `perceive` takes) and truth.jsonl (the markers' ground truth).
    Render {
        /// Output directory (manifest rule, as `study`).
        #[arg(short = 'o', long, value_name = "DIR")]
        out: PathBuf,
        /// Which of the study's teachers demonstrates (1..=8).
        #[arg(long, default_value_t = 8)]
        teacher: usize,
        /// Seed of the teacher's hand and camera (the study's own by default).
        #[arg(long)]
        seed: Option<u64>,
        /// Simulated cell (TOML, docs/simulator.md); the paper's cell by default.
        #[arg(long)]
        cell: Option<PathBuf>,
        /// The lens: `pinhole` (distortion-free) or `plumb-bob` (a webcam's barrel distortion).
        #[arg(long, default_value = "pinhole")]
        lens: String,
        /// One image every N camera frames (30 Hz in the paper cell: 3 gives 10 Hz).
        #[arg(long, default_value_t = 3)]
        every: usize,
        /// Seconds the teacher waits before each demonstration (the teacher's own by default).
        #[arg(long)]
        idle: Option<f64>,
        /// Write into an output directory that holds files semskill did not write.
        #[arg(long)]
        force: bool,
    },
    /// Make a recording from a real cell's teaching run (docs/perceive.md): camera images with
    /// their times, a marker map, the robot's TCP log and the button presses.
    Perceive {
        /// The camera (ROS camera_info YAML).
        #[arg(long)]
        camera: PathBuf,
        /// The marker map (TOML): markers to objects, spots, classes, the camera's placement.
        #[arg(long)]
        markers: PathBuf,
        /// The images, with DIR/times.csv giving each one's time (without it: times in their names).
        #[arg(long, value_name = "DIR")]
        images: PathBuf,
        /// The robot's log (JSON Lines: time, TCP pose, gripper state).
        #[arg(long)]
        robot: PathBuf,
        /// The button presses (JSON Lines: time, event).
        #[arg(long)]
        events: PathBuf,
        /// The recording to write (semskill-demo v1, replaced atomically).
        #[arg(short = 'o', long = "out", value_name = "FILE")]
        out: PathBuf,
        /// Detections to use instead of detecting the markers in the images (JSON Lines in
        /// `semskill markers --json`'s shape, one line per image).
        #[arg(long, value_name = "FILE")]
        detections: Option<PathBuf>,
        /// Seconds: longer gaps in a stream are reported, and images or presses this far
        /// outside the robot log are left out or refused.
        #[arg(long, default_value_t = 0.5)]
        tolerance: f64,
    },
    /// Detect fiducial markers in camera images and estimate each one's pose (docs/markers.md).
    Markers {
        /// PNG or JPEG images (grey or colour) of the calibrated camera.
        #[arg(required = true)]
        images: Vec<PathBuf>,
        /// The camera's calibration: ROS camera_info YAML (or OpenCV's).
        #[arg(long, value_name = "CAMERA.yaml")]
        camera: PathBuf,
        /// Marker dictionary: 4x4_50, 5x5_100, 6x6_250 or 36h11.
        #[arg(long, value_name = "NAME")]
        dictionary: String,
        /// Side of a marker's black square, metres.
        #[arg(long = "size-m", value_name = "S")]
        size_m: f64,
        /// One JSON line per image instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Import a recording from another tool: `import rosbag BAG.mcap --header HEADER.json -o
    /// RECORDING.jsonl` (docs/ros.md).
    Import {
        #[command(subcommand)]
        source: cmd::import::ImportSource,
    },
    /// Export to another tool: `export mcap RECORDING -o OUT.mcap` for ros2 bag play, Foxglove
    /// and Lichtblick (docs/ros.md).
    Export {
        #[command(subcommand)]
        target: cmd::export::ExportTarget,
    },
}

/// One frame of a recording, as `graph` and `scene` name it.
#[derive(clap::Args, Debug)]
struct FrameArgs {
    /// A recording or a scene (semskill-demo v1).
    recording: PathBuf,
    /// Which frame: 12 (frame index, 0 = the first after the header), line:63 (file line,
    /// as `learn` prints them) or t:12.5 (the first frame at or after that time, seconds).
    #[arg(long, value_name = "FRAME|line:N|t:SECONDS", value_parser = cmd::scene::parse_at, allow_negative_numbers = true)]
    at: sensing::FramePosition,
    /// Configuration file (TOML) overriding the embedded defaults.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// `--target NAME`, refused (exit 2) with the known names.
fn parse_target(name: &str) -> Result<robotcode::Target, String> {
    robotcode::Target::from_name(name, "--target").map_err(|e| match e {
        robotcode::Error::Config(e) => e.message,
        other => other.to_string(),
    })
}

fn main() -> ExitCode {
    restore_sigpipe();
    exit::exit_1_on_panic();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Learn {
            recordings: _,
            out,
            config,
            domain_name,
            keep_non_atomic,
            force,
            follow: Some(source),
            target,
            costs,
            inequality,
        } => cmd::follow::run(
            &source,
            &out,
            config.as_deref(),
            (
                &domain_name,
                skill::DomainOptions {
                    action_costs: costs,
                    inequality,
                },
            ),
            keep_non_atomic,
            force,
            target.unwrap_or(robotcode::Target::Drl),
        ),
        Command::Learn {
            recordings,
            out,
            config,
            domain_name,
            keep_non_atomic,
            force,
            follow: None,
            target,
            costs,
            inequality,
        } => cmd::learn::run(
            &recordings,
            &out,
            config.as_deref(),
            (
                &domain_name,
                skill::DomainOptions {
                    action_costs: costs,
                    inequality,
                },
            ),
            keep_non_atomic,
            force,
            target.unwrap_or(robotcode::Target::Drl),
        ),
        Command::Import { source } => cmd::import::run(source),
        Command::Export { target } => cmd::export::run(target),
        Command::Graph { frame, out, svg } => cmd::graph::run(
            &frame.recording,
            frame.at,
            frame.config.as_deref(),
            out.as_deref(),
            svg,
        ),
        Command::Problem {
            init,
            goal,
            domain,
            config,
            output,
            allow_missing,
        } => cmd::problem::run(
            &init,
            &goal,
            domain.as_deref(),
            config.as_deref(),
            &output,
            allow_missing,
        ),
        Command::Plan {
            domain,
            problem,
            plan_file,
            optimal,
            time_limit,
            memory_limit,
            anytime,
        } => cmd::plan::run(
            &domain,
            &problem,
            plan_file.as_deref(),
            optimal,
            time_limit,
            memory_limit,
            anytime,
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
            goal,
            override_config,
            target,
        } => cmd::program::run(
            &skills,
            &plan,
            &scene,
            config.as_deref(),
            output.as_deref(),
            goal.as_deref(),
            override_config,
            target,
        ),
        Command::Study {
            out,
            seed,
            teachers,
            cell,
            config,
            force,
            target,
            runs,
        } => cmd::study::run(
            &out,
            seed,
            teachers,
            cell.as_deref(),
            config.as_deref(),
            force,
            target.unwrap_or(robotcode::Target::Drl),
            runs,
        ),
        Command::Config => fsutil::print(&config::default_toml()).map(|()| Code::Success),
        Command::Bench { which } => cmd::bench::run(which),
        Command::Scene { frame, out } => {
            cmd::scene::run(&frame.recording, frame.at, frame.config.as_deref(), &out)
        }
        Command::Studio {
            dir,
            cell,
            config,
            port,
            host,
            target,
        } => cmd::studio::run(
            &dir,
            cell.as_deref(),
            config.as_deref(),
            port,
            &host,
            target.unwrap_or(robotcode::Target::Drl),
        ),
        Command::Render {
            out,
            teacher,
            seed,
            cell,
            lens,
            every,
            idle,
            force,
        } => cmd::render::run(&cmd::render::Args {
            out,
            teacher,
            seed,
            cell,
            lens,
            every,
            idle,
            force,
        }),
        Command::Perceive {
            camera,
            markers,
            images,
            robot,
            events,
            out,
            detections,
            tolerance,
        } => cmd::perceive::run(&cmd::perceive::Args {
            camera,
            markers,
            images,
            robot,
            events,
            out,
            detections,
            tolerance,
        }),
        Command::Markers {
            images,
            camera,
            dictionary,
            size_m,
            json,
        } => cmd::markers::run(&images, &camera, &dictionary, size_m, json),
    };
    match result {
        Ok(code) => ExitCode::from(code as u8),
        Err(failure) => {
            failure.report();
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// Every visible argument and option of every command, with its command's path.
    fn arguments(cmd: &clap::Command, path: &str, out: &mut Vec<(String, clap::Arg)>) {
        for arg in cmd.get_arguments() {
            let id = arg.get_id().as_str();
            if id != "help" && id != "version" && !arg.is_hide_set() {
                out.push((path.to_string(), arg.clone()));
            }
        }
        for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
            arguments(sub, &format!("{path} {}", sub.get_name()), out);
        }
    }

    #[test]
    fn every_argument_and_option_has_help_text() {
        let mut all = Vec::new();
        arguments(&Cli::command(), "semskill", &mut all);
        assert!(all.len() > 30, "found the arguments");
        let missing: Vec<String> = all
            .iter()
            .filter(|(_, a)| a.get_help().is_none())
            .map(|(path, a)| format!("{path}: {}", a.get_id()))
            .collect();
        assert!(missing.is_empty(), "no help text: {missing:?}");
    }

    #[test]
    fn every_output_is_dash_o_or_dash_dash_out() {
        let mut all = Vec::new();
        arguments(&Cli::command(), "semskill", &mut all);
        let outputs: Vec<&(String, clap::Arg)> = all
            .iter()
            .filter(|(_, a)| ["out", "output", "plan_file"].contains(&a.get_id().as_str()))
            .collect();
        let commands: Vec<&str> = outputs.iter().map(|(path, _)| path.as_str()).collect();
        for command in ["learn", "graph", "problem", "plan", "program", "study"] {
            assert!(
                commands.contains(&format!("semskill {command}").as_str()),
                "{command} has an output option: {commands:?}"
            );
        }
        for (path, arg) in outputs {
            assert_eq!(
                (arg.get_short(), arg.get_long()),
                (Some('o'), Some("out")),
                "{path}"
            );
        }
    }
}
