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
use skill::{Demonstration, Segmenter};
use std::path::Path;

/// The demonstrations of one recording, and what the user should be warned about.
pub struct ReadRecording {
    pub demonstrations: Vec<Demonstration>,
    pub vocabulary: Vocabulary,
    pub warnings: Vec<String>,
    pub frames: usize,
}

/// Streams a recording through a fresh semantic network and cuts it into demonstrations.
/// A recording that ends inside a skill keeps the complete skills before it, with a warning.
pub fn read_recording(path: &Path, config: &Config) -> CmdResult<ReadRecording> {
    let reader = sensing::RecordingReader::open(path).or_bad_input()?;
    let name = path.display().to_string();
    let mut network = SemanticNetwork::new(reader.header(), &config.network);
    let mut segmenter = Segmenter::new(&name);
    let mut demonstrations = Vec::new();
    let mut frames = 0;
    let mut reader = reader;
    for item in reader.by_ref() {
        let sensing::FrameAt { line, frame } = item.or_bad_input()?;
        segmenter
            .before_update(line, &frame, || network.snapshot())
            .or_bad_input()?;
        network.update(&frame);
        if let Some(demo) = segmenter
            .after_update(line, &frame, || network.snapshot())
            .or_bad_input()?
        {
            demonstrations.push(demo);
        }
        frames += 1;
    }
    let mut warnings = Vec::new();
    if let Some(unfinished) = segmenter.finish() {
        warnings.push(format!(
            "{}:{}: event: the recording ends inside the skill started here; it is dropped, the {} complete skill(s) before it are kept",
            name,
            unfinished.start_line,
            demonstrations.len()
        ));
    }
    Ok(ReadRecording {
        demonstrations,
        vocabulary: network.vocabulary(),
        warnings,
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
