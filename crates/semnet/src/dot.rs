//! Graphviz DOT of a network snapshot, the picture of the paper's Fig. 2.
//!
//! One node per network node, labelled with its id, its class and the non-class unary predicates
//! true of it; one arc per binary triplet, labelled with the predicate. Output is sorted (nodes
//! by id, arcs by source, target, predicate), so the same snapshot always gives the same text.
//!
//! Towers are drawn upright, as in the cell: arcs run from a triplet's first node to its second
//! and `dot` ranks top to bottom, so a cube stacked on another is above it and the gripper is
//! above what it holds; the spots share the bottom rank (in id order, left to right) and the
//! gripper the top one.
//! Ids are always quoted and escaped: `"` and `\` are backslash-escaped, control characters
//! become U+FFFD, so no id can end a string early or inject DOT.

use crate::triplet::{NodeKind, Snapshot, Triplet};
use crate::vocab::class_predicate;
use std::fmt::Write;

/// The snapshot as a `digraph`.
pub fn to_dot(snapshot: &Snapshot) -> String {
    let mut out = String::new();
    out.push_str("digraph semantic_network {\n");
    out.push_str("  graph [rankdir=TB, fontname=\"Helvetica\"];\n");
    out.push_str("  node [fontname=\"Helvetica\", fontsize=11];\n");
    out.push_str("  edge [fontname=\"Helvetica\", fontsize=10];\n");

    for (id, node) in &snapshot.nodes {
        let kind_class = match node.kind {
            NodeKind::Gripper => "gripper",
            NodeKind::Spot => "spot",
            NodeKind::Object => "object",
            NodeKind::World => "world",
        };
        let class_predicates = [class_predicate(kind_class), class_predicate(&node.class)];
        let mut label = format!("{}\n({})", escape(id), escape(&node.class));
        for t in snapshot
            .triplets
            .iter()
            .filter(|t| t.is_unary() && &t.from == id)
        {
            if !class_predicates.contains(&t.predicate) {
                label.push('\n');
                label.push_str(&escape(&t.predicate));
            }
        }
        let shape = match node.kind {
            NodeKind::Gripper => "shape=hexagon",
            NodeKind::Spot => "shape=box, style=dashed",
            NodeKind::Object => "shape=box, style=rounded",
            NodeKind::World => "shape=doublecircle",
        };
        // Graphviz reads "\n" inside a quoted label as a line break.
        let label = label.replace('\n', "\\n");
        let _ = writeln!(
            out,
            "  \"{}\" [label=\"{}\", {}];",
            escape(id),
            label,
            shape
        );
    }

    let ids_of = |kind: NodeKind| -> Vec<String> {
        snapshot
            .nodes
            .iter()
            .filter(|(_, node)| node.kind == kind)
            .map(|(id, _)| format!("\"{}\"", escape(id)))
            .collect()
    };
    let grippers = ids_of(NodeKind::Gripper);
    if !grippers.is_empty() {
        let _ = writeln!(out, "  {{ rank=source; {}; }}", grippers.join("; "));
    }
    let spots = ids_of(NodeKind::Spot);
    if !spots.is_empty() {
        let _ = writeln!(out, "  {{ rank=sink; {}; }}", spots.join("; "));
    }
    if spots.len() > 1 {
        // Invisible arcs within the bottom rank keep the spots in id order, left to right.
        let _ = writeln!(out, "  {} [style=invis];", spots.join(" -> "));
    }

    let mut arcs: Vec<&Triplet> = snapshot.triplets.iter().filter(|t| !t.is_unary()).collect();
    arcs.sort_by(|a, b| (&a.from, &a.to, &a.predicate).cmp(&(&b.from, &b.to, &b.predicate)));
    for t in arcs {
        let _ = writeln!(
            out,
            "  \"{}\" -> \"{}\" [label=\"{}\"];",
            escape(&t.from),
            escape(&t.to),
            escape(&t.predicate)
        );
    }
    out.push_str("}\n");
    out
}

