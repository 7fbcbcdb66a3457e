//! Unit tests of `svg.rs`.

use super::*;
use crate::triplet::NodeInfo;
use geom::Pose;

fn node(kind: NodeKind, class: &str) -> NodeInfo {
    NodeInfo {
        kind,
        class: class.to_string(),
        world_from_node: Pose::identity(),
    }
}

/// spot_a ← yellow ← red (a tower of two), spot_b empty, green held.
fn cell() -> Snapshot {
    let mut s = Snapshot::default();
    s.nodes
        .insert("gripper".into(), node(NodeKind::Gripper, "gripper"));
    for spot in ["spot_a", "spot_b"] {
        s.nodes.insert(spot.into(), node(NodeKind::Spot, "spot"));
    }
    for cube in ["cube_yellow", "cube_red", "cube_green"] {
        s.nodes.insert(cube.into(), node(NodeKind::Object, "cube"));
    }
    for t in [
        Triplet::unary("is_a_gripper", "gripper"),
        Triplet::unary("is_a_spot", "spot_a"),
        Triplet::unary("is_a_spot", "spot_b"),
        Triplet::unary("is_spot_empty", "spot_b"),
        Triplet::unary("is_a_cube", "cube_red"),
        Triplet::unary("is_clear_from_top", "cube_red"),
        Triplet::binary("is_occupying_spot", "cube_yellow", "spot_a"),
        Triplet::binary("is_stacked_on", "cube_red", "cube_yellow"),
        Triplet::binary("is_holding", "gripper", "cube_green"),
    ] {
        s.triplets.insert(t);
    }
    s
}

#[test]
fn towers_stand_on_their_spots_and_the_gripper_holds_from_above() {
    let snapshot = cell();
    let (cells, top, columns) = layout(&snapshot);
    assert_eq!(cells["spot_a"], (0.0, 0));
    assert_eq!(cells["cube_yellow"], (0.0, 1));
    assert_eq!(cells["cube_red"], (0.0, 2));
    assert_eq!(cells["spot_b"], (1.0, 0));
    // Above the highest tower (level 2): the held cube, then the gripper over it.
    assert_eq!(cells["cube_green"], (2.0, 3));
    assert_eq!(cells["gripper"], (2.0, 4));
    assert_eq!((top, columns), (4, 3));
}

#[test]
fn two_cubes_on_one_spot_share_it_and_a_free_gripper_is_on_top() {
    let mut s = Snapshot::default();
    s.nodes
        .insert("g".into(), node(NodeKind::Gripper, "gripper"));
    s.nodes.insert("spot".into(), node(NodeKind::Spot, "spot"));
    for cube in ["a", "b", "loose"] {
        s.nodes.insert(cube.into(), node(NodeKind::Object, "cube"));
    }
    s.triplets
        .insert(Triplet::binary("is_occupying_spot", "a", "spot"));
    s.triplets
        .insert(Triplet::binary("is_occupying_spot", "b", "spot"));
    let (cells, top, columns) = layout(&s);
    assert_eq!(cells["spot"], (0.5, 0));
    assert_eq!(cells["a"], (0.0, 1));
    assert_eq!(cells["b"], (1.0, 1));
    assert_eq!(cells["loose"], (2.0, 1));
    assert_eq!(cells["g"], (3.0, 2));
    assert_eq!((top, columns), (2, 4));
}

#[test]
fn a_support_cycle_is_still_drawn_once_per_node() {
    let mut s = Snapshot::default();
    for cube in ["a", "b"] {
        s.nodes.insert(cube.into(), node(NodeKind::Object, "cube"));
    }
    s.triplets
        .insert(Triplet::binary("is_stacked_on", "a", "b"));
    s.triplets
        .insert(Triplet::binary("is_stacked_on", "b", "a"));
    let (cells, _, _) = layout(&s);
    // No spots: the first of the cycle stands on the bottom row, the other on it.
    assert_eq!(cells["a"], (0.0, 0));
    assert_eq!(cells["b"], (0.0, 1));
    let svg = to_svg(&s);
    assert_eq!(svg.matches("class=\"edge\"").count(), 2, "{svg}");
}

