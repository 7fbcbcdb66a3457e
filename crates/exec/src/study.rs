//! The paper's study (docs/method.md §10), simulated end to end: virtual teachers demonstrate in the
//! simulated cell, one domain is learned per teacher, every ordered pair of the arrangements
//! they leave is a problem, every problem is planned against every domain, and every plan is
//! turned into a DRL program and executed in the simulator with its effects checked.
//!
//! A cell with a container class runs the kitting study instead ([`StudySet`]): the kitting
//! teachers ([`sim::kitting_teachers`]) and the kitting problem set ([`sim::kitting_problems`]),
//! each problem named (`sort from initial`) rather than a pair of teachers.
//!
//! Nothing is written here: [`run_study`] returns the report and the output files in memory
//! (relative path → bytes), so the caller can replace the output directory atomically. Results
//! are deterministic for a seed whatever the thread scheduling (rayon maps keep their order);
//! only the timings vary.

use crate::error::Error;
use crate::report::{
    missing_message, rate, ExecutionRow, KindCounts, LearnedSkillRow, MissingSkills, PaperRow,
    PlanRow, ProblemRow, Report, RunRow, TeacherRow, Timings, Totals, FORMAT, PAPER_RUNS,
    PAPER_SOLVED, VERSION,
};
use crate::run::{execute_plan, Outcome, RunOptions};
use pddl::{Domain, Problem};
use planner::plan::Plan;
use planner::{Engine, Options, SearchLimits, Status};
use rayon::prelude::*;
use robotcode::Controller;
use semnet::{SemanticNetwork, Snapshot, Vocabulary};
use sim::teacher::DemoKind;
use sim::{Arrangement, Cell, SimRobot, TeacherProfile};
use skill::naming::base_name_of;
use skill::{Added, Library, SegmentOptions, SkillKind};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Name of every learned domain (as `semskill learn`'s default), so one problem file fits all.
pub const DOMAIN_NAME: &str = "semskill";

/// Which teachers and problems a study runs, chosen by its cell ([`StudySet::of`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudySet {
    /// The paper's: the eight teachers of [`sim::study_teachers`], every ordered pair of the
    /// arrangements they leave a problem `I_J`.
    Paper,
    /// A cell with a container class: the three teachers of [`sim::kitting_teachers`] and the
    /// named problems of [`sim::kitting_problems`].
    Kitting,
}

impl StudySet {
    /// The kitting set when a class of the cell is a container, else the paper's.
    pub fn of(cell: &Cell) -> StudySet {
        if cell
            .config()
            .classes
            .values()
            .any(|c| c.container.is_some())
        {
            StudySet::Kitting
        } else {
            StudySet::Paper
        }
    }

    /// How many teachers the set has (`--teachers` is 1 to this).
    pub fn size(self) -> usize {
        match self {
            StudySet::Paper => 8,
            StudySet::Kitting => 3,
        }
    }

    /// The set's teachers cast in `cell`.
    pub fn teachers(self, cell: &Cell) -> Result<Vec<TeacherProfile>, sim::Error> {
        match self {
            StudySet::Paper => sim::study_teachers(cell),
            StudySet::Kitting => sim::kitting_teachers(cell),
        }
    }

    /// `the study has eight teachers`, for the `--teachers` message.
    fn has(self) -> &'static str {
        match self {
            StudySet::Paper => "the study has eight teachers",
            StudySet::Kitting => "the kitting study has three teachers",
        }
    }
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// The simulated cell (the paper's by default); it chooses the [`StudySet`], whose
    /// teachers are cast in it.
    pub cell: Cell,
    /// Seeds the teachers' hands and cameras and the execution cameras.
    pub seed: u64,
    /// The first N of the set's teachers (1..=8 for the paper's, 1..=3 for kitting).
    pub teachers: usize,
    /// Only the first N problems (in `I_J` order), for quick runs.
    pub problems_limit: Option<usize>,
    /// Perception and robot code of the runs (and of learning and problems: the same network).
    pub run: RunOptions,
    /// How scenes become problems: the goal scene's predicates kept as goal atoms.
    pub problem: semnet::ProblemConfig,
    /// Planner time limit per run.
    pub plan_time_limit: Duration,
}

impl Default for StudyConfig {
    fn default() -> StudyConfig {
        StudyConfig {
            cell: Cell::paper().expect("the embedded paper cell is valid (a sim test checks it)"),
            seed: 1,
            teachers: 8,
            problems_limit: None,
            run: RunOptions::default(),
            problem: semnet::ProblemConfig::default(),
            plan_time_limit: Duration::from_secs(10),
        }
    }
}

impl StudyConfig {
    /// The study's input checks, before any work: the teacher count, a cell the teachers can
    /// be cast in, and a gripper the generated code can operate. `cell_name` names the cell in
    /// errors (its file, or "the embedded paper cell").
    pub fn validate(&self, cell_name: &str) -> Result<(), Error> {
        let set = StudySet::of(&self.cell);
        if !(1..=set.size()).contains(&self.teachers) {
            return Err(teachers_error(self.teachers, set));
        }
        let cast = match set {
            StudySet::Paper => sim::study_teachers(&self.cell).map(|_| ()),
            StudySet::Kitting => sim::kitting_problems(&self.cell).map(|_| ()),
        };
        cast.map_err(|error| Error::StudyCell {
            cell: cell_name.to_string(),
            error,
        })?;
        // The generated code drives the gripper as [drl.gripper] says; the cell's valve is
        // wired as its [gripper.wiring] says. If they differ, no program could ever close the
        // gripper.
        let target = self.run.target;
        target.validate(&self.run.drl).map_err(|e| match e {
            robotcode::Error::Config(e) => Error::RobotConfig {
                message: format!("{} cannot express it: {}", target.language(), e.message),
                field: e.within(&format!("target.{target}")).field,
            },
            other => Error::RobotCode(other),
        })?;
        let wiring = &self.cell.config().gripper.wiring;
        if self.run.drl.gripper != *wiring {
            return Err(Error::StudyWiring {
                cell: cell_name.to_string(),
                cell_valve: describe_wiring(wiring),
                drives: describe_wiring(&self.run.drl.gripper),
            });
        }
        Ok(())
    }
}

