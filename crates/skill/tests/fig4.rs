//! Golden test: the worked example of docs/method.md §7 (Fig. 4 of the paper), from hand-made
//! snapshots: exact Π sets, lifted precondition and effect, and the frame z = n7.

mod common;

use geom::Pose;
use semnet::{NodeInfo, NodeKind, PredicateInfo, Snapshot, Triplet, Vocabulary};
use skill::{
    domain_from_library, ground_skill, learn_skill, Demonstration, Library, Source, Waypoint,
};
use std::collections::BTreeSet;

fn vocab(close_to_symmetric: bool) -> Vocabulary {
    let p = |name: &str, spatial, symmetric| PredicateInfo {
        name: name.into(),
        arity: 2,
        spatial,
        symmetric,
    };
    Vocabulary {
        holding: "holding".into(),
        predicates: vec![
            p("holding", false, false),
            p("on_top", true, false),
            p("close_to", true, close_to_symmetric),
            p("has", false, false),
        ],
    }
}

fn node(kind: NodeKind, class: &str, xyz: [f64; 3]) -> NodeInfo {
    NodeInfo {
        kind,
        class: class.into(),
        world_from_node: Pose::translation(xyz[0], xyz[1], xyz[2]),
    }
}

/// The scene of Fig. 4: cubes n4 and n7 side by side, the cylinder n5 held above them at the
/// start and lying across both (centred between them) at the end.
fn snapshots() -> (Snapshot, Snapshot) {
    let mut start = Snapshot::default();
    start.nodes.insert(
        "n1".into(),
        node(NodeKind::Object, "pyramid", [0.3, -0.2, 0.075]),
    );
    start.nodes.insert(
        "n2".into(),
        node(NodeKind::Object, "cube", [0.3, -0.2, 0.025]),
    );
    start.nodes.insert(
        "n3".into(),
        node(NodeKind::Gripper, "gripper", [0.5, 0.0, 0.3]),
    );
    start.nodes.insert(
        "n4".into(),
        node(NodeKind::Object, "cube", [0.5, -0.03, 0.025]),
    );
    start.nodes.insert(
        "n5".into(),
        node(NodeKind::Object, "cylinder", [0.5, 0.0, 0.28]),
    );
    start
        .nodes
        .insert("n6".into(), node(NodeKind::World, "robot", [0.0, 0.0, 0.0]));
    start.nodes.insert(
        "n7".into(),
        node(NodeKind::Object, "cube", [0.5, 0.03, 0.025]),
    );
    let mut end = start.clone();
    end.nodes.insert(
        "n3".into(),
        node(NodeKind::Gripper, "gripper", [0.5, 0.0, 0.2]),
    );
    end.nodes.insert(
        "n5".into(),
        node(NodeKind::Object, "cylinder", [0.5, 0.0, 0.07]),
    );
    let common = [
        ("on_top", "n1", "n2"),
        ("close_to", "n7", "n4"),
        ("has", "n6", "n3"),
    ];
    for (p, a, b) in common {
        start.triplets.insert(Triplet::binary(p, a, b));
        end.triplets.insert(Triplet::binary(p, a, b));
    }
    start
        .triplets
        .insert(Triplet::binary("holding", "n3", "n5"));
    end.triplets.insert(Triplet::binary("on_top", "n5", "n4"));
    end.triplets.insert(Triplet::binary("on_top", "n5", "n7"));
    (start, end)
}

fn set(ts: &[(&str, &str, &str)]) -> BTreeSet<Triplet> {
    ts.iter()
        .map(|(p, a, b)| Triplet::binary(p, a, b))
        .collect()
}

/// Waypoints of the paper's generated example (0, 0, 200 mm), (0, 0, 100 mm), open,
/// (0, 0, −100 mm) relative to z = n7, tool pointing down.
fn demonstration(start: Snapshot, end: Snapshot) -> Demonstration {
    let world_from_z = end.nodes["n7"].world_from_node;
    let tool_down = Pose::rotation(geom::nalgebra::Vector3::x() * std::f64::consts::PI);
    let waypoint = |z: f64, closed| Waypoint {
        world_from_gripper: world_from_z * Pose::translation(0.0, 0.0, z) * tool_down,
        closed,
        line: 3,
    };
    Demonstration {
        index: 0,
        source: Source {
            recording: "fig4.jsonl".into(),
            first_line: 2,
            last_line: 40,
        },
        g_start: start,
        g_end: end,
        waypoints: vec![
            waypoint(0.2, true),
            waypoint(0.1, true),
            waypoint(0.1, false),
            waypoint(-0.1, false),
        ],
        gripper_closed_at_start: true,
        duration_s: 3.9,
    }
}

