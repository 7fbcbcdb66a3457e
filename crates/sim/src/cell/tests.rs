//! Unit tests of `cell`, beside the code they test.

use super::*;

#[test]
fn paper_cell_parses_and_has_three_cubes_on_three_spots() {
    let cell = Cell::paper().expect("embedded cell");
    assert_eq!(cell.object_ids(), ["cube_yellow", "cube_red", "cube_green"]);
    assert_eq!(cell.spot_ids(), ["spot_a", "spot_b", "spot_c"]);
    let header = cell.header();
    assert_eq!(header.gripper_id, "gripper");
    assert_eq!(header.spots.len(), 3);
    assert_eq!(header.classes["cube"].size_m, [0.05, 0.05, 0.05]);
    assert_eq!(header.robot.as_deref(), Some("doosan-m0609"));
    // The same layout as the synthetic scenes of `sensing`.
    assert_eq!(header, sensing::synth::paper_cell_header());
    assert_eq!(cell.config().camera.noise(), CameraNoise::default());
    // Wired as robotcode's DRL defaults expect.
    assert_eq!(cell.config().gripper.wiring, GripperWiring::default());
}

#[test]
fn fixed_objects_reach_the_recording_header() {
    assert!(Cell::paper()
        .expect("paper")
        .header()
        .fixed_objects
        .is_empty());
    let text = include_str!("../../../../examples/cells/arc-cell.toml");
    let arc = Cell::from_toml_str(text, "arc-cell.toml").expect("arc cell");
    let header = arc.header();
    assert_eq!(
        header.fixed_objects.iter().collect::<Vec<_>>(),
        ["block_spare"]
    );
    assert!(header.is_fixed("block_spare", "block") && !header.is_fixed("block_blue", "block"));
    // Without the flag the spare block is an ordinary object.
    let plain =
        Cell::from_toml_str(&text.replace("fixed = true\n", ""), "plain.toml").expect("plain");
    assert!(plain.header().fixed_objects.is_empty());
}

#[test]
fn unknown_field_is_refused() {
    let text = PAPER_CELL_TOML.replace("reach_m = 0.9", "reach_m = 0.9\nreach_mm = 900");
    let err = Cell::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("reach_mm"), "{err}");
}

#[test]
fn undeclared_class_and_bad_quaternion_are_refused() {
    let text = PAPER_CELL_TOML.replacen("class = \"cube\"", "class = \"ball\"", 1);
    let err = Cell::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("objects[0].class"), "{err}");
    let text = PAPER_CELL_TOML.replacen(
        "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
        "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.5, 1.0]",
        1,
    );
    let err = Cell::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("spots[1].pose.q"), "{err}");
}

#[test]
fn a_validation_error_names_file_line_and_field() {
    let text = PAPER_CELL_TOML.replacen(
        "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
        "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.5, 1.0]",
        1,
    );
    let line = 1 + text
        .lines()
        .position(|l| l.contains("q = [0.0, 0.0, 0.5, 1.0]"))
        .unwrap();
    let err = Cell::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("x.toml:{line}: spots[1].pose.q: ")),
        "{err}"
    );
    let text = PAPER_CELL_TOML.replace("reach_m = 0.9", "reach_m = 0.9\nreach_mm = 900");
    let line = 1 + text.lines().position(|l| l == "reach_mm = 900").unwrap();
    let err = Cell::from_toml_str(&text, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("x.toml:{line}: robot.reach_mm: unknown field")),
        "{err}"
    );
}

#[test]
fn spots_off_the_table_or_out_of_reach_and_a_bad_home_are_refused_by_field() {
    let cases = [
        // spot_b lifted off the table surface
        (
            "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
            "p = [0.45, 0.0, 0.1], q = [0.0, 0.0, 0.0, 1.0]",
            "spots[1].pose.p",
            "table surface",
        ),
        // beyond the table's far edge (x = 0.95)
        (
            "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
            "p = [0.97, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
            "spots[1].pose.p",
            "outside the table",
        ),
        // on the table, but 0.94 m from the base
        (
            "p = [0.45, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
            "p = [0.9, 0.25, 0.0], q = [0.0, 0.0, 0.0, 1.0]",
            "spots[1].pose.p",
            "reach",
        ),
        (
            "home = { p = [0.40, 0.0, 0.25]",
            "home = { p = [0.40, 0.0, -0.05]",
            "robot.home",
            "above the table",
        ),
    ];
    for (from, to, field, why) in cases {
        assert!(PAPER_CELL_TOML.contains(from), "{from}");
        let text = PAPER_CELL_TOML.replacen(from, to, 1);
        let err = Cell::from_toml_str(&text, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains(field) && err.contains(why), "{to}: {err}");
    }
}

