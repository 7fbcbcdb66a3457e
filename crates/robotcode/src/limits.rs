//! What the declared robot can do: its reach about the base, TCP speed and acceleration bounds,
//! and the checks that refuse a skill or a task program the robot could not run.
//!
//! Figures are in docs/robot-limits.md with their source: reach, payload, TCP and joint speeds
//! are the datasheet's; the angular speed and both accelerations are bounds chosen here (the
//! datasheet gives none) and say so. The reach is a sphere of the datasheet radius about the
//! robot base (`[drl] robot_base_mm`, world frame): a conservative stand-in for the real
//! workspace, which is that sphere less a column above and below the base.

use crate::ir::{ProgramFrame, SkillProgram, Step, TaskCall};
use crate::Error;
use geom::Pose;

/// One robot model's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotModel {
    /// The name used in recordings and configuration (`doosan-m0609`).
    pub name: &'static str,
    /// Reach: the largest distance of the tool flange from the base, metres (datasheet).
    pub reach_m: f64,
    /// Rated payload, kg (datasheet).
    pub payload_kg: f64,
    /// Maximum linear TCP speed, mm/s (datasheet).
    pub max_tcp_speed_mm_s: f64,
    /// Maximum joint speeds J1…J6, deg/s (datasheet).
    pub joint_speed_deg_s: [f64; 6],
    /// Bound on the angular TCP speed, deg/s (chosen: the slowest joint's speed, since a
    /// reorientation about the base axis is carried by J1 alone).
    pub max_angular_speed_deg_s: f64,
    /// Bound on the linear TCP acceleration, mm/s² (chosen, not a datasheet figure).
    pub max_tcp_accel_mm_s2: f64,
    /// Bound on the angular TCP acceleration, deg/s² (chosen, not a datasheet figure).
    pub max_angular_accel_deg_s2: f64,
}

/// Doosan Robotics M0609 (M-series datasheet: reach 900 mm, payload 6 kg, TCP speed 1 m/s,
/// joints 150, 150, 180, 225, 225, 225 deg/s).
pub const DOOSAN_M0609: RobotModel = RobotModel {
    name: "doosan-m0609",
    reach_m: 0.900,
    payload_kg: 6.0,
    max_tcp_speed_mm_s: 1000.0,
    joint_speed_deg_s: [150.0, 150.0, 180.0, 225.0, 225.0, 225.0],
    max_angular_speed_deg_s: 150.0,
    max_tcp_accel_mm_s2: 2000.0,
    max_angular_accel_deg_s2: 600.0,
};

/// Every model whose limits are known.
pub const MODELS: &[RobotModel] = &[DOOSAN_M0609];

/// The model named `name`, if its limits are known.
pub fn model(name: &str) -> Option<&'static RobotModel> {
    MODELS.iter().find(|m| m.name == name)
}

/// Euclidean length that neither overflows nor underflows (1e300 stays 1e300, not infinity).
pub fn length(v: [f64; 3]) -> f64 {
    let scale = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    scale * v.iter().map(|c| (c / scale).powi(2)).sum::<f64>().sqrt()
}

/// A distance in metres for a message: millimetres up to a kilometre, then scientific metres
/// (a 300-digit number helps nobody).
pub fn describe_m(metres: f64) -> String {
    if metres.is_finite() && metres.abs() < 1000.0 {
        format!("{:.0} mm", metres * 1000.0)
    } else {
        format!("{metres:e} m")
    }
}

/// A number for a message: plain when moderate, scientific when huge.
pub fn describe(value: f64) -> String {
    if value.is_finite() && value.abs() < 1e7 {
        let text = format!("{value:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{value:e}")
    }
}

/// The robot's reach: a sphere about the base position in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    pub model: &'static RobotModel,
    /// Base position in the world, metres.
    pub world_base_m: [f64; 3],
}

impl Reach {
    /// Distance of a world position from the base, metres.
    pub fn distance_m(&self, world_p: [f64; 3]) -> f64 {
        length([
            world_p[0] - self.world_base_m[0],
            world_p[1] - self.world_base_m[1],
            world_p[2] - self.world_base_m[2],
        ])
    }

    /// `Err(sentence)` when the TCP pose is not finite or farther than the reach from the base.
    pub fn check(&self, world_from_tcp: &Pose) -> Result<(), String> {
        let t = world_from_tcp.translation.vector;
        let r = world_from_tcp.rotation.coords;
        if t.iter().chain(r.iter()).any(|v| !v.is_finite()) {
            return Err("is not a finite pose".to_string());
        }
        let distance = self.distance_m([t.x, t.y, t.z]);
        if distance > self.model.reach_m {
            return Err(format!(
                "is {} from the robot base, beyond the {}'s reach of {}",
                describe_m(distance),
                self.model.name,
                describe_m(self.model.reach_m)
            ));
        }
        Ok(())
    }
}

