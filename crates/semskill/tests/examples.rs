//! The example recordings shipped in `examples/` are written by the project itself: this test
//! regenerates them from `sensing::synth` and checks the committed files are exactly that.

mod common;

use geom::Pose;
use sensing::synth::{paper_cell_header, Script};

fn cube(id: &str, x: f64, y: f64, z: f64) -> (String, String, Pose) {
    (
        id.to_string(),
        "cube".to_string(),
        Pose::translation(x, y, z),
    )
}

/// Four atomic demonstrations in the paper's cell: pick, stack, unstack, place.
pub fn demonstrations() -> String {
    let objects = vec![
        cube("cube_yellow", 0.45, -0.15, 0.025),
        cube("cube_red", 0.45, 0.0, 0.025),
        cube("cube_green", 0.45, 0.15, 0.025),
    ];
    let mut script = Script::new(paper_cell_header(), objects, 7);
    script
        .demo_pick_from_spot("cube_yellow")
        .and_then(|s| s.demo_stack_on("cube_red"))
        .and_then(|s| s.demo_unstack("cube_yellow"))
        .and_then(|s| s.demo_place_on_spot("spot_a"))
        .expect("the example script is valid");
    script.recording()
}

/// A one-frame scene of an arrangement.
pub fn scene(objects: Vec<(String, String, Pose)>, seed: u64) -> String {
    let mut script = Script::new(paper_cell_header(), objects, seed);
    script.pause(0.1).expect("a pause is valid");
    let frames = script.frames();
    let mut text = sensing::header_to_line(script.header());
    text.push('\n');
    text.push_str(&sensing::frame_to_line(frames.last().expect("one frame")));
    text.push('\n');
    text
}

#[test]
fn shipped_examples_are_what_the_generator_writes() {
    common::check_golden(
        "examples/paper-cell/demonstrations.jsonl",
        &demonstrations(),
    );
    let spread = vec![
        cube("cube_yellow", 0.45, -0.15, 0.025),
        cube("cube_red", 0.45, 0.0, 0.025),
        cube("cube_green", 0.45, 0.15, 0.025),
    ];
    common::check_golden("examples/paper-cell/scene-spread.jsonl", &scene(spread, 11));
    let tower = vec![
        cube("cube_green", 0.45, -0.15, 0.025),
        cube("cube_red", 0.45, -0.15, 0.075),
        cube("cube_yellow", 0.45, -0.15, 0.125),
    ];
    common::check_golden("examples/paper-cell/scene-tower.jsonl", &scene(tower, 12));
}
