//! An SVG picture of a network snapshot drawn like the cell, without Graphviz.
//!
//! A tabletop network is small and structured, so a layout of its own reads better than a
//! general graph layout: the spots stand side by side on a table line at the bottom (in id
//! order), each tower rises upright over the spot it occupies (a cube above the one it is
//! stacked on), objects on no spot stand beside them, and the gripper hangs above everything
//! with what it holds just below it; a container is an open box whose walls rise around the
//! parts inside it, a cylinder is drawn as one (shapes from the header's classes, with
//! [`to_svg_with_classes`]). Every binary triplet is an arrow from its first node to
//! its second, labelled with the predicate; node labels are the id, the class and the
//! non-class unary predicates, as in the DOT export. The layout is computed from the
//! snapshot's sorted maps and printed with fixed decimals: the same snapshot always gives the
//! same bytes. Text is XML-escaped; control characters become U+FFFD.

use crate::network::{IS_HOLDING, IS_OCCUPYING_SPOT, IS_STACKED_ON};
use crate::predicates::IS_INSIDE;
use crate::triplet::{NodeKind, Snapshot, Triplet};
use crate::vocab::class_predicate;
use sensing::{ClassDecl, Shape};
use std::collections::BTreeMap;
use std::fmt::Write;

const MARGIN: f64 = 20.0;
const GAP_X: f64 = 44.0;
/// Room between rows for an arrow and its label.
const GAP_Y: f64 = 40.0;
const LINE_HEIGHT: f64 = 15.0;
const PADDING: f64 = 8.0;
/// A generous average glyph width of 12 px Helvetica: labels never overflow their box.
const CHAR_WIDTH: f64 = 7.0;
const MIN_NODE_WIDTH: f64 = 110.0;

