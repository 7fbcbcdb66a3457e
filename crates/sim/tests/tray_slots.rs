//! A tray of capacity 2 in the physics: two parts set into its slots rest there, the world
//! classifies them as inside it, and nothing moves after settling.

use sim::{Arrangement, Cell, World};

#[test]
fn a_tray_of_capacity_two_holds_two_parts_and_nothing_moves() {
    let text = include_str!("../../../examples/cells/kitting.toml").replacen(
        "capacity = 1",
        "capacity = 2",
        1,
    );
    let cell = Cell::from_toml_str(&text, "kitting.toml").expect("valid with capacity 2");
    let mut placements = cell.initial_arrangement().placements;
    for p in &mut placements {
        if p.object == "cube_2" || p.object == "cylinder_1" {
            p.on = "tray_1".into();
        }
    }
    let goal = Arrangement::new(placements);
    let mut world = World::new(&cell).expect("settles");
    world
        .set_arrangement(&goal)
        .expect("both parts rest in the tray");
    assert_eq!(world.arrangement().expect("classified"), goal);
    let before = world.object_poses();
    world.step(2.0);
    for ((id, _, a), (_, _, b)) in before.iter().zip(world.object_poses()) {
        let moved = (a.translation.vector - b.translation.vector).norm();
        assert!(moved < 1e-4, "{id} moved {moved} m after settling");
    }
    // Side by side, 55 mm apart along the tray's x, both on its floor.
    let tray = world.object_pose("tray_1").expect("tray");
    let local = |id: &str| {
        let p = world.object_pose(id).expect(id).translation.vector;
        tray.inverse_transform_point(&p.into())
    };
    let (cube, cylinder) = (local("cube_2"), local("cylinder_1"));
    assert!(
        (cube.x + 0.0275).abs() < 2e-3 && cube.y.abs() < 2e-3,
        "{cube}"
    );
    assert!(
        (cylinder.x - 0.0275).abs() < 2e-3 && cylinder.y.abs() < 2e-3,
        "{cylinder}"
    );
    assert!((cube.z - 0.018).abs() < 2e-3 && (cylinder.z - 0.018).abs() < 2e-3);
}
