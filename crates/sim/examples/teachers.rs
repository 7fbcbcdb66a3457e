//! Records the eight virtual teachers of the paper's study and prints what each did.
//!
//! `cargo run --release -p sim --example teachers [OUT_DIR]` (writes `N.jsonl` when given a dir).
#![allow(clippy::print_stdout, clippy::print_stderr)] // reports what it found

use sim::{paper_teachers, record_teacher, Cell};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cell = Cell::paper()?;
    let out = std::env::args().nth(1).map(std::path::PathBuf::from);
    let spots = cell.spot_ids();
    let start = Instant::now();
    for profile in paper_teachers() {
        let t0 = Instant::now();
        let recording = record_teacher(&cell, &profile)?;
        let kinds: Vec<&str> = recording.skills.iter().map(|k| k.name()).collect();
        println!(
            "#{}: {} skills [{}], {} frames, demo time {:.0} s, leaves {}, {:.0} ms CPU",
            profile.number,
            kinds.len(),
            kinds.join(", "),
            recording.frames.len(),
            recording.demo_time_s,
            recording.final_arrangement.describe(&spots),
            1000.0 * t0.elapsed().as_secs_f64()
        );
        // Read it back with the strict reader: every recording must be valid semskill-demo v1.
        let text = recording.to_jsonl()?;
        let reader = sensing::RecordingReader::from_reader("recording.jsonl", text.as_bytes())?;
        let mut read = 0;
        for frame in reader {
            frame?;
            read += 1;
        }
        if read != recording.frames.len() {
            return Err(format!("read {read} frames of {}", recording.frames.len()).into());
        }
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir)?;
            let file = std::fs::File::create(dir.join(format!("{}.jsonl", profile.number)))?;
            recording.write_jsonl(std::io::BufWriter::new(file))?;
        }
    }
    println!("all eight: {:.2} s CPU", start.elapsed().as_secs_f64());
    Ok(())
}
