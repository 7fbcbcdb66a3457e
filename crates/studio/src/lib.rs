//! semskill studio: a local web application over the same crates as the command line. The
//! cell in 3D, teaching in the simulated cell (`exec::teach`), the learned skills; every asset
//! embedded, nothing fetched at run time.
//!
//! The HTTP layer is thin: [`Studio::handle`] maps a request (method, path, body) to a reply,
//! the teach session and the library are `exec`'s and `store`'s. A small synchronous server
//! (`http`: a thread per connection, `httparse`) calls it; the page polls `/api/state` for live updates.
//!
//! Endpoints (docs/studio.md): `GET /` and `/assets/…` (the embedded page), `GET /api/cell`,
//! `GET /api/state`, `GET /api/graph.svg?id_prefix=P` (the live network, its ids prefixed),
//! `GET /api/timeline?recording=PATH`, `GET /api/frame?recording=PATH&index=N` (scrubbing),
//! `GET /api/files`, `GET /files/PATH` (DIR only), `POST /api/task/plan`, `/api/task/run`,
//! `/api/task/program`, `POST /api/task/start` and `GET /api/task/progress?since=N` (the run
//! streamed to the task page), `POST /api/teach/ACTION`, `POST /api/upload?name=NAME` (a
//! recording, checked by the recording reader), `POST /api/study/start`, `GET
//! /api/study/progress`, `/api/study/runs` and `/api/study/run?teacher=N&problem=I_J` (the study
//! page, `study`), and for `semskill bench studio` only `POST /api/bench/render` (the page's
//! redraw rate, accepted when [`Studio::accept_bench_reports`] was called).

pub mod error;
pub mod files;
mod http;
pub mod study;
pub mod task;

pub use error::Error;

use exec::teach::{TeachOptions, TeachSession};
use exec::LibraryFiles;
use files::{RecordingFile, Workspace, MAX_UPLOAD_BYTES, TEACH_RECORDING};
use serde_json::{json, Value};
use sim::Cell;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};

/// How the studio is served.
#[derive(Debug, Clone)]
pub struct StudioConfig {
    /// The workspace folder (created if absent).
    pub dir: PathBuf,
    pub cell: Cell,
    /// The cell in messages: its file, or "the embedded paper cell" (as `semskill study`).
    pub cell_name: String,
    pub network: semnet::NetworkConfig,
    /// The robot language of the skills and the task program (`--target`, DRL by default).
    pub target: robotcode::Target,
    /// That language's configuration (`[target.NAME]`, `[drl]` for DRL).
    pub robot: robotcode::RobotConfig,
    /// The `[plausibility]` section: a scene the task page grounds is checked as `program`
    /// checks its `--scene`.
    pub plausibility: semnet::PlausibilityConfig,
    /// The `[problem]` section: which goal-scene predicates the task page's goals keep.
    pub problem: semnet::ProblemConfig,
    pub host: String,
    /// 0: any free port (the one chosen is passed to `ready`).
    pub port: u16,
}

impl StudioConfig {
    /// A studio over `dir` on `cell` with the embedded configuration (DRL, every section's
    /// defaults), on 127.0.0.1 at any free port: what `semskill studio DIR` makes when no
    /// configuration file is given.
    pub fn embedded(dir: PathBuf, cell: Cell, cell_name: impl Into<String>) -> StudioConfig {
        StudioConfig {
            dir,
            cell,
            cell_name: cell_name.into(),
            network: semnet::NetworkConfig::default(),
            target: robotcode::Target::Drl,
            robot: robotcode::RobotConfig::default(),
            plausibility: semnet::PlausibilityConfig::default(),
            problem: semnet::ProblemConfig::default(),
            host: "127.0.0.1".to_string(),
            port: 0,
        }
    }
}

/// One reply.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
}

impl Reply {
    fn json(status: u16, value: &Value) -> Reply {
        Reply {
            status,
            content_type: "application/json",
            body: value.to_string().into_bytes(),
        }
    }
    fn error(status: u16, message: impl std::fmt::Display) -> Reply {
        Reply::json(status, &json!({ "error": message.to_string() }))
    }
}