/// What a move of a skill is, for messages: `waypoint 2`, `the transit pose above waypoint 1`.
fn describe_moves(skill: &SkillProgram, transit_height_m: f64) -> Vec<String> {
    let mut names = Vec::new();
    let transit = transit_height_m > 0.0 && !skill.waypoints.is_empty();
    if transit {
        names.push("the transit pose above waypoint 1".to_string());
    }
    for index in 0..skill.waypoints.len() {
        names.push(format!("waypoint {}", index + 1));
    }
    if transit {
        names.push(format!(
            "the transit pose above waypoint {}",
            skill.waypoints.len()
        ));
    }
    names
}

/// The moves of `skill` placed in the world by `world_from_frame`, each with its description.
fn world_moves(
    skill: &SkillProgram,
    world_from_frame: &Pose,
    transit_height_m: f64,
) -> Vec<(String, Pose)> {
    let poses = skill
        .steps_with_transit(transit_height_m)
        .into_iter()
        .filter_map(|s| match s {
            Step::Move(pose) => Some(world_from_frame * pose),
            Step::Gripper(_) => None,
        });
    describe_moves(skill, transit_height_m)
        .into_iter()
        .zip(poses)
        .collect()
}

/// Checks every move of `skill` (its waypoints and transit poses, `transit_height_m` in the
/// skill frame) with the skill frame at `world_from_frame`, as demonstrated or as a task call
/// binds it. `Err((index, sentence))`: the 0-based waypoint the failing move belongs to and
/// what is wrong (`waypoint 2 is 2000 mm from the robot base, beyond …`).
pub fn check_skill_in_world(
    skill: &SkillProgram,
    world_from_frame: &Pose,
    transit_height_m: f64,
    reach: &Reach,
) -> Result<(), (usize, String)> {
    let last = skill.waypoints.len().saturating_sub(1);
    let transit = transit_height_m > 0.0;
    for (position, (what, world_from_tcp)) in world_moves(skill, world_from_frame, transit_height_m)
        .into_iter()
        .enumerate()
    {
        if let Err(why) = reach.check(&world_from_tcp) {
            let waypoint = match (transit, position) {
                (true, 0) => 0,
                (true, p) => (p - 1).min(last),
                (false, p) => p,
            };
            return Err((waypoint, format!("{what} {why}")));
        }
    }
    Ok(())
}

/// Checks a skill before its `def` is written, without knowing where its frame will be: a
/// world-frame skill must lie within reach; a skill in a parameter's frame must not ask for a
/// TCP farther from its frame than twice the reach (both lie within reach of the base), which
/// refuses absurd numbers such as 1e300 before any literal is formatted.
pub fn check_skill_shape(
    skill: &SkillProgram,
    transit_height_m: f64,
    reach: &Reach,
) -> Result<(), Error> {
    let fail = |message: String| Error::Skill {
        skill: skill.name.clone(),
        message,
    };
    match skill.frame {
        ProgramFrame::World => {
            check_skill_in_world(skill, &Pose::identity(), transit_height_m, reach)
                .map_err(|(_, why)| fail(why))
        }
        ProgramFrame::Param(_) => {
            let bound = 2.0 * reach.model.reach_m;
            for (what, frame_from_tcp) in world_moves(skill, &Pose::identity(), transit_height_m) {
                let t = frame_from_tcp.translation.vector;
                let r = frame_from_tcp.rotation.coords;
                if t.iter().chain(r.iter()).any(|v| !v.is_finite()) {
                    return Err(fail(format!("{what} is not a finite pose")));
                }
                let distance = length([t.x, t.y, t.z]);
                if distance > bound {
                    return Err(fail(format!(
                        "{what} is {} from the skill's frame: no two poses within the {}'s \
                         reach of {} are that far apart",
                        describe_m(distance),
                        reach.model.name,
                        describe_m(reach.model.reach_m)
                    )));
                }
            }
            Ok(())
        }
    }
}

