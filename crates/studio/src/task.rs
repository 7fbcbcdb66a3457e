//! The task page's planning and running: an initial and a goal arrangement (objects on spots and
//! on each other) perceived by the study's camera, grounded into a problem against DIR's learned
//! domain, planned by the embedded planner and run in the simulated cell with re-perception
//! after every step, by the library calls `semskill problem`, `plan` and `study` make.

use crate::Error;
use exec::run::{execute_plan_observed, Outcome, RunEvent, RunOptions};
use exec::LibraryFiles;
use planner::{Engine, Options, SearchLimits, Status};
use serde::Deserialize;
use serde_json::{json, Value};
use sim::{Arrangement, Cell, Placement};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// The camera seed of the task page's perception and runs (fixed: the same request gives the
/// same plan and the same run).
const SEED: u64 = 1;

/// How long the planner may search before the page is told it gave up.
const PLAN_TIME_LIMIT: Duration = Duration::from_secs(10);

/// The request body of `/api/task/plan` and `/api/task/run`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskRequest {
    pub init: Vec<PlacementJson>,
    pub goal: Vec<PlacementJson>,
}

/// `{"object": "cube_red", "on": "spot_a"}`: an object on a spot or on another object.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementJson {
    pub object: String,
    pub on: String,
}

fn arrangement(
    field: &str,
    placements: &[PlacementJson],
    cell: &Cell,
) -> Result<Arrangement, Error> {
    let objects = cell.object_ids();
    let spots = cell.spot_ids();
    for p in placements {
        if !objects.contains(&p.object) {
            return Err(Error::Request(format!(
                "request body: field {field}: `{}` is not an object of the cell ({})",
                p.object,
                objects.join(", ")
            )));
        }
        if !objects.contains(&p.on) && !spots.contains(&p.on) {
            return Err(Error::Request(format!(
                "request body: field {field}: `{}` is on `{}`, neither a spot nor an object of the cell",
                p.object, p.on
            )));
        }
    }
    Ok(Arrangement::new(
        placements
            .iter()
            .map(|p| Placement {
                object: p.object.clone(),
                on: p.on.clone(),
            })
            .collect(),
    ))
}

/// A problem ready to plan, and everything the page shows of it.
struct Task {
    domain: pddl::Domain,
    problem: pddl::Problem,
    problem_text: String,
    library: skill::Library,
    skills_json: String,
    init: Arrangement,
    goal_atoms: Vec<String>,
    /// The two arrangements as the camera saw them, as scene files (header and one frame)
    /// and grounded as `semskill problem` and `program` ground a `--scene`.
    init_scene: String,
    goal_scene: String,
    init_snapshot: semnet::Snapshot,
    goal_snapshot: semnet::Snapshot,
    vocabulary: semnet::Vocabulary,
    goal_predicates: Vec<String>,
}

/// A scene file's text grounded through a fresh network by its one frame (as the commands
/// ground `--scene`), checked for plausibility.
fn ground_scene(
    name: &str,
    text: &str,
    network: &semnet::NetworkConfig,
    plausibility: &semnet::PlausibilityConfig,
) -> Result<(semnet::Snapshot, semnet::Vocabulary), Error> {
    let (header, frame) = sensing::read_scene_from(name, text.as_bytes())
        .map_err(|e| Error::Request(e.to_string()))?;
    let mut net = semnet::SemanticNetwork::new(&header, network);
    net.update(&frame);
    let snapshot = net.snapshot();
    if let Some(problem) = semnet::check_scene(&header, &frame, &snapshot, plausibility) {
        return Err(Error::Request(format!(
            "{name}: {problem} (not a possible arrangement)"
        )));
    }
    Ok((snapshot, net.vocabulary()))
}

/// What a task request is answered against: the cell, the library last written to DIR, the
/// run's options and the configuration's `[problem]` and `[plausibility]` sections.
pub struct Context<'a> {
    pub cell: &'a Cell,
    pub files: Option<&'a LibraryFiles>,
    pub options: &'a RunOptions,
    pub goal_predicates: &'a [String],
    pub plausibility: &'a semnet::PlausibilityConfig,
}

