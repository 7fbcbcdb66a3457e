//! Child processes timed end to end: each one runs as the leader of its own process group (so a
//! time limit kills the whole tree), and its CPU time and peak memory are the kernel's figures
//! for it and the descendants it reaped, as `wait4` reports them.
//!
//! A process learns those figures only for its children as a whole (`getrusage` of
//! `RUSAGE_CHILDREN`), and the peak memory there is the largest of every child so far, not a sum
//! that differences could split. So each measured command runs under a measurer: a fresh
//! process (`semskill bench measure`) whose one child is the command, which reports that child's
//! figures as one JSON line. The benchmark runs measurers one at a time.
//!
//! Unix only: process groups, signals and resource usage. Elsewhere every function here that
//! starts or measures a process answers [`Error::Unsupported`].

use crate::Error;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Why the planner benchmark cannot run on this platform.
pub const UNIX_ONLY: &str = "`semskill bench planner` times child processes with Unix APIs";

/// How a measured child process ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ending {
    Exited(i32),
    Signalled(i32),
    /// Killed by the measurer at the time limit.
    TimedOut,
}

impl Ending {
    /// The status shown in the benchmark's tables.
    pub fn status(self) -> String {
        match self {
            Ending::TimedOut => "time limit".to_string(),
            Ending::Exited(code) => format!("exit {code}"),
            Ending::Signalled(signal) => format!("signal {signal}"),
        }
    }
}

/// One measured child process.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProcessRun {
    /// From just before the start to the reaping of the child.
    pub wall: Duration,
    /// User + system CPU time of the child and its reaped descendants.
    pub cpu: Duration,
    pub ending: Ending,
    /// Peak resident set size of the child and its reaped descendants, kilobytes.
    pub max_rss_kb: u64,
}

impl ProcessRun {
    /// The measurer's report: one JSON line.
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Reads the measurer's report: its last line that is a run.
    pub fn from_output(text: &str) -> Option<ProcessRun> {
        text.lines()
            .rev()
            .find_map(|line| serde_json::from_str(line).ok())
    }
}

/// A program and its leading arguments, to which a benchmark appends its own: the measurer
/// (`semskill bench measure`, then `--time-limit S -- PROGRAM ARGS…`) or our planner
/// (`semskill bench planner-one`, then `DOMAIN PROBLEM --config C --time-limit S`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommandLine {
    pub program: PathBuf,
    pub args: Vec<OsString>,
}

/// What the measured process wrote: `stdout.txt` and `stderr.txt` in its working directory.
pub const STDOUT_FILE: &str = "stdout.txt";
pub const STDERR_FILE: &str = "stderr.txt";

#[cfg(unix)]
mod unix {
    use super::*;
    use nix::sys::resource::{getrusage, Usage, UsageWho};
    use nix::sys::signal::{kill, killpg, Signal};
    use nix::sys::time::TimeVal;
    use nix::unistd::Pid;
    use std::fs::File;
    use std::os::unix::process::{CommandExt, ExitStatusExt};
    use std::process::{Command, Stdio};
    use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
    use std::sync::{mpsc, Arc, Once};
    use std::time::Instant;

    /// The process group of the child being measured (0: none), for the interrupt handler.
    static RUNNING_GROUP: AtomicI32 = AtomicI32::new(0);
    /// The measurer running now (0: none), for the interrupt handler.
    static RUNNING_MEASURER: AtomicI32 = AtomicI32::new(0);

    /// On Ctrl-C, SIGTERM or SIGHUP: kill the measured child's group (it is in its own process
    /// group so that a limit kills the whole tree, which the terminal's Ctrl-C does not reach),
    /// pass the signal on to a running measurer, and exit with 130.
    pub fn install_interrupt_handler() {
        static ONCE: Once = Once::new();
        ONCE.call_once(|| {
            // Without a handler (another one is installed), an interrupt still ends this
            // process, but may leave a measured child running to its limit.
            let _ = ctrlc::set_handler(|| {
                let group = RUNNING_GROUP.load(Ordering::SeqCst);
                if group > 0 {
                    let _ = killpg(Pid::from_raw(group), Signal::SIGKILL);
                }
                let measurer = RUNNING_MEASURER.load(Ordering::SeqCst);
                if measurer > 0 {
                    let _ = kill(Pid::from_raw(measurer), Signal::SIGTERM);
                }
                std::process::exit(130);
            });
        });
    }

