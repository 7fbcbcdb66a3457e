//! `bench studio`: the studio's speed while teaching. The frame loop (physics, camera, network,
//! recording and the state JSON the page polls) through the studio's own request handler, split
//! by running its parts alone on the same moves, physics alone the baseline; the time from the
//! stop button to the learned skill in the state JSON over a pick, a place, a stack and an
//! unstack; and the page's redraw rate of the cell view in headless Chromium.

use crate::{load_average, Error};
use cpu_time::ThreadTime;
use geom::nalgebra::{Translation3, Vector3};
use geom::Pose;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What `bench studio` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct StudioBenchOptions {
    /// Jog steps of the frame loop's back-and-forth moves.
    pub jogs: usize,
    /// Seconds the page counts its redraws.
    pub render_seconds: f64,
    /// Headless Chromium: this binary, else `chromium` on PATH.
    pub chromium: Option<PathBuf>,
}

/// The frame loop's jogs by default, and the page's counting time.
pub const DEFAULT_JOGS: usize = 200;
pub const DEFAULT_RENDER_SECONDS: f64 = 5.0;

/// A jog as the page sends it for one arrow key at the 10 mm step.
const STEP_M: f64 = 0.010;
/// How long the page may take to load and post its figure beyond its counting time.
const BROWSER_GRACE: Duration = Duration::from_secs(60);

fn thread_cpu_time() -> Result<Duration, Error> {
    ThreadTime::try_now()
        .map(|t| t.as_duration())
        .map_err(|e| Error::Clock {
            clock: "the thread CPU clock",
            message: e.to_string(),
        })
}

fn study(e: impl std::fmt::Display) -> Error {
    Error::Study(e.to_string())
}

/// The studio as `semskill studio DIR` makes it, on the paper's cell with the embedded
/// configuration.
fn studio_config(dir: &Path) -> Result<studio::StudioConfig, Error> {
    Ok(studio::StudioConfig::embedded(
        dir.to_path_buf(),
        sim::Cell::paper().map_err(study)?,
        "the embedded paper cell",
    ))
}

/// A person at the page, as requests to the studio's handler: jogs of one arrow key's step.
struct Teacher<'a> {
    studio: &'a studio::Studio,
    /// The last reply's state (every teach reply carries it).
    state: Value,
}