const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const VIEW_JS: &str = include_str!("../assets/view.js");
const STYLE_CSS: &str = include_str!("../assets/style.css");
const NETWORK_JS: &str = include_str!("../assets/network.js");
const TASK_JS: &str = include_str!("../assets/task.js");
const STUDY_JS: &str = include_str!("../assets/study.js");

/// The teach session, opened at start (its error, if the recording does not read, is shown
/// by the page instead), and the library last written to DIR.
struct Teach {
    session: Option<TeachSession<RecordingFile>>,
    error: Option<String>,
    written: Option<LibraryFiles>,
}

/// The studio's state behind every request.
pub struct Studio {
    workspace: Workspace,
    cell: Cell,
    network: semnet::NetworkConfig,
    run: exec::run::RunOptions,
    problem: semnet::ProblemConfig,
    plausibility: semnet::PlausibilityConfig,
    teach: Mutex<Teach>,
    study: study::Study,
    /// The task page's run as it happens (`/api/task/start`, `/api/task/progress`).
    task_run: task::SharedRun,
    /// The figures the page posted to `/api/bench/render`; None unless started by the bench.
    bench_reports: Option<Arc<Mutex<Vec<Value>>>>,
}

impl Studio {
    /// Opens the workspace folder and the teach recording in it (continued when present).
    pub fn new(config: &StudioConfig) -> Result<Studio, Error> {
        let workspace = Workspace::open(&config.dir)?;
        let mut options = TeachOptions::new(TEACH_RECORDING);
        options.network = config.network.clone();
        options.target = config.target;
        options.robot = config.robot.clone();
        let mut teach = Teach {
            session: None,
            error: None,
            written: None,
        };
        let opened = workspace
            .read_deleted()
            .and_then(|deleted| {
                options.deleted = deleted;
                workspace.open_recording(TEACH_RECORDING)
            })
            .and_then(|(existing, file)| {
                TeachSession::open(&config.cell, options, &existing, file).map_err(Error::from)
            });
        match opened {
            Ok(session) => teach.session = Some(session),
            Err(e) => teach.error = Some(e.to_string()),
        }
        let run = exec::run::RunOptions {
            network: config.network.clone(),
            drl: config.robot.clone(),
            target: config.target,
            keep_frames: true,
            ..exec::run::RunOptions::default()
        };
        let studio = Studio {
            study: study::Study::new(
                workspace.clone(),
                config.cell.clone(),
                config.cell_name.clone(),
                run.clone(),
                config.problem.clone(),
            ),
            workspace,
            cell: config.cell.clone(),
            network: config.network.clone(),
            run,
            problem: config.problem.clone(),
            plausibility: config.plausibility.clone(),
            teach: Mutex::new(teach),
            task_run: task::SharedRun::default(),
            bench_reports: None,
        };
        {
            let mut teach = studio.lock();
            if let Err(e) = studio.write_library(&mut teach) {
                teach.error = Some(e.to_string());
            }
        }
        Ok(studio)
    }

    /// Accepts `POST /api/bench/render` from now on (a server started by `semskill bench
    /// studio`); the returned list receives each posted figure.
    pub fn accept_bench_reports(&mut self) -> Arc<Mutex<Vec<Value>>> {
        let reports = Arc::new(Mutex::new(Vec::new()));
        self.bench_reports = Some(Arc::clone(&reports));
        reports
    }

    /// `POST /api/bench/render`: the page's count of redraws, kept for the bench.
    fn bench_report(&self, body: &[u8]) -> Reply {
        let Some(reports) = &self.bench_reports else {
            return Reply::error(
                404,
                "/api/bench/render: only on a server started by `semskill bench studio`",
            );
        };
        let report: Value = match serde_json::from_slice(body) {
            Ok(v @ Value::Object(_)) => v,
            _ => return Reply::error(400, "request body: a JSON object is needed"),
        };
        reports
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(report);
        Reply::json(200, &json!({ "accepted": true }))
    }