fn task(request: &TaskRequest, context: &Context<'_>) -> Result<Task, Error> {
    let files = context.files.ok_or_else(|| {
        Error::Request("no skill is learned yet: teach one on the teach page first".into())
    })?;
    let cell = context.cell;
    let options = context.options;
    let init = arrangement("init", &request.init, cell)?;
    let goal = arrangement("goal", &request.goal, cell)?;
    let (_, init_scene) = exec::study::perceive_arrangement(cell, &init, SEED, options)?;
    let (_, goal_scene) = exec::study::perceive_arrangement(cell, &goal, SEED + 1, options)?;
    let (init_snapshot, vocabulary) = ground_scene(
        SCENE_FILE,
        &init_scene,
        &options.network,
        context.plausibility,
    )?;
    let (goal_snapshot, _) = ground_scene(
        GOAL_FILE,
        &goal_scene,
        &options.network,
        context.plausibility,
    )?;
    let domain = pddl::parse_domain(&files.domain_pddl, "domain.pddl")
        .map_err(|e| Error::Request(e.to_string()))?;
    let library = skill::Library::from_json_str(&files.skills_json)
        .map_err(|e| Error::Request(format!("skills.json: {e}")))?;
    let built = skill::problem_from_scenes(
        &init_snapshot,
        &goal_snapshot,
        context.goal_predicates,
        &domain,
        &vocabulary,
        "studio_task",
        skill::ProblemOptions::default(),
    )
    .map_err(|e| Error::Request(format!("goal: {e}")))?;
    let goal_atoms = built.problem.goal.iter().map(ToString::to_string).collect();
    Ok(Task {
        domain,
        problem_text: built.to_pddl(),
        problem: built.problem,
        library,
        skills_json: files.skills_json.clone(),
        init,
        goal_atoms,
        init_scene,
        goal_scene,
        init_snapshot,
        goal_snapshot,
        vocabulary,
        goal_predicates: context.goal_predicates.to_vec(),
    })
}

/// The files of a task program's inputs, as the studio writes them under `DIR/task/`, named
/// in the program's header as `semskill program` names them.
pub const SCENE_FILE: &str = "scene.jsonl";
pub const GOAL_FILE: &str = "goal.jsonl";
pub const PLAN_FILE: &str = "plan.txt";
/// The task program's file stem (as `semskill program` without `-o` names it).
pub const PROGRAM_STEM: &str = "semskill_task";

/// Plans the task; the plan (when one exists) and the page's JSON.
fn plan(task: &Task) -> Result<(Option<planner::plan::Plan>, Value), Error> {
    let options = Options {
        engine: Engine::Satisficing,
        limits: SearchLimits {
            time_limit: Some(PLAN_TIME_LIMIT),
            memory_limit_bytes: None,
        },
    };
    let solution = planner::solve(&task.domain, &task.problem, &options)
        .map_err(|e| Error::Request(format!("problem: {e}")))?;
    let mut reply = json!({ "problem": task.problem_text, "goal": task.goal_atoms });
    let plan = match solution.status {
        Status::Solved(plan) => {
            reply["status"] = json!("solved");
            reply["plan"] = json!(planner::plan::format_plan_with_cost(
                &plan,
                solution.cost,
                solution.general_cost
            ));
            reply["cost"] = json!(solution.cost);
            reply["steps"] = json!(plan
                .steps
                .iter()
                .map(|s| format!("({} {})", s.action, s.args.join(" ")))
                .collect::<Vec<_>>());
            Some(plan)
        }
        Status::Unsolvable(explanation) => {
            reply["status"] = json!("unsolvable");
            reply["explanation"] = json!(explanation.to_string());
            reply["need"] = json!(exec::explain::need_in_skill_words(
                &task.domain,
                &task.problem,
                &explanation
            )
            .map(|n| n.to_string()));
            None
        }
        Status::LimitReached(limit) => {
            reply["status"] = json!("limit");
            reply["explanation"] = json!(format!("stopped by the {limit} limit"));
            None
        }
    };
    Ok((plan, reply))
}

