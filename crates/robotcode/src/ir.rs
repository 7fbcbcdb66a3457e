//! The robot-program IR every backend consumes: a skill as frame + waypoints + gripper states.
//!
//! It is independent of the skill crate: the learner fills it from a learned skill, with names
//! already mapped to safe identifiers (the backends check them again).

use geom::Pose;

/// The frame a skill's waypoints are expressed in (docs/method.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgramFrame {
    /// The waypoints are world poses; moves use the world reference.
    World,
    /// The waypoints are relative to the pose of the skill parameter with this 0-based index,
    /// passed to the skill function as a world posx when it is called.
    Param(usize),
}

/// One waypoint: the TCP pose in the skill's frame and the gripper state there (σ).
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramWaypoint {
    /// `frame_from_tcp`: metres and quaternion, in the skill's [`ProgramFrame`].
    pub frame_from_tcp: Pose,
    /// True when the gripper is closed at this waypoint.
    pub closed: bool,
}

/// One skill as a robot program: `def name(params): ...` in DRL.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillProgram {
    /// Function name; must be a safe identifier (see [`crate::ident`]).
    pub name: String,
    /// Parameter names in the order of the PDDL action's parameters; safe identifiers.
    /// Each is bound to the world pose of a node when the skill is called.
    pub params: Vec<String>,
    /// Where the waypoints are expressed.
    pub frame: ProgramFrame,
    /// Gripper state before the first waypoint (σ at the start of the demonstration).
    pub gripper_closed_at_start: bool,
    /// Waypoints in demonstration order.
    pub waypoints: Vec<ProgramWaypoint>,
}

/// One call of a task program: a skill and the world poses of the nodes bound to its
/// parameters, in parameter order.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCall {
    /// Name of the called skill.
    pub skill: String,
    /// `world_from_node` for each parameter, in parameter order.
    pub args: Vec<Pose>,
}

/// A gripper command the backends emit between moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripperCommand {
    /// Open (σ goes closed → open).
    Open,
    /// Close (σ goes open → closed).
    Close,
}

/// One step of Algorithm 1 after lowering: a move or a gripper command.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Linear move to this `frame_from_tcp` (a waypoint, or a transit pose above one).
    Move(Pose),
    /// Gripper command after the preceding move.
    Gripper(GripperCommand),
}

/// `frame_from_tcp` raised along the frame's z axis to at least `transit_height_m`: same x, y
/// and orientation, z = max(z, transit). Spots and cubes have z-up frames, so this is a
/// vertical lift in the world.
pub fn raised_to_transit(frame_from_tcp: &Pose, transit_height_m: f64) -> Pose {
    let mut raised = *frame_from_tcp;
    let z = &mut raised.translation.vector.z;
    *z = z.max(transit_height_m);
    raised
}

impl SkillProgram {
    /// The steps of Algorithm 1 (docs/method.md §9) without transit moves: for each waypoint a
    /// move, followed by a gripper command when σ differs from the previous waypoint's (for
    /// the first waypoint, from [`SkillProgram::gripper_closed_at_start`]).
    pub fn steps(&self) -> Vec<Step> {
        self.steps_with_transit(0.0)
    }

    /// [`SkillProgram::steps`] framed by transit moves, so that consecutive skills of a task
    /// program travel above whatever stands in the cell instead of in a straight line at the
    /// demonstrated approach height: first a move to the first waypoint raised to the transit
    /// height (see [`raised_to_transit`]), then the demonstrated steps unchanged, then a move to
    /// the last waypoint raised the same way. `transit_height_m` is in metres in the skill's
    /// frame; 0 (or anything not > 0) disables the transit moves. No waypoints, no moves.
    pub fn steps_with_transit(&self, transit_height_m: f64) -> Vec<Step> {
        let mut steps = Vec::with_capacity(self.waypoints.len() * 2 + 2);
        let transit = transit_height_m > 0.0;
        if let (true, Some(first)) = (transit, self.waypoints.first()) {
            steps.push(Step::Move(raised_to_transit(
                &first.frame_from_tcp,
                transit_height_m,
            )));
        }
        let mut closed = self.gripper_closed_at_start;
        for waypoint in &self.waypoints {
            steps.push(Step::Move(waypoint.frame_from_tcp));
            if waypoint.closed != closed {
                steps.push(Step::Gripper(if waypoint.closed {
                    GripperCommand::Close
                } else {
                    GripperCommand::Open
                }));
                closed = waypoint.closed;
            }
        }
        if let (true, Some(last)) = (transit, self.waypoints.last()) {
            steps.push(Step::Move(raised_to_transit(
                &last.frame_from_tcp,
                transit_height_m,
            )));
        }
        steps
    }
}

/// Checks names, frame index and poses of every skill, and that names are unique.
///
/// `check_name` is the backend's identifier rule; `literal` its pose literal (None when the
/// pose cannot be written, e.g. not finite).
pub(crate) fn validate_skills<T>(
    skills: &[SkillProgram],
    check_name: impl Fn(&str, &str) -> Result<(), crate::Error>,
    literal: impl Fn(&Pose) -> Option<T>,
) -> Result<(), crate::Error> {
    use crate::Error;
    let mut names = std::collections::BTreeSet::new();
    for skill in skills {
        check_name(&skill.name, "skill name")?;
        if !names.insert(skill.name.as_str()) {
            return Err(Error::Skill {
                skill: skill.name.clone(),
                message: "defined twice".to_string(),
            });
        }
        let mut params = std::collections::BTreeSet::new();
        for (index, param) in skill.params.iter().enumerate() {
            check_name(
                param,
                &format!("parameter {index} of skill `{}`", skill.name),
            )?;
            if !params.insert(param.as_str()) {
                return Err(Error::Skill {
                    skill: skill.name.clone(),
                    message: format!("parameter `{param}` appears twice"),
                });
            }
        }
        if let ProgramFrame::Param(index) = skill.frame {
            if index >= skill.params.len() {
                return Err(Error::Skill {
                    skill: skill.name.clone(),
                    message: format!(
                        "frame is parameter {index}, but the skill has {} parameter(s)",
                        skill.params.len()
                    ),
                });
            }
        }
        for (index, waypoint) in skill.waypoints.iter().enumerate() {
            if literal(&waypoint.frame_from_tcp).is_none() {
                return Err(Error::Skill {
                    skill: skill.name.clone(),
                    message: format!("waypoint {index} is not a finite pose"),
                });
            }
        }
    }
    Ok(())
}