fn teachers_error(teachers: usize, set: StudySet) -> Error {
    Error::StudyTeachers {
        teachers,
        available: set.size(),
        has: set.has(),
    }
}

/// `monostable on flange output 1 (ON closes), settle 0.5 s`, for messages.
fn describe_wiring(w: &robotcode::GripperWiring) -> String {
    let bank = if w.tool_output {
        "flange"
    } else {
        "control-box"
    };
    match w.valve {
        robotcode::Valve::Monostable => format!(
            "monostable on {bank} output {} ({} closes), settle {} s",
            w.output,
            if w.close_when_on { "ON" } else { "OFF" },
            w.settle_s
        ),
        robotcode::Valve::Bistable => {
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

/// A phase of the study, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Record,
    Learn,
    Problems,
    Plan,
    Execute,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Record => "recording teachers",
            Phase::Learn => "learning domains",
            Phase::Problems => "perceiving arrangements",
            Phase::Plan => "planning",
            Phase::Execute => "executing",
        }
    }
}

/// `done` of `total` items of `phase` are finished (called from worker threads).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    pub phase: Phase,
    pub done: usize,
    pub total: usize,
}

/// The report and every output file, relative path → contents.
#[derive(Debug, Clone)]
pub struct StudyOutput {
    pub report: Report,
    pub files: Vec<(PathBuf, Vec<u8>)>,
}

/// The file name (without extension) of problem `id`'s program: the id, or for KRL, whose
/// first DEF is named after the file and cannot start with a digit, `plan_` and the id.
fn program_stem(target: robotcode::Target, id: &str) -> String {
    match target {
        robotcode::Target::Krl => format!("plan_{id}"),
        _ => id.to_string(),
    }
}

/// One teacher after learning.
struct Taught {
    profile: TeacherProfile,
    recording: sim::Recording,
    library: Library,
    vocabulary: Vocabulary,
    domain: Domain,
    domain_text: String,
    /// The skills' module in the study's robot language.
    code: robotcode::Code,
    pruned: usize,
    /// Demonstrations merged over `part` or kept apart by class, as report lines.
    by_class: Vec<String>,
    warnings: Vec<String>,
}

/// An arrangement of a problem, perceived once as a scene.
struct PerceivedScene {
    /// Its file, `scenes/STEM.jsonl`: the teacher's number, or a kitting arrangement's name.
    stem: String,
    arrangement: Arrangement,
    snapshot: Snapshot,
    /// The scene file's text.
    text: String,
}

/// One problem, built once for every domain.
struct StudyProblem {
    /// `I_J` (the paper's), or the name with underscores (`sort_from_initial`).
    id: String,
    /// The kitting problem's name, `sort from initial`.
    name: Option<String>,
    /// The initial and goal arrangements: indices into the perceived scenes.
    init: usize,
    goal: usize,
    /// The teachers who left them (the paper's problems).
    teachers: Option<(u32, u32)>,
    text: String,
    goal_atoms: Vec<String>,
    /// Mixed into its executions' seeds.
    seed_key: [u64; 2],
}

/// A problem before its PDDL is built: the fields of [`StudyProblem`] but its text and goal.
struct ProblemSpec {
    id: String,
    name: Option<String>,
    init: usize,
    goal: usize,
    teachers: Option<(u32, u32)>,
    seed_key: [u64; 2],
}

/// Planning result of one run.
struct Planned {
    teacher: usize,
    problem: usize,
    row: PlanRow,
    plan: Option<Plan>,
}

/// splitmix64: independent seeds from (study seed, purpose, index…).
fn mix(values: &[u64]) -> u64 {
    let mut z: u64 = 0x9E37_79B9_7F4A_7C15;
    for v in values {
        z = z.wrapping_add(*v).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

struct Counter<'a> {
    phase: Phase,
    total: usize,
    done: AtomicUsize,
    progress: &'a (dyn Fn(Progress) + Sync),
}

impl Counter<'_> {
    fn start(&self) {
        (self.progress)(Progress {
            phase: self.phase,
            done: 0,
            total: self.total,
        });
    }
    fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.progress)(Progress {
            phase: self.phase,
            done,
            total: self.total,
        });
    }
}

fn counter<'a>(phase: Phase, total: usize, progress: &'a (dyn Fn(Progress) + Sync)) -> Counter<'a> {
    let c = Counter {
        phase,
        total,
        done: AtomicUsize::new(0),
        progress,
    };
    c.start();
    c
}

fn demonstrated(kinds: &[DemoKind]) -> KindCounts {
    let n = |k: DemoKind| kinds.iter().filter(|x| **x == k).count();
    KindCounts {
        pick: n(DemoKind::Pick),
        place: n(DemoKind::Place),
        stack: n(DemoKind::Stack),
        unstack: n(DemoKind::Unstack),
        non_atomic: n(DemoKind::NonAtomic),
        total: kinds.len(),
    }
}

