//! `bench core`: the network update's cost per frame on synthetic scenes of growing size, and the
//! cost of learning one demonstration split into network updates, segmentation and the learner.
//! Costs are this thread's CPU time (the cost on one core, whatever else shares the machine),
//! with the wall time beside it.

use crate::{load_average, synthetic_grid_scene, Error};
use cpu_time::ThreadTime;
use semnet::{NetworkConfig, SemanticNetwork};
use sensing::{Event, Frame, Header};
use std::hint::black_box;
use std::io::Write;
use std::time::{Duration, Instant};

/// Network sizes of `bench core` by default.
pub const DEFAULT_SIZES: &str = "10,100,1000";
/// Frames of the learning benchmark's demonstration.
const LEARN_FRAMES: usize = 300;
/// The core's speed targets, printed beside the figures: updates per second of CPU time at
/// 1,000 objects, and microseconds of CPU time to learn one demonstration.
const TARGET_UPDATES_PER_S_AT_1000: f64 = 1_000.0;
const TARGET_LEARN_US: f64 = 1_000.0;

/// What `bench core` measures.
#[derive(Debug, Clone, PartialEq)]
pub struct CoreOptions {
    /// Object counts of the synthetic scenes.
    pub sizes: Vec<usize>,
    /// Minimum measuring time per figure (CPU time, after a warm-up).
    pub min: Duration,
}

/// CPU time of the calling thread (unaffected by other processes sharing the cores).
fn thread_cpu_time() -> Result<Duration, Error> {
    ThreadTime::try_now()
        .map(|t| t.as_duration())
        .map_err(|e| Error::Clock {
            clock: "the thread CPU clock",
            message: e.to_string(),
        })
}

/// Mean cost of one call: wall-clock time and this thread's CPU time. On a loaded machine the
/// wall time includes waiting for a core; the CPU time is the cost on one core.
#[derive(Debug, Clone, Copy)]
struct PerCall {
    wall: Duration,
    cpu: Duration,
}