    fn duration(t: TimeVal) -> Duration {
        Duration::from_secs(u64::try_from(t.tv_sec()).unwrap_or(0))
            + Duration::from_micros(u64::try_from(t.tv_usec()).unwrap_or(0))
    }

    fn children_usage(program: &Path) -> Result<Usage, Error> {
        getrusage(UsageWho::RUSAGE_CHILDREN).map_err(|e| Error::Process {
            program: program.display().to_string(),
            message: format!("resource usage of the children: {e}"),
        })
    }

    /// Peak memory in kilobytes (Apple's kernels report bytes).
    fn kilobytes(max_rss: std::ffi::c_long) -> u64 {
        let value = u64::try_from(max_rss).unwrap_or(0);
        if cfg!(target_vendor = "apple") {
            value / 1024
        } else {
            value
        }
    }

    pub fn run_measured(
        program: &Path,
        args: &[OsString],
        cwd: &Path,
        limit: Duration,
    ) -> Result<ProcessRun, Error> {
        let failed = |message: String| Error::Process {
            program: program.display().to_string(),
            message,
        };
        let output = |name: &str| {
            let path = cwd.join(name);
            File::create(&path).map_err(|e| Error::io(path.display(), e))
        };
        let mut command = Command::new(program);
        command
            .args(args)
            .current_dir(cwd)
            .stdin(Stdio::null())
            .stdout(output(STDOUT_FILE)?)
            .stderr(output(STDERR_FILE)?)
            .process_group(0);
        let before = children_usage(program)?;
        let start = Instant::now();
        let mut child = command
            .spawn()
            .map_err(|e| failed(format!("cannot start: {e}")))?;
        let pid = i32::try_from(child.id()).map_err(|_| failed("pid out of range".into()))?;
        RUNNING_GROUP.store(pid, Ordering::SeqCst);
        let timed_out = Arc::new(AtomicBool::new(false));
        let (done, finished) = mpsc::channel::<()>();
        let watchdog = {
            let timed_out = Arc::clone(&timed_out);
            std::thread::spawn(move || {
                if let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(limit) {
                    timed_out.store(true, Ordering::SeqCst);
                    let _ = killpg(Pid::from_raw(pid), Signal::SIGKILL);
                }
            })
        };
        let waited = child.wait();
        let wall = start.elapsed();
        RUNNING_GROUP.store(0, Ordering::SeqCst);
        let _ = done.send(());
        let _ = watchdog.join();
        let status = waited.map_err(|e| failed(format!("waiting for it: {e}")))?;
        let after = children_usage(program)?;
        let ending = if timed_out.load(Ordering::SeqCst) {
            Ending::TimedOut
        } else if let Some(code) = status.code() {
            Ending::Exited(code)
        } else if let Some(signal) = status.signal() {
            Ending::Signalled(signal)
        } else {
            Ending::Exited(-1)
        };
        let cpu = |u: &Usage| duration(u.user_time()) + duration(u.system_time());
        Ok(ProcessRun {
            wall,
            cpu: cpu(&after).saturating_sub(cpu(&before)),
            ending,
            // The largest of every child reaped so far: this child's own figure in a measurer,
            // whose only child it is.
            max_rss_kb: kilobytes(after.max_rss()),
        })
    }

    pub fn run_via(
        measurer: &CommandLine,
        program: &Path,
        args: &[OsString],
        cwd: &Path,
        limit: Duration,
    ) -> Result<ProcessRun, Error> {
        let failed = |message: String| Error::Process {
            program: measurer.program.display().to_string(),
            message,
        };
        let mut command = Command::new(&measurer.program);
        command
            .args(&measurer.args)
            .arg("--time-limit")
            .arg(limit.as_secs_f64().to_string())
            .arg("--")
            .arg(program)
            .args(args)
            .current_dir(cwd)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let child = command
            .spawn()
            .map_err(|e| failed(format!("cannot start the measurer: {e}")))?;
        RUNNING_MEASURER.store(i32::try_from(child.id()).unwrap_or(0), Ordering::SeqCst);
        let output = child.wait_with_output();
        RUNNING_MEASURER.store(0, Ordering::SeqCst);
        let output = output.map_err(|e| failed(format!("waiting for the measurer: {e}")))?;
        let run = ProcessRun::from_output(&String::from_utf8_lossy(&output.stdout));
        match run {
            Some(run) if output.status.success() => Ok(run),
            _ => {
                let stderr = String::from_utf8_lossy(&output.stderr);
                let last = stderr.lines().last().unwrap_or("").trim();
                Err(failed(format!(
                    "the measurer of `{}` failed ({}){}",
                    program.display(),
                    output.status,
                    if last.is_empty() {
                        String::new()
                    } else {
                        format!(": {last}")
                    }
                )))
            }
        }
    }
}

