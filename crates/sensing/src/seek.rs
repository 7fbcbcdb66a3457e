//! Finding one frame of a recording by its index, its file line or its time, streaming.
//!
//! `semskill learn` names demonstrations by file lines (`demo.jsonl:63-278`), a person thinks in
//! seconds, and tests in frame indices: all three select the same kind of frame here. The
//! reader still reads every frame before the selected one (the semantic network at a frame
//! depends on all frames before it), and nothing after it.

use crate::error::Error;
use crate::reader::{LocatedFrame, RecordingReader};
use std::io::BufRead;

/// The line of the header: frames start on the line after it.
pub const HEADER_LINE: usize = 1;

/// Which frame of a recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FramePosition {
    /// The frame of this 0-based index (0 = the first frame after the header).
    Index(usize),
    /// The frame on this 1-based file line.
    Line(usize),
    /// The first frame whose `t` is at or after this many seconds.
    Time(f64),
}

/// What a recording holds, for telling how far a position beyond its end is.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingExtent {
    /// Frames after the header.
    pub frames: usize,
    /// Lines of the file, the header and trailing blank lines included.
    pub lines: usize,
    /// The line of the last frame, if there is one.
    pub last_frame_line: Option<usize>,
    /// `t` of the first and the last frame, if there is one.
    pub time_span_s: Option<(f64, f64)>,
}

/// The outcome of [`RecordingReader::seek`].
#[derive(Debug, Clone, PartialEq)]
pub enum Seek {
    /// The selected frame, with its 0-based index.
    Found { index: usize, at: LocatedFrame },
    /// A [`FramePosition::Line`] at or before the header line: no frame is there.
    HeaderLine,
    /// No frame matches: the recording was read to its end, and this is what it holds.
    Beyond(RecordingExtent),
}

impl FramePosition {
    /// Whether `at`, the `index`-th frame, is the one selected. Frames are tried in file order,
    /// so the first frame this is true of is the selected one.
    pub fn selects(&self, index: usize, at: &LocatedFrame) -> bool {
        match *self {
            FramePosition::Index(i) => index == i,
            FramePosition::Line(line) => at.line == line,
            FramePosition::Time(t) => at.frame.t >= t,
        }
    }
}

impl<R: BufRead> RecordingReader<R> {
    /// Reads frames until the one `position` selects, handing every frame read (the selected
    /// one included, last) to `visit`. Reading stops after the selected frame; when none
    /// matches, the whole recording has been read and [`Seek::Beyond`] tells what it holds. A
    /// malformed frame before the selected one is an error, as for any reading.
    pub fn seek(
        &mut self,
        position: FramePosition,
        mut visit: impl FnMut(&LocatedFrame),
    ) -> Result<Seek, Error> {
        if matches!(position, FramePosition::Line(line) if line <= HEADER_LINE) {
            return Ok(Seek::HeaderLine);
        }
        let mut frames = 0;
        let mut last_frame_line = None;
        let mut time_span_s: Option<(f64, f64)> = None;
        for item in self.by_ref() {
            let at = item?;
            visit(&at);
            if position.selects(frames, &at) {
                return Ok(Seek::Found { index: frames, at });
            }
            frames += 1;
            last_frame_line = Some(at.line);
            let first_t = time_span_s.map_or(at.frame.t, |(first, _)| first);
            time_span_s = Some((first_t, at.frame.t));
        }
        Ok(Seek::Beyond(RecordingExtent {
            frames,
            lines: self.lines_read(),
            last_frame_line,
            time_span_s,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    const HEADER: &str =
        r#"{"format":"semskill-demo","version":1,"gripper":{"id":"g"},"spots":[],"classes":{}}"#;

    fn recording(times: &[f64], trailing_blank: bool) -> String {
        let mut text = format!("{HEADER}\n");
        for t in times {
            text.push_str(&format!(
                "{{\"t\":{t},\"gripper\":{{\"pose\":{{\"p\":[0,0,0],\"q\":[0,0,0,1]}},\"closed\":false}},\"objects\":[]}}\n"
            ));
        }
        if trailing_blank {
            text.push('\n');
        }
        text
    }

    fn seek(text: &str, position: FramePosition) -> (Seek, Vec<usize>) {
        let mut reader = RecordingReader::from_reader("r.jsonl", Cursor::new(text)).unwrap();
        let mut visited = Vec::new();
        let seek = reader.seek(position, |at| visited.push(at.line)).unwrap();
        (seek, visited)
    }

    fn found(seek: Seek) -> (usize, usize, f64) {
        match seek {
            Seek::Found { index, at } => (index, at.line, at.frame.t),
            other => panic!("expected a frame, got {other:?}"),
        }
    }

    #[test]
    fn index_line_and_time_select_the_same_frame() {
        let text = recording(&[0.0, 0.5, 0.5, 1.0], false);
        for position in [
            FramePosition::Index(1),
            FramePosition::Line(3),
            FramePosition::Time(0.25),
            FramePosition::Time(0.5),
        ] {
            let (seek, visited) = seek(&text, position);
            assert_eq!(found(seek), (1, 3, 0.5), "{position:?}");
            // Every frame up to the selected one is seen, none after it.
            assert_eq!(visited, vec![2, 3], "{position:?}");
        }
        assert_eq!(found(seek(&text, FramePosition::Time(-3.0)).0), (0, 2, 0.0));
        assert_eq!(found(seek(&text, FramePosition::Line(5)).0), (3, 5, 1.0));
    }

    #[test]
    fn positions_beyond_the_end_tell_what_the_recording_holds() {
        let text = recording(&[0.5, 1.0, 2.0], true);
        let extent = RecordingExtent {
            frames: 3,
            lines: 5,
            last_frame_line: Some(4),
            time_span_s: Some((0.5, 2.0)),
        };
        for position in [
            FramePosition::Index(3),
            FramePosition::Line(5),
            FramePosition::Line(99),
            FramePosition::Time(2.0001),
        ] {
            let (seek, visited) = seek(&text, position);
            assert_eq!(seek, Seek::Beyond(extent.clone()), "{position:?}");
            assert_eq!(visited, vec![2, 3, 4]);
        }
        assert_eq!(seek(&text, FramePosition::Line(1)).0, Seek::HeaderLine);
        assert_eq!(seek(&text, FramePosition::Line(0)).0, Seek::HeaderLine);
    }

    #[test]
    fn an_empty_recording_has_no_frame_and_no_time_span() {
        let (seek, visited) = seek(&recording(&[], false), FramePosition::Index(0));
        assert!(visited.is_empty());
        assert_eq!(
            seek,
            Seek::Beyond(RecordingExtent {
                frames: 0,
                lines: 1,
                last_frame_line: None,
                time_span_s: None,
            })
        );
    }

    #[test]
    fn a_bad_frame_before_the_selected_one_is_an_error() {
        let mut text = recording(&[0.0], false);
        text.push_str("{\"t\": }\n");
        text.push_str(recording(&[1.0], false).lines().nth(1).unwrap());
        let mut reader = RecordingReader::from_reader("r.jsonl", Cursor::new(text)).unwrap();
        let error = reader.seek(FramePosition::Index(2), |_| {}).unwrap_err();
        assert_eq!(error.line(), Some(3));
    }
}
