//! Kinematic scripted scenes: noisy demonstrations for tests and examples.

use crate::{ClassDecl, Header, SpotDecl};
use geom::Pose;
use std::collections::BTreeMap;

/// Centre of the table of the paper's cell (world = robot base, z up), on the table surface.
pub const PAPER_TABLE_CENTRE_M: [f64; 3] = [0.45, 0.0, 0.0];
/// Distance between neighbouring spots, metres.
pub const PAPER_SPOT_PITCH_M: f64 = 0.15;
/// Footprint of a spot, metres.
pub const PAPER_SPOT_SIZE_M: [f64; 2] = [0.08, 0.08];
/// Edge of a cube, metres.
pub const PAPER_CUBE_SIZE_M: f64 = 0.05;

/// The header of the paper's cell: gripper `gripper`, spots `spot_a`, `spot_b`, `spot_c` on the
/// table 0.45 m in front of the robot (y = −0.15, 0, +0.15), class `cube` of 50 mm.
pub fn paper_cell_header() -> Header {
    let [x, y, z] = PAPER_TABLE_CENTRE_M;
    let spots = ["spot_a", "spot_b", "spot_c"]
        .iter()
        .zip([-1.0, 0.0, 1.0])
        .map(|(id, k)| SpotDecl {
            id: (*id).to_string(),
            world_from_spot: Pose::translation(x, y + k * PAPER_SPOT_PITCH_M, z),
            size_m: PAPER_SPOT_SIZE_M,
        })
        .collect();
    let mut classes = BTreeMap::new();
    classes.insert(
        "cube".to_string(),
        ClassDecl {
            size_m: [PAPER_CUBE_SIZE_M; 3],
        },
    );
    Header {
        gripper_id: "gripper".to_string(),
        spots,
        classes,
        robot: Some("doosan-m0609".to_string()),
    }
}
