//! Virtual kinaesthetic teaching: the simulated cell driven by a person (the studio's teach
//! page), every camera frame appended to a `semskill-demo` v1 recording as it happens, and the
//! skills learned at each stop by the same reader, learner and library as `semskill learn`.
//!
//! The session writes through `impl Write` (flushed after every frame: nothing recorded is lost
//! when the page or the server goes away) and reads every line it writes back through the
//! recording reader into one live [`skill::FrameLearner`], so that learning sees exactly the
//! bytes on disk: the library it shows is byte-identical to what `semskill learn` writes from
//! that recording. At a stop only the new demonstration is lifted (each demonstration's skill
//! is learned once and kept): the network and the segmenter have run frame by frame already.

use crate::error::Error;
use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use robotcode::{RobotConfig, Target};
use semnet::{NetworkConfig, Snapshot, Vocabulary};
use sensing::{Event, RecordingReader};
use serde::Serialize;
use sim::{Arrangement, Cell, Teleop};
use skill::{Added, Demonstration, FrameLearner, Library, SegmentOptions, Skill};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::io::{BufReader, Read, Write};
use std::sync::{Arc, Mutex, PoisonError};

/// How a session learns and where it records.
#[derive(Debug, Clone)]
pub struct TeachOptions {
    pub network: NetworkConfig,
    /// The robot language of the skills' module (`semskill learn --target`).
    pub target: Target,
    /// That language's configuration (`[target.NAME]`, or `[drl]` for DRL).
    pub robot: RobotConfig,
    /// The PDDL domain's name (`semskill learn --domain-name`).
    pub domain_name: String,
    /// The recording's name as `semskill learn` would be given it (errors and skills.json
    /// name it so).
    pub recording: String,
    /// Seeds the camera's per-frame noise.
    pub seed: u64,
    /// First lines of the demonstrations whose skills were deleted in an earlier session
    /// ([`TeachSession::deleted`]): they stay deleted when the recording is continued.
    pub deleted: Vec<usize>,
}

impl TeachOptions {
    pub fn new(recording: &str) -> TeachOptions {
        TeachOptions {
            network: NetworkConfig::default(),
            target: Target::Drl,
            robot: RobotConfig::default(),
            domain_name: "semskill".to_string(),
            recording: recording.to_string(),
            seed: 1,
            deleted: Vec::new(),
        }
    }
}

/// One learned skill as the teach page shows it: each part cut from the written files or
/// computed by the learner's own functions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkillView {
    pub name: String,
    pub kind: String,
    /// The `(:action …)` of domain.pddl.
    pub action: String,
    /// Lifted add and delete lists, `(pred ?a ?b)`.
    pub add: Vec<String>,
    pub delete: Vec<String>,
    pub precondition: Vec<String>,
    /// Π⁺, Π⁻, Π⁼ of the demonstration, ground triplets `(pred a b)`.
    pub added: Vec<String>,
    pub deleted: Vec<String>,
    pub invariant: Vec<String>,
    pub nodes_of_interest: Vec<String>,
    /// The decision tree's branch and the frame it chose.
    pub branch: String,
    pub frame_parameter: Option<String>,
    pub frame_at: Option<String>,
    /// The skill's block of the module in the target language (DRL's `def`, URScript's `def`,
    /// RAPID's `PROC`, KRL's `DEF`), with its comment line.
    pub code: String,
    pub first_line: usize,
    pub last_line: usize,
}

/// What the library holds now.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Learned {
    /// The robot language of the skills' code (`drl`, `urscript`, `rapid`, `krl`).
    pub target: String,
    pub skills: Vec<SkillView>,
    /// Demonstrations pruned as duplicates: `lines A-B: same as NAME`.
    pub pruned: Vec<String>,
    /// Warnings `semskill learn` would print (a recording ending inside a skill).
    pub warnings: Vec<String>,
    /// None while no skill is learned.
    #[serde(skip)]
    pub files: Option<crate::LibraryFiles>,
}

/// An object as the cell view draws it (ground truth: drawing only, never learning).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectView {
    pub id: String,
    pub class: String,
    pub p: [f64; 3],
    pub q: [f64; 4],
    pub size_m: [f64; 3],
}

