//! Executing a plan in the simulated cell, one skill at a time, with re-perception between skills.
//!
//! Per step: the semantic network (fed only with the camera frames the robot recorded) gives a
//! snapshot → the step's arguments are bound to the perceived world poses → the module plus that
//! one call runs through the strict interpreter of the run's robot language on the simulated robot → the world settles
//! while the camera keeps recording → the skill's add list, grounded with the step's arguments,
//! must be observed and its delete list must not. The first mismatch stops the run and is
//! returned as the outcome; at the end the goal atoms must be observed. Nothing is ever ignored:
//! a run either reaches the goal or names what was not observed.

use crate::error::Error;
use crate::program::{bind_plan, skill_programs};
use planner::plan::{Plan, PlanStep};
use robotcode::{Controller, DrlConfig, TaskCall};
use semnet::{NetworkConfig, SemanticNetwork, Snapshot, Vocabulary};
use sim::{Arrangement, Cell, SimRobot};
use skill::{Library, LiftedAtom};
use std::collections::{BTreeMap, BTreeSet};

/// How a run perceives and drives the cell.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    pub network: NetworkConfig,
    pub drl: DrlConfig,
    /// Camera time before the first skill (the network's filters fill), seconds.
    pub idle_s: f64,
    /// Camera time after each skill before its effects are checked (cubes settle), seconds.
    pub settle_s: f64,
    /// The robot language the programs are written in and run through (its interpreter);
    /// `drl` carries its configuration.
    pub target: robotcode::Target,
    /// The executed program's file name without extension (KRL names its first DEF after it).
    pub program_stem: String,
    /// Keep the camera frames the run perceived and each step's start time in the
    /// [`Execution`] (`semskill study --runs`, for `export mcap`; the studio's replay); off by
    /// default, so a study holds no run's frames in memory.
    pub keep_frames: bool,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            network: NetworkConfig::default(),
            drl: DrlConfig::default(),
            idle_s: 1.0,
            settle_s: 0.8,
            target: robotcode::Target::Drl,
            program_stem: "semskill_task".to_string(),
            keep_frames: false,
        }
    }
}

/// Why a run stopped before the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// An atom of the skill's add list was not observed after the skill.
    EffectNotObserved,
    /// An atom of the skill's delete list was still observed after the skill.
    DeletedStillObserved,
    /// The robot refused or stopped a command (out of reach, protective stop).
    RobotStopped,
    /// A step's argument is not a node of the perceived scene.
    Unbound,
    /// The skill's effects were observed, but something it should not touch changed too
    /// (e.g. a carried cube swept a stack off its spot).
    UnexpectedChange,
    /// Every step's effects were observed, yet some goal atoms are not.
    GoalNotObserved,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Every step's effects and the goal were observed.
    Reached,
    Failed(Failure),
}