    fn lock(&self) -> MutexGuard<'_, Teach> {
        // A panic while holding the lock is caught per request; the state stays usable.
        self.teach
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Answers one request; never panics (a panic inside is a 500 naming the bug).
    pub fn handle(&self, method: &str, url: &str, body: &[u8]) -> Reply {
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.route(method, url, body)
        }));
        caught.unwrap_or_else(|_| {
            Reply::error(
                500,
                "internal error (a bug in semskill studio: please report it)",
            )
        })
    }

    fn route(&self, method: &str, url: &str, body: &[u8]) -> Reply {
        let (raw_path, query) = url.split_once('?').unwrap_or((url, ""));
        let path = match percent_decode(raw_path) {
            Ok(p) => p,
            Err(e) => return Reply::error(400, e),
        };
        match (method, path.as_str()) {
            ("GET", "/" | "/index.html") => asset("text/html; charset=utf-8", INDEX_HTML),
            ("GET", "/assets/app.js") => asset("text/javascript; charset=utf-8", APP_JS),
            ("GET", "/assets/view.js") => asset("text/javascript; charset=utf-8", VIEW_JS),
            ("GET", "/assets/style.css") => asset("text/css; charset=utf-8", STYLE_CSS),
            ("GET", "/assets/network.js") => asset("text/javascript; charset=utf-8", NETWORK_JS),
            ("GET", "/assets/task.js") => asset("text/javascript; charset=utf-8", TASK_JS),
            ("GET", "/assets/study.js") => asset("text/javascript; charset=utf-8", STUDY_JS),
            ("GET", "/api/cell") => self.cell_json(),
            ("GET", "/api/state") => Reply::json(200, &self.state_json(&self.lock())),
            ("GET", "/api/files") => {
                Reply::json(200, &json!({ "files": self.workspace.list(10_000) }))
            }
            ("POST", "/api/upload") => self.upload(query, body),
            ("GET", "/api/graph.svg") => self.live_graph(query),
            ("GET", "/api/timeline") => self.timeline(query),
            ("GET", "/api/task/initial") => Reply::json(
                200,
                &json!({ "placements": task::placements_json(&self.cell.initial_arrangement()) }),
            ),
            ("GET", "/api/task/current") => self.current_arrangement(),
            ("GET", "/api/task/scene") => self.scene_arrangement(query),
            ("POST", "/api/task/plan") => self.task(body, task::plan_reply),
            ("POST", "/api/task/run") => self.task(body, task::run_reply),
            ("POST", "/api/task/start") => self.task_start(body),
            ("GET", "/api/task/progress") => {
                match query_value(query, "since").map(|v| v.map(|s| s.parse::<usize>())) {
                    None => Reply::json(200, &task::progress(&self.task_run, 0)),
                    Some(Ok(Ok(since))) => Reply::json(200, &task::progress(&self.task_run, since)),
                    _ => Reply::error(400, "the query's since=N: a frame index (0 = the first)"),
                }
            }
            ("POST", "/api/task/program") => self.task_program(body),
            ("GET", "/api/frame") => self.frame(query),
            ("POST", "/api/study/start") => match self.study.start(body) {
                Ok(started) => Reply::json(202, &started),
                Err((status, message)) => Reply::error(status, message),
            },
            ("GET", "/api/study/progress") => Reply::json(200, &self.study.progress()),
            ("GET", "/api/study/runs") => answer(self.study.runs()),
            ("GET", "/api/study/run") => self.study_run(query),
            ("POST", "/api/bench/render") => self.bench_report(body),
            ("GET", p) if p.starts_with("/files/") => {
                match self.workspace.read(&p["/files/".len()..]) {
                    Ok(bytes) => Reply {
                        status: 200,
                        content_type: content_type(p),
                        body: bytes,
                    },
                    Err(e @ Error::Refused { .. }) => Reply::error(404, e),
                    Err(e) => Reply::error(500, e),
                }
            }
            ("POST", p) if p.starts_with("/api/teach/") => {
                self.teach(&p["/api/teach/".len()..], body)
            }
            (
                _,
                "/"
                | "/index.html"
                | "/api/cell"
                | "/api/state"
                | "/api/files"
                | "/api/upload"
                | "/api/study/start"
                | "/api/study/progress"
                | "/api/study/runs"
                | "/api/study/run",
            ) => Reply::error(405, format!("{method} {path}: method not allowed")),
            _ => Reply::error(404, format!("{path}: no such page or endpoint")),
        }
    }

    /// `/api/graph.svg?id_prefix=P`: the live network as `semskill graph --svg` draws it, its
    /// ids prefixed with P (none by default). Each drawing the page inlines asks for its own, so
    /// that every arrowhead's `url(#…)` finds its own drawing's marker.
    fn live_graph(&self, query: &str) -> Reply {
        let prefix = match query_value(query, "id_prefix") {
            None => String::new(),
            Some(Ok(p)) if is_id_prefix(&p) => p,
            Some(Ok(p)) => {
                let allowed = format!("at most {MAX_ID_PREFIX} ASCII letters, digits, `-` and `_`");
                return Reply::error(400, format!("id_prefix={p}: {allowed}"));
            }
            Some(Err(e)) => return Reply::error(400, e),
        };
        match &self.lock().session {
            Some(s) => Reply {
                status: 200,
                content_type: "image/svg+xml",
                body: semnet::svg::to_svg_with_id_prefix(
                    &s.snapshot(),
                    &self.cell.header().classes,
                    &prefix,
                )
                .into_bytes(),
            },
            None => Reply::error(409, "teaching is unavailable: no live network"),
        }
    }

    /// `/api/study/run?teacher=N&problem=I_J`.
    fn study_run(&self, query: &str) -> Reply {
        let mut asked = Vec::new();
        for key in ["teacher", "problem"] {
            match query_value(query, key) {
                Some(Ok(v)) => asked.push(v),
                Some(Err(e)) => return Reply::error(400, e),
                None => return Reply::error(400, "the query needs teacher=N&problem=I_J"),
            }
        }
        answer(self.study.run(&asked[0], &asked[1]))
    }

    fn cell_json(&self) -> Reply {
        let c = self.cell.config();
        let config = serde_json::to_value(c).unwrap_or(Value::Null);
        Reply::json(200, &json!({ "cell": config }))
    }

    fn state_json(&self, teach: &Teach) -> Value {
        let (mut state, learned) = match &teach.session {
            Some(s) => (
                serde_json::to_value(s.state()).unwrap_or(Value::Null),
                serde_json::to_value(s.learned()).unwrap_or(Value::Null),
            ),
            None => (Value::Null, Value::Null),
        };
        if let Some(objects) = state.get_mut("objects").and_then(Value::as_array_mut) {
            for object in objects {
                self.add_shape(object);
            }
        }
        json!({
            "recording": TEACH_RECORDING,
            "teach": state,
            "learned": learned,
            "error": teach.error,
        })
    }

    /// Adds the object's class shape (`"box"` or `"cylinder"`) and container (`null` or its
    /// `inner_m`, `depth_m`, `capacity`) to an object of the state JSON, for the cell view.
    fn add_shape(&self, object: &mut Value) {
        let class = object
            .get("class")
            .and_then(Value::as_str)
            .and_then(|c| self.cell.config().classes.get(c));
        if let (Some(class), Some(fields)) = (class, object.as_object_mut()) {
            fields.insert("shape".into(), json!(class.shape.shape().name()));
            fields.insert(
                "container".into(),
                serde_json::to_value(&class.container).unwrap_or(Value::Null),
            );
        }
    }

    fn teach(&self, action: &str, body: &[u8]) -> Reply {
        let args: Value = if body.iter().all(u8::is_ascii_whitespace) {
            json!({})
        } else {
            match serde_json::from_slice(body) {
                Ok(v) => v,
                Err(e) => return Reply::error(400, format!("request body: not JSON ({e})")),
            }
        };
        let mut teach = self.lock();
        let Some(session) = teach.session.as_mut() else {
            let why = teach.error.clone().unwrap_or_default();
            return Reply::error(409, format!("teaching is unavailable: {why}"));
        };
        let number = |field: &str| -> Result<f64, Error> {
            match args.get(field) {
                None => Ok(0.0),
                Some(v) => v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                    Error::Request(format!("request body: field {field}: not a finite number"))
                }),
            }
        };
        let text = |field: &str| -> Result<String, Error> {
            args.get(field)
                .and_then(Value::as_str)
                .map(str::to_string)
                .ok_or_else(|| {
                    Error::Request(format!("request body: field {field}: a string is needed"))
                })
        };
        let mut message = String::new();
        let done: Result<(), Error> = (|| {
            match action {
                "jog" => session.jog(number("dx")?, number("dy")?, number("dz")?, number("dyaw")?)?,
                "park" => session.park()?,
                "home" => session.home()?,
                "start" => session.start()?,
                "stop" => {
                    message = match session.stop()? {
                        Some(name) => format!("learned `{name}`"),
                        None => "no new skill (pruned as a duplicate, or nothing changed)".to_string(),
                    };
                }
                "gripper" => {
                    if let Some(grasped) = session.toggle_gripper()? {
                        message = format!("grasped {grasped}");
                    }
                }
                "waypoint" => session.waypoint()?,
                "undo" => {
                    message = format!("deleted `{}`", session.undo()?);
                    self.workspace.write_deleted(&session.deleted())?;
                }
                "delete" => {
                    let name = text("name")?;
                    session.delete(&name)?;
                    self.workspace.write_deleted(&session.deleted())?;
                    message = format!("deleted `{name}`");
                }
                "reset" => session.reset_object(&text("object")?)?,
                other => {
                    return Err(Error::Request(format!(
                        "/api/teach/{other}: no such action (jog, park, home, start, stop, gripper, waypoint, undo, delete, reset)"
                    )))
                }
            }
            Ok(())
        })();
        let written = self.write_library(&mut teach);
        let mut state = self.state_json(&teach);
        state["message"] = json!(message);
        match done.and(written) {
            Ok(()) => Reply::json(200, &state),
            Err(e) => {
                state["error"] = json!(e.to_string());
                Reply::json(400, &state)
            }
        }
    }

    /// `/api/task/plan` and `/api/task/run` over the library last learned (what DIR holds).
    fn task(&self, body: &[u8], answer: task::Answer) -> Reply {
        let request: task::TaskRequest = match serde_json::from_slice(body) {
            Ok(r) => r,
            Err(e) => return Reply::error(400, format!("request body: {e}")),
        };
        let files = self.lock().written.clone();
        match answer(&request, &self.context(files.as_ref())) {
            Ok(value) => Reply::json(200, &value),
            Err(e) => Reply::error(400, e),
        }
    }

    /// `/api/task/start`: the run of `/api/task/run` in a thread, its progress polled.
    fn task_start(&self, body: &[u8]) -> Reply {
        let request: task::TaskRequest = match serde_json::from_slice(body) {
            Ok(r) => r,
            Err(e) => return Reply::error(400, format!("request body: {e}")),
        };
        let files = self.lock().written.clone();
        match task::start_run(&request, &self.context(files.as_ref()), &self.task_run) {
            Ok((status, value)) => Reply::json(status, &value),
            Err((status, message)) => Reply::error(status, message),
        }
    }

    fn context<'a>(&'a self, files: Option<&'a LibraryFiles>) -> task::Context<'a> {
        task::Context {
            cell: &self.cell,
            files,
            options: &self.run,
            goal_predicates: &self.problem.goal_predicates,
            plausibility: &self.plausibility,
        }
    }

    /// `/api/task/program`: the task program as `semskill program` writes it, with the files
    /// it is made from, written to `DIR/task/` (its own manifest: replaced by the next one).
    fn task_program(&self, body: &[u8]) -> Reply {
        let request: task::TaskRequest = match serde_json::from_slice(body) {
            Ok(r) => r,
            Err(e) => return Reply::error(400, format!("request body: {e}")),
        };
        let files = self.lock().written.clone();
        let (reply, program) = match task::program_of(&request, &self.context(files.as_ref())) {
            Ok(answer) => answer,
            Err(e) => return Reply::error(400, e),
        };
        if let Some(program) = program {
            if let Err(e) = self.workspace.write_task(&program.files) {
                return Reply::error(400, e);
            }
        }
        Reply::json(200, &reply)
    }

    /// The teach session's cell as it is now, as an arrangement (ground truth of the
    /// simulated cell, as a person sees it).
    fn current_arrangement(&self) -> Reply {
        let teach = self.lock();
        let Some(session) = &teach.session else {
            let why = teach.error.clone().unwrap_or_default();
            return Reply::error(409, format!("teaching is unavailable: {why}"));
        };
        match session.arrangement() {
            Ok(a) => Reply::json(200, &json!({ "placements": task::placements_json(&a) })),
            Err(e) => Reply::error(409, e),
        }
    }

    /// `/api/task/scene?path=FILE`: the arrangement a scene file of DIR shows.
    fn scene_arrangement(&self, query: &str) -> Reply {
        let name = match query_value(query, "path") {
            Some(Ok(n)) => n,
            Some(Err(e)) => return Reply::error(400, e),
            None => return Reply::error(400, "the query needs path=SCENE.jsonl"),
        };
        let bytes = match self.workspace.read(&name) {
            Ok(bytes) => bytes,
            Err(e @ Error::Refused { .. }) => return Reply::error(404, e),
            Err(e) => return Reply::error(500, e),
        };
        let Ok(text) = String::from_utf8(bytes) else {
            return Reply::error(400, format!("{name}: not UTF-8 text"));
        };
        match task::scene_arrangement(&name, &text, &self.context(None)) {
            Ok(v) => Reply::json(200, &v),
            Err(e) => Reply::error(400, e),
        }
    }

    /// Writes the library to DIR when it changed since the last write.
    fn write_library(&self, teach: &mut Teach) -> Result<(), Error> {
        let Some(session) = &teach.session else {
            return Ok(());
        };
        let files = session.learned().files.clone();
        if files == teach.written {
            return Ok(());
        }
        match &files {
            Some(f) => self.workspace.write_library(&f.files())?,
            None => self.workspace.write_library(&[])?,
        }
        teach.written = files;
        Ok(())
    }

    /// The recording named by the query's `recording=PATH` (inside DIR), and its name.
    fn recording_of(&self, query: &str) -> Result<(String, Vec<u8>), Reply> {
        let name = match query_value(query, "recording") {
            Some(Ok(n)) => n,
            Some(Err(e)) => return Err(Reply::error(400, e)),
            None => return Err(Reply::error(400, "the query needs recording=FILE.jsonl")),
        };
        match self.workspace.read(&name) {
            Ok(bytes) => Ok((name, bytes)),
            Err(e @ Error::Refused { .. }) => Err(Reply::error(404, e)),
            Err(e) => Err(Reply::error(500, e)),
        }
    }

    fn timeline(&self, query: &str) -> Reply {
        let (name, bytes) = match self.recording_of(query) {
            Ok(r) => r,
            Err(reply) => return reply,
        };
        match exec::teach::timeline::timeline(&name, &bytes, &self.network) {
            Ok(t) => Reply::json(200, &serde_json::to_value(t).unwrap_or(Value::Null)),
            Err(e) => Reply::error(400, e),
        }
    }

    fn frame(&self, query: &str) -> Reply {
        let (name, bytes) = match self.recording_of(query) {
            Ok(r) => r,
            Err(reply) => return reply,
        };
        let Some(Ok(Ok(index))) =
            query_value(query, "index").map(|v| v.map(|s| s.parse::<usize>()))
        else {
            return Reply::error(
                400,
                "the query needs index=N (a frame index, 0 = the first)",
            );
        };
        let (snapshot, frame) =
            match exec::teach::timeline::network_at(&name, &bytes, &self.network, index) {
                Ok(found) => found,
                Err(e) => return Reply::error(400, e),
            };
        let classes = &self.cell.config().classes;
        let mut objects = Vec::new();
        let mut nodes = Vec::new();
        for (id, node) in &snapshot.nodes {
            let (p, q) = geom::pq_from_pose(&node.world_from_node);
            nodes.push(json!([id, p, q]));
            if node.kind == semnet::NodeKind::Object {
                let size = classes.get(&node.class).map_or([0.05; 3], |c| c.size_m);
                let mut object =
                    json!({"id": id, "class": node.class, "p": p, "q": q, "size_m": size});
                self.add_shape(&mut object);
                objects.push(object);
            }
        }
        let mut triplets: Vec<String> = snapshot
            .triplets
            .iter()
            .map(|t| {
                if t.to == t.from {
                    format!("({} {})", t.predicate, t.from)
                } else {
                    format!("({} {} {})", t.predicate, t.from, t.to)
                }
            })
            .collect();
        triplets.sort();
        let (gp, gq) = geom::pq_from_pose(&frame.world_from_gripper);
        Reply::json(
            200,
            &json!({
                "recording": name,
                "index": index,
                "t": frame.t,
                "event": frame.event.map(sensing::Event::name),
                "teach": {
                    "gripper_p": gp, "gripper_q": gq, "gripper_closed": frame.gripper_closed,
                    "held": null, "objects": objects, "nodes": nodes, "triplets": triplets,
                },
                "svg": semnet::svg::to_svg_with_classes(&snapshot, &self.cell.header().classes),
            }),
        )
    }

    fn upload(&self, query: &str, body: &[u8]) -> Reply {
        let name = query_value(query, "name");
        let name = match name {
            Some(Ok(n)) => n,
            Some(Err(e)) => return Reply::error(400, e),
            None => return Reply::error(400, "upload: the query needs name=FILE.jsonl"),
        };
        if !name.ends_with(".jsonl") {
            return Reply::error(
                400,
                format!("{name}: an upload is a recording (FILE.jsonl)"),
            );
        }
        if body.len() > MAX_UPLOAD_BYTES {
            return Reply::error(413, format!("{name}: larger than {MAX_UPLOAD_BYTES} bytes"));
        }
        if let Err(e) = self.workspace.resolve(&name) {
            return Reply::error(400, e);
        }
        // The reader's own check, so the message is the CLI's (`FILE:LINE: field: message`).
        let checked = sensing::RecordingReader::from_reader(&name, body)
            .and_then(|mut r| r.by_ref().try_for_each(|f| f.map(drop)));
        if let Err(e) = checked {
            return Reply::error(400, e);
        }
        match self.workspace.create(&name, body) {
            Ok(()) => Reply::json(200, &json!({ "wrote": name })),
            Err(e) => Reply::error(400, e),
        }
    }
}