fn kind_name(kind: SkillKind) -> &'static str {
    kind.base_name().unwrap_or("other")
}

/// The roles an unsolved problem is diagnosed with, by skill name base: the atomic kinds,
/// and for each container class of the cell (sorted) taking out of it and putting into it
/// (`pick_from_tray`, `place_into_tray`).
fn diagnosed_roles(cell: &Cell) -> Vec<String> {
    let mut roles: Vec<String> = skill::explain::ATOMIC
        .iter()
        .filter_map(|k| k.base_name())
        .map(str::to_string)
        .collect();
    for (class, c) in &cell.config().classes {
        if c.container.is_some() {
            for kind in [SkillKind::PickFrom, SkillKind::PlaceInto] {
                roles.push(
                    skill::explain::SkillRole {
                        kind,
                        class: Some(sensing::ids::safe_identifier(class)),
                        part: None,
                    }
                    .name(),
                );
            }
        }
    }
    roles
}

/// How the study's domains are written: the kitting set's say that two parameters of one
/// type are two objects (`stack ?x ?y - cube` never stacks a cube on itself; with parts of
/// several classes the planner otherwise frees the gripper so); the paper's are as `semskill
/// learn` writes them.
fn domain_options(cell: &Cell) -> skill::domain::DomainOptions {
    skill::domain::DomainOptions {
        inequality: StudySet::of(cell) == StudySet::Kitting,
        ..skill::domain::DomainOptions::default()
    }
}

/// Whether `skill` moves a part of `class`: the object it holds (`is_holding ?g ?x`) is of
/// that class, or lifted to a supertype of every part (a merge).
fn moves_class(skill: &skill::Skill, class: &str) -> bool {
    let held = skill
        .precondition
        .iter()
        .chain(&skill.add)
        .chain(&skill.delete)
        .find(|a| a.predicate == "is_holding")
        .and_then(|a| a.args.get(1));
    held.and_then(|x| skill.parameters.iter().find(|p| &p.name == x))
        .is_some_and(|p| p.lifted.is_some() || p.class == class)
}

/// The part classes of a cell (objects of no container class), sorted.
fn part_classes(cell: &Cell) -> Vec<String> {
    let mut classes: Vec<String> = cell
        .config()
        .objects
        .iter()
        .filter(|o| cell.container(&o.id).is_none())
        .map(|o| o.class.clone())
        .collect();
    classes.sort();
    classes.dedup();
    classes
}

/// Learns one teacher's recording into a library and its domain and DRL module.
fn learn_teacher(
    profile: TeacherProfile,
    recording: sim::Recording,
    config: &StudyConfig,
) -> Result<Taught, Error> {
    let name = format!("teachers/{}/recording.jsonl", profile.number);
    // Frame `i` on line `i + 2`, as in the recording.jsonl written for this teacher.
    let learned = skill::learn_frames(
        &name,
        &recording.header,
        &config.run.network,
        SegmentOptions::default(),
        recording.frames.iter().enumerate().map(|(i, f)| (i + 2, f)),
    )?;
    let mut library = Library::new();
    let added = library.add_demonstrations(&learned.demonstrations, &learned.vocabulary)?;
    let pruned = added
        .iter()
        .filter(|a| matches!(a, Added::Pruned { .. }))
        .count();
    let by_class = learned
        .demonstrations
        .iter()
        .zip(&added)
        .filter(|(_, a)| matches!(a, Added::Merged { .. } | Added::KeptApart { .. }))
        .map(|(demo, a)| {
            let s = &demo.source;
            format!(
                "{}:{}-{}: {}",
                s.recording,
                s.first_line,
                s.last_line,
                a.describe()
            )
        })
        .collect();
    if library.skills.is_empty() {
        return Err(Error::NoSkillLearned {
            teacher: profile.number,
            frames: recording.frames.len(),
        });
    }
    let domain = skill::domain::domain_from_library_with(
        &library,
        &learned.vocabulary,
        DOMAIN_NAME,
        domain_options(&config.cell),
    )?;
    let domain_text = pddl::print_domain(&domain);
    // Plan against the domain as the file reads back, exactly what `semskill plan` would see.
    let domain = pddl::parse_domain(
        &domain_text,
        &format!("teachers/{}/domain.pddl", profile.number),
    )?;
    let programs = crate::skill_programs(&library)?;
    let code = config
        .run
        .target
        .emit_module(&programs, &config.run.drl, "skills")?;
    let warnings = learned.warnings();
    Ok(Taught {
        profile,
        recording,
        library,
        vocabulary: learned.vocabulary,
        domain,
        domain_text,
        code,
        pruned,
        by_class,
        warnings,
    })
}

/// An arrangement as the camera sees it: the robot idle for a while, every frame through a
/// fresh network. Also returns one frame that sees every object, as a scene file's text.
pub fn perceive_arrangement(
    cell: &Cell,
    arrangement: &Arrangement,
    seed: u64,
    options: &RunOptions,
) -> Result<(Snapshot, String), Error> {
    let mut robot = SimRobot::with_arrangement(cell, arrangement, seed)?;
    robot
        .wait(options.idle_s)
        .map_err(|error| Error::SimulatorWait {
            seconds: options.idle_s,
            error,
        })?;
    let frames = robot.take_frames();
    let mut network = SemanticNetwork::new(robot.header(), &options.network);
    for frame in &frames {
        network.update(frame);
    }
    let objects = cell.object_ids().len();
    let scene_frame = frames
        .iter()
        .rev()
        .find(|f| f.objects.len() == objects)
        .cloned()
        .unwrap_or_else(|| robot.perceive_scene().1);
    let scene = format!(
        "{}\n{}\n",
        sensing::header_to_line(robot.header()),
        sensing::frame_to_line(&scene_frame)
    );
    Ok((network.snapshot(), scene))
}

