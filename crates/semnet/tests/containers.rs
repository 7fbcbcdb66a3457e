//! The container predicates under the camera's noise: a static scene of trays with parts in
//! them, parts on spots and a stack, perceived for 10,000 frames, grounds the same triplets at
//! every frame once every object was seen (no chatter), equal to its noise-free grounding (one
//! triplet left open by a band aside) and to the reviewed golden file
//! `tests/golden/containers_static.txt` (`UPDATE_GOLDEN=1` rewrites it).

use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use semnet::{NetworkConfig, SemanticNetwork, Triplet};
use sensing::noise::{Camera, CameraNoise};
use sensing::synth::{paper_cell_header, PAPER_CUBE_SIZE_M};
use sensing::{ClassDecl, ContainerDecl, Frame, Header, ObjectObs, Shape};
use std::collections::BTreeSet;

const CUBE: f64 = PAPER_CUBE_SIZE_M;
/// 200 × 150 × 40 mm outside; a 180 × 130 mm cavity 30 mm deep, so the floor is 10 mm up.
const TRAY: [f64; 3] = [0.20, 0.15, 0.04];
const FLOOR: f64 = 0.01;
/// An upright cylinder, 40 mm across and 60 mm tall.
const PEG: [f64; 3] = [0.04, 0.04, 0.06];

/// The paper's cell (spots a, b, c at x = 0.45, y = −0.15, 0, +0.15) with trays and pegs.
fn header() -> Header {
    let mut header = paper_cell_header();
    let mut tray = ClassDecl::solid(TRAY);
    tray.container = Some(ContainerDecl {
        inner_m: [0.18, 0.13],
        depth_m: 0.03,
        capacity: 3,
    });
    header.classes.insert("tray".to_string(), tray);
    let mut peg = ClassDecl::solid(PEG);
    peg.shape = Shape::Cylinder;
    header.classes.insert("peg".to_string(), peg);
    header
}

fn at(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// The true scene: id, class, pose.
fn scene() -> Vec<(&'static str, &'static str, Pose)> {
    let in_tray = |h: f64| FLOOR + h / 2.0;
    // tray_a on spot_a; tray_b on the bare table, turned 0.4 rad, a cube and a peg in it.
    let (bx, by, byaw) = (0.68, 0.02, 0.4);
    let in_b = |dx: f64, dy: f64| {
        let (s, c) = f64::sin_cos(byaw);
        (bx + c * dx - s * dy, by + s * dx + c * dy)
    };
    let (cx, cy) = in_b(-0.05, 0.02);
    // The peg's perceived centre exactly in the middle of is_inside's lateral band: 5 mm
    // beyond the inner wall (65 mm from the centre along the tray's y), as the Table-3 noise
    // test puts a cube beside its spot. Either value is right; it must not chatter.
    let (px, py) = in_b(0.05, 0.065 + 0.005);
    vec![
        ("tray_a", "tray", at(0.45, -0.15, TRAY[2] / 2.0, 0.0)),
        ("part_1", "cube", at(0.40, -0.16, in_tray(CUBE), 0.2)),
        ("part_2", "cube", at(0.50, -0.13, in_tray(CUBE), -0.1)),
        // A cylinder beside them, well inside the walls: tray_a holds its capacity, 3.
        ("peg_3", "peg", at(0.465, -0.19, in_tray(PEG[2]), 0.0)),
        ("tray_b", "tray", at(bx, by, TRAY[2] / 2.0, byaw)),
        ("part_3", "cube", at(cx, cy, in_tray(CUBE), byaw)),
        ("peg_1", "peg", at(px, py, in_tray(PEG[2]), 0.0)),
        // A tower on spot_b, a peg on spot_c.
        ("base", "cube", at(0.45, 0.0, CUBE / 2.0, 0.05)),
        ("top", "cube", at(0.452, 0.003, 1.5 * CUBE, -0.2)),
        ("peg_2", "peg", at(0.45, 0.15, PEG[2] / 2.0, 0.0)),
        // A cube on the table, on nothing.
        ("loose", "cube", at(0.25, 0.05, CUBE / 2.0, 0.7)),
        // An empty tray on the bare table: the one is_container_empty.
        ("tray_c", "tray", at(0.20, -0.13, TRAY[2] / 2.0, 0.0)),
    ]
}

fn frame(k: usize, objects: Vec<ObjectObs>) -> Frame {
    Frame {
        t: k as f64 / 30.0,
        world_from_gripper: at(0.3, 0.0, 0.4, 0.0),
        gripper_closed: false,
        objects,
        event: None,
    }
}

fn truth(k: usize) -> Frame {
    frame(
        k,
        scene()
            .into_iter()
            .map(|(id, class, pose)| ObjectObs {
                id: id.to_string(),
                class: class.to_string(),
                world_from_object: pose,
            })
            .collect(),
    )
}

fn relations(net: &SemanticNetwork) -> BTreeSet<Triplet> {
    net.snapshot().triplets
}

fn text(triplets: &BTreeSet<Triplet>) -> String {
    triplets
        .iter()
        .map(|t| {
            if t.is_unary() {
                format!("{}({})\n", t.predicate, t.from)
            } else {
                format!("{}({}, {})\n", t.predicate, t.from, t.to)
            }
        })
        .collect()
}

fn check_golden(name: &str, actual: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("creates tests/golden");
        std::fs::write(&path, actual).expect("writes the golden file");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with UPDATE_GOLDEN=1 to create it)",
            path.display()
        )
    });
    assert_eq!(expected, actual, "{} differs", path.display());
}

/// The triplet whose value the band leaves open.
fn in_the_band() -> Triplet {
    Triplet::binary("is_inside", "peg_1", "tray_b")
}

