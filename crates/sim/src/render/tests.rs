//! The renderer's tests: markers where the truth says and as the dictionary codes them,
//! occlusion, lens, blur, determinism.

use super::*;
use crate::cell::{Arrangement, Cell};

fn parked(cell: &Cell) -> SceneState {
    let world = World::new(cell).expect("world");
    let mut world = world;
    world.set_gripper_pose(&cell.config().robot.park.pose());
    SceneState::of(&world, 0.0, None)
}

/// The pixel nearest where a marker's point (x, y in the marker frame) projects.
fn pixel_at(renderer: &Renderer, image: &Image, m: &MarkerTruth, x: f64, y: f64) -> u8 {
    let c = renderer.config();
    let p = m.camera_from_marker * Point3::new(x, y, 0.0);
    let (xd, yd) = c.lens.distort(p.x / p.z, p.y / p.z);
    let (u, v) = (c.fx * xd + c.cx, c.fy * yd + c.cy);
    image.pixels[v.round() as usize * image.width + u.round() as usize]
}

/// Every interior cell of `m` reads as its dictionary code (white above 150, black below 80).
fn reads_as_coded(renderer: &Renderer, image: &Image, m: &MarkerTruth, size: f64) {
    let d = renderer.config().dictionary;
    let n = d.size();
    let cells = d.cells(m.id).expect("code");
    let cell = size / (n + 2) as f64;
    for r in 0..n {
        for c in 0..n {
            let x = -size / 2.0 + (c as f64 + 1.5) * cell;
            let y = size / 2.0 - (r as f64 + 1.5) * cell;
            let value = pixel_at(renderer, image, m, x, y);
            let white = cells[r * n + c];
            assert!(
                if white { value > 150 } else { value < 80 },
                "marker {} cell ({r}, {c}) is {value}, coded {}",
                m.id,
                if white { "white" } else { "black" }
            );
        }
    }
    // The border is black.
    assert!(pixel_at(renderer, image, m, -size / 2.0 + cell / 2.0, 0.0) < 80);
}

#[test]
fn every_marker_is_drawn_where_its_truth_says_and_as_its_code_reads() {
    let cell = Cell::paper().expect("cell");
    let renderer = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let image = renderer.render(None, &parked(&cell), 0);
    assert_eq!((image.width, image.height), (1280, 720));
    let ids: Vec<usize> = image.markers.iter().map(|m| m.id).collect();
    assert_eq!(
        ids,
        [1, 2, 3, 0],
        "the three cubes in cell order, then the world marker"
    );
    for m in &image.markers {
        assert_eq!(m.visible, 1.0, "marker {} is in full view", m.id);
        let size = if m.object.is_some() { 0.04 } else { 0.08 };
        reads_as_coded(&renderer, &image, m, size);
        // Straight down from 1 m: the cube's marker is 0.95 m away, 40 mm ≈ 42 px wide.
        let width = m.corners[1][0] - m.corners[0][0];
        let expected = 1000.0 * size / m.camera_from_marker.translation.z;
        assert!(
            (width - expected).abs() < 1e-9,
            "{width} px, {expected} expected"
        );
        // Top-left as printed is up and left in the image (marker y is world y, image up).
        assert!(m.corners[0][0] < m.corners[1][0] && m.corners[0][1] < m.corners[3][1]);
    }
    let yellow = &image.markers[0];
    assert_eq!(yellow.object.as_deref(), Some("cube_yellow"));
    // The yellow cube stands on spot a, (0.45, -0.15), its top 50 mm up.
    let p = yellow.camera_from_marker.translation.vector;
    assert!((p - Vector3::new(0.0, 0.15, 0.95)).norm() < 2e-3, "{p}");
}