/// What an object rests on, for the layout (the first by id when several are true).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Support<'a> {
    Spot(&'a str),
    Object(&'a str),
    Inside(&'a str),
    Gripper(&'a str),
    Nothing,
}

/// How an object node is outlined.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outline {
    Box,
    Cylinder,
    /// An open box around the parts inside it: their columns' span, left and right centres.
    Container(Option<(f64, f64)>),
}

/// A laid-out node: centre and label lines.
struct Placed<'a> {
    kind: NodeKind,
    id: &'a str,
    x: f64,
    y: f64,
    lines: Vec<String>,
    outline: Outline,
}

/// The snapshot as a standalone SVG document, every object a box.
pub fn to_svg(snapshot: &Snapshot) -> String {
    to_svg_with_classes(snapshot, &BTreeMap::new())
}

/// [`to_svg`] with the objects drawn by their class's shape (a recording header's `classes`):
/// cylinders as cylinders, containers as open boxes around what is inside them.
pub fn to_svg_with_classes(snapshot: &Snapshot, classes: &BTreeMap<String, ClassDecl>) -> String {
    to_svg_with_id_prefix(snapshot, classes, "")
}

/// [`to_svg_with_classes`] with `id_prefix` before every id the document defines (its
/// arrowhead marker, `arrow`) and every `url(#…)` naming one: two drawings inlined in one HTML
/// page need ids of their own, for `url(#…)` finds the first element of that id in the page.
/// The prefix is XML-escaped but otherwise used as given: keep to letters, digits, `-` and `_`
/// for a valid id. An empty prefix gives [`to_svg_with_classes`]'s bytes.
pub fn to_svg_with_id_prefix(
    snapshot: &Snapshot,
    classes: &BTreeMap<String, ClassDecl>,
    id_prefix: &str,
) -> String {
    let arrow = format!("{}arrow", escape(id_prefix));
    let labels = labels(snapshot);
    let max_lines = labels.values().map(Vec::len).max().unwrap_or(1);
    let max_chars = labels
        .values()
        .flatten()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0);
    let node_w = (max_chars as f64 * CHAR_WIDTH + 2.0 * PADDING)
        .max(MIN_NODE_WIDTH)
        .ceil();
    let node_h = max_lines as f64 * LINE_HEIGHT + 2.0 * PADDING;

    let (cells, top_level, columns) = layout(snapshot);
    let width = 2.0 * MARGIN + columns.max(1) as f64 * (node_w + GAP_X) - GAP_X;
    let height = 2.0 * MARGIN + (top_level + 1) as f64 * (node_h + GAP_Y) - GAP_Y;
    let centre_x = |column: f64| MARGIN + column * (node_w + GAP_X) + node_w / 2.0;
    let centre_y =
        |level: usize| MARGIN + (top_level - level) as f64 * (node_h + GAP_Y) + node_h / 2.0;

    let inside = inside_of(snapshot);
    let mut placed: BTreeMap<&str, Placed> = BTreeMap::new();
    for (id, (column, level)) in &cells {
        let node = &snapshot.nodes[*id];
        let decl = classes.get(&node.class);
        let is_container =
            decl.is_some_and(|c| c.container.is_some()) || inside.values().any(|c| c == id);
        let outline = if node.kind != NodeKind::Object {
            Outline::Box
        } else if is_container {
            let columns: Vec<f64> = inside
                .iter()
                .filter(|(_, c)| *c == id)
                .filter_map(|(part, _)| cells.get(part).map(|(column, _)| *column))
                .collect();
            let span = columns
                .iter()
                .copied()
                .reduce(f64::min)
                .zip(columns.iter().copied().reduce(f64::max));
            Outline::Container(span.map(|(a, b)| (centre_x(a), centre_x(b))))
        } else if decl.is_some_and(|c| c.shape == Shape::Cylinder) {
            Outline::Cylinder
        } else {
            Outline::Box
        };
        placed.insert(
            id,
            Placed {
                kind: node.kind,
                id,
                x: centre_x(*column),
                y: centre_y(*level),
                lines: labels[*id].clone(),
                outline,
            },
        );
    }

    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">",
        w = num(width),
        h = num(height)
    );
    out.push_str("<title>semantic network</title>\n");
    let _ = writeln!(
        out,
        "<defs><marker id=\"{arrow}\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" \
         markerWidth=\"8\" markerHeight=\"8\" orient=\"auto-start-reverse\">\
         <path d=\"M0,0 L10,5 L0,10 z\" fill=\"#333333\"/></marker></defs>",
    );
    out.push_str("<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n");
    // The table under the spots.
    if placed.values().any(|p| p.kind == NodeKind::Spot) {
        let y = centre_y(0) + node_h / 2.0 + 6.0;
        let _ = writeln!(
            out,
            "<line class=\"table\" x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#8c7a5b\" stroke-width=\"3\"/>",
            num(MARGIN / 2.0),
            num(width - MARGIN / 2.0),
            y = num(y)
        );
    }
    // Containers' walls first: the parts inside are drawn over them.
    for p in placed.values() {
        draw_walls(&mut out, p, node_w, node_h);
    }
    for p in placed.values() {
        draw_node(&mut out, p, node_w, node_h);
    }
    let mut arcs: Vec<&Triplet> = snapshot.triplets.iter().filter(|t| !t.is_unary()).collect();
    arcs.sort_by(|a, b| (&a.from, &a.to, &a.predicate).cmp(&(&b.from, &b.to, &b.predicate)));
    // Arcs between the same two nodes share a line; their labels are stacked.
    let mut between: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    for t in arcs {
        let (Some(from), Some(to)) = (placed.get(t.from.as_str()), placed.get(t.to.as_str()))
        else {
            continue;
        };
        let pair = if t.from <= t.to {
            (t.from.as_str(), t.to.as_str())
        } else {
            (t.to.as_str(), t.from.as_str())
        };
        let nth = between.entry(pair).or_insert(0);
        draw_arc(&mut out, t, (from, to), (node_w, node_h), *nth, &arrow);
        *nth += 1;
    }
    out.push_str("</svg>\n");
    out
}

/// Label lines of every node: id, `(class)`, then the non-class unary predicates true of it.
fn labels(snapshot: &Snapshot) -> BTreeMap<&str, Vec<String>> {
    let mut labels = BTreeMap::new();
    for (id, node) in &snapshot.nodes {
        let kind_class = match node.kind {
            NodeKind::Gripper => "gripper",
            NodeKind::Spot => "spot",
            NodeKind::Object => "object",
            NodeKind::World => "world",
        };
        let class_predicates = [class_predicate(kind_class), class_predicate(&node.class)];
        let mut lines = vec![id.clone(), format!("({})", node.class)];
        for t in snapshot
            .triplets
            .iter()
            .filter(|t| t.is_unary() && &t.from == id)
        {
            if !class_predicates.contains(&t.predicate) {
                lines.push(t.predicate.clone());
            }
        }
        labels.insert(id.as_str(), lines);
    }
    labels
}