fn without_the_band(triplets: &BTreeSet<Triplet>) -> BTreeSet<Triplet> {
    let mut triplets = triplets.clone();
    triplets.remove(&in_the_band());
    triplets
}

#[test]
fn a_static_scene_with_trays_grounds_without_chatter_under_camera_noise() {
    let header = header();
    let config = NetworkConfig::default();

    // Noise-free: what the scene is.
    let mut exact = SemanticNetwork::new(&header, &config);
    exact.update(&truth(0));
    let truth = relations(&exact);
    for t in [
        Triplet::binary("is_inside", "part_1", "tray_a"),
        Triplet::binary("is_inside", "part_2", "tray_a"),
        Triplet::binary("is_inside", "part_3", "tray_b"),
        Triplet::binary("is_inside", "peg_3", "tray_a"),
        Triplet::unary("is_container_empty", "tray_c"),
        Triplet::binary("is_occupying_spot", "tray_a", "spot_a"),
        Triplet::binary("is_occupying_spot", "base", "spot_b"),
        Triplet::binary("is_occupying_spot", "peg_2", "spot_c"),
        Triplet::binary("is_stacked_on", "top", "base"),
    ] {
        assert!(truth.contains(&t), "{t:?} missing:\n{}", text(&truth));
    }
    for t in &truth {
        // A part in a tray (or in the band of one) is on no spot and not on the tray's rim.
        if ["part_1", "part_2", "part_3", "peg_1", "peg_3"].contains(&t.from.as_str()) {
            assert!(
                t.predicate == "is_inside"
                    || t.predicate == "is_clear_from_top"
                    || t.predicate.starts_with("is_a"),
                "{t:?}"
            );
        }
        // Only the tray with nothing in it is empty (a cube is no container).
        if t.predicate == "is_container_empty" {
            assert_eq!(t.from, "tray_c", "{t:?}");
        }
    }

    // Through the camera: the first complete frame is the scene (the band aside), the golden
    // file, and no frame after it changes a triplet.
    let run = perceive(&header, &config);
    assert!(run.complete < 5, "{}", run.complete);
    assert_eq!(
        text(&without_the_band(&run.first)),
        text(&without_the_band(&truth))
    );
    check_golden("containers_static.txt", &text(&run.first));
    assert!(
        run.changes.is_empty(),
        "{} frames change, first {:?}",
        run.changes.len(),
        run.changes.first()
    );

    // The network's belief is a possible scene (parts on the trays' floors, within their
    // walls) that grounds back to the same triplets, as `semskill scene` and `problem` use it.
    let belief = run.network.snapshot();
    let scene_frame = semnet::scene::belief_frame(&belief, 0.0);
    // (The band's triplet may reground either way: a fresh network takes the midpoint.)
    let (lacks, adds) =
        semnet::scene::regrounding_differences(&header, &config, &belief, &scene_frame);
    assert!(
        lacks.iter().chain(&adds).all(|t| *t == in_the_band()),
        "{lacks:?} {adds:?}"
    );
    let plausibility = semnet::PlausibilityConfig::default();
    assert_eq!(
        semnet::check_scene(&header, &scene_frame, &belief, &plausibility),
        None
    );
    // The support prior: parts at their tray's floor, the tray on spot_a's surface.
    let z = |id: &str| belief.nodes[id].world_from_node.translation.z;
    assert!(
        (z("tray_a") - TRAY[2] / 2.0).abs() < 1e-9,
        "{}",
        z("tray_a")
    );
    assert!(
        (z("part_1") - (FLOOR + CUBE / 2.0)).abs() < 1e-9,
        "{}",
        z("part_1")
    );

    // The same stream without hysteresis chatters, in the band's triplet only: the noise does
    // reach the band, and the other measures stay clear of theirs.
    let plain = NetworkConfig {
        hysteresis: false,
        ..config.clone()
    };
    let run = perceive(&header, &plain);
    assert!(run.changes.len() > 10, "{}", run.changes.len());
    let band = format!("{:?}", in_the_band());
    for (k, differ) in &run.changes {
        assert_eq!(differ, &band, "frame {k}");
    }
}

/// A run of the scene through the camera.
struct Run {
    /// The first frame in which every object has been seen (a detection may drop out).
    complete: usize,
    /// The triplets at that frame.
    first: BTreeSet<Triplet>,
    /// Each later frame whose triplets differ from the first's, with the triplets that differ.
    changes: Vec<(usize, String)>,
    /// The network after the last frame.
    network: SemanticNetwork,
}

/// The scene through the §8 camera model (a static bias per object, σ ≈ 5 mm along the ray,
/// flips and dropouts; fixed seed) for 10,000 frames.
fn perceive(header: &Header, config: &NetworkConfig) -> Run {
    let mut camera = Camera::overhead(CameraNoise::default(), 14);
    let mut net = SemanticNetwork::new(header, config);
    let mut first: Option<(usize, BTreeSet<Triplet>)> = None;
    let mut changes = Vec::new();
    for k in 0..10_000 {
        let seen: Vec<ObjectObs> = scene()
            .into_iter()
            .filter_map(|(id, class, pose)| camera.observe(id, class, &pose, false))
            .collect();
        net.update(&frame(k, seen));
        let now = relations(&net);
        match &first {
            None if net.snapshot().nodes.len() == 1 + 3 + scene().len() => {
                first = Some((k, now));
            }
            None => {}
            Some((_, first)) if *first != now => {
                let differ: Vec<String> = now
                    .symmetric_difference(first)
                    .map(|t| format!("{t:?}"))
                    .collect();
                changes.push((k, differ.join(" ")));
            }
            Some(_) => {}
        }
    }
    let (complete, first) = first.expect("every object is seen at least once");
    Run {
        complete,
        first,
        changes,
        network: net,
    }
}
