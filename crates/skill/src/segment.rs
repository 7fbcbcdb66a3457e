//! Segmentation: a stream of frames (and the network it drives) into demonstrations.
//!
//! One demonstration is the frames from a `start` event to a `stop` event, both included
//! (FORMATS.md). Its record (METHOD.md §3) is G_k, the network just *before* the start frame
//! is applied, G_{k+λ}, the network just *after* the stop frame is applied, and the gripper
//! pose and state of every `waypoint` frame in between. Snapshots are taken only at start and
//! stop (through a closure), never per frame, so segmenting costs almost nothing.

use crate::error::{Context, Error};
use geom::Pose;
use semnet::Snapshot;
use sensing::{Event, Frame};

/// Where a demonstration came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    pub recording: String,
    /// 1-based line of the start frame.
    pub first_line: usize,
    /// 1-based line of the stop frame.
    pub last_line: usize,
}

/// One teacher waypoint: the tool centre point in the world and the gripper state.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    pub world_from_gripper: Pose,
    pub closed: bool,
}

/// One demonstrated skill, before it is turned into an action.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// 0-based index of the demonstration within its recording.
    pub index: usize,
    pub source: Source,
    /// G_k: the network just before the start frame.
    pub g_start: Snapshot,
    /// G_{k+λ}: the network after the stop frame.
    pub g_end: Snapshot,
    pub waypoints: Vec<Waypoint>,
    /// The commanded gripper state in the start frame.
    pub gripper_closed_at_start: bool,
    /// Time from the start frame to the stop frame, seconds.
    pub duration_s: f64,
}

/// A skill whose `stop` never came (the recording ended inside it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unfinished {
    pub recording: String,
    pub index: usize,
    pub start_line: usize,
}

struct Open {
    index: usize,
    first_line: usize,
    t_start: f64,
    g_start: Snapshot,
    waypoints: Vec<Waypoint>,
    gripper_closed_at_start: bool,
}

/// Frame-by-frame segmenter. For every frame, call [`Segmenter::before_update`], let the
/// network apply the frame, then call [`Segmenter::after_update`].
pub struct Segmenter {
    recording: String,
    open: Option<Open>,
    next_index: usize,
}

impl Segmenter {
    pub fn new(recording: &str) -> Segmenter {
        Segmenter {
            recording: recording.to_string(),
            open: None,
            next_index: 0,
        }
    }

    fn context(&self, line: usize) -> Context {
        Context {
            recording: self.recording.clone(),
            line: Some(line),
            skill: self
                .open
                .as_ref()
                .map(|o| o.index)
                .or(Some(self.next_index)),
        }
    }

    /// Before the network applies `frame`. `snapshot_before` is called only for a start frame.
    pub fn before_update(
        &mut self,
        line: usize,
        frame: &Frame,
        snapshot_before: impl FnOnce() -> Snapshot,
    ) -> Result<(), Error> {
        if frame.event != Some(Event::Start) {
            return Ok(());
        }
        if let Some(open) = &self.open {
            return Err(Error::Segmentation {
                context: self.context(line),
                message: format!(
                    "`start` inside the skill started at line {}",
                    open.first_line
                ),
            });
        }
        self.open = Some(Open {
            index: self.next_index,
            first_line: line,
            t_start: frame.t,
            g_start: snapshot_before(),
            waypoints: Vec::new(),
            gripper_closed_at_start: frame.gripper_closed,
        });
        self.next_index += 1;
        Ok(())
    }

    /// After the network applied `frame`. `snapshot_after` is called only for a stop frame,
    /// which returns the finished demonstration.
    pub fn after_update(
        &mut self,
        line: usize,
        frame: &Frame,
        snapshot_after: impl FnOnce() -> Snapshot,
    ) -> Result<Option<Demonstration>, Error> {
        match frame.event {
            Some(Event::Waypoint) => match &mut self.open {
                Some(open) => {
                    open.waypoints.push(Waypoint {
                        world_from_gripper: frame.world_from_gripper,
                        closed: frame.gripper_closed,
                    });
                    Ok(None)
                }
                None => Err(Error::Segmentation {
                    context: self.context(line),
                    message: "`waypoint` outside a skill".to_string(),
                }),
            },
            Some(Event::Stop) => match self.open.take() {
                Some(open) => Ok(Some(Demonstration {
                    index: open.index,
                    source: Source {
                        recording: self.recording.clone(),
                        first_line: open.first_line,
                        last_line: line,
                    },
                    g_start: open.g_start,
                    g_end: snapshot_after(),
                    waypoints: open.waypoints,
                    gripper_closed_at_start: open.gripper_closed_at_start,
                    duration_s: frame.t - open.t_start,
                })),
                None => Err(Error::Segmentation {
                    context: self.context(line),
                    message: "`stop` outside a skill".to_string(),
                }),
            },
            _ => Ok(None),
        }
    }

    /// True while a skill is open.
    pub fn in_skill(&self) -> bool {
        self.open.is_some()
    }

