//! `semskill study`: the paper's study, simulated end to end; the report on stdout, DIR written
//! by the manifest rule of `fsutil` (report.json, teachers/, scenes/, problems/, plans/,
//! programs/), checked before any simulation.

use crate::config;
use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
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

pub fn run(
    out: &Path,
    seed: u64,
    teachers: usize,
    cell_path: Option<&Path>,
    config_path: Option<&Path>,
    force: bool,
) -> CmdResult {
    if !(1..=8).contains(&teachers) {
        return Err(bad_input(format!(
            "--teachers: {teachers} is not in 1..=8 (the study has eight teachers)"
        )));
    }
    let settings = config::load(config_path).or_bad_input()?;
    let cell = match cell_path {
        Some(path) => sim::Cell::from_path(path).or_bad_input()?,
        None => sim::Cell::paper().map_err(anyhow::Error::from)?,
    };
    let cell_name = cell_path.map_or_else(
        || "the embedded paper cell".to_string(),
        |p| p.display().to_string(),
    );
    // The teachers must fit the cell: refuse a cell they cannot be cast in before any work.
    match sim::study_teachers(&cell) {
        Ok(_) => {}
        Err(sim::Error::Invalid { field, message, .. }) => {
            return Err(bad_input(format!("{cell_name}: field {field}: {message}")))
        }
        Err(e) => return Err(bad_input(format!("{cell_name}: {e}"))),
    }
    // The generated code drives the gripper as [drl.gripper] says; the cell's valve is wired as
    // its [gripper.wiring] says. If they differ, no program could ever close the gripper.
    if settings.drl.gripper != cell.config().gripper.wiring {
        return Err(bad_input(format!(
            "{cell_name}: field gripper.wiring: the cell's valve is {}, the configuration's \
             [drl.gripper] drives {}: the generated code would not operate this cell's \
             gripper (make them equal)",
            describe_wiring(&cell.config().gripper.wiring),
            describe_wiring(&settings.drl.gripper)
        )));
    }
    // Before any simulation: an output that cannot be written fails now, not after the study.
    let output_dir = OutputDir::prepare(out, "study", force)?;
    let defaults = exec::StudyConfig::default();
    let config = exec::StudyConfig {
        cell,
        seed,
        teachers,
        run: exec::RunOptions {
            network: settings.network,
            drl: settings.drl,
            ..defaults.run.clone()
        },
        problem: settings.problem,
        ..defaults
    };
    let reporter = Reporter::new();
    let progress = |p: Progress| reporter.report(p);
    // Whatever fails inside the study is a bug or a simulator fault, never the user's input.
    let output = exec::run_study(&config, &progress).map_err(anyhow::Error::from)?;
    let written = output_dir.write(&output.files)?;
    super::report_removed(out, &written);
    crate::fsutil::print(&format!(
        "{}\nwrote {} ({} files: report.json, teachers/, scenes/, problems/, plans/, programs/)\n",
        output.report.to_table(),
        out.display(),
        output.files.len()
    ))?;
    Ok(Code::Success)
}

/// `monostable on flange output 1 (ON closes), settle 0.5 s`, for messages.
fn describe_wiring(w: &robotcode::drl::GripperWiring) -> String {
    let bank = if w.tool_output {
        "flange"
    } else {
        "control-box"
    };
    match w.valve {
        robotcode::drl::Valve::Monostable => format!(
            "monostable on {bank} output {} ({} closes), settle {} s",
            w.output,
            if w.close_when_on { "ON" } else { "OFF" },
            w.settle_s
        ),
        robotcode::drl::Valve::Bistable => {
            format!(
            "bistable on {bank} outputs {} (close) and {} (open), {} pulses of {} s, settle {} s",
            w.output,
            w.open_output,
            if w.close_when_on { "active-high" } else { "active-low" },
            w.pulse_s,
            w.settle_s
        )
        }
    }
}