/// The shape of [`plan_reply`] and [`run_reply`].
pub type Answer = fn(&TaskRequest, &Context<'_>) -> Result<Value, Error>;

/// `/api/task/plan`.
pub fn plan_reply(request: &TaskRequest, context: &Context<'_>) -> Result<Value, Error> {
    let task = task(request, context)?;
    Ok(plan(&task)?.1)
}

/// `/api/task/run`: plans, then runs the plan in the simulated cell as the study does; every
/// step `ok` (its effects observed), `failed` (the first whose effects were not) or `not_run`.
pub fn run_reply(request: &TaskRequest, context: &Context<'_>) -> Result<Value, Error> {
    let task = task(request, context)?;
    let (plan, reply) = plan(&task)?;
    let Some(plan) = plan else {
        return Ok(reply);
    };
    run_plan(
        &task,
        &plan,
        reply,
        context.cell,
        context.options,
        &mut |_| {},
    )
}

/// Runs a solved task's plan; `reply` is its plan reply, completed with the run.
fn run_plan(
    task: &Task,
    plan: &planner::plan::Plan,
    mut reply: Value,
    cell: &Cell,
    options: &RunOptions,
    observe: &mut dyn FnMut(RunEvent<'_>),
) -> Result<Value, Error> {
    let execution = execute_plan_observed(
        cell,
        &task.init,
        SEED,
        &task.library,
        plan,
        &task.goal_atoms,
        options,
        observe,
    )?;
    let failure = match &execution.outcome {
        Outcome::Reached => None,
        Outcome::Failed(f) => Some(f),
    };
    let checks = checks(
        plan.steps.len(),
        execution.steps_run,
        failure.and_then(|f| f.step),
    );
    reply["checks"] = json!(checks);
    let frames = execution
        .recording
        .as_ref()
        .map_or(&[][..], |(_, frames)| frames.as_slice());
    reply["replay"] = replay(frames);
    // The simulator's end state, shaped as a replay frame (the gripper as the last camera frame
    // recorded it): the camera may have lost a cube the run moved (a release under the parked
    // gripper), so its last frame can show that cube where it was before the run.
    reply["end"] = frames.last().map_or(Value::Null, |last| {
        let truth = execution
            .true_poses
            .iter()
            .map(|(id, pose)| {
                let (p, q) = geom::pq_from_pose(pose);
                (id.clone(), (p, q))
            })
            .collect();
        replay_frame(last, &truth)
    });
    reply["reached"] = json!(execution.reached());
    reply["failure"] = json!(failure.map(|f| f.message.clone()));
    reply["program"] = json!(execution.program);
    reply["final"] = json!(execution.true_arrangement.map(|a| a
        .placements
        .iter()
        .map(|p| json!({ "object": p.object, "on": p.on }))
        .collect::<Vec<_>>()));
    Ok(reply)
}

/// How much faster than the simulated clock a live run is streamed (the replay's pace: three
/// times the run's).
const LIVE_SPEED: f64 = 3.0;

/// The task page's run as it happens (`POST /api/task/start`, polled by `GET
/// /api/task/progress`): the plan's steps, how many passed their checks, the replay frames
/// perceived so far, and at the end `/api/task/run`'s reply for the same request.
#[derive(Debug, Default)]
pub struct LiveRun {
    /// Counts the runs started (the page polls the one it started).
    id: u64,
    running: bool,
    steps: Vec<String>,
    checked: usize,
    frames: Vec<Value>,
    replay: ReplayFrames,
    reply: Option<Value>,
    error: Option<String>,
}

/// A live run shared with the thread that runs it.
pub type SharedRun = Arc<Mutex<LiveRun>>;

fn lock(run: &Mutex<LiveRun>) -> MutexGuard<'_, LiveRun> {
    run.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// `POST /api/task/start`: plans at once (no plan: the plan reply, 200, as `/api/task/run`
/// answers it), else starts the run in a thread, paced to [`LIVE_SPEED`] times the simulated
/// clock so the page can follow it, and answers 202 with the plan. One run at a time.
pub fn start_run(
    request: &TaskRequest,
    context: &Context<'_>,
    live: &SharedRun,
) -> Result<(u16, Value), (u16, String)> {
    if lock(live).running {
        return Err((
            409,
            "a run is already going: one at a time (see /api/task/progress)".to_string(),
        ));
    }
    let bad = |e: Error| (400, e.to_string());
    let task = task(request, context).map_err(bad)?;
    let (plan, reply) = plan(&task).map_err(bad)?;
    let Some(plan) = plan else {
        return Ok((200, reply));
    };
    let id = {
        let mut run = lock(live);
        if run.running {
            return Err((409, "a run is already going: one at a time".to_string()));
        }
        *run = LiveRun {
            id: run.id + 1,
            running: true,
            steps: reply["steps"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(Value::as_str)
                        .map(String::from)
                        .collect()
                })
                .unwrap_or_default(),
            ..LiveRun::default()
        };
        run.id
    };
    let mut started = reply.clone();
    started["started"] = json!(true);
    started["id"] = json!(id);
    let (cell, options, shared) = (
        context.cell.clone(),
        context.options.clone(),
        Arc::clone(live),
    );
    let spawned = std::thread::Builder::new()
        .name("semskill-task-run".to_string())
        .spawn(move || {
            let mut last_t: Option<f64> = None;
            let mut observe = |event: RunEvent<'_>| match event {
                RunEvent::Perceived(frames) => {
                    lock(&shared).push_frames(frames);
                    // Paced by the frames' own clock (no wall clock read).
                    if let (Some(first), Some(last)) = (frames.first(), frames.last()) {
                        let from = last_t.unwrap_or(first.t);
                        let dt = (last.t - from).max(0.0) / LIVE_SPEED;
                        last_t = Some(last.t);
                        std::thread::sleep(Duration::from_secs_f64(dt.min(60.0)));
                    }
                }
                RunEvent::Checked(step) => lock(&shared).checked = step,
            };
            let done = run_plan(&task, &plan, reply, &cell, &options, &mut observe);
            let mut run = lock(&shared);
            run.running = false;
            match done {
                Ok(value) => run.reply = Some(value),
                Err(e) => run.error = Some(e.to_string()),
            }
        });
    if let Err(e) = spawned {
        let mut run = lock(live);
        run.running = false;
        run.error = Some(format!("cannot start the run's thread: {e}"));
        return Err((500, format!("cannot start the run's thread: {e}")));
    }
    Ok((202, started))
}