/// The skill a task call names and its arguments written as `literal`s, checking the skill
/// exists, the argument count, and that every pose can be written.
pub(crate) fn call_arguments<'a, T>(
    skills: &'a [SkillProgram],
    index: usize,
    call: &TaskCall,
    literal: impl Fn(&Pose) -> Option<T>,
) -> Result<(&'a SkillProgram, Vec<T>), crate::Error> {
    let call_error = |message: String| crate::Error::Call {
        index,
        skill: call.skill.clone(),
        message,
    };
    let skill = skills
        .iter()
        .find(|s| s.name == call.skill)
        .ok_or_else(|| call_error("no skill of that name in the program".to_string()))?;
    if call.args.len() != skill.params.len() {
        return Err(call_error(format!(
            "{} argument(s) given, the skill takes {}",
            call.args.len(),
            skill.params.len()
        )));
    }
    let args = call
        .args
        .iter()
        .zip(&skill.params)
        .enumerate()
        .map(|(arg_index, (pose, param))| {
            literal(pose).ok_or_else(|| {
                call_error(format!(
                    "argument {arg_index} (`{param}`) is not a finite pose"
                ))
            })
        })
        .collect::<Result<Vec<T>, _>>()?;
    Ok((skill, args))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn waypoint(z: f64, closed: bool) -> ProgramWaypoint {
        ProgramWaypoint {
            frame_from_tcp: Pose::translation(0.0, 0.0, z),
            closed,
        }
    }

    #[test]
    fn gripper_commands_follow_sigma_changes() {
        let skill = SkillProgram {
            name: "pick".into(),
            params: vec!["c".into()],
            frame: ProgramFrame::Param(0),
            gripper_closed_at_start: false,
            waypoints: vec![
                waypoint(0.2, false),
                waypoint(0.1, true),
                waypoint(0.2, true),
                waypoint(0.3, false),
            ],
        };
        let kinds: Vec<String> = skill
            .steps()
            .iter()
            .map(|s| match s {
                Step::Move(p) => format!("m{:.1}", p.translation.vector.z),
                Step::Gripper(GripperCommand::Open) => "open".into(),
                Step::Gripper(GripperCommand::Close) => "close".into(),
            })
            .collect();
        assert_eq!(kinds, ["m0.2", "m0.1", "close", "m0.2", "m0.3", "open"]);
    }

    #[test]
    fn first_waypoint_compares_with_start_state() {
        let skill = SkillProgram {
            name: "place".into(),
            params: vec![],
            frame: ProgramFrame::World,
            gripper_closed_at_start: true,
            waypoints: vec![waypoint(0.1, false)],
        };
        assert_eq!(
            skill.steps(),
            vec![
                Step::Move(skill.waypoints[0].frame_from_tcp),
                Step::Gripper(GripperCommand::Open)
            ]
        );
    }

    fn kinds(steps: &[Step]) -> Vec<String> {
        steps
            .iter()
            .map(|s| match s {
                Step::Move(p) => format!("m{:.2}", p.translation.vector.z),
                Step::Gripper(GripperCommand::Open) => "open".into(),
                Step::Gripper(GripperCommand::Close) => "close".into(),
            })
            .collect()
    }

    #[test]
    fn transit_moves_frame_the_demonstrated_steps() {
        let mut skill = SkillProgram {
            name: "stack".into(),
            params: vec!["c".into()],
            frame: ProgramFrame::Param(0),
            gripper_closed_at_start: true,
            waypoints: vec![
                waypoint(0.1, true),
                waypoint(0.05, false),
                waypoint(0.4, false),
            ],
        };
        skill.waypoints[0].frame_from_tcp =
            geom::pose_from_posx([30.0, -20.0, 100.0, 15.0, 170.0, -40.0]);
        let steps = skill.steps_with_transit(0.25);
        // The last waypoint is already above 0.25 m: its transit pose keeps its own z.
        assert_eq!(
            kinds(&steps),
            ["m0.25", "m0.10", "m0.05", "open", "m0.40", "m0.40"]
        );
        // Only frame z differs from the first waypoint.
        let Step::Move(raised) = &steps[0] else {
            panic!("first step is not a move")
        };
        let first = &skill.waypoints[0].frame_from_tcp;
        assert_eq!(raised.rotation, first.rotation);
        assert_eq!(raised.translation.vector.x, first.translation.vector.x);
        assert_eq!(raised.translation.vector.y, first.translation.vector.y);
        // Disabled: exactly the demonstrated steps.
        assert_eq!(skill.steps_with_transit(0.0), skill.steps());
        assert_eq!(kinds(&skill.steps()), ["m0.10", "m0.05", "open", "m0.40"]);
        skill.waypoints.clear();
        assert!(skill.steps_with_transit(0.25).is_empty());
    }
}
