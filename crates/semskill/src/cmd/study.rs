//! `semskill study`: the paper's study, simulated end to end; the report on stdout, DIR written
//! by the manifest rule of `fsutil` (report.json, teachers/, scenes/, problems/, plans/,
//! programs/), checked before any simulation.

use crate::config;
use crate::exit::{CmdResult, Code, OrBadInput};
use crate::fsutil::OutputDir;
use exec::study::{Phase, Progress};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Progress on stderr: a redrawn bar on a terminal, one line per finished phase otherwise.
struct Reporter {
    terminal: bool,
    state: Mutex<(Option<Phase>, Instant)>,
}

impl Reporter {
    fn new() -> Reporter {
        Reporter {
            terminal: std::io::stderr().is_terminal(),
            state: Mutex::new((None, Instant::now())),
        }
    }

    fn report(&self, p: Progress) {
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        let mut err = std::io::stderr().lock();
        if self.terminal {
            let finished = p.done == p.total;
            // Redraw at most 20 times a second, and always at a phase's start and end.
            if state.0 == Some(p.phase)
                && !finished
                && p.done != 0
                && state.1.elapsed() < Duration::from_millis(50)
            {
                return;
            }
            const WIDTH: usize = 30;
            let filled = (WIDTH * p.done).checked_div(p.total).unwrap_or(WIDTH);
            let _ = write!(
                err,
                "\r[{}{}] {:>3}/{:<3} {:<24}",
                "#".repeat(filled),
                " ".repeat(WIDTH - filled),
                p.done,
                p.total,
                p.phase.name()
            );
            if finished {
                let _ = writeln!(err);
            }
            let _ = err.flush();
            *state = (Some(p.phase), Instant::now());
        } else if p.done == p.total {
            let _ = writeln!(
                err,
                "semskill: study: {} done ({})",
                p.phase.name(),
                p.total
            );
            *state = (Some(p.phase), Instant::now());
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub fn run(
    out: &Path,
    seed: u64,
    teachers: Option<usize>,
    cell_path: Option<&Path>,
    config_path: Option<&Path>,
    force: bool,
    target: robotcode::Target,
    runs: bool,
) -> CmdResult {
    let settings = config::load(config_path).or_bad_input()?;
    let cell = match cell_path {
        Some(path) => sim::Cell::from_path(path).or_bad_input()?,
        None => sim::Cell::paper().map_err(anyhow::Error::from)?,
    };
    let cell_name = cell_path.map_or_else(
        || "the embedded paper cell".to_string(),
        |p| p.display().to_string(),
    );
    let defaults = exec::StudyConfig::default();
    // All the teachers of the cell's study (the paper's eight, kitting's three) by default.
    let teachers = teachers.unwrap_or_else(|| exec::study::StudySet::of(&cell).size());
    let config = exec::StudyConfig {
        cell,
        seed,
        teachers,
        run: exec::RunOptions {
            drl: settings.robot(target),
            network: settings.network,
            target,
            keep_frames: runs,
            ..defaults.run.clone()
        },
        problem: settings.problem,
        ..defaults
    };
    // The teachers must fit the cell and its gripper: refused before any work.
    config.validate(&cell_name).or_bad_input()?;
    // Before any simulation: an output that cannot be written fails now, not after the study.
    let output_dir = OutputDir::prepare(out, "study", force)?;
    let reporter = Reporter::new();
    let progress = |p: Progress| reporter.report(p);
    // Whatever fails inside the study is a bug or a simulator fault, never the user's input.
    let output = exec::run_study(&config, &progress).map_err(anyhow::Error::from)?;
    let written = output_dir.write(&output.files)?;
    super::report_removed(out, &written);
    crate::fsutil::print(&format!(
        "{}\nwrote {} ({} files: report.json, teachers/, scenes/, problems/, plans/, programs/{})\n",
        output.report.to_table(),
        out.display(),
        output.files.len(),
        if runs { ", runs/" } else { "" }
    ))?;
    Ok(Code::Success)
}
