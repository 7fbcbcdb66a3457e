//! Learned skills as robot programs, and plans bound to the world poses of perceived nodes.

use crate::error::Error;
use planner::plan::Plan;
use robotcode::{ProgramFrame, ProgramWaypoint, SkillProgram, TaskCall};
use semnet::Snapshot;
use skill::{Library, Skill};
use std::collections::BTreeMap;

/// The robot-program IR of one learned skill: same name, parameters in the PDDL order, the
/// chosen frame as a parameter index (or world), the waypoints in that frame.
pub fn skill_program(skill: &Skill) -> Result<SkillProgram, Error> {
    let frame = match &skill.frame.parameter {
        None => ProgramFrame::World,
        Some(name) => {
            let index = skill
                .parameters
                .iter()
                .position(|p| &p.name == name)
                .ok_or_else(|| {
                    Error::Other(format!(
                        "skill `{}`: frame parameter `{name}` is not one of its parameters",
                        skill.name
                    ))
                })?;
            ProgramFrame::Param(index)
        }
    };
    Ok(SkillProgram {
        name: skill.name.clone(),
        params: skill.parameters.iter().map(|p| p.name.clone()).collect(),
        frame,
        gripper_closed_at_start: skill.gripper_closed_at_start,
        waypoints: skill
            .waypoints
            .iter()
            .map(|w| ProgramWaypoint {
                frame_from_tcp: w.frame_from_gripper.to_pose(),
                closed: w.closed,
            })
            .collect(),
    })
}

/// Every skill of a library, in library order.
pub fn skill_programs(library: &Library) -> Result<Vec<SkillProgram>, Error> {
    library.skills.iter().map(skill_program).collect()
}

/// Below these a node counts as not moved by a demonstration (perception noise).
const MOVED_M: f64 = 0.002;
const MOVED_RAD: f64 = 0.02;

/// Binds each plan step to the world poses of the nodes named by its arguments.
///
/// The first step sees the poses of `scene`. Each later step sees the poses the earlier steps
/// are predicted to leave: a node that moved in a skill's demonstration is moved the same way
/// relative to the skill's frame (`world_from_node_new = A_call · A_demo⁻¹ · world_from_node_end`,
/// A the frame's world pose; A = identity for world-frame skills). This is what one program
/// for a whole plan needs; execution with re-perception between skills binds each step to the
/// perceived poses instead ([`bind_plan`] on one step at a time).
///
/// PDDL object names are the safe identifiers of node ids (`sensing::safe_identifier`), so the
/// scene's nodes are looked up through that mapping.
pub fn bind_plan_predicting(
    plan: &Plan,
    library: &Library,
    scene: &Snapshot,
) -> Result<Vec<TaskCall>, Error> {
    let mut poses = poses_by_identifier(scene);
    let mut calls = Vec::with_capacity(plan.steps.len());
    for (index, step) in plan.steps.iter().enumerate() {
        let one = Plan {
            steps: vec![step.clone()],
        };
        let call = bind_with(&one, library, &poses, index)?.remove(0);
        let Some(skill) = library.get(&step.action) else {
            continue;
        };
        let world_from_frame_call = match &skill.frame.parameter {
            None => geom::Pose::identity(),
            Some(name) => skill
                .parameters
                .iter()
                .position(|p| &p.name == name)
                .map_or_else(geom::Pose::identity, |i| call.args[i]),
        };
        let frame_from_world_demo = skill.frame.world_from_frame.to_pose().inverse();
        for (arg, motion) in step.args.iter().zip(&skill.motions) {
            let start = motion.world_from_node_at_start.to_pose();
            let end = motion.world_from_node_at_end.to_pose();
            let moved = geom::translation_distance(&start, &end) > MOVED_M
                || geom::rotation_angle_between(&start, &end) > MOVED_RAD;
            if moved {
                poses.insert(
                    arg.clone(),
                    world_from_frame_call * frame_from_world_demo * end,
                );
            }
        }
        calls.push(call);
    }
    Ok(calls)
}

/// Binds each plan step to the world poses of the nodes named by its arguments in `scene`, as
/// they are now (no prediction: for one step at a time with re-perception).
pub fn bind_plan(plan: &Plan, library: &Library, scene: &Snapshot) -> Result<Vec<TaskCall>, Error> {
    bind_with(plan, library, &poses_by_identifier(scene), 0)
}

fn poses_by_identifier(scene: &Snapshot) -> BTreeMap<String, geom::Pose> {
    scene
        .nodes
        .iter()
        .map(|(id, info)| (sensing::safe_identifier(id), info.world_from_node))
        .collect()
}

fn bind_with(
    plan: &Plan,
    library: &Library,
    poses: &BTreeMap<String, geom::Pose>,
    first_step: usize,
) -> Result<Vec<TaskCall>, Error> {
    plan.steps
        .iter()
        .enumerate()
        .map(|(index, step)| {
            let binding = |message: String| Error::Binding {
                step: first_step + index + 1,
                action: step.action.clone(),
                message,
            };
            let skill = library
                .get(&step.action)
                .ok_or_else(|| binding("no learned skill has this name".to_string()))?;
            if skill.parameters.len() != step.args.len() {
                return Err(binding(format!(
                    "takes {} arguments, the plan gives {}",
                    skill.parameters.len(),
                    step.args.len()
                )));
            }
            let args = step
                .args
                .iter()
                .map(|arg| {
                    poses
                        .get(arg)
                        .copied()
                        .ok_or_else(|| binding(format!("`{arg}` is not a node of the scene")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(TaskCall {
                skill: skill.name.clone(),
                args,
            })
        })
        .collect()
}