/// The session's state for the page.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeachState {
    pub recording: String,
    pub time_s: f64,
    /// Frame lines in the recording (the header is line 1).
    pub lines: usize,
    pub in_skill: bool,
    pub gripper_p: [f64; 3],
    pub gripper_q: [f64; 4],
    pub gripper_yaw_rad: f64,
    pub gripper_closed: bool,
    pub held: Option<String>,
    pub objects: Vec<ObjectView>,
    /// The live semantic network: `(pred from to)`, sorted.
    pub triplets: Vec<String>,
    /// Node frames of the live network: (node, p, q).
    pub nodes: Vec<(String, [f64; 3], [f64; 4])>,
}

/// A teach session over one recording.
pub struct TeachSession<W: Write> {
    options: TeachOptions,
    teleop: Teleop,
    out: W,
    /// The recording's bytes so far (what the file holds).
    text: Vec<u8>,
    lines: usize,
    in_skill: bool,
    /// The recording reader and the learner, fed each line as it is written.
    live: LiveLearner,
    /// First lines of the demonstrations whose skills the teacher deleted.
    deleted: BTreeSet<usize>,
    /// First lines of the kept skills, oldest first (for undo).
    kept: Vec<(usize, String)>,
    learned: Learned,
}

impl<W: Write> std::fmt::Debug for TeachSession<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TeachSession")
            .field("recording", &self.options.recording)
            .field("lines", &self.lines)
            .finish_non_exhaustive()
    }
}

/// Bytes appended by the session and read once by the live recording reader.
#[derive(Debug, Clone, Default)]
struct Pending(Arc<Mutex<VecDeque<u8>>>);

impl Pending {
    fn push(&self, bytes: &[u8]) {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .extend(bytes);
    }
}

impl Read for Pending {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let mut queue = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        let n = queue.len().min(out.len());
        for (slot, byte) in out.iter_mut().zip(queue.drain(..n)) {
            *slot = byte;
        }
        Ok(n)
    }
}

/// The recording as `semskill learn` reads it, one line at a time as the session writes it:
/// the reader's checks and line numbers, the learner's network and segmenter, and the skill of
/// each demonstration learned once (by its first line).
struct LiveLearner {
    pending: Pending,
    reader: RecordingReader<BufReader<Pending>>,
    learner: FrameLearner,
    skills: BTreeMap<usize, Skill>,
    /// The first error the reader or the learner gave: every later learning reports it, as
    /// `semskill learn` would over the same bytes.
    broken: Option<String>,
}

impl LiveLearner {
    /// A reader that has read `header_line` (and nothing after it).
    fn open(name: &str, header_line: &[u8], network: &NetworkConfig) -> Result<LiveLearner, Error> {
        let pending = Pending::default();
        pending.push(header_line);
        let reader = RecordingReader::from_reader(name, BufReader::new(pending.clone()))
            .map_err(Error::Recording)?;
        let options = SegmentOptions {
            split_non_atomic: true,
        };
        let learner = FrameLearner::new(name, reader.header(), network, options);
        Ok(LiveLearner {
            pending,
            reader,
            learner,
            skills: BTreeMap::new(),
            broken: None,
        })
    }

    /// Feeds `bytes` (complete lines) and reads `frames` frames from them (never more: the
    /// reader must not meet the end of what was written so far).
    fn feed(&mut self, bytes: &[u8], frames: usize) {
        self.pending.push(bytes);
        for _ in 0..frames {
            if self.broken.is_some() {
                break;
            }
            match self.reader.next() {
                Some(Ok(located)) => {
                    if let Err(e) = self.learner.push(located.line, &located.frame) {
                        self.broken = Some(Error::from(e).to_string());
                    }
                }
                Some(Err(e)) => self.broken = Some(e.to_string()),
                None => {
                    self.broken = Some("internal: the live reader ended early".to_string());
                }
            }
        }
    }

    fn check(&self) -> Result<(), Error> {
        match &self.broken {
            Some(message) => Err(Error::Teach(message.clone())),
            None => Ok(()),
        }
    }

    /// The demonstrations not deleted and their skills, each learned once.
    fn kept(
        &mut self,
        deleted: &BTreeSet<usize>,
    ) -> Result<(Vec<Demonstration>, Vec<Skill>, Vocabulary), Error> {
        self.check()?;
        let vocabulary = self.learner.vocabulary();
        let mut demos = Vec::new();
        let mut skills = Vec::new();
        for demo in self.learner.demonstrations() {
            let line = demo.source.first_line;
            if deleted.contains(&line) {
                continue;
            }
            let skill = match self.skills.get(&line) {
                Some(skill) => skill.clone(),
                None => {
                    let skill = skill::learn_skill(demo, &vocabulary)?;
                    self.skills.insert(line, skill.clone());
                    skill
                }
            };
            demos.push(demo.clone());
            skills.push(skill);
        }
        Ok((demos, skills, vocabulary))
    }
}