/// A study answer, or its refusal with its status.
fn answer(result: Result<Value, study::Refusal>) -> Reply {
    match result {
        Ok(value) => Reply::json(200, &value),
        Err((status, message)) => Reply::error(status, message),
    }
}

fn asset(content_type: &'static str, text: &'static str) -> Reply {
    Reply {
        status: 200,
        content_type,
        body: text.as_bytes().to_vec(),
    }
}

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("json" | "jsonl") => "application/json",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("html") => "text/html; charset=utf-8",
        _ => "text/plain; charset=utf-8",
    }
}

/// The longest `id_prefix` of `/api/graph.svg`.
const MAX_ID_PREFIX: usize = 32;

/// A prefix that keeps an SVG id valid and `url(#…)` unquoted: ASCII letters, digits, `-`, `_`.
fn is_id_prefix(p: &str) -> bool {
    p.len() <= MAX_ID_PREFIX
        && p.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

/// The decoded value of `key` in a query string.
fn query_value(query: &str, key: &str) -> Option<Result<String, Error>> {
    query
        .split('&')
        .find_map(|kv| kv.strip_prefix(key).and_then(|rest| rest.strip_prefix('=')))
        .map(percent_decode)
}

/// `%XX` decoded; a malformed escape or bytes that are not UTF-8 are refused.
fn percent_decode(text: &str) -> Result<String, Error> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| Error::Request(format!("{text}: a malformed %-escape")))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| Error::Request(format!("{text}: not UTF-8 once decoded")))
}