/// `GET /api/task/progress?since=N`: the live run's state, its replay frames from index N on.
pub fn progress(live: &SharedRun, since: usize) -> Value {
    let run = lock(live);
    let checks: Vec<&str> = match &run.reply {
        Some(reply) => reply["checks"]
            .as_array()
            .map(|c| c.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default(),
        None => (1..=run.steps.len())
            .map(|n| match n {
                n if n <= run.checked => "ok",
                n if n == run.checked + 1 && run.running => "running",
                _ => "not_run",
            })
            .collect(),
    };
    json!({
        "id": run.id,
        "running": run.running,
        "steps": run.steps,
        "checks": checks,
        "frames": run.frames.get(since..).unwrap_or(&[]),
        "next": run.frames.len(),
        "reply": run.reply,
        "error": run.error,
    })
}

impl LiveRun {
    fn push_frames(&mut self, frames: &[sensing::Frame]) {
        for frame in frames {
            if let Some(value) = self.replay.push(frame) {
                self.frames.push(value);
            }
        }
    }
}

/// [`replay`]'s frames one camera frame at a time: every third, each object where it was
/// last seen.
#[derive(Debug, Default)]
struct ReplayFrames {
    seen: BTreeMap<String, ([f64; 3], [f64; 4])>,
    count: usize,
}

impl ReplayFrames {
    fn push(&mut self, frame: &sensing::Frame) -> Option<Value> {
        for o in &frame.objects {
            self.seen
                .insert(o.id.clone(), geom::pq_from_pose(&o.world_from_object));
        }
        let i = self.count;
        self.count += 1;
        (i % 3 == 0).then(|| replay_frame(frame, &self.seen))
    }
}

fn replay_frame(frame: &sensing::Frame, seen: &BTreeMap<String, ([f64; 3], [f64; 4])>) -> Value {
    let (gp, gq) = geom::pq_from_pose(&frame.world_from_gripper);
    json!({
        "t": frame.t,
        "gripper_p": gp,
        "gripper_q": gq,
        "gripper_closed": frame.gripper_closed,
        "objects": seen.iter().map(|(id, (p, q))| json!({ "id": id, "p": p, "q": q })).collect::<Vec<_>>(),
    })
}

/// Each step's check: `failed` (the step whose effects were not observed), `ok` (run, its
/// effects observed) or `not_run`; shared by the task and the study pages.
pub(crate) fn checks(steps: usize, steps_run: usize, failed: Option<usize>) -> Vec<&'static str> {
    (1..=steps)
        .map(|n| match failed {
            Some(f) if f == n => "failed",
            _ if n <= steps_run => "ok",
            _ => "not_run",
        })
        .collect()
}