#[test]
fn every_node_and_arc_is_drawn_with_its_label() {
    let svg = to_svg(&cell());
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.ends_with("</svg>\n"));
    for id in [
        "gripper",
        "spot_a",
        "spot_b",
        "cube_yellow",
        "cube_red",
        "cube_green",
    ] {
        assert!(svg.contains(&format!("data-id=\"{id}\"")), "{id}");
    }
    assert!(svg.contains(
        "data-from=\"cube_red\" data-to=\"cube_yellow\" data-predicate=\"is_stacked_on\""
    ));
    assert_eq!(svg.matches("class=\"edge\"").count(), 3);
    // Unary predicates label their node; class predicates do not.
    assert!(svg.contains(">is_clear_from_top</tspan>"));
    assert!(!svg.contains(">is_a_cube<"));
    assert_eq!(svg, to_svg(&cell()), "deterministic");
}

#[test]
fn hostile_ids_are_escaped() {
    let mut s = Snapshot::default();
    let id = "<a href=\"x\">&'\u{1}";
    s.nodes.insert(id.into(), node(NodeKind::Object, "cu<be"));
    let svg = to_svg(&s);
    assert!(
        svg.contains("data-id=\"&lt;a href=&quot;x&quot;&gt;&amp;&apos;\u{FFFD}\""),
        "{svg}"
    );
    assert!(svg.contains("(cu&lt;be)"), "{svg}");
    assert!(!svg.contains("<a "), "{svg}");
}

proptest::proptest! {
    /// Any ids and classes give well-formed XML that names every node and arc.
    #[test]
    fn any_ids_give_valid_svg(a in proptest::prelude::any::<String>(), b in proptest::prelude::any::<String>(), class in proptest::prelude::any::<String>()) {
        proptest::prop_assume!(a != b);
        let mut s = Snapshot::default();
        s.nodes.insert(a.clone(), node(NodeKind::Object, &class));
        s.nodes.insert(b.clone(), node(NodeKind::Spot, "spot"));
        s.triplets.insert(Triplet::binary("is_occupying_spot", &a, &b));
        let svg = to_svg(&s);
        let doc = roxmltree::Document::parse(&svg).map_err(|e| proptest::test_runner::TestCaseError::fail(format!("{e}: {svg}")))?;
        let nodes = doc.descendants().filter(|n| n.attribute("data-id").is_some()).count();
        let edges = doc.descendants().filter(|n| n.attribute("data-predicate").is_some()).count();
        proptest::prop_assert_eq!((nodes, edges), (2, 1));
    }
}

#[test]
fn numbers_are_stable() {
    assert_eq!(num(12.0), "12");
    assert_eq!(num(12.25), "12.3");
    assert_eq!(num(-0.01), "0");
    assert_eq!(num(3.04), "3");
}

