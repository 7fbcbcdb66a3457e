//! Tests of the segmenter: start/stop cuts, lazy snapshots, out-of-order buttons, splitting
//! at carry tops.

use super::*;
use semnet::Triplet;

/// A stand-in network: one triplet per frame seen, so snapshots tell when they were taken.
struct Counter {
    frames: usize,
}
impl Counter {
    fn snapshot(&self) -> Snapshot {
        let mut s = Snapshot::default();
        s.triplets
            .insert(Triplet::unary(&format!("seen_{}", self.frames), "n"));
        s
    }
}

/// Demonstrations of one stream, and the skill left open at its end (if any).
#[derive(Debug, Clone, PartialEq)]
struct Segmented {
    demonstrations: Vec<Demonstration>,
    unfinished: Option<Unfinished>,
}

/// The segmenter over (line, frame) with the stand-in network, called exactly as
/// `crate::recording::FrameLearner` calls it around the semantic network's update.
fn segment<'a>(
    recording: &str,
    frames: impl IntoIterator<Item = (usize, &'a Frame)>,
    options: SegmentOptions,
) -> Result<Segmented, Error> {
    let mut net = Counter { frames: 0 };
    let mut segmenter = Segmenter::with_options(recording, options);
    let mut demonstrations = Vec::new();
    for (line, frame) in frames {
        segmenter.before_update(line, frame, || net.snapshot())?;
        net.frames += 1;
        if let Some(demo) = segmenter.after_update(line, frame, || net.snapshot())? {
            demonstrations.push(demo);
        }
    }
    Ok(Segmented {
        demonstrations,
        unfinished: segmenter.finish(),
    })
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
    let out = segment(
        "r.jsonl",
        frames.iter().enumerate().map(|(i, f)| (i + 2, f)),
        SegmentOptions::default(),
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
    for (events, bad_line) in [
        (vec![Some(Event::Stop)], 1),
        (vec![Some(Event::Waypoint)], 1),
        (vec![Some(Event::Start), None, Some(Event::Start)], 3),
    ] {
        let frames: Vec<_> = events.into_iter().map(|e| frame(0.0, e, false)).collect();
        let err = segment(
            "x",
            frames.iter().enumerate().map(|(i, f)| (i + 1, f)),
            SegmentOptions::default(),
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
    segment(
        "r.jsonl",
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