#[test]
fn the_gripper_hides_the_marker_below_it() {
    let cell = Cell::paper().expect("cell");
    let renderer = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let mut state = parked(&cell);
    let (_, _, yellow) = state
        .objects
        .iter()
        .find(|o| o.0 == "cube_yellow")
        .expect("yellow")
        .clone();
    // 10 cm above the marker, tool down: the housing covers the whole top face.
    state.world_from_tcp = Pose::from_parts(
        Translation3::new(yellow.translation.x, yellow.translation.y, 0.175),
        cell.config().robot.home.pose().rotation,
    );
    let image = renderer.render(None, &state, 0);
    let seen = |id: usize| {
        image
            .markers
            .iter()
            .find(|m| m.id == id)
            .expect("marker")
            .visible
    };
    assert_eq!(seen(1), 0.0);
    assert_eq!(seen(2), 1.0);
    // Half across the marker: part of it shows.
    state.world_from_tcp = Translation3::new(0.04, 0.0, 0.0) * state.world_from_tcp;
    let image = renderer.render(None, &state, 0);
    let partly = image
        .markers
        .iter()
        .find(|m| m.id == 1)
        .expect("marker")
        .visible;
    assert!(partly > 0.05 && partly < 0.95, "{partly}");
}

#[test]
fn a_plumb_bob_lens_bends_the_image_and_its_truth_alike() {
    let cell = Cell::paper().expect("cell");
    let config = RenderConfig {
        lens: Lens::WEBCAM,
        ..RenderConfig::default()
    };
    let renderer = Renderer::new(&cell, config).expect("renderer");
    let straight = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let state = parked(&cell);
    let image = renderer.render(None, &state, 0);
    let reference = straight.render(None, &state, 0);
    for (m, r) in image.markers.iter().zip(&reference.markers) {
        assert_eq!(m.camera_from_marker, r.camera_from_marker);
        let size = if m.object.is_some() { 0.04 } else { 0.08 };
        reads_as_coded(&renderer, &image, m, size);
    }
    // Barrel distortion pulls the far world marker toward the centre.
    let (world, world_ref) = (&image.markers[3], &reference.markers[3]);
    assert!((world.corners[0][0] - 639.5).abs() < (world_ref.corners[0][0] - 639.5).abs() - 1.0);
    let (x, y) = Lens::WEBCAM.undistort(0.3, -0.2);
    let (xd, yd) = Lens::WEBCAM.distort(x, y);
    assert!((xd - 0.3).abs() < 1e-9 && (yd + 0.2).abs() < 1e-9);
}

