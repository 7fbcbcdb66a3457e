//! Doosan posx ↔ SE(3) at the backend edge (mm, degrees, intrinsic ZYZ, Doosan's inverse branch).
//!
//! Private stand-ins with the contract of `geom::posx_from_pose` / `geom::pose_from_posx`
//! (ROBOT-LANGUAGES.md §2.1), used until geom provides them.

use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;

/// Below this, r13 and r23 are treated as zero: the gimbal case b = 0° or 180°, where
/// Doosan puts the whole z rotation into c with a = 0.
const GIMBAL_EPS: f64 = 1e-12;

/// `posx(x, y, z, a, b, c)` (mm, deg, R = Rz(a)·Ry(b)·Rz(c)) as a pose in metres.
pub fn pose_from_posx(p: [f64; 6]) -> Pose {
    let [x, y, z, a, b, c] = p;
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), b.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c.to_radians());
    Pose::from_parts(
        Translation3::new(x / 1000.0, y / 1000.0, z / 1000.0),
        rotation,
    )
}

/// A pose as Doosan posx, with the controller's own inverse branch (b ∈ [0°, 180°]).
pub fn posx_from_pose(pose: &Pose) -> [f64; 6] {
    let rotation = pose.rotation.to_rotation_matrix();
    let m = rotation.matrix();
    let (r11, r12, r13) = (m[(0, 0)], m[(0, 1)], m[(0, 2)]);
    let (r21, r22, r23) = (m[(1, 0)], m[(1, 1)], m[(1, 2)]);
    let r33 = m[(2, 2)];
    let a = if r13.abs() < GIMBAL_EPS && r23.abs() < GIMBAL_EPS {
        0.0
    } else {
        r23.atan2(r13)
    };
    let (sa, ca) = a.sin_cos();
    let b = (ca * r13 + sa * r23).atan2(r33);
    let c = (-sa * r11 + ca * r21).atan2(-sa * r12 + ca * r22);
    let t = pose.translation.vector * 1000.0;
    [
        t.x,
        t.y,
        t.z,
        a.to_degrees(),
        b.to_degrees(),
        c.to_degrees(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn angle_between(p: &Pose, q: &Pose) -> f64 {
        p.rotation.angle_to(&q.rotation)
    }

    #[test]
    fn test_vectors() {
        // ROBOT-LANGUAGES.md §9 TV1, TV2, TV3, TV5.
        let cases: [([f64; 6], [f64; 6]); 5] = [
            (
                [400.0, 0.0, 300.0, 0.0, 180.0, 0.0],
                [400.0, 0.0, 300.0, 0.0, 180.0, 0.0],
            ),
            (
                [300.0, -150.0, 250.0, 90.0, 180.0, 0.0],
                [300.0, -150.0, 250.0, 0.0, 180.0, -90.0],
            ),
            (
                [500.0, 100.0, 20.0, 30.0, 45.0, 60.0],
                [500.0, 100.0, 20.0, 30.0, 45.0, 60.0],
            ),
            (
                [0.0, 0.0, 0.0, 30.0, 0.0, 40.0],
                [0.0, 0.0, 0.0, 0.0, 0.0, 70.0],
            ),
            (
                [0.0, 0.0, 0.0, 30.0, 180.0, 40.0],
                [0.0, 0.0, 0.0, 0.0, 180.0, 10.0],
            ),
        ];
        for (input, expected) in cases {
            let got = posx_from_pose(&pose_from_posx(input));
            for k in 0..6 {
                assert!((got[k] - expected[k]).abs() < 1e-6, "{input:?} -> {got:?}");
            }
        }
        let tv3 = pose_from_posx([500.0, 100.0, 20.0, 30.0, 45.0, 60.0]);
        let m = tv3.rotation.to_rotation_matrix();
        assert!((m[(0, 1)] - -0.780330).abs() < 1e-6);
        assert!((m[(2, 0)] - -0.353553).abs() < 1e-6);
    }

    proptest::proptest! {
        #[test]
        fn round_trip_compares_rotations(
            x in -1000.0..1000.0f64, y in -1000.0..1000.0f64, z in -1000.0..1000.0f64,
            a in -180.0..180.0f64, b in 0.0..180.0f64, c in -180.0..180.0f64,
            snap in 0u8..3,
        ) {
            let b = match snap { 0 => 0.0, 1 => 180.0, _ => b };
            let pose = pose_from_posx([x, y, z, a, b, c]);
            let back = pose_from_posx(posx_from_pose(&pose));
            proptest::prop_assert!(angle_between(&pose, &back) < 1e-9);
            proptest::prop_assert!((pose.translation.vector - back.translation.vector).norm() < 1e-12);
        }
    }
}
