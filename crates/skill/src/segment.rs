//! Segmentation: a stream of frames (and the network it drives) into demonstrations.
//!
//! One demonstration is the frames from a `start` event to a `stop` event, both included
//! (docs/recording-format.md). Its record (docs/method.md §3) is G_k, the network just *before* the start frame
//! is applied, G_{k+λ}, the network just *after* the stop frame is applied, and the gripper
//! pose and state of every `waypoint` frame in between. Snapshots are taken only at start and
//! stop (through a closure), never per frame, so segmenting costs almost nothing.
//!
//! By default a non-atomic demonstration (a grasp and a release in one start/stop) is cut at
//! the top of its carry into a pick and a place (docs/method.md §11, see [`Segmenter`]); that costs
//! a snapshot on a few closed waypoints.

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
    /// 1-based line of the recording where the waypoint button was pressed.
    pub line: usize,
}

/// One demonstrated skill, before it is turned into an action.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// 0-based index of the demonstration within its recording (after splitting, the parts of
    /// one start/stop take consecutive indices; see [`Segmenter`]).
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
    /// Index the open part would have had (see [`Demonstration::index`]).
    pub index: usize,
    /// 1-based line of the teacher's `start` frame.
    pub start_line: usize,
}

/// How the segmenter cuts a start/stop span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SegmentOptions {
    /// Split a non-atomic demonstration (grasp … release in one start/stop) at each carry's
    /// top into a pick-like and a place-like part (docs/method.md §11). `false` keeps the paper's
    /// behaviour: one demonstration per start/stop.
    pub split_non_atomic: bool,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            split_non_atomic: true,
        }
    }
}

/// The highest closed waypoint seen so far in the current carry.
struct CarryTop {
    /// Position in `Open::waypoints`.
    waypoint: usize,
    z: f64,
    line: usize,
    t: f64,
    /// The network right after this waypoint's frame.
    snapshot: Snapshot,
    /// Line of the first frame after this waypoint (where the next part starts).
    next_line: Option<usize>,
}

struct Open {
    index: usize,
    /// Line of the teacher's `start` frame (for [`Unfinished`]).
    start_line: usize,
    /// First line of the current part (the start frame, or the frame after a carry top).
    first_line: usize,
    t_start: f64,
    g_start: Snapshot,
    waypoints: Vec<Waypoint>,
    gripper_closed_at_start: bool,
    /// Gripper state after the last frame seen in this skill.
    closed: bool,
    /// Inside a carry: the gripper closed during this skill and has not opened yet.
    carrying: bool,
    top: Option<CarryTop>,
}

/// Frame-by-frame segmenter. For every frame, call [`Segmenter::before_update`], let the
/// network apply the frame, then call [`Segmenter::after_update`].
///
/// # Automatic segmentation (docs/method.md §11)
///
/// Unless built with [`Segmenter::keeping_non_atomic`], a start/stop span in which the gripper
/// closes (σ 0→1) and later opens (σ 1→0) is cut at the carry's top: the highest closed
/// waypoint (world z of the gripper) between the close and the open, the earliest on a tie.
/// The part up to and including that waypoint (a pick) ends with the network right after the
/// waypoint's frame; the next part (a place or stack) starts from that same network, with the
/// gripper closed, and its first line is the frame after the waypoint. Every such grasp/release
/// pair cuts once, so one span may yield several parts; the waypoints of the parts concatenate
/// to the span's waypoints.
///
/// - A carry without any waypoint between the close and the open is not cut: that span stays
///   one non-atomic demonstration (`pick_and_place`), as in the paper.
/// - A release is recognised on frames before the stop frame; a gripper change on the stop
///   frame itself cuts nothing.
/// - A part is handed out as soon as its carry's release is seen (so [`Segmenter::after_update`]
///   still returns at most one demonstration per frame); if the recording then ends before the
///   stop, the parts already cut are kept and only the remainder is [`Unfinished`].
///
/// Snapshots: at start and stop, and on a closed waypoint inside a carry only when it is higher
/// than the carry's top so far — a few per demonstration.
///
/// Indices: [`Demonstration::index`] counts the demonstrations (parts) cut from the recording,
/// 0-based, in stream order; the parts of one span take consecutive indices. Without
/// splitting this is the index of the start/stop span.
pub struct Segmenter {
    recording: String,
    options: SegmentOptions,
    open: Option<Open>,
    next_index: usize,
}