#[test]
fn motion_during_the_exposure_blurs_and_the_noise_is_seeded() {
    let cell = Cell::paper().expect("cell");
    let config = RenderConfig {
        noise_sigma: 0.0,
        ..RenderConfig::default()
    };
    let renderer = Renderer::new(&cell, config).expect("renderer");
    let mut before = parked(&cell);
    // Home, above the middle spot: in view (the park pose is not).
    before.world_from_tcp = cell.config().robot.home.pose();
    let mut now = before.clone();
    // The gripper moves 10 cm along x in one frame period (3 m/s).
    now.world_from_tcp = Translation3::new(0.1, 0.0, 0.0) * before.world_from_tcp;
    let sharp = renderer.render(None, &now, 0);
    let blurred = renderer.render(Some(&before), &now, 0);
    let grey = |image: &Image| image.pixels.iter().filter(|&&p| p > 20 && p < 100).count();
    // The housing (grey 0.22) smeared over the table (0.45): more pixels in between.
    assert!(
        grey(&blurred) > grey(&sharp) + 200,
        "{} vs {}",
        grey(&blurred),
        grey(&sharp)
    );

    let noisy = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let a = noisy.render(None, &before, 7);
    let b = noisy.render(None, &before, 7);
    let c = noisy.render(None, &before, 8);
    assert_eq!(a.pixels, b.pixels, "deterministic for a seed");
    assert_ne!(a.pixels, c.pixels, "each image its own noise");
    let png = a.png().expect("png");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn the_texts_perceive_reads_name_every_marker_and_the_camera() {
    let cell = Cell::paper().expect("cell");
    let config = RenderConfig::default();
    let map = marker_map_toml(&cell, &config);
    for needle in [
        "dictionary = \"4x4_50\"",
        "object = \"cube_green\"",
        "id = 3",
        "[world]",
    ] {
        assert!(map.contains(needle), "{needle} in {map}");
    }
    let yaml = camera_yaml(&config);
    assert!(
        yaml.contains("data: [1000, 0, 639.5, 0, 1000, 359.5, 0, 0, 1]"),
        "{yaml}"
    );
    let state = SceneState {
        event: Some(Event::Waypoint),
        ..parked(&cell)
    };
    assert!(robot_line(&state).starts_with("{\"t\": 0, \"tcp\": {\"p\": [0.3, -0.42, 0.3]"));
    assert_eq!(
        event_line(&state).as_deref(),
        Some("{\"t\": 0, \"event\": \"waypoint\"}")
    );
    let image = Renderer::new(&cell, config)
        .expect("r")
        .render(None, &state, 0);
    let line = image.truth_json("frame_000000.png", 0.0);
    assert!(line.starts_with("{\"image\": \"frame_000000.png\", \"t\": 0, \"markers\": [{\"id\": 1, \"object\": \"cube_yellow\", \"corners\": [["));
}

fn kitting() -> Cell {
    let text = include_str!("../../../../examples/cells/kitting.toml");
    Cell::from_toml_str(text, "kitting.toml").expect("the kitting cell is valid")
}

/// Every marker the truth shows whole is found by the detector, its corners within 1.5 px.
fn all_visible_detected(renderer: &Renderer, image: &Image) -> usize {
    let grey = vision::GreyImage {
        width: image.width,
        height: image.height,
        pixels: image.pixels.clone(),
    };
    let found = vision::detect(&grey, renderer.config().dictionary);
    let mut checked = 0;
    for m in image.markers.iter().filter(|m| m.visible >= 0.999) {
        let d = found
            .iter()
            .find(|d| d.id as usize == m.id)
            .unwrap_or_else(|| {
                panic!(
                    "marker {} ({:?}) is in full view but not detected",
                    m.id, m.object
                )
            });
        for (a, b) in d.corners.iter().zip(&m.corners) {
            let off = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!(off < 1.5, "marker {} corner {off} px from its truth", m.id);
        }
        checked += 1;
    }
    checked
}

/// The pixel nearest where a world point projects (pinhole).
fn pixel_of(renderer: &Renderer, image: &Image, world: Vector3<f64>) -> u8 {
    let c = renderer.config();
    let p = renderer.world_from_camera.inverse() * Point3::from(world);
    let (u, v) = (c.fx * p.x / p.z + c.cx, c.fy * p.y / p.z + c.cy);
    image.pixels[v.round() as usize * image.width + u.round() as usize]
}

/// What a face of `albedo` with world `normal` reads as under the default light, noiseless.
fn lit(config: &RenderConfig, albedo: f64, normal: Vector3<f64>) -> f64 {
    let light = Vector3::from(config.light).normalize();
    255.0 * albedo * (config.ambient + (1.0 - config.ambient) * normal.dot(&light).max(0.0))
}

#[test]
fn cylinders_and_trays_are_drawn_as_what_they_are_and_their_markers_are_found() {
    let cell = kitting();
    let renderer = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let state = parked(&cell);
    let image = renderer.render(None, &state, 0);
    let seen = |id: &str| {
        image
            .markers
            .iter()
            .find(|m| m.object.as_deref() == Some(id))
            .map(|m| m.visible)
    };
    // The lower cube is under the upper one; the cylinders' discs and the empty trays' floors
    // are in full view.
    assert_eq!(seen("cube_1"), Some(0.0));
    for id in ["cube_2", "cylinder_1", "cylinder_2", "tray_1", "tray_2"] {
        assert_eq!(seen(id), Some(1.0), "{id}");
    }
    assert_eq!(
        all_visible_detected(&renderer, &image),
        6,
        "5 objects and the world marker"
    );
    // A tray's floor marker lies on the floor: 8 mm up, 22 mm below the rim.
    let tray = image
        .markers
        .iter()
        .find(|m| m.object.as_deref() == Some("tray_1"))
        .expect("tray marker");
    let up = (renderer.world_from_camera * tray.camera_from_marker)
        .translation
        .z;
    assert!((up - 0.008).abs() < 1e-3, "tray marker at z = {up}");

    // Colours, without noise or anti-aliasing: one sample, σ = 0.
    let config = RenderConfig {
        samples: 1,
        noise_sigma: 0.0,
        ..RenderConfig::default()
    };
    let flat = Renderer::new(&cell, config.clone()).expect("renderer");
    let image = flat.render(None, &state, 0);
    let pose_of = |id: &str| {
        state
            .objects
            .iter()
            .find(|o| o.0 == id)
            .map(|o| o.2)
            .expect("object")
    };
    let index = |id: &str| cell.object_ids().iter().position(|o| o == id).expect("id");
    let albedo = |id: &str| 0.55 + 0.1 * (index(id) % 3) as f64;
    // The rim of tray 1's −x wall, midway between its outer and inner edges.
    let tray = pose_of("tray_1");
    let rim = tray * Point3::new(-0.06, 0.0, 0.015);
    let value = pixel_of(&flat, &image, rim.coords) as f64;
    let expected = lit(&config, albedo("tray_1"), tray.rotation * Vector3::z());
    assert!(
        (value - expected).abs() < 2.0,
        "rim {value}, expected {expected}"
    );
    // The side of cylinder 2, mid-height, on the facet facing the camera.
    let cyl = pose_of("cylinder_2");
    let eye = cyl.inverse() * Point3::from(renderer.world_from_camera.translation.vector);
    let step = std::f64::consts::TAU / CYLINDER_SEGMENTS as f64;
    let facet = (eye.y.atan2(eye.x).rem_euclid(std::f64::consts::TAU) / step).floor();
    let a = (facet + 0.5) * step;
    let r = 0.02 * (step / 2.0).cos();
    let side = cyl * Point3::new(r * a.cos(), r * a.sin(), 0.0);
    let value = pixel_of(&flat, &image, side.coords) as f64;
    let normal = cyl.rotation * Vector3::new(a.cos(), a.sin(), 0.0);
    let expected = lit(&config, albedo("cylinder_2"), normal);
    assert!(
        (value - expected).abs() < 2.0,
        "side {value}, expected {expected}"
    );
    // The floor of the empty tray is its white label, not the grey of the table.
    let floor = tray * Point3::new(0.04, 0.04, -0.007);
    assert!(pixel_of(&flat, &image, floor.coords) > 200);
}

#[test]
fn a_part_in_a_tray_is_drawn_inside_it() {
    let cell = kitting();
    let renderer = Renderer::new(&cell, RenderConfig::default()).expect("renderer");
    let mut world = World::new(&cell).expect("world");
    let mut placements = cell.initial_arrangement().placements;
    for p in &mut placements {
        if p.object == "cylinder_1" {
            p.on = "tray_1".into();
        }
        if p.object == "cube_2" {
            p.on = "tray_2".into();
        }
    }
    world
        .set_arrangement(&Arrangement::new(placements))
        .expect("the parts rest in the trays");
    world.set_gripper_pose(&cell.config().robot.park.pose());
    let state = SceneState::of(&world, 0.0, None);
    let image = renderer.render(None, &state, 0);
    // The parts' markers are found; a tray's floor marker is partly hidden by its part.
    assert!(all_visible_detected(&renderer, &image) >= 5);
    for m in &image.markers {
        match m.object.as_deref() {
            Some("tray_1" | "tray_2") => assert!(m.visible < 0.9, "{:?}: {}", m.object, m.visible),
            Some("cylinder_1" | "cube_2" | "cube_1" | "cylinder_2") => {
                assert_eq!(m.visible, 1.0, "{:?}", m.object);
            }
            _ => {}
        }
    }
    // The cylinder's top is 8 mm (the floor) plus its 50 mm above the table.
    let cyl = image
        .markers
        .iter()
        .find(|m| m.object.as_deref() == Some("cylinder_1"))
        .expect("cylinder marker");
    let top = (renderer.world_from_camera * cyl.camera_from_marker)
        .translation
        .z;
    assert!((top - 0.058).abs() < 2e-3, "cylinder top at z = {top}");
}

#[test]
fn the_marker_map_puts_each_marker_where_it_is_drawn() {
    let cell = kitting();
    let map = marker_map_toml(&cell, &RenderConfig::default());
    // A cylinder's marker fits its 40 mm disc; a tray's lies on its floor.
    assert!(
        map.contains("object = \"cylinder_1\"\nclass = \"cylinder\"\nsize_m = 0.026\n"),
        "{map}"
    );
    assert!(map.contains("object = \"tray_1\"\nclass = \"tray\"\nsize_m = 0.04\nobject_from_marker = { p = [0, 0, -0.00699"), "{map}");
    assert!(map.contains("object = \"cube_1\"\nclass = \"cube\"\nsize_m = 0.04\nobject_from_marker = { p = [0, 0, 0.025]"), "{map}");
}
