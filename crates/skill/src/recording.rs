//! The learner's one frame-by-frame driver: a fresh semantic network and a segmenter fed one
//! frame at a time, what `semskill learn` runs over a streamed file and the study and the tests
//! over frames in memory.

use crate::error::Error;
use crate::segment::{Demonstration, SegmentOptions, Segmenter, Unfinished};
use semnet::{NetworkConfig, SemanticNetwork, Vocabulary};
use sensing::{Frame, Header};

/// The demonstrations of one recording, the vocabulary its network grounds, and the skill left
/// open at its end (if any).
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedFrames {
    pub demonstrations: Vec<Demonstration>,
    pub vocabulary: Vocabulary,
    /// The recording ended inside this skill: it is dropped, the complete ones are kept.
    pub unfinished: Option<Unfinished>,
}

impl LearnedFrames {
    /// What the user should be told: a recording that ends inside a skill.
    pub fn warnings(&self) -> Vec<String> {
        self.unfinished
            .iter()
            .map(|unfinished| {
                format!(
                    "{}:{}: event: the recording ends inside the skill started here; it is dropped, the {} complete skill(s) before it are kept",
                    unfinished.recording,
                    unfinished.start_line,
                    self.demonstrations.len()
                )
            })
            .collect()
    }
}

/// The network and the segmenter of one recording, fed one frame at a time.
pub struct FrameLearner {
    network: SemanticNetwork,
    segmenter: Segmenter,
    demonstrations: Vec<Demonstration>,
    frames: usize,
}

impl FrameLearner {
    /// `recording` names the recording in errors and in each demonstration's source.
    pub fn new(
        recording: &str,
        header: &Header,
        config: &NetworkConfig,
        options: SegmentOptions,
    ) -> FrameLearner {
        FrameLearner {
            network: SemanticNetwork::new(header, config),
            segmenter: Segmenter::with_options(recording, options),
            demonstrations: Vec::new(),
            frames: 0,
        }
    }

    /// G ← h(G, y) for the frame at (1-based) `line`, cutting demonstrations as they end.
    /// Every frame updates the network, also outside skills (the scene may change between them).
    pub fn push(&mut self, line: usize, frame: &Frame) -> Result<(), Error> {
        let network = &mut self.network;
        self.segmenter
            .before_update(line, frame, || network.snapshot())?;
        network.update(frame);
        if let Some(demo) = self
            .segmenter
            .after_update(line, frame, || network.snapshot())?
        {
            self.demonstrations.push(demo);
        }
        self.frames += 1;
        Ok(())
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The demonstrations, and the skill still open if the recording ended inside it.
    pub fn finish(self) -> LearnedFrames {
        LearnedFrames {
            unfinished: self.segmenter.finish(),
            demonstrations: self.demonstrations,
            vocabulary: self.network.vocabulary(),
        }
    }
}

/// [`FrameLearner`] over `frames`, given as (1-based line, frame); frames in memory laid out as
/// a `semskill-demo` file have frame `i` on line `i + 2` (the header is line 1).
pub fn learn_frames<I, F>(
    recording: &str,
    header: &Header,
    config: &NetworkConfig,
    options: SegmentOptions,
    frames: I,
) -> Result<LearnedFrames, Error>
where
    I: IntoIterator<Item = (usize, F)>,
    F: std::borrow::Borrow<Frame>,
{
    let mut learner = FrameLearner::new(recording, header, config, options);
    for (line, frame) in frames {
        learner.push(line, frame.borrow())?;
    }
    Ok(learner.finish())
}