#[test]
fn fig4_effect_sets_and_nodes_of_interest() {
    let (start, end) = snapshots();
    let g = ground_skill(&start, &end, &vocab(false));
    assert_eq!(
        g.effects.added,
        set(&[("on_top", "n5", "n4"), ("on_top", "n5", "n7")])
    );
    assert_eq!(g.effects.deleted, set(&[("holding", "n3", "n5")]));
    assert_eq!(
        g.effects.invariant,
        set(&[
            ("on_top", "n1", "n2"),
            ("close_to", "n7", "n4"),
            ("has", "n6", "n3")
        ])
    );
    let noi: BTreeSet<String> = ["n3", "n4", "n5", "n7"]
        .iter()
        .map(std::string::ToString::to_string)
        .collect();
    assert_eq!(g.nodes_of_interest, noi);
    assert_eq!(
        g.effects.invariant_among(&noi),
        set(&[("close_to", "n7", "n4")])
    );
    assert_eq!(
        g.precondition,
        set(&[("holding", "n3", "n5"), ("close_to", "n7", "n4")])
    );
}

#[test]
fn fig4_lifted_action_and_frame() {
    let (start, end) = snapshots();
    let demo = demonstration(start, end.clone());
    let skill = learn_skill(&demo, &vocab(false)).expect("learns");
    let binding: Vec<(&str, &str)> = skill
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), p.bound_to.as_str()))
        .collect();
    assert_eq!(
        binding,
        [("g", "n3"), ("x", "n5"), ("y", "n4"), ("z", "n7")]
    );
    let render = |atoms: &[skill::LiftedAtom]| -> Vec<String> {
        atoms
            .iter()
            .map(|a| format!("({} ?{})", a.predicate, a.args.join(" ?")))
            .collect()
    };
    assert_eq!(
        render(&skill.precondition),
        [
            "(is_a_gripper ?g)",
            "(is_a_cylinder ?x)",
            "(is_a_cube ?y)",
            "(is_a_cube ?z)",
            "(close_to ?z ?y)",
            "(holding ?g ?x)"
        ]
    );
    assert_eq!(render(&skill.add), ["(on_top ?x ?y)", "(on_top ?x ?z)"]);
    assert_eq!(render(&skill.delete), ["(holding ?g ?x)"]);
    // Frame: z (n7) at the end; the tie between n4 and n7 (equidistant) goes to n7.
    assert_eq!(skill.frame.branch, "released_onto");
    assert_eq!(skill.frame.parameter.as_deref(), Some("z"));
    assert_eq!(skill.frame.at, Some(skill::NodePoseAt::End));
    assert_eq!(skill.frame.world_from_frame.p, [0.5, 0.03, 0.025]);
    // Waypoints re-expressed in z: (0, 0, 0.2), (0, 0, 0.1), (0, 0, 0.1), (0, 0, -0.1).
    let heights: Vec<f64> = skill
        .waypoints
        .iter()
        .map(|w| w.frame_from_gripper.p[2])
        .collect();
    for (got, want) in heights.iter().zip([0.2, 0.1, 0.1, -0.1]) {
        assert!((got - want).abs() < 1e-12, "{heights:?}");
    }
    for w in &skill.waypoints {
        assert!(w.frame_from_gripper.p[0].abs() < 1e-12 && w.frame_from_gripper.p[1].abs() < 1e-12);
    }
    assert_eq!(skill.kind, skill::SkillKind::Stack);

    let mut lib = Library::new();
    lib.add(skill);
    common::check_golden("fig4.skills.json", &lib.to_json_string().expect("writes"));
    let domain = domain_from_library(&lib, &vocab(false), "fig4").expect("domain");
    common::check_golden("fig4.domain.pddl", &pddl::print_domain(&domain));
    // The golden library reads back to the same library.
    assert_eq!(
        Library::from_json_str(&lib.to_json_string().expect("writes")).expect("reads back"),
        lib
    );
}

#[test]
fn fig4_with_symmetric_close_to_prints_the_papers_order() {
    let (start, end) = snapshots();
    let skill = learn_skill(&demonstration(start, end), &vocab(true)).expect("learns");
    let close: Vec<&Vec<String>> = skill
        .precondition
        .iter()
        .filter(|a| a.predicate == "close_to")
        .map(|a| &a.args)
        .collect();
    // Canonical order n4 < n7: (close_to ?y ?z), as the paper prints it.
    assert_eq!(close, [&vec!["y".to_string(), "z".to_string()]]);
}