#[test]
fn arrangement_checks() {
    let cell = Cell::paper().expect("cell");
    let tower = Arrangement::from_stacks(&[("spot_b", &["cube_green", "cube_red", "cube_yellow"])]);
    cell.check_arrangement(&tower).expect("tower is valid");
    assert_eq!(
        tower.stack_on("spot_b"),
        ["cube_green", "cube_red", "cube_yellow"]
    );
    let poses = cell.arrangement_poses(&tower).expect("poses");
    let top = poses
        .iter()
        .find(|(id, _)| id == "cube_yellow")
        .expect("yellow");
    assert!((top.1.translation.z - 0.125).abs() < 1e-12);

    let missing = Arrangement::from_stacks(&[("spot_a", &["cube_red"])]);
    assert!(cell.check_arrangement(&missing).is_err());
    let two_on_one = Arrangement::new(vec![
        Placement {
            object: "cube_red".into(),
            on: "spot_a".into(),
        },
        Placement {
            object: "cube_green".into(),
            on: "spot_a".into(),
        },
        Placement {
            object: "cube_yellow".into(),
            on: "spot_b".into(),
        },
    ]);
    assert!(cell.check_arrangement(&two_on_one).is_err());
    let cycle = Arrangement::new(vec![
        Placement {
            object: "cube_red".into(),
            on: "cube_green".into(),
        },
        Placement {
            object: "cube_green".into(),
            on: "cube_red".into(),
        },
        Placement {
            object: "cube_yellow".into(),
            on: "spot_b".into(),
        },
    ]);
    assert!(cell.check_arrangement(&cycle).is_err());
}

const KITTING_TOML: &str = include_str!("../../../../examples/cells/kitting.toml");

#[test]
fn shapes_and_containers_reach_the_header_and_old_cells_are_unchanged() {
    let cell = Cell::from_toml_str(KITTING_TOML, "kitting.toml").expect("kitting");
    let header = cell.header();
    assert_eq!(header.classes["cube"], ClassDecl::solid([0.05, 0.05, 0.05]));
    assert_eq!(header.classes["cylinder"].shape, sensing::Shape::Cylinder);
    assert_eq!(
        header.classes["tray"].container,
        Some(sensing::ContainerDecl {
            inner_m: [0.11, 0.11],
            depth_m: 0.022,
            capacity: 1,
        })
    );
    // Parts in a tray stand on its floor: 8 mm above its bottom, 7 mm below its centre.
    let floor = cell.support_height_m("tray_1").expect("tray");
    assert!((floor + 0.007).abs() < 1e-12, "{floor}");
    // Cells without the new fields read as before: every class a solid box.
    let paper = Cell::paper().expect("paper");
    assert!(paper
        .config()
        .classes
        .values()
        .all(|c| c.shape == ShapeConfig::Box && c.container.is_none()));
}

