//! SE(3) poses in metres and unit quaternions, and the conversions to robot pose conventions.
//!
//! A pose is an [`Pose`] (`nalgebra::Isometry3<f64>`) named `a_from_b`: it maps coordinates in
//! frame `b` to coordinates in frame `a` (`world_from_gripper * p_gripper = p_world`).
//! Millimetres and degrees never appear here except in the explicit robot-convention
//! conversions (`posx`), which the robot-code backends call at their edge.

pub use nalgebra;

/// A rigid transform `a_from_b`: metres and a unit quaternion.
pub type Pose = nalgebra::Isometry3<f64>;

/// Builds a pose from a position in metres and a quaternion in ROS order `[x, y, z, w]`.
/// The quaternion is normalised; the caller is responsible for rejecting far-from-unit input.
pub fn pose_from_pq(p: [f64; 3], q_xyzw: [f64; 4]) -> Pose {
    let q = nalgebra::Quaternion::new(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
    Pose::from_parts(
        nalgebra::Translation3::new(p[0], p[1], p[2]),
        nalgebra::UnitQuaternion::from_quaternion(q),
    )
}

/// The position (metres) and canonical quaternion `[x, y, z, w]` with `w >= 0` of a pose.
pub fn pq_from_pose(pose: &Pose) -> ([f64; 3], [f64; 4]) {
    let t = pose.translation.vector;
    let mut q = *pose.rotation.quaternion();
    if q.w < 0.0 {
        q = -q;
    }
    ([t.x, t.y, t.z], [q.i, q.j, q.k, q.w])
}