/// A task program and the files it was made from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskProgram {
    /// (path under `DIR/task/`, bytes): the scene, the goal scene, the plan, the program (KRL:
    /// its `.dat` before its `.src`).
    pub files: Vec<(String, Vec<u8>)>,
    /// The program's main file name (`semskill_task.drl`).
    pub program: String,
}

/// The task program of a solved task, made as `semskill program --skills skills.json --plan
/// plan.txt --scene scene.jsonl --goal goal.jsonl` makes it (no `--config`: the configuration
/// skills.json records): the plan checked against both scenes by the plan validator, its
/// calls bound to the scene's poses (and those the earlier steps are predicted to leave),
/// under the same header.
fn task_program(task: &Task, plan_text: &str) -> Result<TaskProgram, Error> {
    let bad = |e: exec::Error| Error::Request(format!("{PLAN_FILE}: {e}"));
    let plan = planner::plan::parse_plan(plan_text, PLAN_FILE)
        .map_err(|e| Error::Request(e.to_string()))?;
    let target = exec::robot_config::recorded_target(&task.library).map_err(bad)?;
    let recorded = exec::robot_config::recorded(&task.library).map_err(bad)?;
    let choice =
        exec::robot_config::choose_for(target, recorded.as_ref(), None, false).map_err(bad)?;
    let source = match choice.source {
        exec::robot_config::Source::Recorded { .. } => "as recorded in skills.json",
        exec::robot_config::Source::Defaults { .. } => {
            "the defaults (skills.json records no configuration)"
        }
    };
    let check = exec::program::PlanCheck::Reaches {
        goal: &task.goal_snapshot,
        goal_predicates: &task.goal_predicates,
    };
    exec::program::check_plan(
        &plan,
        &task.library,
        &task.vocabulary,
        &task.init_snapshot,
        check,
    )
    .map_err(bad)?;
    let calls =
        exec::bind_plan_predicting(&plan, &task.library, &task.init_snapshot).map_err(bad)?;
    let programs = exec::skill_programs(&task.library).map_err(bad)?;
    let inputs = [
        exec::program::Input {
            role: "Scene",
            file: SCENE_FILE,
            bytes: task.init_scene.as_bytes(),
        },
        exec::program::Input {
            role: "Goal",
            file: GOAL_FILE,
            bytes: task.goal_scene.as_bytes(),
        },
        exec::program::Input {
            role: "Skills",
            file: "skills.json",
            bytes: task.skills_json.as_bytes(),
        },
    ];
    let header = exec::program::task_header(PLAN_FILE, &plan, check.describe(), &inputs, source);
    let code = target
        .emit_task_program(
            &programs,
            &calls,
            &choice.config,
            Some(&header),
            PROGRAM_STEM,
        )
        .map_err(|e| Error::Request(format!("{PLAN_FILE}: {e}")))?;
    let mut files = vec![
        (SCENE_FILE.to_string(), task.init_scene.clone().into_bytes()),
        (GOAL_FILE.to_string(), task.goal_scene.clone().into_bytes()),
        (PLAN_FILE.to_string(), plan_text.as_bytes().to_vec()),
    ];
    // KRL's .dat first: the .src that needs it appears last.
    for file in code.files.iter().rev() {
        files.push((
            format!("{PROGRAM_STEM}.{}", file.extension),
            file.text.clone().into_bytes(),
        ));
    }
    Ok(TaskProgram {
        files,
        program: format!("{PROGRAM_STEM}.{}", target.extension()),
    })
}