/// Complete non-blank lines of `text` (the header's included).
fn content_lines(text: &[u8]) -> usize {
    text.split(|&b| b == b'\n')
        .filter(|l| !l.iter().all(|b| matches!(b, b' ' | b'\t' | b'\r')))
        .count()
}

/// A gap of simulated time between a continued recording's last frame and the new ones (the
/// teacher came back).
const CONTINUE_GAP_S: f64 = 1.0;
/// Simulated time the scene settles in view before the stop frame, as the virtual teachers
/// hold it: a cube just released falls and comes to rest, the network's filter (8 frames) and
/// dwell (0.1 s) catch up, so the stop frame's network (G_{k+λ}) shows the settled result. The
/// simulator only advances when asked, so without it a stop pressed right after a release
/// would see the cube in mid-air. It costs the computing of these frames, not their time.
pub const SETTLE_BEFORE_STOP_S: f64 = 1.0;
const SETTLE_AFTER_GRIPPER_S: f64 = 0.4;

fn refused(message: impl Into<String>) -> Error {
    Error::Teach(message.into())
}

impl<W: Write> TeachSession<W> {
    /// Opens a session in `cell`: `existing` is what the recording file holds already (empty
    /// for a new one: the header is written), `out` appends to it. A recording made in another
    /// cell, or that does not read, is refused with its line and field.
    pub fn open(
        cell: &Cell,
        options: TeachOptions,
        existing: &[u8],
        mut out: W,
    ) -> Result<TeachSession<W>, Error> {
        let header = cell.header();
        let mut text = existing.to_vec();
        let mut lines = 1;
        let mut in_skill = false;
        let mut offset = 0.0;
        let live = if existing.is_empty() {
            let line = sensing::writer::header_to_line(&header);
            text = format!("{line}\n").into_bytes();
            out.write_all(&text)
                .and_then(|()| out.flush())
                .map_err(|e| io_error(&options.recording, &e))?;
            LiveLearner::open(&options.recording, &text, &options.network)?
        } else {
            // The whole file is checked first, so that a bad one is refused at open.
            let mut reader = RecordingReader::from_reader(&options.recording, existing)
                .map_err(Error::Recording)?;
            if reader.header() != &header {
                return Err(refused(format!(
                    "{}:1: header: the recording was made in another cell (its gripper, spots or classes differ from {}); continue it in that cell (--cell) or teach into a new folder",
                    options.recording,
                    cell.config().name
                )));
            }
            let mut last = None;
            let mut frames = 0;
            for item in reader.by_ref() {
                let located = item.map_err(Error::Recording)?;
                lines = located.line;
                frames += 1;
                last = Some(located.frame);
            }
            in_skill = reader.unterminated_skill().is_some();
            if !existing.ends_with(b"\n") {
                text.push(b'\n');
                out.write_all(b"\n")
                    .and_then(|()| out.flush())
                    .map_err(|e| io_error(&options.recording, &e))?;
            }
            offset = last.map_or(0.0, |f| f.t + CONTINUE_GAP_S);
            // The header line, then the frames through the live reader and learner.
            let header_end = text
                .iter()
                .position(|&b| b == b'\n')
                .map_or(text.len(), |i| i + 1);
            let mut live =
                LiveLearner::open(&options.recording, &text[..header_end], &options.network)?;
            debug_assert_eq!(content_lines(&text[header_end..]), frames);
            live.feed(&text[header_end..], frames);
            live.check()?;
            live
        };
        let teleop = Teleop::new(cell, options.seed, &cell.initial_arrangement(), offset)
            .map_err(Error::Sim)?;
        let deleted = options.deleted.iter().copied().collect();
        let mut session = TeachSession {
            options,
            teleop,
            out,
            text,
            lines,
            in_skill,
            live,
            deleted,
            kept: Vec::new(),
            learned: Learned::default(),
        };
        // The first frame of the (continued) session: the cell as it is now.
        session.teleop.hold(0.1);
        session.record()?;
        session.relearn()?;
        Ok(session)
    }

