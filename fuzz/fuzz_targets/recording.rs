#![no_main]
//! Fuzz target: the recording reader must never panic on any bytes; errors must name the file
//! and a line; and whatever it accepts, the writer writes back into a file it accepts again.

use sensing::{read_scene_from, RecordingReader, RecordingWriter};

const NAME: &str = "fuzz.jsonl";

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = read_scene_from(NAME, data);

    let mut reader = match RecordingReader::from_reader(NAME, data) {
        Ok(reader) => reader,
        Err(err) => {
            check_error(&err);
            return;
        }
    };
    let mut frames = Vec::new();
    let mut failed = false;
    for item in reader.by_ref() {
        match item {
            Ok(frame) => {
                assert!(frame.line >= 2, "frame line {}", frame.line);
                frames.push(frame.frame);
            }
            Err(err) => {
                check_error(&err);
                failed = true;
            }
        }
    }
    assert!(
        reader.next().is_none(),
        "the reader restarted after its end"
    );
    let unterminated = reader.unterminated_skill();
    if failed {
        assert_eq!(
            unterminated, None,
            "unterminated skill reported after an error"
        );
    }

    // The valid prefix, written back, reads back whole.
    let mut writer = RecordingWriter::new(Vec::new(), reader.header()).expect("write to memory");
    for frame in &frames {
        writer.write_frame(frame).expect("write to memory");
    }
    let bytes = writer.finish().expect("flush memory");
    let mut again = match RecordingReader::from_reader("rewritten.jsonl", bytes.as_slice()) {
        Ok(again) => again,
        Err(err) => panic!("rewritten header rejected: {err}"),
    };
    assert_eq!(again.header().gripper_id, reader.header().gripper_id);
    let mut count = 0;
    for item in again.by_ref() {
        if let Err(err) = item {
            panic!("rewritten frame rejected: {err}");
        }
        count += 1;
    }
    assert_eq!(count, frames.len());
    if !failed {
        assert_eq!(again.unterminated_skill().is_some(), unterminated.is_some());
    }
});

fn check_error(err: &sensing::Error) {
    let message = err.to_string();
    assert!(
        message.starts_with(NAME),
        "error without file name: {message}"
    );
    assert!(
        err.line().is_some_and(|line| line >= 1),
        "error without line: {message}"
    );
    assert!(!err.message().is_empty(), "empty message: {message}");
}
