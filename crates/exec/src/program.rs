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

/// Binds each plan step to the world poses of the nodes named by its arguments in `scene`.
///
/// PDDL object names are the safe identifiers of node ids (`sensing::safe_identifier`), so the
/// scene's nodes are looked up through that mapping.
pub fn bind_plan(plan: &Plan, library: &Library, scene: &Snapshot) -> Result<Vec<TaskCall>, Error> {
    let by_identifier: BTreeMap<String, &semnet::NodeInfo> = scene
        .nodes
        .iter()
        .map(|(id, info)| (sensing::safe_identifier(id), info))
        .collect();
    plan.steps
        .iter()
        .enumerate()
        .map(|(index, step)| {
            let binding = |message: String| Error::Binding {
                step: index + 1,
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
                    by_identifier
                        .get(arg)
                        .map(|node| node.world_from_node)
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