impl Segmenter {
    /// A segmenter that splits non-atomic demonstrations ([`SegmentOptions::default`]).
    pub fn new(recording: &str) -> Segmenter {
        Segmenter::with_options(recording, SegmentOptions::default())
    }

    /// The paper's behaviour: one demonstration per start/stop, never split.
    pub fn keeping_non_atomic(recording: &str) -> Segmenter {
        Segmenter::with_options(
            recording,
            SegmentOptions {
                split_non_atomic: false,
            },
        )
    }

    pub fn with_options(recording: &str, options: SegmentOptions) -> Segmenter {
        Segmenter {
            recording: recording.to_string(),
            options,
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
                    open.start_line
                ),
            });
        }
        self.open = Some(Open {
            index: self.next_index,
            start_line: line,
            first_line: line,
            t_start: frame.t,
            g_start: snapshot_before(),
            waypoints: Vec::new(),
            gripper_closed_at_start: frame.gripper_closed,
            closed: frame.gripper_closed,
            carrying: false,
            top: None,
        });
        self.next_index += 1;
        Ok(())
    }

    /// After the network applied `frame`. `snapshot_after` is called for a stop frame, which
    /// returns the finished demonstration (or its last part), and, when splitting, for a
    /// closed waypoint that is a new carry top. A release frame ending a carry with a top
    /// returns the part cut there.
    pub fn after_update(
        &mut self,
        line: usize,
        frame: &Frame,
        snapshot_after: impl FnOnce() -> Snapshot,
    ) -> Result<Option<Demonstration>, Error> {
        match frame.event {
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
            Some(Event::Waypoint) if self.open.is_none() => Err(Error::Segmentation {
                context: self.context(line),
                message: "`waypoint` outside a skill".to_string(),
            }),
            _ => Ok(self.track(line, frame, snapshot_after)),
        }
    }

    /// A frame inside a skill other than its stop: waypoints, gripper changes, carry tops.
    fn track(
        &mut self,
        line: usize,
        frame: &Frame,
        snapshot_after: impl FnOnce() -> Snapshot,
    ) -> Option<Demonstration> {
        let split = self.options.split_non_atomic;
        let open = self.open.as_mut()?;
        if let Some(top) = &mut open.top {
            top.next_line.get_or_insert(line);
        }
        let was_closed = open.closed;
        open.closed = frame.gripper_closed;
        if !was_closed && open.closed {
            open.carrying = true;
            open.top = None;
        }
        if frame.event == Some(Event::Waypoint) {
            open.waypoints.push(Waypoint {
                world_from_gripper: frame.world_from_gripper,
                closed: frame.gripper_closed,
                line,
            });
            let z = frame.world_from_gripper.translation.vector.z;
            // Strictly higher only: on a tie the earliest waypoint stays the top.
            if split
                && open.carrying
                && frame.gripper_closed
                && open.top.as_ref().is_none_or(|top| z > top.z)
            {
                open.top = Some(CarryTop {
                    waypoint: open.waypoints.len() - 1,
                    z,
                    line,
                    t: frame.t,
                    snapshot: snapshot_after(),
                    next_line: None,
                });
            }
        }
        if was_closed && !open.closed {
            let carried = open.carrying;
            open.carrying = false;
            if carried {
                if let Some(top) = open.top.take() {
                    let next_index = self.next_index;
                    self.next_index += 1;
                    return Some(cut(open, top, next_index, &self.recording));
                }
            }
        }
        None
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
            start_line: o.start_line,
        })
    }
}