/// Column (centre, in node widths) and level (0 = the spots' row) of every node, the top
/// level and the number of columns.
fn layout(snapshot: &Snapshot) -> (BTreeMap<&str, (f64, usize)>, usize, usize) {
    let kind = |id: &str| snapshot.nodes.get(id).map(|n| n.kind);
    let objects: Vec<&str> = ids(snapshot, NodeKind::Object);
    let held: BTreeMap<&str, &str> = snapshot
        .triplets
        .iter()
        .filter(|t| {
            t.predicate == IS_HOLDING
                && !t.is_unary()
                && kind(&t.from) == Some(NodeKind::Gripper)
                && kind(&t.to) == Some(NodeKind::Object)
        })
        .map(|t| (t.to.as_str(), t.from.as_str()))
        .collect();
    let mut support: BTreeMap<&str, Support> = BTreeMap::new();
    for &object in &objects {
        let first = |predicate: &str, of: NodeKind| {
            snapshot
                .triplets
                .iter()
                .filter(|t| t.predicate == predicate && t.from == object && !t.is_unary())
                .map(|t| t.to.as_str())
                .find(|to| kind(to) == Some(of))
        };
        let s = if let Some(gripper) = held.get(object) {
            Support::Gripper(gripper)
        } else if let Some(container) =
            first(IS_INSIDE, NodeKind::Object).filter(|c| !held.contains_key(c))
        {
            Support::Inside(container)
        } else if let Some(lower) =
            first(IS_STACKED_ON, NodeKind::Object).filter(|lower| !held.contains_key(lower))
        {
            Support::Object(lower)
        } else if let Some(spot) = first(IS_OCCUPYING_SPOT, NodeKind::Spot) {
            Support::Spot(spot)
        } else {
            Support::Nothing
        };
        support.insert(object, s);
    }

    let mut children: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (&object, s) in &support {
        if let Support::Object(parent)
        | Support::Inside(parent)
        | Support::Spot(parent)
        | Support::Gripper(parent) = *s
        {
            children.entry(parent).or_default().push(object);
        }
    }
    // Roots in drawing order: spots, objects on no spot, other nodes; then grippers, rightmost.
    let mut standing: Vec<&str> = ids(snapshot, NodeKind::Spot);
    standing.extend(
        objects
            .iter()
            .copied()
            .filter(|o| support[o] == Support::Nothing),
    );
    standing.extend(ids(snapshot, NodeKind::World));

    // Objects on no spot stand beside the spots, on the table (the row above the spots).
    let table_level = usize::from(standing.iter().any(|id| kind(id) == Some(NodeKind::Spot)));
    let mut cells: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
    let mut next_column = 0usize;
    let mut top = 0usize;
    let mut pending: Vec<&str> = standing;
    loop {
        for root in std::mem::take(&mut pending) {
            let level = if kind(root) == Some(NodeKind::Object) {
                table_level
            } else {
                0
            };
            let width = place_tower(root, level, next_column, &children, &mut cells, &mut top);
            next_column += width;
        }
        // Objects whose supports form a cycle (measurements may, the predicates never do) were
        // reached from no root: the first of each cycle stands on its own.
        match objects
            .iter()
            .find(|o| !cells.contains_key(*o) && !held.contains_key(*o))
        {
            Some(first) => pending.push(first),
            None => break,
        }
    }

    // The grippers hang above the highest tower, each over what it holds.
    let grippers = ids(snapshot, NodeKind::Gripper);
    let holding_any = grippers.iter().any(|g| children.contains_key(g));
    let above = if cells.is_empty() { 0 } else { top + 1 };
    let gripper_level = above + usize::from(holding_any);
    for gripper in grippers {
        let held_objects = children.get(gripper).cloned().unwrap_or_default();
        let width = held_objects.len().max(1);
        for (i, object) in held_objects.iter().enumerate() {
            cells.insert(object, ((next_column + i) as f64, gripper_level - 1));
        }
        let centre = next_column as f64 + (width as f64 - 1.0) / 2.0;
        cells.insert(gripper, (centre, gripper_level));
        next_column += width;
    }
    let top = cells.values().map(|(_, level)| *level).max().unwrap_or(0);
    (cells, top, next_column)
}

