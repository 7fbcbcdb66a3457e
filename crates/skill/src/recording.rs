//! Driving the semantic network over a recording: the convenience entry of the learner.

use crate::error::Error;
use crate::segment::{segment_frames_with, NetworkStep, SegmentOptions, Segmented};
use semnet::Snapshot;
use sensing::Frame;

impl NetworkStep for semnet::SemanticNetwork {
    fn step(&mut self, frame: &Frame) -> Result<(), String> {
        self.update(frame);
        Ok(())
    }
    fn snapshot(&self) -> Snapshot {
        semnet::SemanticNetwork::snapshot(self)
    }
}

/// Grounds a recording through a fresh [`semnet::SemanticNetwork`] and cuts it into
/// demonstrations, splitting non-atomic ones. `frames` are (1-based line, frame); the
/// vocabulary to learn with is `SemanticNetwork::new(header, config).vocabulary()`.
pub fn learn_recording<I, F>(
    recording: &str,
    header: &sensing::Header,
    config: &semnet::NetworkConfig,
    frames: I,
) -> Result<Segmented, Error>
where
    I: IntoIterator<Item = (usize, F)>,
    F: std::borrow::Borrow<Frame>,
{
    learn_recording_with(recording, header, config, frames, SegmentOptions::default())
}

/// [`learn_recording`] with explicit segmentation options.
pub fn learn_recording_with<I, F>(
    recording: &str,
    header: &sensing::Header,
    config: &semnet::NetworkConfig,
    frames: I,
    options: SegmentOptions,
) -> Result<Segmented, Error>
where
    I: IntoIterator<Item = (usize, F)>,
    F: std::borrow::Borrow<Frame>,
{
    let mut network = semnet::SemanticNetwork::new(header, config);
    segment_frames_with(recording, &mut network, frames, options)
}