    /// Ends the stream: the skill still open, if any, is returned so the caller can warn.
    pub fn finish(self) -> Option<Unfinished> {
        self.open.map(|o| Unfinished {
            recording: self.recording,
            index: o.index,
            start_line: o.first_line,
        })
    }
}

/// The two things segmentation needs from a semantic network.
pub trait NetworkStep {
    /// Applies one frame: G ← h(G, y).
    fn step(&mut self, frame: &Frame) -> Result<(), String>;
    /// The network now.
    fn snapshot(&self) -> Snapshot;
}

/// Demonstrations of one recording, and the skill left open at its end (if any).
#[derive(Debug, Clone, PartialEq)]
pub struct Segmented {
    pub demonstrations: Vec<Demonstration>,
    pub unfinished: Option<Unfinished>,
}

/// Drives `network` over `frames` (1-based line, frame) and cuts them into demonstrations.
/// Every frame updates the network, also outside skills (the scene may change between them).
pub fn segment_frames<N, I, F>(
    recording: &str,
    network: &mut N,
    frames: I,
) -> Result<Segmented, Error>
where
    N: NetworkStep,
    I: IntoIterator<Item = (usize, F)>,
    F: std::borrow::Borrow<Frame>,
{
    let mut segmenter = Segmenter::new(recording);
    let mut demonstrations = Vec::new();
    for (line, frame) in frames {
        let frame = frame.borrow();
        segmenter.before_update(line, frame, || network.snapshot())?;
        network.step(frame).map_err(|message| Error::Network {
            context: segmenter.context(line),
            message,
        })?;
        if let Some(demo) = segmenter.after_update(line, frame, || network.snapshot())? {
            demonstrations.push(demo);
        }
    }
    Ok(Segmented {
        demonstrations,
        unfinished: segmenter.finish(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use semnet::Triplet;

    /// A stand-in network: one triplet per frame seen, so snapshots tell when they were taken.
    struct Counter {
        frames: usize,
    }
    impl NetworkStep for Counter {
        fn step(&mut self, _frame: &Frame) -> Result<(), String> {
            self.frames += 1;
            Ok(())
        }
        fn snapshot(&self) -> Snapshot {
            let mut s = Snapshot::default();
            s.triplets
                .insert(Triplet::unary(&format!("seen_{}", self.frames), "n"));
            s
        }
    }

    fn frame(t: f64, event: Option<Event>, closed: bool) -> Frame {
        Frame {
            t,
            world_from_gripper: Pose::translation(t, 0.0, 0.0),
            gripper_closed: closed,
            objects: Vec::new(),
            event,
        }
    }

    #[test]
    fn cuts_start_to_stop_with_waypoints_and_lazy_snapshots() {
        let frames = [
            frame(0.0, None, false),
            frame(1.0, Some(Event::Start), false),
            frame(2.0, Some(Event::Waypoint), false),
            frame(3.0, Some(Event::Gripper), true),
            frame(4.0, Some(Event::Waypoint), true),
            frame(5.0, Some(Event::Stop), true),
            frame(6.0, None, true),
            frame(7.0, Some(Event::Start), true),
        ];
        let mut net = Counter { frames: 0 };
        let out = segment_frames(
            "r.jsonl",
            &mut net,
            frames.iter().enumerate().map(|(i, f)| (i + 2, f)),
        )
        .expect("valid stream");
        assert_eq!(out.demonstrations.len(), 1);
        let d = &out.demonstrations[0];
        assert_eq!(d.index, 0);
        assert_eq!(
            d.source,
            Source {
                recording: "r.jsonl".into(),
                first_line: 3,
                last_line: 7
            }
        );
        // G_k before the start frame (1 frame applied), G_{k+λ} after the stop frame (6 applied).
        assert!(d.g_start.triplets.contains(&Triplet::unary("seen_1", "n")));
        assert!(d.g_end.triplets.contains(&Triplet::unary("seen_6", "n")));
        assert_eq!(d.waypoints.len(), 2);
        assert!(!d.waypoints[0].closed && d.waypoints[1].closed);
        assert_eq!(d.waypoints[1].world_from_gripper.translation.vector.x, 4.0);
        assert!(!d.gripper_closed_at_start);
        assert_eq!(d.duration_s, 4.0);
        assert_eq!(
            out.unfinished,
            Some(Unfinished {
                recording: "r.jsonl".into(),
                index: 1,
                start_line: 9
            })
        );
    }

    #[test]
    fn buttons_out_of_order_are_errors_not_panics() {
        let mut net = Counter { frames: 0 };
        for (events, bad_line) in [
            (vec![Some(Event::Stop)], 1),
            (vec![Some(Event::Waypoint)], 1),
            (vec![Some(Event::Start), None, Some(Event::Start)], 3),
        ] {
            let frames: Vec<_> = events.into_iter().map(|e| frame(0.0, e, false)).collect();
            let err = segment_frames(
                "x",
                &mut net,
                frames.iter().enumerate().map(|(i, f)| (i + 1, f)),
            )
            .expect_err("out of order");
            match err {
                Error::Segmentation { context, .. } => assert_eq!(context.line, Some(bad_line)),
                other => panic!("unexpected {other:?}"),
            }
        }
    }
}