/// Places `root` and everything resting on it from `column` on; returns the columns it takes.
fn place_tower<'a>(
    root: &'a str,
    level: usize,
    column: usize,
    children: &BTreeMap<&'a str, Vec<&'a str>>,
    cells: &mut BTreeMap<&'a str, (f64, usize)>,
    top: &mut usize,
) -> usize {
    if cells.contains_key(root) {
        return 0;
    }
    // Claimed before the children, so a support cycle cannot recurse forever.
    cells.insert(root, (column as f64, level));
    *top = (*top).max(level);
    let mut width = 0;
    for child in children.get(root).map_or(&[][..], Vec::as_slice) {
        width += place_tower(child, level + 1, column + width, children, cells, top);
    }
    let width = width.max(1);
    cells.insert(root, (column as f64 + (width as f64 - 1.0) / 2.0, level));
    width
}

/// Each object inside a container (`is_inside(part, container)`, the first container by id).
fn inside_of(snapshot: &Snapshot) -> BTreeMap<&str, &str> {
    let mut inside = BTreeMap::new();
    for t in &snapshot.triplets {
        if t.predicate == IS_INSIDE && !t.is_unary() {
            inside.entry(t.from.as_str()).or_insert(t.to.as_str());
        }
    }
    inside
}

/// A container's open box: walls from below its label up to the middle of the parts inside it
/// (one row up), or a little above its own label when it is empty.
fn draw_walls(out: &mut String, p: &Placed, w: f64, h: f64) {
    let Outline::Container(span) = p.outline else {
        return;
    };
    let (left, right) = span.map_or((p.x, p.x), |(a, b)| (a.min(p.x), b.max(p.x)));
    let (left, right) = (left - w / 2.0 - 8.0, right + w / 2.0 + 8.0);
    let bottom = p.y + h / 2.0 + 6.0;
    let rim = if span.is_some() {
        p.y - h / 2.0 - GAP_Y - h / 2.0
    } else {
        p.y - h / 2.0 - 10.0
    };
    let _ = writeln!(
        out,
        "<path class=\"container-walls\" data-id=\"{}\" d=\"M{},{} L{},{} L{},{} L{},{}\" fill=\"#f7f3e8\" stroke=\"#6b5b3e\" stroke-width=\"4\" stroke-linejoin=\"round\"/>",
        escape(p.id),
        num(left),
        num(rim),
        num(left),
        num(bottom),
        num(right),
        num(bottom),
        num(right),
        num(rim)
    );
}

fn ids(snapshot: &Snapshot, kind: NodeKind) -> Vec<&str> {
    snapshot
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == kind)
        .map(|(id, _)| id.as_str())
        .collect()
}

fn draw_node(out: &mut String, p: &Placed, w: f64, h: f64) {
    let (left, top) = (p.x - w / 2.0, p.y - h / 2.0);
    let (class, shape) = match p.kind {
        NodeKind::Gripper => {
            let d = 14.0;
            let points = [
                (left, p.y),
                (left + d, top),
                (left + w - d, top),
                (left + w, p.y),
                (left + w - d, top + h),
                (left + d, top + h),
            ]
            .iter()
            .map(|(x, y)| format!("{},{}", num(*x), num(*y)))
            .collect::<Vec<_>>()
            .join(" ");
            (
                "gripper",
                format!("<polygon points=\"{points}\" fill=\"#e8eef7\" stroke=\"#3b5b8c\" stroke-width=\"1.5\"/>"),
            )
        }
        NodeKind::Spot => (
            "spot",
            format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#f4f1ea\" stroke=\"#8c7a5b\" stroke-dasharray=\"5,3\"/>",
                num(left),
                num(top),
                num(w),
                num(h)
            ),
        ),
        NodeKind::Object if p.outline == Outline::Cylinder => {
            // A side between two elliptic ends, the top end drawn whole.
            let ry = 7.0;
            let (rx, bottom) = (w / 2.0, top + h);
            (
                "object cylinder",
                format!(
                    "<path d=\"M{l},{t} A{rx},{ry} 0 0 1 {r},{t} L{r},{b} A{rx},{ry} 0 0 1 {l},{b} Z\" fill=\"{fill}\" stroke=\"#333333\" stroke-width=\"1.5\"/><ellipse cx=\"{cx}\" cy=\"{t}\" rx=\"{rx}\" ry=\"{ry}\" fill=\"{fill}\" stroke=\"#333333\" stroke-width=\"1.5\"/>",
                    l = num(left),
                    r = num(left + w),
                    t = num(top + ry),
                    b = num(bottom - ry),
                    rx = num(rx),
                    ry = num(ry),
                    cx = num(p.x),
                    fill = tint(p.id)
                ),
            )
        }
        NodeKind::Object => (
            if matches!(p.outline, Outline::Container(_)) {
                "object container"
            } else {
                "object"
            },
            format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" rx=\"6\" fill=\"{}\" stroke=\"#333333\" stroke-width=\"1.5\"/>",
                num(left),
                num(top),
                num(w),
                num(h),
                tint(p.id)
            ),
        ),
        NodeKind::World => (
            "world",
            format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" rx=\"{}\" fill=\"#ffffff\" stroke=\"#333333\" stroke-width=\"3\"/>",
                num(left),
                num(top),
                num(w),
                num(h),
                num(h / 2.0)
            ),
        ),
    };
    let id = escape(p.id);
    let _ = write!(
        out,
        "<g class=\"node {class}\" data-id=\"{id}\"><title>{id}</title>{shape}<text text-anchor=\"middle\">"
    );
    let first_y = p.y - (p.lines.len() as f64 - 1.0) * LINE_HEIGHT / 2.0 + 4.0;
    for (i, line) in p.lines.iter().enumerate() {
        let weight = if i == 0 { " font-weight=\"bold\"" } else { "" };
        let _ = write!(
            out,
            "<tspan x=\"{}\" y=\"{}\"{weight}>{}</tspan>",
            num(p.x),
            num(first_y + i as f64 * LINE_HEIGHT),
            escape(line)
        );
    }
    out.push_str("</text></g>\n");
}