/// Hands out `open`'s part up to `top` and turns `open` into the next part, numbered
/// `next_index`, which starts after `top` with the gripper closed.
fn cut(open: &mut Open, top: CarryTop, next_index: usize, recording: &str) -> Demonstration {
    let rest = open
        .waypoints
        .split_off((top.waypoint + 1).min(open.waypoints.len()));
    let part = Demonstration {
        index: open.index,
        source: Source {
            recording: recording.to_string(),
            first_line: open.first_line,
            last_line: top.line,
        },
        g_start: std::mem::replace(&mut open.g_start, top.snapshot.clone()),
        g_end: top.snapshot,
        waypoints: std::mem::replace(&mut open.waypoints, rest),
        gripper_closed_at_start: open.gripper_closed_at_start,
        duration_s: top.t - open.t_start,
    };
    open.index = next_index;
    // The release frame comes after the top, so `next_line` is always set by now.
    open.first_line = top.next_line.unwrap_or(top.line + 1);
    open.t_start = top.t;
    open.gripper_closed_at_start = true;
    part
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

/// Drives `network` over `frames` (1-based line, frame) and cuts them into demonstrations,
/// splitting non-atomic ones ([`SegmentOptions::default`]).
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
    segment_frames_with(recording, network, frames, SegmentOptions::default())
}