/// The domain a problem is written against when it must fit every learned domain: the
/// vocabulary's predicates and the type and finest class predicate of every node seen (as
/// `semskill problem` without `--domain` builds it).
pub fn reference_domain(vocabulary: &Vocabulary, scenes: &[&Snapshot]) -> Result<Domain, Error> {
    let mut domain = skill::domain_from_library(&Library::new(), vocabulary, DOMAIN_NAME)?;
    for node in scenes.iter().flat_map(|s| s.nodes.values()) {
        let name = skill::domain::class_type(node.kind, &node.class);
        let parent = skill::domain::kind_type(node.kind);
        if name != parent && !domain.types.iter().any(|t| t.name == name) {
            domain.types.push(pddl::Typed {
                name: name.clone(),
                ty: pddl::Type::Name(parent.to_string()),
            });
        }
        for predicate in skill::lift::class_predicates_of(node.kind, &node.class)
            .into_iter()
            .take(1)
        {
            if !domain.predicates.iter().any(|p| p.name == predicate) {
                domain.predicates.push(pddl::PredicateDecl {
                    name: predicate,
                    params: vec![pddl::Typed {
                        name: "a".to_string(),
                        ty: pddl::Type::Name(name.clone()),
                    }],
                });
            }
        }
    }
    Ok(domain)
}

fn solve(domain: &Domain, problem: &Problem, limit: Duration) -> Result<planner::Solution, Error> {
    let options = Options {
        engine: Engine::Satisficing,
        limits: SearchLimits {
            time_limit: Some(limit),
            memory_limit_bytes: None,
        },
    };
    Ok(planner::solve(domain, problem, &options)?)
}

/// Plans one problem against one domain; an unsolved problem is diagnosed by adding, from
/// other teachers' libraries, the roles ([`diagnosed_roles`]) this library lacks.
fn plan_run(
    taught: &[Taught],
    teacher: usize,
    problems: &[StudyProblem],
    index: usize,
    donors: &BTreeMap<String, usize>,
    config: &StudyConfig,
) -> Result<Planned, Error> {
    let t = &taught[teacher];
    let sp = &problems[index];
    let file = format!("problems/{}.pddl", sp.id);
    let started = Instant::now();
    // The planner refused the task: an `error` row, no plan.
    let refused = |explanation: String| Planned {
        teacher,
        problem: index,
        row: PlanRow {
            status: "error".into(),
            steps: 0,
            unreachable_goals: Vec::new(),
            explanation,
            needs: Vec::new(),
            expanded: 0,
            time_ms: started.elapsed().as_secs_f64() * 1e3,
        },
        plan: None,
    };
    let problem = match pddl::parse_problem_for_domain(&sp.text, &file, &t.domain) {
        Ok(p) => p,
        Err(e) => return Ok(refused(format!("the problem does not fit the domain: {e}"))),
    };
    let solution = match solve(&t.domain, &problem, config.plan_time_limit) {
        Ok(s) => s,
        Err(e) => return Ok(refused(e.to_string())),
    };
    let mut row = PlanRow {
        status: String::new(),
        steps: 0,
        unreachable_goals: Vec::new(),
        explanation: String::new(),
        needs: Vec::new(),
        expanded: solution.stats.expanded as u64,
        time_ms: 0.0,
    };
    let plan = match solution.status {
        Status::Solved(plan) => {
            // A plan the validator rejects is a planner bug: never execute it.
            match planner::validate::validate(&t.domain, &problem, &plan) {
                Ok(planner::validate::Validation::Valid { .. }) => {}
                Ok(invalid) => {
                    return Err(Error::PlanRejected {
                        teacher: t.profile.number,
                        problem: sp.id.clone(),
                        reason: format!("the planner's plan is {invalid}"),
                    })
                }
                Err(e) => {
                    return Err(Error::PlanRejected {
                        teacher: t.profile.number,
                        problem: sp.id.clone(),
                        reason: format!("cannot validate the plan: {e}"),
                    })
                }
            }
            row.status = "solved".into();
            row.steps = plan.steps.len();
            Some(plan)
        }
        Status::Unsolvable(explanation) => {
            row.status = "unsolvable".into();
            row.unreachable_goals = explanation.unreachable_goals();
            row.explanation = explanation.to_string();
            row.needs = diagnose_missing(taught, teacher, &sp.text, &file, donors, config)?;
            None
        }
        Status::LimitReached(limit) => {
            row.status = "limit".into();
            row.explanation = format!("stopped by the {limit} limit");
            None
        }
    };
    row.time_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(Planned {
        teacher,
        problem: index,
        row,
        plan,
    })
}