/// The first thing that went wrong, in the terms of the plan.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Failure {
    /// 1-based step; `None` for the goal check after the last step.
    pub step: Option<usize>,
    /// `(stack gripper_ cube_red cube_green)`; empty for the goal check.
    pub action: String,
    pub kind: FailureKind,
    /// The atoms concerned, `(is_stacked_on cube_red cube_green)`.
    pub atoms: Vec<String>,
    /// What else changed during the failing step, outside its add and delete lists:
    /// `lost (is_stacked_on cube_red cube_green)`, `gained (is_occupying_spot cube_red spot_a)`.
    pub side_effects: Vec<String>,
    /// One sentence: `step 3 (stack gripper_ cube_red cube_green): expected
    /// (is_stacked_on cube_red cube_green), not observed`.
    pub message: String,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    pub outcome: Outcome,
    /// Steps whose program ran (the failing one included).
    pub steps_run: usize,
    /// The executed task program: the module and every call that ran, with the posx literals
    /// actually used (bound to the poses perceived just before each call).
    pub program: String,
    /// Simulated time from the start of the run, seconds.
    pub sim_time_s: f64,
    /// The network after the last perception.
    pub final_snapshot: Snapshot,
    /// Ground truth at the end, for checking the checker (tests, the study's cross-check);
    /// `None` when the objects do not form an arrangement (a cube toppled off the spots).
    /// Never used to decide the outcome.
    pub true_arrangement: Option<Arrangement>,
    /// Ground truth at the end: every object's id and `world_from_object`, in configuration
    /// order, for showing where the run left the cell (the camera may not see a cube at its
    /// end). Never used to decide the outcome.
    pub true_poses: Vec<(String, geom::Pose)>,
    /// The executed task program's files in the run's target language (`program` is the
    /// first one's text).
    pub code: robotcode::Code,
    /// With [`RunOptions::keep_frames`]: the cell's header and every camera frame the run
    /// perceived, in order (a `semskill-demo` recording of the execution); otherwise `None`.
    pub recording: Option<(sensing::Header, Vec<sensing::Frame>)>,
    /// With [`RunOptions::keep_frames`]: each step that ran, `(time of the last frame before
    /// its program started, "(pick gripper_ cube_red spot_a)")`; otherwise empty.
    pub step_starts: Vec<(f64, String)>,
}

impl Execution {
    pub fn reached(&self) -> bool {
        self.outcome == Outcome::Reached
    }
}

/// `(pred a b)`.
fn atom_text(predicate: &str, args: &[&str]) -> String {
    let mut text = format!("({predicate}");
    for a in args {
        text.push(' ');
        text.push_str(a);
    }
    text.push(')');
    text
}

/// The observed atoms of a snapshot in PDDL terms (node ids as `skill::object_name` names them), with both
/// orders of symmetric predicates as the domain's effects have them.
pub fn observed_atoms(snapshot: &Snapshot, vocabulary: &Vocabulary) -> BTreeSet<String> {
    let mut atoms = BTreeSet::new();
    for t in &snapshot.triplets {
        let from = skill::object_name(&t.from);
        if t.is_unary() {
            atoms.insert(atom_text(&t.predicate, &[&from]));
            continue;
        }
        let to = skill::object_name(&t.to);
        atoms.insert(atom_text(&t.predicate, &[&from, &to]));
        if vocabulary.get(&t.predicate).is_some_and(|p| p.symmetric) {
            atoms.insert(atom_text(&t.predicate, &[&to, &from]));
        }
    }
    atoms
}

fn step_text(step: &PlanStep) -> String {
    let args: Vec<&str> = step.args.iter().map(String::as_str).collect();
    atom_text(&step.action, &args)
}

/// Grounds lifted atoms with the step's arguments (parameter name → object).
fn ground(atoms: &[LiftedAtom], binding: &BTreeMap<&str, &str>) -> Result<Vec<String>, String> {
    atoms
        .iter()
        .map(|a| {
            let args = a
                .args
                .iter()
                .map(|p| {
                    binding
                        .get(p.as_str())
                        .copied()
                        .ok_or_else(|| format!("`{p}` is not a parameter"))
                })
                .collect::<Result<Vec<&str>, String>>()?;
            Ok(atom_text(&a.predicate, &args))
        })
        .collect()
}