    /// The recording's bytes so far.
    pub fn recording_text(&self) -> &[u8] {
        &self.text
    }

    pub fn learned(&self) -> &Learned {
        &self.learned
    }

    pub fn in_skill(&self) -> bool {
        self.in_skill
    }

    /// First lines of the demonstrations whose skills the teacher deleted, sorted (to be
    /// kept beside the recording and given back through [`TeachOptions::deleted`]).
    pub fn deleted(&self) -> Vec<usize> {
        self.deleted.iter().copied().collect()
    }

    /// The live semantic network (what the network believes now).
    pub fn snapshot(&self) -> Snapshot {
        self.live.learner.network().snapshot()
    }

    /// Jogs the gripper by (dx, dy, dz) metres in the world and turns it by `dyaw` radians
    /// about the vertical.
    pub fn jog(&mut self, dx: f64, dy: f64, dz: f64, dyaw: f64) -> Result<(), Error> {
        if ![dx, dy, dz, dyaw].iter().all(|v| v.is_finite()) {
            return Err(refused("a jog needs finite numbers"));
        }
        let here = self.teleop.world().world_from_tcp();
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), dyaw);
        let to = Pose::from_parts(
            Translation3::from(here.translation.vector + Vector3::new(dx, dy, dz)),
            turn * here.rotation,
        );
        self.move_to(&to)
    }

    /// Moves the gripper to the cell's park pose (out of the camera's view of the spots), up
    /// first, clear of the stacks.
    pub fn park(&mut self) -> Result<(), Error> {
        let park = self.teleop.world().cell().config().robot.park.pose();
        self.go_to(&park)
    }

    /// Moves the gripper to the cell's home pose, up first.
    pub fn home(&mut self) -> Result<(), Error> {
        let home = self.teleop.world().cell().config().robot.home.pose();
        self.go_to(&home)
    }

    fn go_to(&mut self, to: &Pose) -> Result<(), Error> {
        let here = self.teleop.world().world_from_tcp();
        let high = to.translation.z.max(here.translation.z);
        let up = Pose::from_parts(
            Translation3::new(here.translation.x, here.translation.y, high),
            here.rotation,
        );
        let across = Pose::from_parts(
            Translation3::new(to.translation.x, to.translation.y, high),
            to.rotation,
        );
        for pose in [up, across, *to] {
            self.move_to(&pose)?;
        }
        Ok(())
    }

    fn move_to(&mut self, to: &Pose) -> Result<(), Error> {
        let moved = self.teleop.move_to(to).map_err(Error::Sim);
        // Frames taken before a refusal are recorded all the same: they happened.
        self.record()?;
        moved
    }

    /// The start button: a skill begins.
    pub fn start(&mut self) -> Result<(), Error> {
        if self.in_skill {
            return Err(refused(
                "start: a skill is already being demonstrated; press stop first",
            ));
        }
        self.teleop.press(Event::Start);
        self.in_skill = true;
        self.record()
    }

    /// The stop button: the scene settles in view, the skill ends and is learned at once.
    /// Returns the name it was learned as (None: pruned as a duplicate, or not a skill).
    pub fn stop(&mut self) -> Result<Option<String>, Error> {
        if !self.in_skill {
            return Err(refused(
                "stop: no skill is being demonstrated; press start first",
            ));
        }
        self.teleop.hold(SETTLE_BEFORE_STOP_S);
        self.teleop.press(Event::Stop);
        self.in_skill = false;
        self.record()?;
        let before: BTreeSet<String> = self.kept.iter().map(|(_, n)| n.clone()).collect();
        self.relearn()?;
        Ok(self
            .kept
            .iter()
            .map(|(_, n)| n.clone())
            .find(|n| !before.contains(n)))
    }

    /// The gripper button: closes (grasping what is between the fingers) or opens.
    pub fn toggle_gripper(&mut self) -> Result<Option<String>, Error> {
        let grasped = if self.teleop.world().gripper_closed() {
            self.teleop.open_gripper();
            None
        } else {
            self.teleop.close_gripper()
        };
        self.teleop.hold(SETTLE_AFTER_GRIPPER_S);
        self.record()?;
        Ok(grasped)
    }

    /// The waypoint button (inside a skill only, as the recording format requires).
    pub fn waypoint(&mut self) -> Result<(), Error> {
        if !self.in_skill {
            return Err(refused("waypoint: only inside a skill (press start first)"));
        }
        self.teleop.press(Event::Waypoint);
        self.record()
    }

    /// The teacher sets the cubes by hand (outside a skill), recorded as the camera sees it.
    pub fn rearrange(&mut self, arrangement: &Arrangement) -> Result<(), Error> {
        if self.in_skill {
            return Err(refused(
                "rearranging by hand inside a skill would teach the hand's move: press stop first",
            ));
        }
        let done = self.teleop.rearrange(arrangement).map_err(Error::Sim);
        self.record()?;
        done
    }

    /// Puts one object back where the cell's initial arrangement has it (the others stay,
    /// unless that place is taken: then the whole initial arrangement is restored).
    pub fn reset_object(&mut self, object: &str) -> Result<(), Error> {
        let cell = self.teleop.world().cell().clone();
        let initial = cell.initial_arrangement();
        if cell.object(object).is_none() {
            return Err(refused(format!("reset: no object `{object}` in the cell")));
        }
        let target = match self.teleop.world().arrangement() {
            Ok(now) => {
                let mut placements: Vec<_> = now
                    .placements
                    .into_iter()
                    .filter(|p| p.object != object)
                    .collect();
                if let Some(home) = initial.placements.iter().find(|p| p.object == object) {
                    placements.push(home.clone());
                }
                let candidate = Arrangement::new(placements);
                if cell.check_arrangement(&candidate).is_ok() {
                    candidate
                } else {
                    initial
                }
            }
            Err(_) => initial,
        };
        self.rearrange(&target)
    }

    /// Deletes a learned skill (its demonstration stays in the recording).
    pub fn delete(&mut self, name: &str) -> Result<(), Error> {
        let Some(first_line) = self
            .kept
            .iter()
            .find(|(_, n)| n == name)
            .map(|(line, _)| *line)
        else {
            return Err(refused(format!("delete: no skill `{name}`")));
        };
        self.deleted.insert(first_line);
        self.relearn()
    }

    /// Deletes the skill learned last; returns its name.
    pub fn undo(&mut self) -> Result<String, Error> {
        let Some((line, name)) = self.kept.iter().max_by_key(|(line, _)| *line).cloned() else {
            return Err(refused("undo: no skill to undo"));
        };
        self.deleted.insert(line);
        self.relearn()?;
        Ok(name)
    }

    /// The cell as it is now, as an arrangement (ground truth: what a person sees); refused
    /// while an object is held or off the spots.
    pub fn arrangement(&self) -> Result<Arrangement, Error> {
        self.teleop.world().arrangement().map_err(Error::Sim)
    }

    /// The state the page draws.
    pub fn state(&self) -> TeachState {
        let world = self.teleop.world();
        let cell = world.cell();
        let tcp = world.world_from_tcp();
        let (gripper_p, gripper_q) = geom::pq_from_pose(&tcp);
        let x = tcp.rotation * Vector3::x();
        let snapshot: Snapshot = self.snapshot();
        let mut triplets: Vec<String> = snapshot.triplets.iter().map(triplet_text).collect();
        triplets.sort();
        TeachState {
            recording: self.options.recording.clone(),
            time_s: self.teleop.time_s(),
            lines: self.lines,
            in_skill: self.in_skill,
            gripper_p,
            gripper_q,
            gripper_yaw_rad: x.y.atan2(x.x),
            gripper_closed: world.gripper_closed(),
            held: world.held_object().map(str::to_string),
            objects: world
                .object_poses()
                .into_iter()
                .map(|(id, class, pose)| {
                    let (p, q) = geom::pq_from_pose(&pose);
                    ObjectView {
                        size_m: cell.object_size(&id).unwrap_or([0.0; 3]),
                        id,
                        class,
                        p,
                        q,
                    }
                })
                .collect(),
            triplets,
            nodes: snapshot
                .nodes
                .iter()
                .map(|(id, node)| {
                    let (p, q) = geom::pq_from_pose(&node.world_from_node);
                    (id.clone(), p, q)
                })
                .collect(),
        }
    }

    /// Appends the frames taken since the last call to the recording, flushed.
    fn record(&mut self) -> Result<(), Error> {
        let frames = self.teleop.take_frames();
        if frames.is_empty() {
            return Ok(());
        }
        let mut chunk = String::new();
        for frame in &frames {
            chunk.push_str(&sensing::writer::frame_to_line(frame));
            chunk.push('\n');
        }
        self.out
            .write_all(chunk.as_bytes())
            .and_then(|()| self.out.flush())
            .map_err(|e| io_error(&self.options.recording, &e))?;
        self.text.extend_from_slice(chunk.as_bytes());
        // What was written, read back as `semskill learn` reads it.
        self.live.feed(chunk.as_bytes(), frames.len());
        self.lines += frames.len();
        Ok(())
    }

    /// The library of the recording's demonstrations so far, as `semskill learn` makes it,
    /// without the skills the teacher deleted: the demonstrations are the live learner's, each
    /// one's skill lifted once.
    fn relearn(&mut self) -> Result<(), Error> {
        let (demos, skills, vocabulary) = self.live.kept(&self.deleted)?;
        let warnings = self.live.learner.warnings();
        let (learned, kept) = library_of_skills(&demos, skills, &vocabulary, &self.options)?;
        self.kept = kept;
        self.learned = Learned {
            warnings,
            ..learned
        };
        Ok(())
    }
}

