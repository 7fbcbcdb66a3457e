//! `semskill scene`: cuts a scene (the header and one frame) out of a recording, and the
//! `--at` position (frame index, file line or time) that `scene` and `graph` share.

use crate::config::{self, Config};
use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use crate::fsutil::{check_output_file, write_file_atomically};
use semnet::SemanticNetwork;
use sensing::{FramePosition, Header, LocatedFrame, Seek};
use std::path::Path;

/// What `--at` accepts, for help and error messages.
pub const AT_SYNTAX: &str =
    "a frame index (12; 0 = the first frame after the header), a file line (line:63) or a time in seconds (t:12.5)";

/// Parses `--at`: `12` (frame index), `line:63` (1-based file line, as `learn` prints them) or
/// `t:12.5` (the first frame at or after that time, seconds).
pub fn parse_at(text: &str) -> Result<FramePosition, String> {
    let expected = || format!("expected {AT_SYNTAX}");
    if let Some(line) = text.strip_prefix("line:") {
        let line: usize = line
            .parse()
            .map_err(|_| format!("`line:` takes a whole line number; {}", expected()))?;
        if line == 0 {
            return Err("file lines count from 1 (line 1 is the header)".to_string());
        }
        return Ok(FramePosition::Line(line));
    }
    if let Some(time) = text.strip_prefix("t:") {
        let t: f64 = time
            .parse()
            .map_err(|_| format!("`t:` takes a time in seconds; {}", expected()))?;
        if !t.is_finite() {
            return Err("the time must be a finite number of seconds".to_string());
        }
        return Ok(FramePosition::Time(t));
    }
    text.parse()
        .map(FramePosition::Index)
        .map_err(|_| expected())
}

/// `--at` as the user wrote it (in its canonical form), for messages.
pub fn describe_at(position: FramePosition) -> String {
    match position {
        FramePosition::Index(index) => format!("{index}"),
        FramePosition::Line(line) => format!("line:{line}"),
        FramePosition::Time(t) => format!("t:{t}"),
    }
}

/// A recording streamed through a fresh network up to and including one frame.
pub struct NetworkAt {
    pub header: Header,
    pub network: SemanticNetwork,
    /// The selected frame's 0-based index.
    pub index: usize,
    pub at: LocatedFrame,
}

/// Streams `recording` through a fresh semantic network up to the frame `position` selects;
/// a position the recording does not reach is bad input naming what the recording holds.
pub fn network_at(
    recording: &Path,
    position: FramePosition,
    config: &Config,
) -> CmdResult<NetworkAt> {
    let mut reader = sensing::RecordingReader::open(recording).or_bad_input()?;
    let header = reader.header().clone();
    let mut network = SemanticNetwork::new(&header, &config.network);
    let seek = reader
        .seek(position, |at| network.update(&at.frame))
        .or_bad_input()?;
    let at_text = describe_at(position);
    let name = recording.display();
    match seek {
        Seek::Found { index, at } => Ok(NetworkAt {
            header,
            network,
            index,
            at,
        }),
        Seek::HeaderLine => Err(bad_input(format!(
            "{name}: --at {at_text}: line 1 is the header; the first frame is on line 2"
        ))),
        Seek::Beyond(extent) if extent.frames == 0 => Err(bad_input(format!(
            "{name}: --at {at_text}: the recording has no frame after its header"
        ))),
        Seek::Beyond(extent) => {
            let holds = match position {
                FramePosition::Index(_) => format!(
                    "the recording has {} frame(s), 0 to {}",
                    extent.frames,
                    extent.frames - 1
                ),
                FramePosition::Line(_) => format!(
                    "the recording has {} line(s), its frames on lines 2 to {}",
                    extent.lines,
                    extent.last_frame_line.unwrap_or(2)
                ),
                FramePosition::Time(_) => {
                    let (first, last) = extent.time_span_s.unwrap_or((0.0, 0.0));
                    format!(
                        "the recording's {} frame(s) span t = {first:.3} s to t = {last:.3} s",
                        extent.frames
                    )
                }
            };
            Err(bad_input(format!("{name}: --at {at_text}: {holds}")))
        }
    }
}

