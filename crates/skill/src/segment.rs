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

    /// The skill open now, if any (what [`Segmenter::finish`] would return), for a live caller
    /// that warns without ending the stream.
    pub fn unfinished(&self) -> Option<Unfinished> {
        self.open.as_ref().map(|o| Unfinished {
            recording: self.recording.clone(),
            index: o.index,
            start_line: o.start_line,
        })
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

#[cfg(test)]
mod tests;