/// Serves the studio until the process ends; `ready` is told the address listened on (port 0
/// picks a free one).
pub fn serve(config: &StudioConfig, ready: impl FnOnce(SocketAddr)) -> Result<(), Error> {
    let studio = Arc::new(Studio::new(config)?);
    serve_studio(studio, config, ready)
}

/// Serves `studio` (made from `config`, perhaps with [`Studio::accept_bench_reports`]) at
/// `config`'s address until the process ends; `ready` is told the address listened on.
pub fn serve_studio(
    studio: Arc<Studio>,
    config: &StudioConfig,
    ready: impl FnOnce(SocketAddr),
) -> Result<(), Error> {
    let address = format!("{}:{}", config.host, config.port);
    let listen_error = |message: String| Error::Listen {
        address: address.clone(),
        message,
    };
    let listener =
        std::net::TcpListener::bind(address.as_str()).map_err(|e| listen_error(e.to_string()))?;
    let bound = listener
        .local_addr()
        .map_err(|e| listen_error(e.to_string()))?;
    ready(bound);
    let handler: Arc<http::Handler> = Arc::new(move |method: &str, target: &str, body: &[u8]| {
        studio.handle(method, target, body)
    });
    http::serve(listener, handler, MAX_UPLOAD_BYTES);
    Ok(())
}

#[cfg(test)]
mod tests;