/// Checks every move of every call of a task program, each skill's frame bound to the call's
/// argument. Errors name the plan step (1-based), the skill and the waypoint (1-based).
pub fn check_task(
    skills: &[SkillProgram],
    calls: &[TaskCall],
    transit_height_m: f64,
    reach: &Reach,
) -> Result<(), Error> {
    for (index, call) in calls.iter().enumerate() {
        let Some(skill) = skills.iter().find(|s| s.name == call.skill) else {
            // Unknown skills and argument counts are the emitter's errors.
            continue;
        };
        let world_from_frame = match skill.frame {
            ProgramFrame::World => Pose::identity(),
            ProgramFrame::Param(p) => match call.args.get(p) {
                Some(pose) => *pose,
                None => continue,
            },
        };
        check_skill_in_world(skill, &world_from_frame, transit_height_m, reach).map_err(
            |(_, why)| Error::Limit {
                context: format!("plan step {} (`{}`)", index + 1, call.skill),
                message: why,
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::ProgramWaypoint;

    fn reach() -> Reach {
        Reach {
            model: &DOOSAN_M0609,
            world_base_m: [0.0, 0.0, 0.0],
        }
    }

    fn skill(frame: ProgramFrame, points: &[[f64; 3]]) -> SkillProgram {
        SkillProgram {
            name: "pick".into(),
            params: vec!["g".into(), "c".into()],
            frame,
            gripper_closed_at_start: false,
            waypoints: points
                .iter()
                .map(|p| ProgramWaypoint {
                    frame_from_tcp: Pose::translation(p[0], p[1], p[2]),
                    closed: false,
                })
                .collect(),
        }
    }

    #[test]
    fn the_m0609_is_known_and_the_only_model() {
        assert_eq!(model("doosan-m0609"), Some(&DOOSAN_M0609));
        assert_eq!(model("ur5e"), None);
        assert_eq!(DOOSAN_M0609.reach_m, 0.9);
        assert_eq!(DOOSAN_M0609.max_tcp_speed_mm_s, 1000.0);
    }

    #[test]
    fn lengths_do_not_overflow() {
        assert_eq!(length([1e300, 0.0, 0.0]), 1e300);
        assert!((length([3.0, 4.0, 0.0]) - 5.0).abs() < 1e-12);
        assert_eq!(describe_m(2.0), "2000 mm");
        assert_eq!(describe_m(1e300), "1e300 m");
        assert_eq!(describe(1e9), "1e9");
        assert_eq!(describe(1000.0), "1000");
    }

    #[test]
    fn a_far_waypoint_is_named_one_based() {
        let s = skill(
            ProgramFrame::Param(1),
            &[[0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        );
        let world_from_cube = Pose::translation(0.45, 0.0, 0.025);
        let (index, why) = check_skill_in_world(&s, &world_from_cube, 0.0, &reach()).unwrap_err();
        assert_eq!(index, 2);
        assert_eq!(
            why,
            "waypoint 3 is 2450 mm from the robot base, beyond the doosan-m0609's reach of 900 mm"
        );
        // Transit moves are checked and named too.
        let s = skill(ProgramFrame::Param(1), &[[0.0, 0.0, 0.1]]);
        let (index, why) = check_skill_in_world(&s, &world_from_cube, 5.0, &reach()).unwrap_err();
        assert_eq!(index, 0);
        assert!(
            why.starts_with("the transit pose above waypoint 1 is 5045 mm"),
            "{why}"
        );
        check_skill_in_world(&s, &world_from_cube, 0.25, &reach()).unwrap();
    }

    #[test]
    fn absurd_relative_waypoints_are_refused_before_formatting() {
        let s = skill(ProgramFrame::Param(1), &[[1e300, 0.0, 0.0]]);
        let text = check_skill_shape(&s, 0.0, &reach())
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("waypoint 1 is 1e300 m from the skill's frame"),
            "{text}"
        );
        let s = skill(ProgramFrame::World, &[[0.4, 0.0, 0.1]]);
        check_skill_shape(&s, 0.25, &reach()).unwrap();
        let s = skill(ProgramFrame::World, &[[0.4, 0.0, 0.1], [0.0, 1.0, 0.0]]);
        let text = check_skill_shape(&s, 0.0, &reach())
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("waypoint 2 is 1000 mm from the robot base"),
            "{text}"
        );
    }

    #[test]
    fn task_calls_are_checked_where_they_bind() {
        let s = skill(ProgramFrame::Param(1), &[[0.0, 0.0, 0.05]]);
        let near = TaskCall {
            skill: "pick".into(),
            args: vec![Pose::identity(), Pose::translation(0.45, 0.0, 0.025)],
        };
        let far = TaskCall {
            skill: "pick".into(),
            args: vec![Pose::identity(), Pose::translation(1.45, 0.0, 0.025)],
        };
        check_task(
            std::slice::from_ref(&s),
            std::slice::from_ref(&near),
            0.25,
            &reach(),
        )
        .unwrap();
        let text = check_task(&[s], &[near, far], 0.25, &reach())
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("plan step 2 (`pick`): the transit pose above waypoint 1 is"),
            "{text}"
        );
    }
}
