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
        unfinished_warnings(self.unfinished.as_ref(), self.demonstrations.len())
    }
}

/// The warning of a skill left open after `complete` complete ones.
fn unfinished_warnings(unfinished: Option<&Unfinished>, complete: usize) -> Vec<String> {
    unfinished
        .iter()
        .map(|unfinished| {
            format!(
                "{}:{}: event: the recording ends inside the skill started here; it is dropped, the {} complete skill(s) before it are kept",
                unfinished.recording,
                unfinished.start_line,
                complete
            )
        })
        .collect()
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
        FrameLearner::with_network(recording, SemanticNetwork::new(header, config), options)
    }

    /// As [`FrameLearner::new`] over a network built by the caller (for example with more
    /// predicates registered, `SemanticNetwork::with_registry`): the skills speak its
    /// vocabulary.
    pub fn with_network(
        recording: &str,
        network: SemanticNetwork,
        options: SegmentOptions,
    ) -> FrameLearner {
        FrameLearner {
            network,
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

    /// The demonstrations completed so far, in order: a live follower learns each one the
    /// moment [`FrameLearner::push`] makes it appear here.
    pub fn demonstrations(&self) -> &[Demonstration] {
        &self.demonstrations
    }

    /// The vocabulary the network grounds (the same before and after any frame).
    pub fn vocabulary(&self) -> Vocabulary {
        self.network.vocabulary()
    }

    /// The network after the last frame pushed (what a live caller shows).
    pub fn network(&self) -> &SemanticNetwork {
        &self.network
    }

    /// What [`LearnedFrames::warnings`] would say if the stream ended now.
    pub fn warnings(&self) -> Vec<String> {
        unfinished_warnings(
            self.segmenter.unfinished().as_ref(),
            self.demonstrations.len(),
        )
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

#[cfg(test)]
mod tests {
    use super::*;
    use sensing::synth::{paper_cell_header, Script, PAPER_CUBE_SIZE_M};
    use sensing::Event;

    /// A scripted pick of the yellow cube from its spot, as frames.
    fn pick_frames() -> (Header, Vec<Frame>) {
        let header = paper_cell_header();
        let mut pose = header.spots[0].world_from_spot;
        pose.translation.vector.z += PAPER_CUBE_SIZE_M / 2.0;
        let objects = vec![("cube_yellow".to_string(), "cube".to_string(), pose)];
        let mut script = Script::new(header.clone(), objects, 7);
        script.demo_pick_from_spot("cube_yellow").expect("script");
        (header, script.frames())
    }

    fn learn(header: &Header, frames: &[Frame]) -> LearnedFrames {
        let config = NetworkConfig::default();
        let mut learner = FrameLearner::new("r.jsonl", header, &config, SegmentOptions::default());
        for (i, frame) in frames.iter().enumerate() {
            learner.push(i + 2, frame).expect("valid stream");
        }
        assert_eq!(learner.frames(), frames.len());
        let live = learner.warnings();
        let learned = learner.finish();
        assert_eq!(
            live,
            learned.warnings(),
            "the live warnings are the final ones"
        );
        let lines = frames.iter().enumerate().map(|(i, f)| (i + 2, f));
        let again = learn_frames("r.jsonl", header, &config, SegmentOptions::default(), lines)
            .expect("valid stream");
        assert_eq!(learned, again, "learn_frames is the same driver");
        learned
    }

    #[test]
    fn a_recording_ending_inside_a_skill_keeps_the_complete_ones_and_warns() {
        let (header, frames) = pick_frames();
        let whole = learn(&header, &frames);
        assert_eq!(whole.demonstrations.len(), 1);
        assert!(whole.warnings().is_empty());

        let start = frames
            .iter()
            .position(|f| f.event == Some(Event::Start))
            .expect("a start");
        let cut = learn(&header, &frames[..start + 3]);
        assert!(cut.demonstrations.is_empty());
        assert_eq!(
            cut.warnings(),
            [format!(
                "r.jsonl:{}: event: the recording ends inside the skill started here; it is dropped, the 0 complete skill(s) before it are kept",
                start + 2
            )]
        );
    }
}