#[test]
fn bad_shapes_and_containers_are_refused_by_field() {
    let cases = [
        (
            "size_m = [0.04, 0.04, 0.05]",
            "size_m = [0.04, 0.03, 0.05]",
            "classes.cylinder.size_m",
            "diameter",
        ),
        (
            "shape = \"cylinder\"",
            "shape = \"sphere\"",
            "shape",
            "unknown variant",
        ),
        (
            "inner_m = [0.11, 0.11]",
            "inner_m = [0.11, 0.14]",
            "classes.tray.container.inner_m[1]",
            "smaller than the outer size",
        ),
        (
            "depth_m = 0.022",
            "depth_m = 0.03",
            "classes.tray.container.depth_m",
            "less than the outer height",
        ),
        (
            "capacity = 1",
            "capacity = 3",
            "classes.tray.container.capacity",
            "3 parts do not fit",
        ),
        (
            "capacity = 1",
            "capacity = 0",
            "classes.tray.container.capacity",
            "at least 1",
        ),
        (
            "capacity = 1",
            "capacity = 1\nslots = 2",
            "slots",
            "unknown field",
        ),
    ];
    for (from, to, field, why) in cases {
        assert!(KITTING_TOML.contains(from), "{from}");
        let text = KITTING_TOML.replacen(from, to, 1);
        let err = Cell::from_toml_str(&text, "k.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains(field) && err.contains(why), "{to}: {err}");
        assert!(err.starts_with("k.toml:"), "located: {err}");
    }
}

#[test]
fn container_arrangements_are_checked() {
    let cell = Cell::from_toml_str(KITTING_TOML, "kitting.toml").expect("kitting");
    let with = |changes: &[(&str, &str)]| {
        let mut a = cell.initial_arrangement();
        for (object, on) in changes {
            if let Some(p) = a.placements.iter_mut().find(|p| p.object == *object) {
                p.on = (*on).to_string();
            }
        }
        cell.check_arrangement(&Arrangement::new(a.placements))
    };
    with(&[("cylinder_1", "tray_1")]).expect("a part in a tray");
    let err = |changes: &[(&str, &str)]| with(changes).unwrap_err().to_string();
    assert!(err(&[("cylinder_1", "tray_1"), ("cylinder_2", "tray_1")])
        .contains("tray_1 holds 2 parts, more than its capacity 1"));
    assert!(err(&[("tray_1", "cube_2")]).contains("container: it stands on a spot"));
    assert!(
        err(&[("cylinder_1", "tray_1"), ("cylinder_2", "cylinder_1")])
            .contains("nothing is stacked on a part in a container")
    );
    let poses = cell
        .arrangement_poses(&Arrangement::new(
            cell.initial_arrangement()
                .placements
                .into_iter()
                .map(|mut p| {
                    if p.object == "cube_2" {
                        p.on = "tray_2".into();
                    }
                    p
                })
                .collect(),
        ))
        .expect("poses");
    let z = |id: &str| {
        poses
            .iter()
            .find(|(o, _)| o == id)
            .expect(id)
            .1
            .translation
            .z
    };
    // On the tray's 8 mm floor, centred.
    assert!((z("cube_2") - 0.033).abs() < 1e-12, "{}", z("cube_2"));
    assert!((z("tray_2") - 0.015).abs() < 1e-12);
}

#[test]
fn a_container_of_capacity_two_holds_two_parts_in_slots_along_its_x() {
    let text = KITTING_TOML.replacen("capacity = 1", "capacity = 2", 1);
    let cell = Cell::from_toml_str(&text, "k.toml").expect("two 50 mm parts fit 110 mm");
    let mut a = cell.initial_arrangement();
    for p in &mut a.placements {
        if p.object == "cylinder_1" || p.object == "cube_2" {
            p.on = "tray_1".into();
        }
    }
    let poses = cell
        .arrangement_poses(&Arrangement::new(a.placements.clone()))
        .expect("poses");
    let at = |id: &str| {
        poses
            .iter()
            .find(|(o, _)| o == id)
            .expect(id)
            .1
            .translation
            .vector
    };
    let tray = at("tray_1");
    // Slots at ∓27.5 mm along the tray's x, in object id order: cube_2 first.
    assert!(
        (at("cube_2") - tray - geom::nalgebra::Vector3::new(-0.0275, 0.0, 0.018)).norm() < 1e-12
    );
    assert!(
        (at("cylinder_1") - tray - geom::nalgebra::Vector3::new(0.0275, 0.0, 0.018)).norm() < 1e-12
    );
    // The next free slot after the first part is the second; none after both.
    let world_from_tray = poses.iter().find(|(o, _)| o == "tray_1").expect("tray").1;
    let cube = poses.iter().find(|(o, _)| o == "cube_2").expect("cube").1;
    let cylinder = poses
        .iter()
        .find(|(o, _)| o == "cylinder_1")
        .expect("cylinder")
        .1;
    assert_eq!(
        cell.free_slot("tray_1", world_from_tray, &[]).map(|s| s.0),
        Some(0)
    );
    assert_eq!(
        cell.free_slot("tray_1", world_from_tray, &[cube])
            .map(|s| s.0),
        Some(1)
    );
    assert_eq!(
        cell.free_slot("tray_1", world_from_tray, &[cube, cylinder]),
        None
    );
    // A third part is over the capacity.
    for p in &mut a.placements {
        if p.object == "cylinder_2" {
            p.on = "tray_1".into();
        }
    }
    let err = cell
        .check_arrangement(&Arrangement::new(a.placements))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("tray_1 holds 3 parts, more than its capacity 2"),
        "{err}"
    );
}