/// The smallest set of roles ([`diagnosed_roles`]) the teacher's library lacks whose skills
/// (as another teacher learned them) make the problem solvable: each role alone first, then
/// all together; in the kitting set then the roles it has for other part classes only, each
/// (`place[cube]`), then all together.
fn diagnose_missing(
    taught: &[Taught],
    teacher: usize,
    problem_text: &str,
    file: &str,
    donors: &BTreeMap<String, usize>,
    config: &StudyConfig,
) -> Result<Vec<String>, Error> {
    let t = &taught[teacher];
    let missing: Vec<String> = diagnosed_roles(&config.cell)
        .into_iter()
        .filter(|r| {
            !t.library
                .skills
                .iter()
                .any(|s| base_name_of(s).as_ref() == Some(r))
        })
        .filter(|r| donors.contains_key(r))
        .collect();
    let donated = |role: &str| -> Option<skill::Skill> {
        let donor = *donors.get(role)?;
        taught[donor]
            .library
            .skills
            .iter()
            .find(|s| base_name_of(s).as_deref() == Some(role))
            .cloned()
    };
    let mut candidates: Vec<Candidate> = missing
        .iter()
        .map(|r| Candidate {
            needs: vec![r.clone()],
            added: donated(r).into_iter().collect(),
            beside: Vec::new(),
        })
        .collect();
    if missing.len() > 1 {
        candidates.push(Candidate {
            needs: missing.clone(),
            added: missing.iter().filter_map(|r| donated(r)).collect(),
            beside: Vec::new(),
        });
    }
    // The kitting set: a role the library has for some part classes only, `place[cube]`,
    // with the first other teacher's skill of that role for that class.
    if StudySet::of(&config.cell) == StudySet::Kitting {
        let mut gaps: Vec<(String, skill::Skill)> = Vec::new();
        for role in diagnosed_roles(&config.cell) {
            for class in part_classes(&config.cell) {
                let covered = |s: &skill::Skill| {
                    base_name_of(s).as_ref() == Some(&role) && moves_class(s, &class)
                };
                if t.library.skills.iter().any(covered) {
                    continue;
                }
                if let Some(s) = taught
                    .iter()
                    .flat_map(|o| &o.library.skills)
                    .find(|s| covered(s))
                {
                    // Beside the library's own skill of that role, not merged into it (a
                    // merge may prune it as a duplicate up to the class).
                    let mut lent = s.clone();
                    lent.name = format!("{}_lent_{}", s.name, gaps.len() + 1);
                    gaps.push((format!("{role}[{class}]"), lent));
                }
            }
        }
        candidates.extend(gaps.iter().map(|(need, s)| Candidate {
            needs: vec![need.clone()],
            added: Vec::new(),
            beside: vec![s.clone()],
        }));
        if gaps.len() > 1 {
            let (needs, beside) = gaps.into_iter().unzip();
            candidates.push(Candidate {
                needs,
                added: Vec::new(),
                beside,
            });
        }
    }
    for Candidate {
        needs,
        added,
        beside,
    } in candidates
    {
        let mut library = t.library.clone();
        for skill in added {
            library.add(skill);
        }
        library.skills.extend(beside);
        let domain = skill::domain::domain_from_library_with(
            &library,
            &t.vocabulary,
            DOMAIN_NAME,
            domain_options(&config.cell),
        )?;
        let Ok(problem) = pddl::parse_problem_for_domain(problem_text, file, &domain) else {
            continue;
        };
        if let Ok(solution) = solve(&domain, &problem, config.plan_time_limit) {
            if matches!(solution.status, Status::Solved(_)) {
                return Ok(needs);
            }
        }
    }
    Ok(Vec::new())
}

/// Skills lent to a library to see whether they make a problem solvable, and the needs they
/// stand for.
struct Candidate {
    needs: Vec<String>,
    /// Added as a learned skill would be (merged or pruned against the library's own).
    added: Vec<skill::Skill>,
    /// Put beside the library's skills as they are.
    beside: Vec<skill::Skill>,
}