impl<'a> Teacher<'a> {
    fn new(studio: &'a studio::Studio) -> Result<Teacher<'a>, Error> {
        let mut teacher = Teacher {
            studio,
            state: Value::Null,
        };
        teacher.state = teacher.request("GET", "/api/state", b"")?;
        Ok(teacher)
    }

    fn request(&self, method: &str, url: &str, body: &[u8]) -> Result<Value, Error> {
        let reply = self.studio.handle(method, url, body);
        let value: Value = serde_json::from_slice(&reply.body).unwrap_or(Value::Null);
        if reply.status != 200 {
            return Err(Error::Demonstration(format!(
                "{method} {url}: {} {}",
                reply.status, value["error"]
            )));
        }
        Ok(value)
    }

    fn act(&mut self, action: &str, body: Value) -> Result<(), Error> {
        let url = format!("/api/teach/{action}");
        self.state = self.request("POST", &url, body.to_string().as_bytes())?;
        Ok(())
    }

    fn lines(&self) -> u64 {
        self.state["teach"]["lines"].as_u64().unwrap_or(0)
    }

    fn point(value: &Value) -> [f64; 3] {
        [0, 1, 2].map(|i| value[i].as_f64().unwrap_or(f64::NAN))
    }

    fn gripper(&self) -> [f64; 3] {
        Teacher::point(&self.state["teach"]["gripper_p"])
    }

    fn object(&self, id: &str) -> Result<[f64; 3], Error> {
        self.state["teach"]["objects"]
            .as_array()
            .and_then(|objects| objects.iter().find(|o| o["id"] == id))
            .map(|o| Teacher::point(&o["p"]))
            .ok_or_else(|| Error::Demonstration(format!("no object {id} in the state")))
    }

    /// Jogs one axis to `target`, in steps of one key press and one last shorter step.
    fn axis(&mut self, axis: usize, target: f64) -> Result<(), Error> {
        let name = ["dx", "dy", "dz"][axis];
        loop {
            let delta = target - self.gripper()[axis];
            if delta.abs() < 1e-4 {
                return Ok(());
            }
            let step = delta.clamp(-STEP_M, STEP_M);
            self.act("jog", json!({ name: step }))?;
        }
    }

    fn go(&mut self, to: [f64; 3]) -> Result<(), Error> {
        for (axis, target) in to.into_iter().enumerate() {
            self.axis(axis, target)?;
        }
        Ok(())
    }

    /// Grasps `cube` from above; with waypoints inside a skill.
    fn grasp(&mut self, cube: &str, waypoints: bool) -> Result<(), Error> {
        let c = self.object(cube)?;
        self.go([c[0], c[1], c[2] + 0.1])?;
        self.waypoint(waypoints)?;
        self.axis(2, c[2] - 0.003)?;
        self.act("gripper", json!({}))?;
        self.waypoint(waypoints)?;
        self.axis(2, c[2] + 0.1)?;
        self.waypoint(waypoints)
    }

    fn waypoint(&mut self, press: bool) -> Result<(), Error> {
        if press {
            self.act("waypoint", json!({}))?;
        }
        Ok(())
    }

    /// Releases the held cube with its bottom 3 mm above `surface`.
    fn release(&mut self, cube: &str, surface: [f64; 3]) -> Result<(), Error> {
        let hang = self.object(cube)?[2] - self.gripper()[2];
        let centre = surface[2] + 0.025 + 0.003;
        self.go([surface[0], surface[1], centre - hang + 0.1])?;
        self.act("waypoint", json!({}))?;
        self.axis(2, centre - hang)?;
        self.act("gripper", json!({}))?;
        self.act("waypoint", json!({}))?;
        self.axis(2, centre - hang + 0.1)?;
        self.act("waypoint", json!({}))
    }

    /// The stop button, timed on the wall clock: the reply is the state with the new skill.
    /// The stop request alone (the park before it is not counted): its wall clock and its
    /// thread CPU time.
    fn stop(&mut self, expected: &str) -> Result<(Duration, Duration), Error> {
        self.act("park", json!({}))?;
        let cpu0 = thread_cpu_time()?;
        let start = Instant::now();
        self.act("stop", json!({}))?;
        let took = start.elapsed();
        let cpu = thread_cpu_time()? - cpu0;
        let learned = self.state["learned"]["skills"]
            .as_array()
            .is_some_and(|skills| skills.iter().any(|s| s["name"] == expected));
        if !learned {
            return Err(Error::Demonstration(format!(
                "`{expected}` is not in the state after stop: {}",
                self.state["message"]
            )));
        }
        Ok((took, cpu))
    }
}

/// The frame loop's figures.
struct FrameLoop {
    frames: u64,
    jogs: usize,
    /// Thread CPU time of the jog requests (physics, camera, network, recording, state JSON
    /// in each reply).
    handle: Duration,
    /// One `GET /api/state`, the page's poll.
    state_json: Duration,
    physics: Duration,
    teleop: Duration,
    network: Duration,
}

/// Back and forth along y above the spots, `jogs` key presses.
fn jog_script(jogs: usize) -> Vec<f64> {
    (0..jogs)
        .map(|k| if (k / 20) % 2 == 0 { STEP_M } else { -STEP_M })
        .collect()
}

fn frame_loop(jogs: usize) -> Result<FrameLoop, Error> {
    let dir = tempfile::tempdir().map_err(|e| Error::io("a temporary folder", e))?;
    let config = studio_config(dir.path())?;
    let studio = studio::Studio::new(&config).map_err(study)?;
    let mut teacher = Teacher::new(&studio)?;
    let script = jog_script(jogs);
    let lines_before = teacher.lines();
    let start_pose = config.cell.config().robot.home.pose();

    // The whole loop, through the handler the server calls.
    let t0 = thread_cpu_time()?;
    for dy in &script {
        teacher.act("jog", json!({ "dy": dy }))?;
    }
    let handle = thread_cpu_time()? - t0;
    let frames = teacher.lines() - lines_before;
    let polls = 50;
    let t0 = thread_cpu_time()?;
    for _ in 0..polls {
        teacher.request("GET", "/api/state", b"")?;
    }
    let state_json = (thread_cpu_time()? - t0) / polls;

    // Physics and camera: the same moves through the simulator's teleoperation alone.
    let cell = &config.cell;
    let mut teleop = sim::Teleop::new(cell, 1, &cell.initial_arrangement(), 0.0).map_err(study)?;
    let targets = targets_of(&start_pose, &script);
    let t0 = thread_cpu_time()?;
    for to in &targets {
        teleop.move_to(to).map_err(study)?;
    }
    let teleop_time = thread_cpu_time()? - t0;
    let recorded = teleop.take_frames();

    // Physics alone: the same gripper path in the same steps, no camera.
    let mut world = sim::World::new(cell).map_err(study)?;
    world
        .set_arrangement(&cell.initial_arrangement())
        .map_err(study)?;
    world.set_gripper_pose(&start_pose);
    let t0 = thread_cpu_time()?;
    for to in &targets {
        move_physics_only(&mut world, to);
    }
    let physics = thread_cpu_time()? - t0;

    // The network alone on the frames the camera took.
    let mut network = semnet::SemanticNetwork::new(&cell.header(), &config.network);
    let t0 = thread_cpu_time()?;
    for frame in &recorded {
        network.update(frame);
    }
    let network_time = thread_cpu_time()? - t0;
    Ok(FrameLoop {
        frames,
        jogs,
        handle,
        state_json,
        physics,
        teleop: teleop_time,
        network: network_time,
    })
}

/// The poses the jogs lead to from `from` (`exec::teach`'s jog: a translation, yaw kept).
fn targets_of(from: &Pose, script: &[f64]) -> Vec<Pose> {
    let mut here = *from;
    script
        .iter()
        .map(|dy| {
            here = Pose::from_parts(
                Translation3::from(here.translation.vector + Vector3::new(0.0, *dy, 0.0)),
                here.rotation,
            );
            here
        })
        .collect()
}

/// `sim::Teleop::move_to`'s path and steps without the camera: the physics of a jog alone.
fn move_physics_only(world: &mut sim::World, to: &Pose) {
    // The teleoperation's pace (`sim::teleop`): 0.15 m/s, at least 0.1 s a move.
    let from = world.world_from_tcp();
    let distance = (to.translation.vector - from.translation.vector).norm();
    let duration = (distance / 0.15).max(0.1);
    let steps = (duration / world.time_step_s()).ceil().max(1.0) as usize;
    for i in 1..=steps {
        let s = i as f64 / steps as f64;
        let blend = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        world.set_gripper_pose(&from.lerp_slerp(to, blend));
        let _ = world.finger_contacts();
        world.step_fixed();
    }
}

/// One stop, timed.
struct Stop {
    name: &'static str,
    /// The stop request to its reply (the state JSON with the new skill), wall clock.
    wall: Duration,
    /// The same, thread CPU time (the handler runs on this thread; waits for the disk and for
    /// the other processes of a loaded machine are not in it).
    cpu: Duration,
    /// The library's files written as the stop writes them (atomically, fsync'd), wall clock.
    write: Duration,
    /// The recording's lines at the stop.
    lines: u64,
    /// The whole recording read and learned again (what each stop did before), thread CPU.
    relearn: Duration,
}

/// The settling the stop holds ([`exec::teach::SETTLE_BEFORE_STOP_S`] of simulated time):
/// physics, camera and network over its frames, thread CPU time.
fn settle_cost(config: &studio::StudioConfig) -> Result<Duration, Error> {
    let cell = &config.cell;
    let mut teleop = sim::Teleop::new(cell, 1, &cell.initial_arrangement(), 0.0).map_err(study)?;
    let mut network = semnet::SemanticNetwork::new(&cell.header(), &config.network);
    teleop.hold(0.5);
    for frame in &teleop.take_frames() {
        network.update(frame);
    }
    let t0 = thread_cpu_time()?;
    teleop.hold(exec::teach::SETTLE_BEFORE_STOP_S);
    for frame in &teleop.take_frames() {
        network.update(frame);
        let _ = sensing::frame_to_line(frame);
    }
    Ok(thread_cpu_time()? - t0)
}

/// The four demonstrations of the paper, each timed from its stop request to its reply; and
/// the settling's cost.
fn stop_to_skill() -> Result<(Vec<Stop>, Duration), Error> {
    let dir = tempfile::tempdir().map_err(|e| Error::io("a temporary folder", e))?;
    let config = studio_config(dir.path())?;
    let studio = studio::Studio::new(&config).map_err(study)?;
    let scratch = tempfile::tempdir().map_err(|e| Error::io("a temporary folder", e))?;
    let copy = studio::files::Workspace::open(scratch.path()).map_err(study)?;
    let mut t = Teacher::new(&studio)?;
    let spot_a = [0.45, -0.15, 0.0];
    let mut out = Vec::new();
    let mut timed = |t: &mut Teacher<'_>, name: &'static str| -> Result<(), Error> {
        let (wall, cpu) = t.stop(name)?;
        let lines = t.lines();
        // The same three files written again the same way, into another folder.
        let files: Vec<(PathBuf, Vec<u8>)> = ["domain.pddl", "skills.drl", "skills.json"]
            .iter()
            .map(|f| {
                let body = studio.handle("GET", &format!("/files/{f}"), b"").body;
                (PathBuf::from(f), body)
            })
            .collect();
        let t0 = Instant::now();
        copy.write_library(&files).map_err(study)?;
        let write = t0.elapsed();
        // The old way, for comparison: the recording read and learned again from its start.
        let text = studio.handle("GET", "/files/teach.jsonl", b"").body;
        let options = exec::teach::TeachOptions::new("teach.jsonl");
        let t0 = thread_cpu_time()?;
        let (demos, vocabulary, _) =
            exec::teach::learn_recording("teach.jsonl", &text, &options.network).map_err(study)?;
        exec::teach::learn_library(&demos, &vocabulary, &options).map_err(study)?;
        out.push(Stop {
            name,
            wall,
            cpu,
            write,
            lines,
            relearn: thread_cpu_time()? - t0,
        });
        Ok(())
    };
    t.act("park", json!({}))?;
    t.act("start", json!({}))?;
    t.grasp("cube_yellow", true)?;
    timed(&mut t, "pick")?;
    t.act("start", json!({}))?;
    t.release("cube_yellow", spot_a)?;
    timed(&mut t, "place")?;
    t.grasp("cube_yellow", false)?;
    t.act("park", json!({}))?;
    t.act("start", json!({}))?;
    let red = t.object("cube_red")?;
    t.release("cube_yellow", [red[0], red[1], red[2] + 0.025])?;
    timed(&mut t, "stack")?;
    t.act("start", json!({}))?;
    t.grasp("cube_yellow", true)?;
    timed(&mut t, "unstack")?;
    Ok((out, settle_cost(&config)?))
}

/// `chromium` on PATH (Debian's package), or the given binary.
fn find_chromium(given: Option<&Path>) -> Result<PathBuf, Error> {
    if let Some(path) = given {
        return if path.is_file() {
            Ok(path.to_path_buf())
        } else {
            Err(Error::Option {
                option: "--chromium",
                message: format!("{}: no such file", path.display()),
            })
        };
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|p| p.is_file())
        .ok_or_else(|| Error::Option {
            option: "--chromium",
            message: "headless Chromium is needed for the page's render rate: install Debian's `chromium` (or give --chromium PATH)".into(),
        })
}

/// A browser started by the bench, killed (by its handle) when done.
struct Browser(Child);

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The page's redraw rate: the studio served in this process, the page opened in headless
/// Chromium with `?bench=render`, its posted figure.
fn render_rate(chromium: &Path, seconds: f64) -> Result<Value, Error> {
    let dir = tempfile::tempdir().map_err(|e| Error::io("a temporary folder", e))?;
    let config = studio_config(&dir.path().join("ws"))?;
    let mut server = studio::Studio::new(&config).map_err(study)?;
    let reports = server.accept_bench_reports();
    let server = Arc::new(server);
    let (tx, rx) = std::sync::mpsc::channel();
    // The server's accept loop runs until the process ends, as `semskill studio`'s does.
    std::thread::spawn(move || {
        let served = studio::serve_studio(server, &config, |address| {
            let _ = tx.send(Ok(address));
        });
        if let Err(e) = served {
            let _ = tx.send(Err(e.to_string()));
        }
    });
    let address = rx
        .recv_timeout(Duration::from_secs(30))
        .map_err(|e| Error::Study(format!("the studio server did not start: {e}")))?
        .map_err(Error::Study)?;
    let url = format!("http://{address}/?bench=render&seconds={seconds}");
    let profile = dir.path().join("chromium-profile");
    let _browser = Browser(
        Command::new(chromium)
            .args([
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--window-size=1400,1000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg(&url)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Error::Process {
                program: chromium.display().to_string(),
                message: e.to_string(),
            })?,
    );
    let deadline = Instant::now() + Duration::from_secs_f64(seconds) + BROWSER_GRACE;
    loop {
        if let Some(report) = take_report(&reports) {
            return Ok(report);
        }
        if Instant::now() > deadline {
            return Err(Error::Process {
                program: chromium.display().to_string(),
                message: format!("the page at {url} posted no render figure in time"),
            });
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn take_report(reports: &Mutex<Vec<Value>>) -> Option<Value> {
    reports
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .pop()
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Runs `bench studio`, writing its report to `out`.
pub fn run(options: &StudioBenchOptions, out: &mut dyn Write) -> Result<(), Error> {
    if options.jogs == 0 {
        return Err(Error::Option {
            option: "--jogs",
            message: "at least one jog".into(),
        });
    }
    crate::seconds(options.render_seconds, "--render-seconds")?;
    let chromium = find_chromium(options.chromium.as_deref())?;
    say!(
        out,
        "bench studio: the paper cell, thread CPU time unless said (load average {})",
        load_average()
    );

    let f = frame_loop(options.jogs)?;
    let n = f.frames.max(1) as f64;
    let per = |d: Duration| ms(d) / n;
    let camera = f.teleop.saturating_sub(f.physics);
    let rest = f.handle.saturating_sub(f.teleop + f.network);
    say!(
        out,
        "frame loop: {} jogs of {} mm, {} camera frames",
        f.jogs,
        STEP_M * 1e3,
        f.frames
    );
    say!(out, "{:<44} {:>10} {:>11}", "part", "ms/frame", "× physics");
    let base = per(f.physics).max(1e-9);
    for (name, d) in [
        ("physics (baseline)", f.physics),
        ("camera", camera),
        ("network update", f.network),
        ("recording, request and reply's state JSON", rest),
    ] {
        say!(out, "{:<44} {:>10.3} {:>11.2}", name, per(d), per(d) / base);
    }
    let loop_ms = per(f.handle);
    let pushed_ms = loop_ms + ms(f.state_json);
    say!(
        out,
        "state JSON (GET /api/state): {:.3} ms",
        ms(f.state_json)
    );
    say!(
        out,
        "frame loop rate: {:.0} frames/s (jog requests), {:.0} frames/s with the state JSON pushed every frame (target ≥ 60)",
        1e3 / loop_ms.max(1e-9),
        1e3 / pushed_ms.max(1e-9)
    );

    let (stops, settle) = stop_to_skill()?;
    say!(
        out,
        "stop → skill: the stop request to its reply with the skill (wall clock), which holds {} s of simulated settling ({:.1} ms thread CPU: physics, camera, network) and writes the library (3 files and the manifest, fsync'd: timed alone, wall clock); the whole recording learned again (what each stop did before) for comparison",
        exec::teach::SETTLE_BEFORE_STOP_S,
        ms(settle)
    );
    say!(
        out,
        "{:<10} {:>7} {:>12} {:>8} {:>14} {:>16} {:>12}",
        "stop",
        "lines",
        "→ skill ms",
        "CPU ms",
        "of it write ms",
        "relearn all ms",
        "relearn÷stop"
    );
    for s in &stops {
        say!(
            out,
            "{:<10} {:>7} {:>12.1} {:>8.1} {:>14.1} {:>16.1} {:>12.1}",
            s.name,
            s.lines,
            ms(s.wall),
            ms(s.cpu),
            ms(s.write),
            ms(s.relearn),
            ms(s.relearn) / ms(s.cpu).max(1e-9)
        );
    }
    let worst = stops.iter().map(|s| s.wall).max().unwrap_or_default();
    say!(
        out,
        "stop → skill: at most {:.1} ms wall clock, {:.1} ms thread CPU (target ≤ 50)",
        ms(worst),
        ms(stops.iter().map(|s| s.cpu).max().unwrap_or_default())
    );

    let report = render_rate(&chromium, options.render_seconds)?;
    let number = |key: &str| report[key].as_f64().unwrap_or(f64::NAN);
    say!(
        out,
        "page render rate: {:.1} fps ({} animation frames that each moved the gripper and completed a redraw of the {}×{} cell view, in {:.2} s, headless Chromium, target 60)",
        number("fps"),
        report["frames"],
        report["width"],
        report["height"],
        number("seconds")
    );
    say!(
        out,
        "the browser's ceiling here: {:.1} animation frames/s with nothing drawn; one redraw {:.2} ms (cached table, spots and reach: {:.2} ms, rebuilt every time: {:.2} ms, × {:.1})",
        number("ceiling_fps"),
        number("draw_ms"),
        number("draw_cached_ms"),
        number("draw_uncached_ms"),
        number("draw_uncached_ms") / number("draw_cached_ms").max(1e-9)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_physics_path_ends_where_the_jogs_lead() {
        let cell = sim::Cell::paper().expect("cell");
        let mut world = sim::World::new(&cell).expect("world");
        let home = cell.config().robot.home.pose();
        world.set_gripper_pose(&home);
        let targets = targets_of(&home, &jog_script(3));
        for to in &targets {
            move_physics_only(&mut world, to);
        }
        let reached = world.world_from_tcp().translation.vector;
        let expected = home.translation.vector + Vector3::new(0.0, 3.0 * STEP_M, 0.0);
        assert!((reached - expected).norm() < 1e-9, "{reached:?}");
    }

    #[test]
    fn a_missing_chromium_is_named() {
        let error = find_chromium(Some(Path::new("/nonexistent/chromium"))).unwrap_err();
        assert!(error.to_string().starts_with("--chromium: "), "{error}");
    }
}