/// Runs `step` repeatedly (after a warm-up of a tenth of the time) until at least `min` of CPU
/// time has passed; returns the mean cost per call.
fn time_per_call(min: Duration, mut step: impl FnMut()) -> Result<PerCall, Error> {
    let warm_up = thread_cpu_time()?;
    while thread_cpu_time()?.saturating_sub(warm_up) < min / 10 {
        step();
    }
    let mut calls: u32 = 0;
    let mut batch: u32 = 1;
    let start = Instant::now();
    let cpu_start = thread_cpu_time()?;
    loop {
        for _ in 0..batch {
            step();
        }
        calls = calls.saturating_add(batch);
        let cpu = thread_cpu_time()?.saturating_sub(cpu_start);
        if cpu >= min {
            let calls = calls.max(1);
            return Ok(PerCall {
                wall: start.elapsed() / calls,
                cpu: cpu / calls,
            });
        }
        // Read the clock rarely for fast steps, often enough to stop near `min`.
        batch = batch.saturating_mul(2).min(1 << 16);
    }
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// Runs `bench core` and writes its report to `out` as it goes.
pub fn run(options: &CoreOptions, out: &mut dyn Write) -> Result<(), Error> {
    let min = options.min;
    if options.sizes.is_empty() || options.sizes.contains(&0) {
        return Err(Error::Option {
            option: "--sizes",
            message: "expected positive object counts".into(),
        });
    }
    if min.is_zero() {
        return Err(Error::Option {
            option: "--min-seconds",
            message: "expected a positive number of seconds".into(),
        });
    }
    say!(
        out,
        "semskill bench core (release build expected; load average {} at start)",
        load_average()
    );
    say!(out);
    say!(
        out,
        "network update, synthetic grid scene (one frame per update, t advancing);"
    );
    say!(
        out,
        "cpu = this thread's CPU time (one core), wall = clock time (includes waiting for a core):"
    );
    say!(
        out,
        "{:>8} {:>8} {:>12} {:>12} {:>14}",
        "objects",
        "nodes",
        "cpu_us/upd",
        "wall_us/upd",
        "updates/s(cpu)"
    );
    let mut measured: Vec<(usize, Duration)> = Vec::new();
    for &objects in &options.sizes {
        let (header, mut frame) = synthetic_grid_scene(objects);
        let nodes = 1 + header.spots.len() + objects;
        let mut network = SemanticNetwork::new(&header, &NetworkConfig::default());
        let per_update = time_per_call(min, || {
            frame.t += 1.0 / 30.0;
            network.update(black_box(&frame));
        })?;
        black_box(network.snapshot());
        say!(
            out,
            "{:>8} {:>8} {:>12.2} {:>12.2} {:>14.0}",
            objects,
            nodes,
            micros(per_update.cpu),
            micros(per_update.wall),
            1.0 / per_update.cpu.as_secs_f64()
        );
        measured.push((objects, per_update.cpu));
    }
    say!(out);
    say!(out, "growth of the update time (cpu) between sizes:");
    for pair in measured.windows(2) {
        let [(n1, t1), (n2, t2)] = pair else { continue };
        let size_ratio = *n2 as f64 / *n1 as f64;
        let time_ratio = t2.as_secs_f64() / t1.as_secs_f64();
        say!(
            out,
            "  {n1} -> {n2} objects: x{time_ratio:.1} (linear x{size_ratio:.0}, quadratic x{:.0}; exponent {:.2})",
            size_ratio * size_ratio,
            time_ratio.ln() / size_ratio.ln()
        );
    }
    if let Some((_, t)) = measured.iter().find(|(n, _)| *n == 1000) {
        let rate = 1.0 / t.as_secs_f64();
        say!(
            out,
            "  target: >= {TARGET_UPDATES_PER_S_AT_1000:.0} updates/s at 1000 objects on one core: {rate:.0} ({})",
            if rate >= TARGET_UPDATES_PER_S_AT_1000 { "met" } else { "NOT met" }
        );
    }
    say!(out);
    learn_bench(min, out)
}

/// The demonstration of the learning benchmark: the paper's cell (three cubes on three spots),
/// one pick of the yellow cube, padded before it to about `LEARN_FRAMES` frames.
fn learn_demo_frames() -> Result<(Header, Vec<Frame>), Error> {
    use sensing::synth::{paper_cell_header, Script, DEFAULT_RATE_HZ, PAPER_CUBE_SIZE_M};
    let header = paper_cell_header();
    let objects: Vec<(String, String, geom::Pose)> = ["cube_yellow", "cube_red", "cube_green"]
        .iter()
        .zip(&header.spots)
        .map(|(id, spot)| {
            let mut pose = spot.world_from_spot;
            pose.translation.vector.z += PAPER_CUBE_SIZE_M / 2.0;
            (id.to_string(), "cube".to_string(), pose)
        })
        .collect();
    let scripted = |e: sensing::synth::SynthError| Error::Demonstration(e.to_string());
    let frames_with_pad = |pad_s: f64| -> Result<Vec<Frame>, Error> {
        let mut script = Script::new(header.clone(), objects.clone(), 7);
        if pad_s > 0.0 {
            script.pause(pad_s).map_err(scripted)?;
        }
        script
            .demo_pick_from_spot("cube_yellow")
            .map_err(scripted)?;
        Ok(script.frames())
    };
    let mut frames = frames_with_pad(0.0)?;
    if frames.len() < LEARN_FRAMES {
        let missing = (LEARN_FRAMES - frames.len()) as f64;
        frames = frames_with_pad(missing / DEFAULT_RATE_HZ)?;
    }
    // Trimming keeps the whole skill (start .. stop) and the frames after it.
    let start = frames
        .iter()
        .position(|f| f.event == Some(Event::Start))
        .ok_or_else(|| Error::Demonstration("the scripted demonstration has no start".into()))?;
    let excess = frames.len().saturating_sub(LEARN_FRAMES).min(start);
    frames.drain(..excess);
    Ok((header, frames))
}

/// Segments `frames` through the one learner driver (`skill::learn_frames`, as `semskill learn`
/// does): the first demonstration and the vocabulary.
fn segment_in_memory(
    header: &Header,
    frames: &[Frame],
) -> Result<(skill::Demonstration, semnet::Vocabulary), Error> {
    let learned = skill::learn_frames(
        "bench",
        header,
        &NetworkConfig::default(),
        skill::SegmentOptions::default(),
        frames
            .iter()
            .enumerate()
            .map(|(index, frame)| (index + 2, frame)),
    )
    .map_err(|e| Error::Demonstration(e.to_string()))?;
    let demo = learned.demonstrations.into_iter().next().ok_or_else(|| {
        Error::Demonstration("the demonstration produced no complete skill".into())
    })?;
    Ok((demo, learned.vocabulary))
}

fn learn_bench(min: Duration, out: &mut dyn Write) -> Result<(), Error> {
    let (header, frames) = learn_demo_frames()?;
    let (demo, vocabulary) = segment_in_memory(&header, &frames)?;
    let learned = skill::learn_skill(&demo, &vocabulary)
        .map_err(|e| Error::Demonstration(format!("learning it: {e}")))?;
    let network_only = time_per_call(min, || {
        let mut network = SemanticNetwork::new(&header, &NetworkConfig::default());
        for frame in &frames {
            network.update(frame);
        }
        black_box(network.snapshot());
    })?;
    let segmentation = time_per_call(min, || {
        black_box(segment_in_memory(&header, &frames).ok());
    })?;
    let learning = time_per_call(min, || {
        black_box(skill::learn_skill(&demo, &vocabulary).ok());
    })?;
    let total = segmentation.cpu + learning.cpu;
    let total_wall = segmentation.wall + learning.wall;
    let share = |part: Duration| 100.0 * part.as_secs_f64() / total.as_secs_f64();
    let (network_only, segmentation, learning) = (network_only.cpu, segmentation.cpu, learning.cpu);
    say!(
        out,
        "learning one demonstration ({} frames, paper cell, pick of cube_yellow -> skill `{}`, {} waypoints), cpu time:",
        frames.len(),
        learned.kind.base_name().unwrap_or("other"),
        demo.waypoints.len()
    );
    say!(
        out,
        "  network updates       {:>9.1} us  ({:>4.1} %)",
        micros(network_only),
        share(network_only)
    );
    let segmenting = segmentation.saturating_sub(network_only);
    say!(
        out,
        "  segmentation+snapshots{:>9.1} us  ({:>4.1} %)",
        micros(segmenting),
        share(segmenting)
    );
    say!(
        out,
        "  learner (learn_skill) {:>9.1} us  ({:>4.1} %)",
        micros(learning),
        share(learning)
    );
    say!(
        out,
        "  total per demonstration {:>7.1} us (wall {:.1} us); target <= {TARGET_LEARN_US:.0} us on one core: {}",
        micros(total),
        micros(total_wall),
        if micros(total) <= TARGET_LEARN_US {
            "met"
        } else {
            "NOT met"
        }
    );
    say!(out, "load average {} at end", load_average());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_learning_demonstration_has_about_300_frames_and_one_skill() {
        let (header, frames) = learn_demo_frames().unwrap();
        assert!(
            (LEARN_FRAMES - 5..=LEARN_FRAMES + 5).contains(&frames.len()),
            "{}",
            frames.len()
        );
        let (demo, vocabulary) = segment_in_memory(&header, &frames).unwrap();
        assert!(!demo.waypoints.is_empty());
        let learned = skill::learn_skill(&demo, &vocabulary).unwrap();
        assert_eq!(learned.kind, skill::SkillKind::Pick);
    }

    #[test]
    fn a_zero_size_is_refused_before_anything_is_written() {
        let mut out = Vec::new();
        let options = CoreOptions {
            sizes: vec![10, 0],
            min: Duration::from_millis(1),
        };
        let error = run(&options, &mut out).unwrap_err();
        assert!(error.to_string().starts_with("--sizes: "), "{error}");
        assert!(out.is_empty());
    }
}
