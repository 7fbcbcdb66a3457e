//! One module per subcommand, and the reading helpers they share.

pub mod bench;
pub mod graph;
pub mod learn;
pub mod plan;
pub mod problem;
pub mod program;
pub mod study;
pub mod validate;

use crate::config::Config;
use crate::exit::{CmdResult, OrBadInput};
use anyhow::Context;
use semnet::{SemanticNetwork, Snapshot, Vocabulary};
use skill::Demonstration;
use std::path::Path;

/// The demonstrations of one recording, and what the user should be warned about.
pub struct ReadRecording {
    pub demonstrations: Vec<Demonstration>,
    pub vocabulary: Vocabulary,
    pub warnings: Vec<String>,
    pub frames: usize,
}

/// Streams a recording through a fresh semantic network and cuts it into demonstrations
/// (non-atomic ones split at each carry unless `keep_non_atomic`). A recording that ends inside
/// a skill keeps the complete skills before it, with a warning.
pub fn read_recording(
    path: &Path,
    config: &Config,
    keep_non_atomic: bool,
) -> CmdResult<ReadRecording> {
    let mut reader = sensing::RecordingReader::open(path).or_bad_input()?;
    let options = skill::SegmentOptions {
        split_non_atomic: !keep_non_atomic,
    };
    let mut learner = exec::learn::FrameLearner::new(
        &path.display().to_string(),
        reader.header(),
        &config.network,
        options,
    );
    for item in reader.by_ref() {
        let sensing::FrameAt { line, frame } = item.or_bad_input()?;
        learner.push(line, &frame).or_bad_input()?;
    }
    let frames = learner.frames();
    let learned = learner.finish();
    Ok(ReadRecording {
        demonstrations: learned.demonstrations,
        vocabulary: learned.vocabulary,
        warnings: learned.warnings,
        frames,
    })
}

/// Grounds a scene (one frame) through the same semantic network as recordings.
pub fn ground_scene(path: &Path, config: &Config) -> CmdResult<(Snapshot, Vocabulary)> {
    let (header, frame) = sensing::read_scene(path).or_bad_input()?;
    let mut network = SemanticNetwork::new(&header, &config.network);
    network.update(&frame);
    Ok((network.snapshot(), network.vocabulary()))
}

/// Reads a text file, naming it in the error (a missing input is bad input).
pub fn read_text(path: &Path) -> CmdResult<String> {
    std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .or_bad_input()
}