pub fn run(
    recording: &Path,
    position: FramePosition,
    config_path: Option<&Path>,
    out: &Path,
) -> CmdResult {
    check_output_file(out)?;
    let config = config::load(config_path).or_bad_input()?;
    let NetworkAt {
        header,
        network,
        index,
        at,
    } = network_at(recording, position, &config)?;
    let belief = network.snapshot();
    let frame = semnet::scene::belief_frame(&belief, at.frame.t);
    let mut text = sensing::header_to_line(&header);
    text.push('\n');
    text.push_str(&sensing::frame_to_line(&frame));
    text.push('\n');
    write_file_atomically(out, text.as_bytes())?;

    let unseen: Vec<&str> = frame
        .objects
        .iter()
        .filter(|o| !at.frame.objects.iter().any(|seen| seen.id == o.id))
        .map(|o| o.id.as_str())
        .collect();
    let unseen = if unseen.is_empty() {
        String::new()
    } else {
        format!(
            " ({} not seen in that frame, at the last pose the network knows: {})",
            unseen.len(),
            unseen.join(", ")
        )
    };
    crate::fsutil::print(&format!(
        "wrote {}: {} at frame {index} (line {}, t = {:.3} s): {} object(s){unseen}\n",
        out.display(),
        recording.display(),
        at.line,
        at.frame.t,
        frame.objects.len(),
    ))?;
    let (lacks, adds) =
        semnet::scene::regrounding_differences(&header, &config.network, &belief, &frame);
    if !lacks.is_empty() || !adds.is_empty() {
        let list = |triplets: &[semnet::Triplet]| {
            triplets
                .iter()
                .map(|t| {
                    if t.is_unary() {
                        format!("({} {})", t.predicate, t.from)
                    } else {
                        format!("({} {} {})", t.predicate, t.from, t.to)
                    }
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut parts = Vec::new();
        if !adds.is_empty() {
            parts.push(format!("adds {}", list(&adds)));
        }
        if !lacks.is_empty() {
            parts.push(format!("lacks {}", list(&lacks)));
        }
        eprintln!(
            "semskill: warning: {}: the network at that frame had not yet accepted a change its poses show: \
             grounded as a scene, it {}; cut the scene where nothing is moving",
            out.display(),
            parts.join(" and ")
        );
    }
    Ok(Code::Success)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_accepts_an_index_a_line_and_a_time() {
        assert_eq!(parse_at("12"), Ok(FramePosition::Index(12)));
        assert_eq!(parse_at("0"), Ok(FramePosition::Index(0)));
        assert_eq!(parse_at("line:63"), Ok(FramePosition::Line(63)));
        assert_eq!(parse_at("t:12.5"), Ok(FramePosition::Time(12.5)));
        assert_eq!(parse_at("t:3"), Ok(FramePosition::Time(3.0)));
        for position in ["7", "line:2", "t:0.25"] {
            assert_eq!(describe_at(parse_at(position).unwrap()), position);
        }
    }

    #[test]
    fn at_refuses_what_is_not_a_position() {
        for (text, says) in [
            ("", "expected a frame index"),
            ("-1", "expected a frame index"),
            ("1.5", "expected a frame index"),
            ("frame:3", "expected a frame index"),
            ("line:", "`line:` takes a whole line number"),
            ("line:x", "`line:` takes a whole line number"),
            ("line:0", "lines count from 1"),
            ("t:", "`t:` takes a time in seconds"),
            ("t:NaN", "finite"),
            ("t:inf", "finite"),
        ] {
            let error = parse_at(text).unwrap_err();
            assert!(error.contains(says), "{text:?}: {error}");
        }
    }
}
