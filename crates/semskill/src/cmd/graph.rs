//! `semskill graph`: the semantic network at one frame of a recording, as Graphviz DOT or SVG.

use crate::config;
use crate::exit::{CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use sensing::FramePosition;
use std::path::Path;

pub fn run(
    recording: &Path,
    at: FramePosition,
    config_path: Option<&Path>,
    out: Option<&Path>,
    svg: bool,
) -> CmdResult {
    if let Some(path) = out {
        check_output_file(path)?;
    }
    let config = config::load(config_path).or_bad_input()?;
    let cut = super::scene::network_at(recording, at, &config)?;
    let snapshot = cut.network.snapshot();
    let text = if svg {
        semnet::svg::to_svg_with_classes(&snapshot, &cut.header.classes)
    } else {
        semnet::dot::to_dot(&snapshot)
    };
    match out {
        Some(path) => {
            write_file_atomically(path, text.as_bytes())?;
            crate::fsutil::print(&format!("wrote {}\n", path.display()))?;
        }
        None => crate::fsutil::print(&text)?,
    }
    Ok(Code::Success)
}
