//! Unit tests of `frame`, beside the code they test.

use super::*;
use crate::effects::ground_skill;
use semnet::{NodeInfo, NodeKind, PredicateInfo};

fn vocab() -> Vocabulary {
    let p = |name: &str, arity, spatial| PredicateInfo {
        name: name.into(),
        arity,
        spatial,
        symmetric: false,
    };
    Vocabulary {
        holding: "holding".into(),
        predicates: vec![
            p("holding", 2, false),
            p("on", 2, true),
            p("touching", 2, false),
        ],
    }
}

fn node(kind: NodeKind, x: f64) -> NodeInfo {
    NodeInfo {
        kind,
        class: "cube".into(),
        world_from_node: Pose::translation(x, 0.0, 0.0),
    }
}

fn snap(nodes: &[(&str, f64)], triplets: &[(&str, &str, &str)]) -> Snapshot {
    let mut s = Snapshot::default();
    for (id, x) in nodes {
        let kind = if *id == "g" {
            NodeKind::Gripper
        } else {
            NodeKind::Object
        };
        s.nodes.insert(id.to_string(), node(kind, *x));
    }
    for (p, a, b) in triplets {
        s.triplets.insert(Triplet::binary(p, a, b));
    }
    s
}

fn choose(start: &Snapshot, end: &Snapshot) -> FrameChoice {
    let g = ground_skill(start, end, &vocab());
    choose_frame(&g, start, end, &vocab(), &Context::default()).expect("poses present")
}

#[test]
fn natural_order_reads_numbers_as_numbers() {
    assert_eq!(natural_cmp("n7", "n10"), Ordering::Less);
    assert_eq!(natural_cmp("n10", "n7"), Ordering::Greater);
    assert_eq!(natural_cmp("a", "b"), Ordering::Less);
    assert_eq!(natural_cmp("n07", "n7"), Ordering::Less);
    assert_eq!(natural_cmp("n7", "n7"), Ordering::Equal);
}

#[test]
fn every_branch_of_the_tree() {
    let nodes = [("g", 0.0), ("a", 1.0), ("b", 2.0), ("c", 3.0)];
    // 1a: released onto b: frame b at end.
    let c = choose(
        &snap(&nodes, &[("holding", "g", "a")]),
        &snap(&nodes, &[("on", "a", "b")]),
    );
    assert_eq!(
        c.branch,
        Branch::Released {
            object: "a".into(),
            onto: Some("b".into())
        }
    );
    assert_eq!(c.node, Some(("b".into(), NodePoseAt::End)));
    assert_eq!(c.world_from_frame.translation.vector.x, 2.0);
    // 1b: released, a non-spatial relation only: world.
    let c = choose(
        &snap(&nodes, &[("holding", "g", "a")]),
        &snap(&nodes, &[("touching", "a", "b")]),
    );
    assert_eq!(
        c.branch,
        Branch::Released {
            object: "a".into(),
            onto: None
        }
    );
    assert_eq!(c.node, None);
    // 2: grasped: frame a at start (a moves: its end pose differs).
    let end_nodes = [("g", 0.0), ("a", 9.0), ("b", 2.0), ("c", 3.0)];
    let c = choose(
        &snap(&nodes, &[("on", "a", "b")]),
        &snap(&end_nodes, &[("holding", "g", "a")]),
    );
    assert_eq!(c.branch, Branch::Grasped { object: "a".into() });
    assert_eq!(c.node, Some(("a".into(), NodePoseAt::Start)));
    assert_eq!(c.world_from_frame.translation.vector.x, 1.0);
    // 3a: held throughout, used on c.
    let c = choose(
        &snap(&nodes, &[("holding", "g", "a")]),
        &snap(&nodes, &[("holding", "g", "a"), ("on", "a", "c")]),
    );
    assert_eq!(
        c.branch,
        Branch::HeldThroughout {
            object: "a".into(),
            onto: Some("c".into())
        }
    );
    assert_eq!(c.node, Some(("c".into(), NodePoseAt::End)));
    // 3b: held throughout, nothing new.
    let c = choose(
        &snap(&nodes, &[("holding", "g", "a")]),
        &snap(&nodes, &[("holding", "g", "a"), ("touching", "b", "c")]),
    );
    assert_eq!(
        c.branch,
        Branch::HeldThroughout {
            object: "a".into(),
            onto: None
        }
    );
    assert_eq!(c.node, None);
    // 4: nothing held.
    let c = choose(
        &snap(&nodes, &[("on", "a", "b")]),
        &snap(&nodes, &[("on", "a", "c")]),
    );
    assert_eq!(c.branch, Branch::NothingHeld);
    assert_eq!(c.world_from_frame, Pose::identity());
}

#[test]
fn tie_break_prefers_the_nearest_then_the_greatest_id() {
    let start = |n: &[(&str, f64)]| snap(n, &[("holding", "g", "a")]);
    let end = |n: &[(&str, f64)]| snap(n, &[("on", "a", "b"), ("on", "a", "c"), ("on", "a", "c2")]);
    // a at 0.5: b (0.5 away) is nearer than c (2.5) and c2 (5.5).
    let nodes = [("g", 0.0), ("a", 0.5), ("b", 1.0), ("c", 3.0), ("c2", 6.0)];
    assert_eq!(
        choose(&start(&nodes), &end(&nodes)).node,
        Some(("b".into(), NodePoseAt::End))
    );
    // a exactly between b and c: tie, the greatest id among the tied (c, not c2 which is far).
    let nodes = [("g", 0.0), ("a", 2.0), ("b", 1.0), ("c", 3.0), ("c2", 6.0)];
    assert_eq!(
        choose(&start(&nodes), &end(&nodes)).node,
        Some(("c".into(), NodePoseAt::End))
    );
}

#[test]
fn a_missing_pose_is_an_error() {
    let nodes = [("g", 0.0), ("a", 1.0)];
    let start = snap(&nodes, &[("holding", "g", "a")]);
    let end = snap(&nodes, &[("on", "a", "ghost")]);
    let g = ground_skill(&start, &end, &vocab());
    let err = choose_frame(&g, &start, &end, &vocab(), &Context::default())
        .expect_err("ghost has no pose");
    assert!(matches!(err, Error::MissingPose { node, .. } if node == "ghost"));
}