/// [`segment_frames`] with explicit options.
pub fn segment_frames_with<N, I, F>(
    recording: &str,
    network: &mut N,
    frames: I,
    options: SegmentOptions,
) -> Result<Segmented, Error>
where
    N: NetworkStep,
    I: IntoIterator<Item = (usize, F)>,
    F: std::borrow::Borrow<Frame>,
{
    let mut segmenter = Segmenter::with_options(recording, options);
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

    /// A frame at height `z`, so carry tops can be placed.
    fn at(t: f64, z: f64, event: Option<Event>, closed: bool) -> Frame {
        Frame {
            world_from_gripper: Pose::translation(t, 0.0, z),
            ..frame(t, event, closed)
        }
    }

    fn run(frames: &[Frame], options: SegmentOptions) -> Segmented {
        let mut net = Counter { frames: 0 };
        segment_frames_with(
            "r.jsonl",
            &mut net,
            frames.iter().enumerate().map(|(i, f)| (i + 1, f)),
            options,
        )
        .expect("valid stream")
    }

    const KEEP: SegmentOptions = SegmentOptions {
        split_non_atomic: false,
    };

    /// Pick at z 0.05, lift to 0.3 (twice: a tie), carry down, release, retreat; then an atomic
    /// skill. Lines are 1-based positions in this list.
    fn pick_and_place_then_atomic() -> Vec<Frame> {
        vec![
            at(0.0, 0.4, Some(Event::Start), false),     // 1
            at(1.0, 0.2, Some(Event::Waypoint), false),  // 2 approach
            at(2.0, 0.05, Some(Event::Gripper), true),   // 3 close
            at(3.0, 0.05, Some(Event::Waypoint), true),  // 4 grasp
            at(4.0, 0.3, Some(Event::Waypoint), true),   // 5 lift: the top
            at(5.0, 0.3, Some(Event::Waypoint), true),   // 6 same height: not the top
            at(6.0, 0.1, None, true),                    // 7
            at(7.0, 0.1, Some(Event::Waypoint), true),   // 8 down
            at(8.0, 0.1, Some(Event::Gripper), false),   // 9 release
            at(9.0, 0.2, Some(Event::Waypoint), false),  // 10 retreat
            at(10.0, 0.2, Some(Event::Stop), false),     // 11
            at(11.0, 0.2, Some(Event::Start), false),    // 12
            at(12.0, 0.2, Some(Event::Waypoint), false), // 13
            at(13.0, 0.2, Some(Event::Stop), false),     // 14
        ]
    }

    #[test]
    fn a_grasp_and_release_splits_at_the_earliest_highest_closed_waypoint() {
        let out = run(&pick_and_place_then_atomic(), SegmentOptions::default());
        let d = &out.demonstrations;
        assert_eq!(d.len(), 3);
        assert_eq!(d.iter().map(|d| d.index).collect::<Vec<_>>(), [0, 1, 2]);
        let lines: Vec<_> = d
            .iter()
            .map(|d| (d.source.first_line, d.source.last_line))
            .collect();
        assert_eq!(lines, [(1, 5), (6, 11), (12, 14)]);
        let zs = |d: &Demonstration| -> Vec<f64> {
            d.waypoints
                .iter()
                .map(|w| w.world_from_gripper.translation.vector.z)
                .collect()
        };
        assert_eq!(zs(&d[0]), [0.2, 0.05, 0.3]);
        assert_eq!(zs(&d[1]), [0.3, 0.1, 0.2]);
        // The pick ends, and the place starts, with the network right after line 5's frame.
        let after_5 = Triplet::unary("seen_5", "n");
        assert!(d[0]
            .g_start
            .triplets
            .contains(&Triplet::unary("seen_0", "n")));
        assert!(d[0].g_end.triplets.contains(&after_5));
        assert!(d[1].g_start.triplets.contains(&after_5));
        assert!(d[1]
            .g_end
            .triplets
            .contains(&Triplet::unary("seen_11", "n")));
        assert!(!d[0].gripper_closed_at_start && d[1].gripper_closed_at_start);
        assert_eq!((d[0].duration_s, d[1].duration_s), (4.0, 6.0));

        let kept = run(&pick_and_place_then_atomic(), KEEP);
        assert_eq!(kept.demonstrations.len(), 2);
        assert_eq!(kept.demonstrations[0].waypoints.len(), 6);
        assert_eq!(kept.demonstrations[1].index, 1);
        assert_eq!(d[2].waypoints, kept.demonstrations[1].waypoints);
    }

    #[test]
    fn no_waypoint_inside_the_carry_keeps_the_demonstration_whole() {
        let frames = [
            at(0.0, 0.4, Some(Event::Start), false),
            at(1.0, 0.2, Some(Event::Waypoint), false),
            at(2.0, 0.05, Some(Event::Gripper), true),
            at(3.0, 0.3, None, true),
            at(4.0, 0.1, Some(Event::Gripper), false),
            at(5.0, 0.2, Some(Event::Waypoint), false),
            at(6.0, 0.2, Some(Event::Stop), false),
        ];
        let out = run(&frames, SegmentOptions::default());
        assert_eq!(out, run(&frames, KEEP));
        assert_eq!(out.demonstrations.len(), 1);
    }

    #[test]
    fn held_from_the_start_or_to_the_stop_is_no_carry() {
        // Closed at start, released, grasped again, still closed at stop: a place then a pick,
        // no grasp/release pair inside, so one demonstration.
        let frames = [
            at(0.0, 0.4, Some(Event::Start), true),
            at(1.0, 0.5, Some(Event::Waypoint), true),
            at(2.0, 0.1, Some(Event::Gripper), false),
            at(3.0, 0.1, Some(Event::Gripper), true),
            at(4.0, 0.5, Some(Event::Waypoint), true),
            at(5.0, 0.5, Some(Event::Stop), true),
        ];
        assert_eq!(
            run(&frames, SegmentOptions::default()).demonstrations.len(),
            1
        );
    }

    #[test]
    fn two_carries_cut_twice_and_an_unfinished_remainder_is_reported() {
        let mut frames = vec![at(0.0, 0.4, Some(Event::Start), false)];
        for k in 0..2 {
            let t = 1.0 + 4.0 * k as f64;
            frames.push(at(t, 0.05, Some(Event::Gripper), true));
            frames.push(at(t + 1.0, 0.3, Some(Event::Waypoint), true));
            frames.push(at(t + 2.0, 0.1, Some(Event::Gripper), false));
            frames.push(at(t + 3.0, 0.2, Some(Event::Waypoint), false));
        }
        let mut finished = frames.clone();
        finished.push(at(9.0, 0.2, Some(Event::Stop), false));
        let out = run(&finished, SegmentOptions::default());
        let lines: Vec<_> = out
            .demonstrations
            .iter()
            .map(|d| (d.index, d.source.first_line, d.source.last_line))
            .collect();
        assert_eq!(lines, [(0, 1, 3), (1, 4, 7), (2, 8, 10)]);

        // Without the stop the parts already cut stay; the remainder is unfinished.
        let out = run(&frames, SegmentOptions::default());
        assert_eq!(out.demonstrations.len(), 2);
        assert_eq!(
            out.unfinished,
            Some(Unfinished {
                recording: "r.jsonl".into(),
                index: 2,
                start_line: 1
            })
        );
    }

    /// One random skill body: (event, z) per frame; `Gripper` toggles the state.
    fn body() -> impl proptest::strategy::Strategy<Value = Vec<(u8, u8)>> {
        proptest::collection::vec((0u8..3, 0u8..4), 0..14)
    }

    proptest::proptest! {
        /// Splitting never loses or reorders a waypoint, and the parts of a start/stop tile its
        /// lines and its duration.
        #[test]
        fn splitting_never_loses_a_waypoint(
            skills in proptest::collection::vec((proptest::bool::ANY, body()), 1..4)
        ) {
            let mut frames = Vec::new();
            let mut t = 0.0;
            let mut push = |frames: &mut Vec<Frame>, event, z: u8, closed: bool| {
                t += 1.0;
                frames.push(at(t, f64::from(z) * 0.1, event, closed));
            };
            for (closed_at_start, body) in &skills {
                let mut closed = *closed_at_start;
                push(&mut frames, Some(Event::Start), 0, closed);
                for &(e, z) in body {
                    let event = match e {
                        0 => None,
                        1 => Some(Event::Waypoint),
                        _ => {
                            closed = !closed;
                            Some(Event::Gripper)
                        }
                    };
                    push(&mut frames, event, z, closed);
                }
                push(&mut frames, Some(Event::Stop), 0, closed);
            }
            let split = run(&frames, SegmentOptions::default());
            let kept = run(&frames, KEEP);
            proptest::prop_assert_eq!(kept.demonstrations.len(), skills.len());
            let mut parts = split.demonstrations.iter().peekable();
            for (n, whole) in kept.demonstrations.iter().enumerate() {
                let mut waypoints = Vec::new();
                let mut line = whole.source.first_line;
                let mut duration = 0.0;
                let mut closed_at_start = whole.gripper_closed_at_start;
                while let Some(part) = parts.next_if(|p| p.source.last_line <= whole.source.last_line) {
                    proptest::prop_assert_eq!(part.source.first_line, line, "skill {}", n);
                    proptest::prop_assert_eq!(part.gripper_closed_at_start, closed_at_start);
                    line = part.source.last_line + 1;
                    duration += part.duration_s;
                    waypoints.extend(part.waypoints.iter().cloned());
                    closed_at_start = true;
                }
                proptest::prop_assert_eq!(line, whole.source.last_line + 1);
                proptest::prop_assert_eq!(&waypoints, &whole.waypoints);
                proptest::prop_assert!((duration - whole.duration_s).abs() < 1e-9);
            }
            proptest::prop_assert!(parts.next().is_none());
            let indices: Vec<usize> = split.demonstrations.iter().map(|d| d.index).collect();
            proptest::prop_assert_eq!(indices, (0..split.demonstrations.len()).collect::<Vec<_>>());
        }
    }
}