#[test]
fn a_cylinder_is_drawn_as_one_and_a_tray_as_an_open_box_around_its_parts() {
    let mut s = Snapshot::default();
    s.nodes
        .insert("spot_a".into(), node(NodeKind::Spot, "spot"));
    s.nodes.insert("bay_1".into(), node(NodeKind::Spot, "spot"));
    s.nodes
        .insert("cylinder_1".into(), node(NodeKind::Object, "cylinder"));
    s.nodes
        .insert("cube_1".into(), node(NodeKind::Object, "cube"));
    s.nodes
        .insert("tray_1".into(), node(NodeKind::Object, "tray"));
    for t in [
        Triplet::binary("is_occupying_spot", "tray_1", "bay_1"),
        Triplet::binary("is_occupying_spot", "cube_1", "spot_a"),
        Triplet::binary("is_inside", "cylinder_1", "tray_1"),
    ] {
        s.triplets.insert(t);
    }
    let mut classes = BTreeMap::new();
    classes.insert("cube".to_string(), ClassDecl::solid([0.05; 3]));
    classes.insert(
        "cylinder".to_string(),
        ClassDecl {
            shape: Shape::Cylinder,
            ..ClassDecl::solid([0.04, 0.04, 0.05])
        },
    );
    classes.insert(
        "tray".to_string(),
        ClassDecl {
            container: Some(sensing::ContainerDecl {
                inner_m: [0.11, 0.11],
                depth_m: 0.022,
                capacity: 1,
            }),
            ..ClassDecl::solid([0.13, 0.13, 0.03])
        },
    );
    let svg = to_svg_with_classes(&s, &classes);
    assert!(
        svg.contains("class=\"node object cylinder\" data-id=\"cylinder_1\""),
        "{svg}"
    );
    assert!(
        svg.contains("class=\"node object container\" data-id=\"tray_1\""),
        "{svg}"
    );
    assert!(
        svg.contains("class=\"node object\" data-id=\"cube_1\""),
        "{svg}"
    );
    assert_eq!(svg.matches("class=\"container-walls\"").count(), 1);
    // The cylinder stands one row above its tray, in the tray's column, inside its walls.
    let y_of = |id: &str| -> f64 {
        let at = svg.find(&format!("data-id=\"{id}\"><title>")).expect(id);
        let rest = &svg[at..];
        let y = rest.find(" y=\"").expect("y") + 4;
        rest[y..rest[y..].find('"').unwrap() + y]
            .parse()
            .expect("number")
    };
    assert!(y_of("cylinder_1") < y_of("tray_1"));
    let walls = &svg[svg.find("container-walls").unwrap()..];
    let d = &walls[walls.find(" d=\"M").unwrap() + 5..];
    let left: f64 = d[..d.find(',').unwrap()].parse().unwrap();
    let cx = |id: &str| -> f64 {
        let at = svg.find(&format!("data-id=\"{id}\"><title>")).expect(id);
        let rest = &svg[at..];
        let x = rest.find("<tspan x=\"").expect("x") + 10;
        rest[x..rest[x..].find('"').unwrap() + x]
            .parse()
            .expect("number")
    };
    assert!(left < cx("cylinder_1") && (cx("cylinder_1") - cx("tray_1")).abs() < 1e-9);
    // Without the classes, the same snapshot is all boxes.
    let plain = to_svg(&s);
    assert!(!plain.contains("cylinder\" data-id") && plain.contains("container-walls"));
}

#[test]
fn an_id_prefix_renames_every_id_and_its_references_and_nothing_else() {
    let plain = to_svg(&cell());
    let prefixed = to_svg_with_id_prefix(&cell(), &BTreeMap::new(), "live-");
    let doc = roxmltree::Document::parse(&prefixed).expect("XML");
    let ids: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("id"))
        .collect();
    assert_eq!(ids, ["live-arrow"], "{prefixed}");
    // Every arc's arrowhead names the drawing's own marker.
    let ends: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("marker-end"))
        .collect();
    assert_eq!(ends, ["url(#live-arrow)"; 3], "{prefixed}");
    // Apart from the ids, the bytes of the unprefixed drawing.
    assert_eq!(
        prefixed
            .replace("id=\"live-arrow\"", "id=\"arrow\"")
            .replace("url(#live-arrow)", "url(#arrow)"),
        plain
    );
    assert_eq!(to_svg_with_id_prefix(&cell(), &BTreeMap::new(), ""), plain);
    // A prefix that would break out of the attribute is escaped.
    let hostile = to_svg_with_id_prefix(&cell(), &BTreeMap::new(), "\"><x");
    assert!(hostile.contains("id=\"&quot;&gt;&lt;xarrow\""), "{hostile}");
    roxmltree::Document::parse(&hostile).expect("still XML");
}
