//! Learning from frames in memory: the semantic network and segmenter over a recording, then
//! one skill per demonstration into a pruned library — what `semskill learn` does per file.

use crate::error::Error;
use semnet::{NetworkConfig, SemanticNetwork, Vocabulary};
use sensing::{Frame, Header};
use skill::library::Added;
use skill::{learn_skill, Demonstration, Library, SegmentOptions, Segmenter};

/// The demonstrations of one recording, the vocabulary its network grounds, and warnings.
#[derive(Debug, Clone)]
pub struct LearnedFrames {
    pub demonstrations: Vec<Demonstration>,
    pub vocabulary: Vocabulary,
    /// E.g. a recording that ends inside a skill (that skill is dropped, the others kept).
    pub warnings: Vec<String>,
}

/// Streams `frames` through a fresh semantic network and cuts them into demonstrations,
/// splitting non-atomic ones at the top of each carry (`SegmentOptions::default()`).
///
/// `name` names the recording in errors and in each demonstration's source; frame `i` is
/// line `i + 2` (the header is line 1), as in a `semskill-demo` file.
pub fn learn_frames<'a, I>(
    name: &str,
    header: &Header,
    frames: I,
    config: &NetworkConfig,
) -> Result<LearnedFrames, Error>
where
    I: IntoIterator<Item = &'a Frame>,
{
    learn_frames_with(name, header, frames, config, SegmentOptions::default())
}

/// [`learn_frames`] with explicit segmentation options (`split_non_atomic: false` keeps one
/// demonstration per start/stop, as in the paper).
pub fn learn_frames_with<'a, I>(
    name: &str,
    header: &Header,
    frames: I,
    config: &NetworkConfig,
    options: SegmentOptions,
) -> Result<LearnedFrames, Error>
where
    I: IntoIterator<Item = &'a Frame>,
{
    let mut learner = FrameLearner::new(name, header, config, options);
    for (index, frame) in frames.into_iter().enumerate() {
        learner.push(index + 2, frame)?;
    }
    Ok(learner.finish())
}

/// The network and the segmenter of one recording, fed one frame at a time: what
/// [`learn_frames`] runs over frames in memory and `semskill learn` over a streamed file.
pub struct FrameLearner {
    name: String,
    network: SemanticNetwork,
    segmenter: Segmenter,
    demonstrations: Vec<Demonstration>,
    frames: usize,
}

impl FrameLearner {
    pub fn new(
        name: &str,
        header: &Header,
        config: &NetworkConfig,
        options: SegmentOptions,
    ) -> FrameLearner {
        FrameLearner {
            name: name.to_string(),
            network: SemanticNetwork::new(header, config),
            segmenter: Segmenter::with_options(name, options),
            demonstrations: Vec::new(),
            frames: 0,
        }
    }

    /// G ← h(G, y) for the frame at (1-based) `line`, cutting demonstrations as they end.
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

    /// The demonstrations; a skill still open (the recording ended inside it) is dropped with
    /// a warning, the complete ones before it are kept.
    pub fn finish(self) -> LearnedFrames {
        let mut warnings = Vec::new();
        if let Some(unfinished) = self.segmenter.finish() {
            warnings.push(format!(
                "{}:{}: event: the recording ends inside the skill started here; it is dropped, the {} complete skill(s) before it are kept",
                self.name,
                unfinished.start_line,
                self.demonstrations.len()
            ));
        }
        LearnedFrames {
            demonstrations: self.demonstrations,
            vocabulary: self.network.vocabulary(),
            warnings,
        }
    }
}

/// What happened to one demonstration when it was added to the library.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LearnedSkill {
    Kept(String),
    Pruned { duplicate_of: String },
}

/// Learns every demonstration in order into `library`; one entry per demonstration.
pub fn add_demonstrations(
    library: &mut Library,
    demonstrations: &[Demonstration],
    vocabulary: &Vocabulary,
) -> Result<Vec<LearnedSkill>, Error> {
    demonstrations
        .iter()
        .map(|demo| {
            let skill = learn_skill(demo, vocabulary)?;
            Ok(match library.add(skill) {
                Added::Kept(name) => LearnedSkill::Kept(name),
                Added::Pruned { duplicate_of } => LearnedSkill::Pruned { duplicate_of },
            })
        })
        .collect()
}