/// Runs the whole study; `progress` hears about every finished item of every phase.
pub fn run_study(
    config: &StudyConfig,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<StudyOutput, Error> {
    let cell = &config.cell;
    // Task programs park the arm out of the camera's view between skills: the cell's park
    // pose, unless the configuration chose one.
    let mut run = config.run.clone();
    if run.drl.park.is_none() {
        run.drl.park = Some(geom::posx_from_pose(&cell.config().robot.park.pose()));
    }
    let run = &run;
    let set = StudySet::of(cell);
    let all = set.teachers(cell)?;
    if config.teachers == 0 || config.teachers > all.len() {
        return Err(teachers_error(config.teachers, set));
    }
    let study_start = Instant::now();
    let mut timings = Timings::default();

    // Record.
    let profiles: Vec<TeacherProfile> = all
        .into_iter()
        .take(config.teachers)
        .map(|mut p| {
            p.seed = mix(&[config.seed, 1, p.seed]);
            p
        })
        .collect();
    let phase_start = Instant::now();
    let c = counter(Phase::Record, profiles.len(), progress);
    let recordings: Vec<sim::Recording> = profiles
        .par_iter()
        .map(|p| {
            let r = sim::record_teacher(cell, p);
            c.tick();
            r
        })
        .collect::<Result<_, _>>()?;
    timings.record_s = phase_start.elapsed().as_secs_f64();

    // Learn.
    let phase_start = Instant::now();
    let c = counter(Phase::Learn, profiles.len(), progress);
    let taught: Vec<Taught> = profiles
        .into_par_iter()
        .zip(recordings.into_par_iter())
        .map(|(p, r)| {
            let t = learn_teacher(p, r, config);
            c.tick();
            t
        })
        .collect::<Result<_, _>>()?;
    timings.learn_s = phase_start.elapsed().as_secs_f64();

    // Problems: each arrangement perceived as a scene; the paper's every ordered pair of the
    // teachers' arrangements, the kitting set's named problems.
    let phase_start = Instant::now();
    // (stem, arrangement, seed) of every scene, and the problems as scene indices.
    let mut wanted: Vec<(String, Arrangement, u64)> = Vec::new();
    let mut pairs: Vec<ProblemSpec> = Vec::new();
    match set {
        StudySet::Paper => {
            for t in &taught {
                let number = t.profile.number;
                wanted.push((
                    number.to_string(),
                    t.profile.final_arrangement.clone(),
                    mix(&[config.seed, 2, u64::from(number)]),
                ));
            }
            for (i, ti) in taught.iter().enumerate() {
                for (j, tj) in taught.iter().enumerate() {
                    if i == j {
                        continue;
                    }
                    let (a, b) = (ti.profile.number, tj.profile.number);
                    let key = [u64::from(a), u64::from(b)];
                    pairs.push(ProblemSpec {
                        id: format!("{a}_{b}"),
                        name: None,
                        init: i,
                        goal: j,
                        teachers: Some((a, b)),
                        seed_key: key,
                    });
                }
            }
        }
        StudySet::Kitting => {
            let mut scene_of = |stem: &str, arrangement: &Arrangement| -> usize {
                if let Some(i) = wanted.iter().position(|(_, a, _)| a == arrangement) {
                    return i;
                }
                let index = wanted.len() as u64;
                wanted.push((
                    stem.to_string(),
                    arrangement.clone(),
                    mix(&[config.seed, 2, 1000 + index]),
                ));
                wanted.len() - 1
            };
            for (index, p) in sim::kitting_problems(cell)?.into_iter().enumerate() {
                // Names read `GOAL from START`: each arrangement's scene is named after it.
                let (goal_name, start_name) = p
                    .name
                    .split_once(" from ")
                    .unwrap_or((p.name.as_str(), p.name.as_str()));
                let init = scene_of(start_name, &p.initial);
                let goal = scene_of(goal_name, &p.goal);
                let id = sensing::ids::safe_identifier(&p.name.replace(' ', "_"));
                pairs.push(ProblemSpec {
                    id,
                    name: Some(p.name),
                    init,
                    goal,
                    teachers: None,
                    seed_key: [1000, index as u64],
                });
            }
        }
    }
    let c = counter(Phase::Problems, wanted.len(), progress);
    let scenes: Vec<PerceivedScene> = wanted
        .into_par_iter()
        .map(|(stem, arrangement, seed)| {
            let s = perceive_arrangement(cell, &arrangement, seed, &config.run).map(
                |(snapshot, text)| PerceivedScene {
                    stem,
                    arrangement,
                    snapshot,
                    text,
                },
            );
            c.tick();
            s
        })
        .collect::<Result<_, _>>()?;
    let vocabulary = taught
        .first()
        .map_or_else(Vocabulary::table3, |t| t.vocabulary.clone());
    let snapshots: Vec<&Snapshot> = scenes.iter().map(|s| &s.snapshot).collect();
    let reference = reference_domain(&vocabulary, &snapshots)?;
    let mut problems = Vec::new();
    for ProblemSpec {
        id,
        name,
        init,
        goal,
        teachers,
        seed_key,
    } in pairs
    {
        let built = skill::problem_from_scenes(
            &scenes[init].snapshot,
            &scenes[goal].snapshot,
            &config.problem.goal_predicates,
            &reference,
            &vocabulary,
            &format!("problem_{id}"),
            skill::ProblemOptions::default(),
        )?;
        let problem = &built.problem;
        problems.push(StudyProblem {
            text: built.to_pddl(),
            goal_atoms: problem
                .goal
                .iter()
                .map(std::string::ToString::to_string)
                .collect(),
            id,
            name,
            init,
            goal,
            teachers,
            seed_key,
        });
    }
    if let Some(limit) = config.problems_limit {
        problems.truncate(limit);
    }
    timings.problems_s = phase_start.elapsed().as_secs_f64();

    // Plan: every problem against every domain.
    let phase_start = Instant::now();
    let mut donors: BTreeMap<String, usize> = BTreeMap::new();
    for (index, t) in taught.iter().enumerate() {
        for s in &t.library.skills {
            if let Some(role) = base_name_of(s) {
                donors.entry(role).or_insert(index);
            }
        }
    }
    let pairs: Vec<(usize, usize)> = (0..taught.len())
        .flat_map(|t| (0..problems.len()).map(move |p| (t, p)))
        .collect();
    let c = counter(Phase::Plan, pairs.len(), progress);
    let planned: Vec<Planned> = pairs
        .par_iter()
        .map(|&(t, p)| {
            let r = plan_run(&taught, t, &problems, p, &donors, config);
            c.tick();
            r
        })
        .collect::<Result<_, _>>()?;
    timings.plan_s = phase_start.elapsed().as_secs_f64();

    // Execute every plan.
    let phase_start = Instant::now();
    let to_run: Vec<(&Planned, &Plan)> = planned
        .iter()
        .filter_map(|p| p.plan.as_ref().map(|plan| (p, plan)))
        .collect();
    let c = counter(Phase::Execute, to_run.len(), progress);
    let executions: Vec<crate::run::Execution> = to_run
        .par_iter()
        .map(|&(p, plan)| {
            let t = &taught[p.teacher];
            let sp = &problems[p.problem];
            let seed = mix(&[
                config.seed,
                3,
                u64::from(t.profile.number),
                sp.seed_key[0],
                sp.seed_key[1],
            ]);
            let options = RunOptions {
                program_stem: program_stem(run.target, &sp.id),
                ..run.clone()
            };
            let e = execute_plan(
                cell,
                &scenes[sp.init].arrangement,
                seed,
                &t.library,
                plan,
                &sp.goal_atoms,
                &options,
            );
            c.tick();
            e
        })
        .collect::<Result<_, _>>()?;
    timings.execute_s = phase_start.elapsed().as_secs_f64();
    timings.total_s = study_start.elapsed().as_secs_f64();

    assemble(
        config, &taught, &scenes, &problems, planned, executions, timings,
    )
}

/// An executed run's folder (`semskill study --runs`, read by `semskill export mcap`): the
/// camera frames it perceived as a recording, `run.json` (teacher, problem, outcome, each
/// step's start time), and its problem, plan and program beside them.
#[allow(clippy::too_many_arguments)]
fn run_files(
    files: &mut Vec<(PathBuf, Vec<u8>)>,
    dir: &std::path::Path,
    teacher: u32,
    problem: &StudyProblem,
    plan: &Plan,
    e: &crate::run::Execution,
    header: &sensing::Header,
    frames: &[sensing::Frame],
) -> Result<(), Error> {
    let failed = |e: std::io::Error| Error::RunRecording {
        teacher,
        problem: problem.id.clone(),
        message: e.to_string(),
    };
    let mut writer = sensing::RecordingWriter::new(Vec::new(), header).map_err(failed)?;
    for frame in frames {
        writer.write_frame(frame).map_err(failed)?;
    }
    let recording = writer.finish().map_err(failed)?;
    files.push((dir.join("recording.jsonl"), recording));
    let outcome = match &e.outcome {
        Outcome::Reached => "reached".to_string(),
        Outcome::Failed(f) => f.message.clone(),
    };
    let steps: Vec<serde_json::Value> = e
        .step_starts
        .iter()
        .map(|(t, action)| serde_json::json!({"t": t, "action": action}))
        .collect();
    let mut run = serde_json::json!({
        "format": "semskill-run", "version": 1, "teacher": teacher, "problem": problem.id,
        "reached": e.reached(), "outcome": outcome, "steps": steps,
    });
    if let (Some(name), Some(fields)) = (&problem.name, run.as_object_mut()) {
        fields.insert("name".into(), serde_json::Value::String(name.clone()));
    }
    files.push((dir.join("run.json"), format!("{run:#}\n").into_bytes()));
    files.push((dir.join("problem.pddl"), problem.text.clone().into_bytes()));
    files.push((
        dir.join("plan.plan"),
        planner::plan::format_plan(plan).into_bytes(),
    ));
    for file in &e.code.files {
        files.push((
            dir.join(format!("program.{}", file.extension)),
            file.text.clone().into_bytes(),
        ));
    }
    Ok(())
}

/// The report and the files, from everything the phases produced.
fn assemble(
    config: &StudyConfig,
    taught: &[Taught],
    scenes: &[PerceivedScene],
    problems: &[StudyProblem],
    planned: Vec<Planned>,
    executions: Vec<crate::run::Execution>,
    timings: Timings,
) -> Result<StudyOutput, Error> {
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let cell = &config.cell;
    for t in taught {
        let dir = PathBuf::from("teachers").join(t.profile.number.to_string());
        files.push((
            dir.join("recording.jsonl"),
            t.recording.to_jsonl()?.into_bytes(),
        ));
        files.push((dir.join("domain.pddl"), t.domain_text.clone().into_bytes()));
        for file in &t.code.files {
            files.push((
                dir.join(format!("skills.{}", file.extension)),
                file.text.clone().into_bytes(),
            ));
        }
        // Like `semskill learn`'s: the library records the [drl] its skills.drl was made with,
        // so `semskill program` on a study library drives the same wiring.
        let mut library = t.library.clone();
        library.drl = Some(crate::robot_config::record_of(&config.run.drl)?);
        if config.run.target != robotcode::Target::Drl {
            library.target = Some(config.run.target.name().to_string());
        }
        files.push((
            dir.join("skills.json"),
            library.to_json_string()?.into_bytes(),
        ));
    }
    for scene in scenes {
        files.push((
            PathBuf::from("scenes").join(format!("{}.jsonl", scene.stem)),
            scene.text.clone().into_bytes(),
        ));
    }
    for p in problems {
        files.push((
            PathBuf::from("problems").join(format!("{}.pddl", p.id)),
            p.text.clone().into_bytes(),
        ));
    }

    let mut runs = Vec::with_capacity(planned.len());
    let mut executions = executions.into_iter();
    for p in planned {
        let t = &taught[p.teacher];
        let sp = &problems[p.problem];
        let dir = t.profile.number.to_string();
        let execution = match &p.plan {
            None => None,
            Some(plan) => {
                let e = executions.next().ok_or_else(|| Error::ExecutionMissing {
                    teacher: t.profile.number,
                    problem: sp.id.clone(),
                })?;
                files.push((
                    PathBuf::from("plans")
                        .join(&dir)
                        .join(format!("{}.plan", sp.id)),
                    planner::plan::format_plan(plan).into_bytes(),
                ));
                for file in &e.code.files {
                    files.push((
                        PathBuf::from("programs").join(&dir).join(format!(
                            "{}.{}",
                            program_stem(config.run.target, &sp.id),
                            file.extension
                        )),
                        file.text.clone().into_bytes(),
                    ));
                }
                if let Some((header, frames)) = &e.recording {
                    run_files(
                        &mut files,
                        &PathBuf::from("runs").join(&dir).join(&sp.id),
                        t.profile.number,
                        sp,
                        plan,
                        &e,
                        header,
                        frames,
                    )?;
                }
                let goal = &scenes[sp.goal].arrangement;
                Some(ExecutionRow {
                    truth_reached: e.true_arrangement.as_ref() == Some(goal),
                    reached: e.reached(),
                    steps_run: e.steps_run,
                    sim_time_s: e.sim_time_s,
                    failure: match e.outcome {
                        Outcome::Reached => None,
                        Outcome::Failed(f) => Some(f),
                    },
                })
            }
        };
        runs.push(RunRow {
            teacher: t.profile.number,
            problem: sp.id.clone(),
            plan: p.row,
            execution,
        });
    }

    // What the cell's objects are called in messages: `cube` (the paper's first object's
    // class), `part` (kitting: parts of several classes).
    let set = StudySet::of(cell);
    let noun = match set {
        StudySet::Paper => cell
            .config()
            .objects
            .first()
            .map_or_else(|| "object".to_string(), |o| o.class.clone()),
        StudySet::Kitting => "part".to_string(),
    };
    let mut teachers = Vec::with_capacity(taught.len());
    for t in taught {
        let mine: Vec<&RunRow> = runs
            .iter()
            .filter(|r| r.teacher == t.profile.number)
            .collect();
        let mut by_needs: BTreeMap<Vec<String>, Vec<String>> = BTreeMap::new();
        for r in mine.iter().filter(|r| !r.plan.needs.is_empty()) {
            by_needs
                .entry(r.plan.needs.clone())
                .or_default()
                .push(r.problem.clone());
        }
        teachers.push(TeacherRow {
            teacher: t.profile.number,
            demonstrated: demonstrated(&t.recording.skills),
            demo_time_s: t.recording.demo_time_s,
            frames: t.recording.frames.len(),
            arrangement: cell.describe(&t.profile.final_arrangement),
            skills: t
                .library
                .skills
                .iter()
                .map(|s| LearnedSkillRow {
                    name: s.name.clone(),
                    kind: kind_name(s.kind).to_string(),
                    parameters: s.parameters.len(),
                    waypoints: s.waypoints.len(),
                })
                .collect(),
            pruned: t.pruned,
            by_class: t.by_class.clone(),
            warnings: t.warnings.clone(),
            problems: mine.len(),
            planned: mine.iter().filter(|r| r.plan.status == "solved").count(),
            executed: mine
                .iter()
                .filter(|r| r.execution.as_ref().is_some_and(|e| e.reached))
                .count(),
            missing_skills: by_needs
                .into_iter()
                .map(|(kinds, problems)| MissingSkills {
                    message: missing_message(problems.len(), &kinds, &noun),
                    kinds,
                    problems,
                })
                .collect(),
        });
    }

    let total = runs.len();
    let planned_count = runs.iter().filter(|r| r.plan.status == "solved").count();
    let executed = runs
        .iter()
        .filter(|r| r.execution.as_ref().is_some_and(|e| e.reached))
        .count();
    let lost_to_missing_skills = runs.iter().filter(|r| !r.plan.needs.is_empty()).count();
    let totals = Totals {
        runs: total,
        planned: planned_count,
        planned_rate: rate(planned_count, total),
        executed,
        executed_rate: rate(executed, total),
        lost_to_missing_skills,
        lost_otherwise: total - planned_count - lost_to_missing_skills,
        execution_failures: planned_count - executed,
        verdicts_contradicted_by_truth: runs
            .iter()
            .filter_map(|r| r.execution.as_ref())
            .filter(|e| e.reached != e.truth_reached)
            .count(),
    };
    let report = Report {
        format: FORMAT.to_string(),
        version: VERSION,
        seed: config.seed,
        teachers,
        problems: problems
            .iter()
            .map(|p| ProblemRow {
                id: p.id.clone(),
                name: p.name.clone(),
                init_teacher: p.teachers.map(|t| t.0),
                goal_teacher: p.teachers.map(|t| t.1),
                init: cell.describe(&scenes[p.init].arrangement),
                goal: cell.describe(&scenes[p.goal].arrangement),
                goal_atoms: p.goal_atoms.clone(),
            })
            .collect(),
        runs,
        totals,
        // The paper's figures compare with the paper's study only.
        paper: (set == StudySet::Paper).then(|| PaperRow {
            runs: PAPER_RUNS,
            planned: PAPER_SOLVED,
            planned_rate: rate(PAPER_SOLVED, PAPER_RUNS),
            note: "(7 domains 100 %, domain #1 48 %: its volunteer never demonstrated unstack)"
                .to_string(),
        }),
        timings,
    };
    files.push((PathBuf::from("report.json"), report.to_json().into_bytes()));
    files.push((PathBuf::from("report.txt"), report.to_table().into_bytes()));
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(StudyOutput { report, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_refuses_a_teacher_count_out_of_range_and_a_gripper_the_code_cannot_drive() {
        let config = StudyConfig::default();
        assert!(config.validate("paper").is_ok());
        for teachers in [0, 9] {
            let bad = StudyConfig {
                teachers,
                ..config.clone()
            };
            let e = bad.validate("paper").expect_err("out of range");
            assert_eq!(
                e.to_string(),
                format!("--teachers: {teachers} is not in 1..=8 (the study has eight teachers)")
            );
        }
        let mut miswired = config.clone();
        miswired.run.drl.gripper.output += 1;
        let e = miswired.validate("cell.toml").expect_err("miswired");
        assert!(matches!(e, Error::StudyWiring { .. }), "{e:?}");
        let text = e.to_string();
        assert!(
            text.starts_with("cell.toml: field gripper.wiring: the cell's valve is monostable"),
            "{text}"
        );
    }
}