/// Runs `program args` in `cwd` as the leader of a new process group, with its stdout and
/// stderr in [`STDOUT_FILE`] and [`STDERR_FILE`] there; kills the whole group at `limit`.
/// The CPU time is this child's; the peak memory is the largest of every child this process
/// has reaped, hence the child's own only in a process with no other children (a measurer).
pub fn run_measured(
    program: &Path,
    args: &[OsString],
    cwd: &Path,
    limit: Duration,
) -> Result<ProcessRun, Error> {
    #[cfg(unix)]
    return unix::run_measured(program, args, cwd, limit);
    #[cfg(not(unix))]
    {
        let _ = (program, args, cwd, limit);
        Err(Error::Unsupported(UNIX_ONLY))
    }
}

/// What `semskill bench measure` does: runs `program args` in the current directory under
/// [`run_measured`], an interrupt killing its process group.
pub fn measure(program: &Path, args: &[OsString], limit: Duration) -> Result<ProcessRun, Error> {
    #[cfg(unix)]
    unix::install_interrupt_handler();
    run_measured(program, args, Path::new("."), limit)
}

/// Runs `program args` in `cwd` under a fresh `measurer` process and returns its report: the
/// figures of that one child.
pub fn run_via(
    measurer: &CommandLine,
    program: &Path,
    args: &[OsString],
    cwd: &Path,
    limit: Duration,
) -> Result<ProcessRun, Error> {
    #[cfg(unix)]
    return unix::run_via(measurer, program, args, cwd, limit);
    #[cfg(not(unix))]
    {
        let _ = (measurer, program, args, cwd, limit);
        Err(Error::Unsupported(UNIX_ONLY))
    }
}

/// Makes an interrupt (Ctrl-C, SIGTERM, SIGHUP) end the measured child and its measurer too;
/// fails where child processes cannot be measured.
pub fn prepare() -> Result<(), Error> {
    #[cfg(unix)]
    {
        unix::install_interrupt_handler();
        Ok(())
    }
    #[cfg(not(unix))]
    Err(Error::Unsupported(UNIX_ONLY))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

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
        let args: Vec<OsString> = vec!["-c".into(), "echo out; echo err >&2; exit 3".into()];
        let run = run_measured(
            Path::new("/bin/sh"),
            &args,
            dir.path(),
            Duration::from_secs(5),
        )
        .unwrap();
        assert_eq!(run.ending, Ending::Exited(3));
        assert!(run.max_rss_kb > 0);
        let read = |name| std::fs::read_to_string(dir.path().join(name)).unwrap();
        assert_eq!(
            (read(STDOUT_FILE), read(STDERR_FILE)),
            ("out\n".into(), "err\n".into())
        );
    }

    #[test]
    fn a_child_killed_by_a_signal_is_reported_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let args: Vec<OsString> = vec!["-c".into(), "kill -9 $$".into()];
        let run = run_measured(
            Path::new("/bin/sh"),
            &args,
            dir.path(),
            Duration::from_secs(5),
        )
        .unwrap();
        assert_eq!(run.ending, Ending::Signalled(9));
        assert_eq!(run.ending.status(), "signal 9");
    }

    #[test]
    fn a_program_that_cannot_start_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let error = run_measured(
            Path::new("/nonexistent/planner"),
            &[],
            dir.path(),
            Duration::from_secs(1),
        )
        .unwrap_err()
        .to_string();
        assert!(
            error.starts_with("/nonexistent/planner: cannot start"),
            "{error}"
        );
    }

    #[test]
    fn the_report_line_reads_back() {
        let run = ProcessRun {
            wall: Duration::from_micros(1_500),
            cpu: Duration::from_micros(700),
            ending: Ending::Signalled(9),
            max_rss_kb: 2048,
        };
        let text = format!("noise\n{}\n", run.to_line());
        assert_eq!(ProcessRun::from_output(&text), Some(run));
        assert_eq!(ProcessRun::from_output("no report\n"), None);
    }
}