/// Feeds the frames the robot recorded since the last call to the network, keeping them in
/// `kept` when the run keeps its frames.
fn perceive(
    robot: &mut SimRobot,
    network: &mut SemanticNetwork,
    kept: &mut Option<Vec<sensing::Frame>>,
    observe: &mut dyn FnMut(RunEvent<'_>),
) {
    let frames = robot.take_frames();
    for frame in &frames {
        network.update(frame);
    }
    observe(RunEvent::Perceived(&frames));
    if let Some(kept) = kept {
        kept.extend(frames);
    }
}

fn failure(
    step: Option<usize>,
    action: String,
    kind: FailureKind,
    atoms: Vec<String>,
    side_effects: Vec<String>,
    detail: String,
) -> Outcome {
    let mut message = match step {
        Some(i) => format!("step {i} {action}: {detail}"),
        None => format!("after the last step: {detail}"),
    };
    if !side_effects.is_empty() && kind != FailureKind::UnexpectedChange {
        message.push_str(&format!("; meanwhile {}", side_effects.join(", ")));
    }
    Outcome::Failed(Failure {
        step,
        action,
        kind,
        atoms,
        side_effects,
        message,
    })
}

/// Changes between `before` and `after` that a step with these effects does not explain.
/// Class predicates never change and are left out.
fn side_effects(
    before: &BTreeSet<String>,
    after: &BTreeSet<String>,
    add: &[String],
    delete: &[String],
) -> Vec<String> {
    let is_class = |a: &str| a.starts_with("(is_a_") || a.starts_with("(is_an_");
    let mut changes = Vec::new();
    for a in before.difference(after) {
        if !delete.contains(a) && !is_class(a) {
            changes.push(format!("lost {a}"));
        }
    }
    for a in after.difference(before) {
        if !add.contains(a) && !is_class(a) {
            changes.push(format!("gained {a}"));
        }
    }
    changes
}

/// A run as it happens, told to the observer of [`execute_plan_observed`] (the studio streams
/// a run to its page so).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunEvent<'a> {
    /// The camera frames perceived since the last event, in order.
    Perceived(&'a [sensing::Frame]),
    /// The 1-based step whose effects were just observed (its check passed).
    Checked(usize),
}

/// Runs `plan` in `cell` from `initial`, checking every step's effects and then `goal`
/// (`(pred a b)` atoms in PDDL names) against the re-perceived network.
///
/// `seed` seeds the camera noise. Physical failures are outcomes; a program semskill generated
/// that the interpreter refuses, or a simulator that cannot be built, is an error.
pub fn execute_plan(
    cell: &Cell,
    initial: &Arrangement,
    seed: u64,
    library: &Library,
    plan: &Plan,
    goal: &[String],
    options: &RunOptions,
) -> Result<Execution, Error> {
    execute_plan_observed(
        cell,
        initial,
        seed,
        library,
        plan,
        goal,
        options,
        &mut |_| {},
    )
}

/// [`execute_plan`], telling `observe` what the camera perceived and which step passed its
/// check as it happens (the run itself is the same).
#[allow(clippy::too_many_arguments)]
pub fn execute_plan_observed(
    cell: &Cell,
    initial: &Arrangement,
    seed: u64,
    library: &Library,
    plan: &Plan,
    goal: &[String],
    options: &RunOptions,
    observe: &mut dyn FnMut(RunEvent<'_>),
) -> Result<Execution, Error> {
    let programs = skill_programs(library)?;
    let mut robot = SimRobot::with_arrangement(cell, initial, seed)?;
    let mut network = SemanticNetwork::new(robot.header(), &options.network);
    let vocabulary = network.vocabulary();
    let t0 = robot.time_s();
    let mut kept = options.keep_frames.then(Vec::new);
    let mut step_starts = Vec::new();
    let wait = |robot: &mut SimRobot, seconds: f64| -> Result<(), Error> {
        robot
            .wait(seconds)
            .map_err(|error| Error::SimulatorWait { seconds, error })
    };
    wait(&mut robot, options.idle_s)?;
    perceive(&mut robot, &mut network, &mut kept, observe);

    let mut calls: Vec<TaskCall> = Vec::with_capacity(plan.steps.len());
    let mut outcome = Outcome::Reached;
    let mut steps_run = 0;
    for (index, step) in plan.steps.iter().enumerate() {
        let number = index + 1;
        let action = step_text(step);
        let snapshot = network.snapshot();
        let one = Plan {
            steps: vec![step.clone()],
        };
        let call = match bind_plan(&one, library, &snapshot) {
            Ok(mut bound) if bound.len() == 1 => bound.remove(0),
            Ok(_) => return Err(Error::BindingLost { step: number }),
            Err(Error::Binding { message, .. }) => {
                outcome = failure(
                    Some(number),
                    action,
                    FailureKind::Unbound,
                    Vec::new(),
                    Vec::new(),
                    format!("cannot bind its arguments: {message}"),
                );
                break;
            }
            Err(e) => return Err(e),
        };
        let skill = library
            .get(&step.action)
            .ok_or_else(|| Error::UnknownSkill {
                step: number,
                action: step.action.clone(),
            })?;
        let binding: BTreeMap<&str, &str> = skill
            .parameters
            .iter()
            .map(|p| p.name.as_str())
            .zip(step.args.iter().map(String::as_str))
            .collect();
        let grounding = |atoms: &[LiftedAtom]| {
            ground(atoms, &binding).map_err(|message| Error::Grounding {
                skill: skill.name.clone(),
                message,
            })
        };
        let add = grounding(&skill.add)?;
        let delete = grounding(&skill.delete)?;
        let before = observed_atoms(&snapshot, &vocabulary);
        let program = options.target.emit_task_program(
            &programs,
            std::slice::from_ref(&call),
            &options.drl,
            None,
            &options.program_stem,
        )?;
        calls.push(call);
        steps_run += 1;
        if let Some(frames) = &kept {
            // The last frame perceived before the step: the frames' own clock.
            step_starts.push((frames.last().map_or(0.0, |f| f.t), action.clone()));
        }
        let result = options
            .target
            .run(&program, &options.drl.gripper, &mut robot);
        match result {
            Ok(_) => {}
            Err(robotcode::Error::Controller { error, .. }) => {
                // Let the world settle so the final snapshot shows where things ended up.
                wait(&mut robot, options.settle_s)?;
                perceive(&mut robot, &mut network, &mut kept, observe);
                let after = observed_atoms(&network.snapshot(), &vocabulary);
                outcome = failure(
                    Some(number),
                    action,
                    FailureKind::RobotStopped,
                    Vec::new(),
                    side_effects(&before, &after, &add, &delete),
                    format!("the robot stopped: {error}"),
                );
                break;
            }
            Err(source) => {
                return Err(Error::Interpreter {
                    context: format!("step {number} {action}"),
                    error: source,
                })
            }
        }
        wait(&mut robot, options.settle_s)?;
        perceive(&mut robot, &mut network, &mut kept, observe);

        let observed = observed_atoms(&network.snapshot(), &vocabulary);
        let changes = side_effects(&before, &observed, &add, &delete);
        let missing: Vec<String> = add
            .iter()
            .filter(|a| !observed.contains(*a))
            .cloned()
            .collect();
        if !missing.is_empty() {
            let detail = format!("expected {}, not observed", missing.join(", "));
            outcome = failure(
                Some(number),
                action,
                FailureKind::EffectNotObserved,
                missing,
                changes,
                detail,
            );
            break;
        }
        let lingering: Vec<String> = delete
            .iter()
            .filter(|a| observed.contains(*a))
            .cloned()
            .collect();
        if !lingering.is_empty() {
            let detail = format!("expected {} to end, still observed", lingering.join(", "));
            outcome = failure(
                Some(number),
                action,
                FailureKind::DeletedStillObserved,
                lingering,
                changes,
                detail,
            );
            break;
        }
        if !changes.is_empty() {
            let detail = format!(
                "its effects were observed, but also unexpectedly {}",
                changes.join(", ")
            );
            outcome = failure(
                Some(number),
                action,
                FailureKind::UnexpectedChange,
                Vec::new(),
                changes,
                detail,
            );
            break;
        }
        observe(RunEvent::Checked(number));
    }
    let final_snapshot = network.snapshot();
    if outcome == Outcome::Reached {
        let observed = observed_atoms(&final_snapshot, &vocabulary);
        let missing: Vec<String> = goal
            .iter()
            .filter(|a| !observed.contains(*a))
            .cloned()
            .collect();
        if !missing.is_empty() {
            let detail = format!("goal atoms not observed: {}", missing.join(", "));
            outcome = failure(
                None,
                String::new(),
                FailureKind::GoalNotObserved,
                missing,
                Vec::new(),
                detail,
            );
        }
    }
    let code = options.target.emit_task_program(
        &programs,
        &calls,
        &options.drl,
        None,
        &options.program_stem,
    )?;
    Ok(Execution {
        outcome,
        steps_run,
        program: code.main().to_string(),
        sim_time_s: robot.time_s() - t0,
        final_snapshot,
        true_arrangement: robot.world().arrangement().ok(),
        true_poses: robot
            .world()
            .object_poses()
            .into_iter()
            .map(|(id, _, pose)| (id, pose))
            .collect(),
        code,
        recording: kept.map(|frames| (robot.header().clone(), frames)),
        step_starts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use semnet::{PredicateInfo, Triplet};

    fn atoms(list: &[&str]) -> BTreeSet<String> {
        list.iter().map(std::string::ToString::to_string).collect()
    }

    #[test]
    fn observed_atoms_use_safe_names_and_both_orders_of_symmetric_predicates() {
        let mut vocabulary = Vocabulary::table3();
        vocabulary.predicates.push(PredicateInfo {
            name: "close_to".into(),
            arity: 2,
            spatial: true,
            symmetric: true,
        });
        let mut snapshot = Snapshot::default();
        snapshot
            .triplets
            .insert(Triplet::binary("is_stacked_on", "Cube-Red", "cube_green"));
        snapshot
            .triplets
            .insert(Triplet::binary("close_to", "a", "b"));
        snapshot
            .triplets
            .insert(Triplet::unary("is_gripper_empty", "gripper"));
        let observed = observed_atoms(&snapshot, &vocabulary);
        let red = skill::object_name("Cube-Red");
        assert!(observed.contains(&format!("(is_stacked_on {red} cube_green)")));
        assert!(!observed.contains(&format!("(is_stacked_on cube_green {red})")));
        assert!(observed.contains("(close_to a b)") && observed.contains("(close_to b a)"));
        assert!(observed.contains("(is_gripper_empty gripper_)"));
        assert_eq!(observed.len(), 4);
    }

    #[test]
    fn side_effects_are_the_changes_the_skill_does_not_explain() {
        let before = atoms(&[
            "(is_gripper_empty g)",
            "(is_occupying_spot r b)",
            "(is_stacked_on y r)",
            "(is_a_cube r)",
        ]);
        let after = atoms(&[
            "(is_holding g r)",
            "(is_occupying_spot y a)",
            "(is_a_cube r)",
        ]);
        let add = vec!["(is_holding g r)".to_string()];
        let delete = vec![
            "(is_gripper_empty g)".to_string(),
            "(is_occupying_spot r b)".to_string(),
        ];
        assert_eq!(
            side_effects(&before, &after, &add, &delete),
            ["lost (is_stacked_on y r)", "gained (is_occupying_spot y a)"]
        );
        // Exactly the skill's effects: nothing else to report.
        let after = atoms(&["(is_holding g r)", "(is_stacked_on y r)", "(is_a_cube r)"]);
        assert!(side_effects(&before, &after, &add, &delete).is_empty());
    }

    #[test]
    fn lifted_atoms_ground_with_the_steps_arguments() {
        let binding: BTreeMap<&str, &str> = [("g", "gripper"), ("x", "cube_red")].into();
        let atom = |p: &str, args: &[&str]| LiftedAtom {
            predicate: p.into(),
            args: args.iter().map(std::string::ToString::to_string).collect(),
        };
        assert_eq!(
            ground(&[atom("is_holding", &["g", "x"])], &binding).expect("bound"),
            ["(is_holding gripper cube_red)"]
        );
        assert!(ground(&[atom("is_clear_from_top", &["y"])], &binding).is_err());
    }
}