fn io_error(recording: &str, error: &std::io::Error) -> Error {
    Error::Teach(format!("{recording}: cannot write: {error}"))
}

/// `(pred a)` for a unary triplet (its `to` is its `from`), `(pred a b)` otherwise.
fn triplet_text(t: &semnet::Triplet) -> String {
    if t.to == t.from {
        format!("({} {})", t.predicate, t.from)
    } else {
        format!("({} {} {})", t.predicate, t.from, t.to)
    }
}

fn atom_text(a: &skill::LiftedAtom) -> String {
    let mut text = format!("({}", a.predicate);
    for arg in &a.args {
        text.push_str(" ?");
        text.push_str(arg);
    }
    text.push(')');
    text
}

/// The demonstrations of a recording's bytes, read and cut as `semskill learn` does (non-atomic
/// ones split), its vocabulary and warnings.
pub fn learn_recording(
    name: &str,
    bytes: &[u8],
    network: &NetworkConfig,
) -> Result<(Vec<Demonstration>, Vocabulary, Vec<String>), Error> {
    let mut reader = RecordingReader::from_reader(name, bytes).map_err(Error::Recording)?;
    let options = SegmentOptions {
        split_non_atomic: true,
    };
    let mut learner = skill::FrameLearner::new(name, reader.header(), network, options);
    for item in reader.by_ref() {
        let sensing::LocatedFrame { line, frame } = item.map_err(Error::Recording)?;
        learner.push(line, &frame)?;
    }
    let learned = learner.finish();
    let warnings = learned.warnings();
    Ok((learned.demonstrations, learned.vocabulary, warnings))
}