/// `/api/task/program`: plans the task and makes its program ([`task_program`]); the reply
/// names the files (for `DIR/task/`) and holds the program's text.
pub fn program_of(
    request: &TaskRequest,
    context: &Context<'_>,
) -> Result<(Value, Option<TaskProgram>), Error> {
    let task = task(request, context)?;
    let (plan, mut reply) = plan(&task)?;
    if plan.is_none() {
        return Ok((reply, None));
    }
    let plan_text = reply["plan"].as_str().unwrap_or_default().to_string();
    let program = task_program(&task, &plan_text)?;
    let main = program
        .files
        .iter()
        .find(|(name, _)| *name == program.program)
        .map(|(_, bytes)| String::from_utf8_lossy(bytes).into_owned());
    reply["program_file"] = json!(program.program);
    reply["program"] = json!(main);
    reply["files"] = json!(program
        .files
        .iter()
        .map(|(name, _)| format!("task/{name}"))
        .collect::<Vec<_>>());
    Ok((reply, Some(program)))
}

/// `{"object", "on"}` rows of an arrangement.
pub fn placements_json(arrangement: &Arrangement) -> Value {
    json!(arrangement
        .placements
        .iter()
        .map(|p| json!({ "object": p.object, "on": p.on }))
        .collect::<Vec<_>>())
}

/// The arrangement a scene file of DIR shows, as the network grounds it: each object in the
/// container it is inside (the simulator's arrangements put a part "on" its tray), else on the
/// object it is stacked directly on, else on the spot it occupies; an object on none (held,
/// toppled, unseen) is left out and named.
pub fn scene_arrangement(name: &str, text: &str, context: &Context<'_>) -> Result<Value, Error> {
    let (snapshot, _) = ground_scene(name, text, &context.options.network, context.plausibility)?;
    let mut placements = Vec::new();
    let mut unplaced = Vec::new();
    for object in context.cell.object_ids() {
        let on = |predicate: &str| {
            snapshot
                .triplets
                .iter()
                .find(|t| t.predicate == predicate && t.from == object && t.to != object)
                .map(|t| t.to.clone())
        };
        match on("is_inside")
            .or_else(|| on("is_stacked_on"))
            .or_else(|| on("is_occupying_spot"))
        {
            Some(on) => placements.push(json!({ "object": object, "on": on })),
            None => unplaced.push(object),
        }
    }
    Ok(json!({ "scene": name, "placements": placements, "unplaced": unplaced }))
}

/// Every third camera frame of a run (10 per second at the cell's 30), for the page's replay:
/// the time, the gripper's pose and state, and each object where the camera last saw it (an
/// object hidden in a frame stays where it was seen).
pub(crate) fn replay(frames: &[sensing::Frame]) -> Value {
    let mut replay = ReplayFrames::default();
    let mut out = Vec::new();
    for (i, frame) in frames.iter().enumerate() {
        match replay.push(frame) {
            Some(value) => out.push(value),
            // The last frame always: the run's end as it was seen.
            None if i + 1 == frames.len() => out.push(replay_frame(frame, &replay.seen)),
            None => {}
        }
    }
    json!(out)
}