/// One arc, its line ending in the marker of id `arrow`.
fn draw_arc(
    out: &mut String,
    t: &Triplet,
    (from, to): (&Placed, &Placed),
    (w, h): (f64, f64),
    nth: usize,
    arrow: &str,
) {
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    // From the border of one box to the border of the other, along the line between centres.
    let clip = |sign: f64| -> (f64, f64) {
        let sx = if dx == 0.0 {
            f64::INFINITY
        } else {
            (w / 2.0) / dx.abs()
        };
        let sy = if dy == 0.0 {
            f64::INFINITY
        } else {
            (h / 2.0) / dy.abs()
        };
        let s = sx.min(sy).min(0.5);
        (sign * s * dx, sign * s * dy)
    };
    let (ox, oy) = clip(1.0);
    let (x1, y1) = (from.x + ox, from.y + oy);
    let (x2, y2) = (to.x - ox, to.y - oy);
    let (mx, my) = ((x1 + x2) / 2.0, (y1 + y2) / 2.0 + nth as f64 * LINE_HEIGHT);
    let (from_id, to_id, predicate) = (escape(&t.from), escape(&t.to), escape(&t.predicate));
    let _ = writeln!(
        out,
        "<g class=\"edge\" data-from=\"{from_id}\" data-to=\"{to_id}\" data-predicate=\"{predicate}\">\
         <title>{predicate}({from_id}, {to_id})</title>\
         <line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#333333\" stroke-width=\"1.5\" marker-end=\"url(#{arrow})\"/>\
         <text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#333333\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\">{predicate}</text></g>",
        num(x1),
        num(y1),
        num(x2),
        num(y2),
        num(mx + 6.0),
        num(my + 4.0)
    );
}

/// A light fill for objects whose id names a colour (`cube_red`), grey otherwise.
fn tint(id: &str) -> &'static str {
    let id = id.to_ascii_lowercase();
    for (colour, fill) in [
        ("red", "#f6c6c6"),
        ("green", "#c9ebc4"),
        ("blue", "#c7d8f5"),
        ("yellow", "#fbf0a6"),
        ("orange", "#fbd8b0"),
        ("purple", "#e0cdf0"),
        ("black", "#bdbdbd"),
        ("white", "#ffffff"),
    ] {
        if id.contains(colour) {
            return fill;
        }
    }
    "#eeeeee"
}

/// A coordinate with at most one decimal, `-0` written as `0`: stable text for equal layouts.
fn num(x: f64) -> String {
    let rounded = (x * 10.0).round() / 10.0 + 0.0;
    if rounded.fract() == 0.0 {
        format!("{rounded:.0}")
    } else {
        format!("{rounded:.1}")
    }
}

/// Text safe inside XML character data and double-quoted attributes.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Not characters of XML 1.0 (or, for tab and newlines, not kept in attributes).
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests;