/// The library of `demos` and its three files, made by the same calls as `semskill learn`;
/// also the (first line, name) of each kept skill.
pub fn learn_library(
    demos: &[Demonstration],
    vocabulary: &Vocabulary,
    options: &TeachOptions,
) -> Result<(Learned, Vec<(usize, String)>), Error> {
    let skills = demos
        .iter()
        .map(|demo| skill::learn_skill(demo, vocabulary))
        .collect::<Result<Vec<_>, _>>()?;
    library_of_skills(demos, skills, vocabulary, options)
}

/// [`learn_library`] over the skills already learned from `demos` (one each, in order, by
/// `skill::learn_skill`): the library is built as `Library::add_demonstrations` builds it.
fn library_of_skills(
    demos: &[Demonstration],
    skills: Vec<Skill>,
    vocabulary: &Vocabulary,
    options: &TeachOptions,
) -> Result<(Learned, Vec<(usize, String)>), Error> {
    let mut library = Library::new();
    let added: Vec<Added> = skills.into_iter().map(|s| library.add(s)).collect();
    let mut kept = Vec::new();
    let mut pruned = Vec::new();
    for (demo, added) in demos.iter().zip(added) {
        match added {
            Added::Kept(name) | Added::KeptApart { name, .. } => {
                kept.push((demo.source.first_line, name));
            }
            Added::Pruned { duplicate_of } => pruned.push(format!(
                "lines {}-{}: same precondition and effects as `{duplicate_of}`",
                demo.source.first_line, demo.source.last_line
            )),
            merged @ Added::Merged { .. } => pruned.push(format!(
                "lines {}-{}: {}",
                demo.source.first_line,
                demo.source.last_line,
                merged.describe()
            )),
        }
    }
    if library.skills.is_empty() {
        return Ok((
            Learned {
                target: options.target.name().to_string(),
                pruned,
                ..Learned::default()
            },
            kept,
        ));
    }
    // The files `semskill learn --target T` writes, from the same function.
    let files = crate::library_files(
        &mut library,
        vocabulary,
        &options.domain_name,
        options.target,
        &options.robot,
    )?;
    let domain_pddl = &files.domain_pddl;
    let module = files.code.first().map_or("", |f| f.text.as_str());
    let mut views = Vec::new();
    for s in &library.skills {
        let demo = demos
            .iter()
            .find(|d| d.source.first_line == s.source.first_line)
            .ok_or_else(|| refused(format!("skill `{}` lost its demonstration", s.name)))?;
        let ground = skill::ground_skill(&demo.g_start, &demo.g_end, vocabulary);
        let texts = |set: &BTreeSet<semnet::Triplet>| -> Vec<String> {
            set.iter().map(triplet_text).collect()
        };
        views.push(SkillView {
            name: s.name.clone(),
            kind: serde_json::to_value(s.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            action: cut_block(domain_pddl, &format!("(:action {}\n", s.name), "(:action "),
            add: s.add.iter().map(atom_text).collect(),
            delete: s.delete.iter().map(atom_text).collect(),
            precondition: s.precondition.iter().map(atom_text).collect(),
            added: texts(&ground.effects.added),
            deleted: texts(&ground.effects.deleted),
            invariant: texts(&ground.effects.invariant),
            nodes_of_interest: ground.nodes_of_interest.iter().cloned().collect(),
            branch: s.frame.branch.clone(),
            frame_parameter: s.frame.parameter.clone(),
            frame_at: s.frame.at.map(|at| format!("{at:?}").to_lowercase()),
            code: code_block(module, options.target, &s.name),
            first_line: s.source.first_line,
            last_line: s.source.last_line,
        });
    }
    Ok((
        Learned {
            target: options.target.name().to_string(),
            skills: views,
            pruned,
            warnings: Vec::new(),
            files: Some(files),
        },
        kept,
    ))
}

/// The block of `text` starting at the line holding `start`, up to the next line starting
/// with `next` (trimmed) or the domain's closing `)`, trailing blank lines dropped.
fn cut_block(text: &str, start: &str, next: &str) -> String {
    let Some(at) = text.find(start) else {
        return String::new();
    };
    let begin = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut out = Vec::new();
    for (i, line) in text[begin..].lines().enumerate() {
        if i > 0 && (line.trim_start().starts_with(next) || line == ")") {
            break;
        }
        out.push(line);
    }
    while out.last().is_some_and(|l| l.trim().is_empty()) {
        out.pop();
    }
    out.join("\n")
}

/// One skill's block of a module in `target`'s language: from its comment line (KRL: from
/// its `DEF` line, which comes before the comment) to its end keyword (`end`, `ENDPROC`,
/// `END`), or for DRL, whose `def` ends by indentation, up to the next skill's comment.
fn code_block(module: &str, target: Target, name: &str) -> String {
    let lines: Vec<&str> = module.lines().collect();
    let marker = format!("skill {name}:");
    let is_comment_of = |line: &str, marker: &str| {
        let t = line.trim_start();
        t.strip_prefix(['#', '!', ';'])
            .is_some_and(|rest| rest.trim_start().starts_with(marker))
    };
    let Some(at) = lines.iter().position(|l| is_comment_of(l, &marker)) else {
        return String::new();
    };
    let start = match target {
        Target::Krl => (0..at)
            .rev()
            .find(|&i| lines[i].starts_with("DEF ") || lines[i].starts_with("GLOBAL DEF "))
            .unwrap_or(at),
        _ => at,
    };
    let end_keyword = match target {
        Target::Drl => None,
        Target::Urscript => Some("end"),
        Target::Rapid => Some("ENDPROC"),
        Target::Krl => Some("END"),
    };
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate().skip(start) {
        if end_keyword.is_none() && i > at && is_comment_of(line, "skill ") {
            break;
        }
        out.push(*line);
        if i > at && end_keyword == Some(line.trim()) {
            break;
        }
    }
    while out.last().is_some_and(|l| l.trim().is_empty()) {
        out.pop();
    }
    out.join("\n")
}

pub mod timeline;

#[cfg(test)]
mod tests;
