//! `semskill graph`: the semantic network at one frame of a recording, as Graphviz DOT.

use crate::config;
use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use std::path::Path;

pub fn run(
    recording: &Path,
    at: usize,
    config_path: Option<&Path>,
    output: Option<&Path>,
) -> CmdResult {
    if let Some(path) = output {
        check_output_file(path)?;
    }
    let config = config::load(config_path).or_bad_input()?;
    let mut reader = sensing::RecordingReader::open(recording).or_bad_input()?;
    let mut network = semnet::SemanticNetwork::new(reader.header(), &config.network);
    let mut seen = 0;
    for item in reader.by_ref() {
        let frame = item.or_bad_input()?.frame;
        network.update(&frame);
        seen += 1;
        if seen > at {
            break;
        }
    }
    if seen <= at {
        return Err(bad_input(format!(
            "{}: --at {at}: the recording has only {seen} frame(s) (frames count from 0)",
            recording.display()
        )));
    }
    let dot = semnet::dot::to_dot(&network.snapshot());
    match output {
        Some(path) => {
            write_file_atomically(path, dot.as_bytes())?;
            crate::fsutil::print(&format!("wrote {}\n", path.display()))?;
        }
        None => crate::fsutil::print(&dot)?,
    }
    Ok(Code::Success)
}