/// Text safe inside a DOT double-quoted string.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triplet::NodeInfo;
    use geom::Pose;
    use proptest::prelude::*;

    fn node(kind: NodeKind, class: &str) -> NodeInfo {
        NodeInfo {
            kind,
            class: class.to_string(),
            world_from_node: Pose::identity(),
        }
    }

    fn fig2_like() -> Snapshot {
        let mut s = Snapshot::default();
        s.nodes
            .insert("g".into(), node(NodeKind::Gripper, "gripper"));
        s.nodes
            .insert("spot_a".into(), node(NodeKind::Spot, "spot"));
        s.nodes
            .insert("yellow".into(), node(NodeKind::Object, "cube"));
        s.nodes.insert("red".into(), node(NodeKind::Object, "cube"));
        for t in [
            Triplet::unary("is_a_gripper", "g"),
            Triplet::unary("is_gripper_empty", "g"),
            Triplet::unary("is_a_spot", "spot_a"),
            Triplet::unary("is_an_object", "yellow"),
            Triplet::unary("is_a_cube", "yellow"),
            Triplet::unary("is_an_object", "red"),
            Triplet::unary("is_a_cube", "red"),
            Triplet::unary("is_clear_from_top", "red"),
            Triplet::binary("is_occupying_spot", "yellow", "spot_a"),
            Triplet::binary("is_stacked_on", "red", "yellow"),
        ] {
            s.triplets.insert(t);
        }
        s
    }

    #[test]
    fn nodes_and_arcs_of_a_small_scene() {
        let dot = to_dot(&fig2_like());
        let expected = "digraph semantic_network {
  graph [rankdir=TB, fontname=\"Helvetica\"];
  node [fontname=\"Helvetica\", fontsize=11];
  edge [fontname=\"Helvetica\", fontsize=10];
  \"g\" [label=\"g\\n(gripper)\\nis_gripper_empty\", shape=hexagon];
  \"red\" [label=\"red\\n(cube)\\nis_clear_from_top\", shape=box, style=rounded];
  \"spot_a\" [label=\"spot_a\\n(spot)\", shape=box, style=dashed];
  \"yellow\" [label=\"yellow\\n(cube)\", shape=box, style=rounded];
  { rank=source; \"g\"; }
  { rank=sink; \"spot_a\"; }
  \"red\" -> \"yellow\" [label=\"is_stacked_on\"];
  \"yellow\" -> \"spot_a\" [label=\"is_occupying_spot\"];
}
";
        assert_eq!(dot, expected);
    }

    #[test]
    fn hostile_ids_stay_inside_their_quotes() {
        let mut s = Snapshot::default();
        let id = "a\"]; x -> y; \"\\";
        s.nodes
            .insert(id.into(), node(NodeKind::Object, "cu\"be\n"));
        s.triplets
            .insert(Triplet::binary("p", id, id.trim_end_matches('\\')));
        let dot = to_dot(&s);
        assert!(dot.contains("\"a\\\"]; x -> y; \\\"\\\\\""), "{dot}");
        // The newline of the class cannot break the line; the whole graph stays 7 lines.
        assert!(dot.contains("(cu\\\"be\u{FFFD})"), "{dot}");
        assert_eq!(dot.lines().count(), 4 + 1 + 1 + 1, "{dot}");
        let arc = dot.lines().nth(5).expect("the arc line");
        assert!(arc.starts_with("  \"a\\\"]; x -> y; "), "{arc}");
        assert!(arc.ends_with("[label=\"p\"];"), "{arc}");
    }

    proptest! {
        /// Every line of the output has balanced, unescaped quotes: no id can break out.
        #[test]
        fn quotes_balance_for_any_id(id in any::<String>(), class in any::<String>()) {
            let mut s = Snapshot::default();
            s.nodes.insert(id.clone(), node(NodeKind::Object, &class));
            s.triplets.insert(Triplet::binary("is_stacked_on", &id, "other"));
            let dot = to_dot(&s);
            for line in dot.lines() {
                let mut quotes = 0;
                let mut escaped = false;
                for c in line.chars() {
                    match c {
                        '\\' if !escaped => escaped = true,
                        '"' if !escaped => quotes += 1,
                        _ => escaped = false,
                    }
                    if c != '\\' { escaped = false; }
                }
                prop_assert_eq!(quotes % 2, 0, "{}", line);
            }
            prop_assert_eq!(dot.lines().count(), 4 + 1 + 1 + 1);
        }
    }
}
