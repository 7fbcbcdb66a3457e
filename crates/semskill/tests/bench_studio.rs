//! End-to-end test of `semskill bench studio --quick` through the binary: the report's lines
//! (frame loop split, stop to skill for the four demonstrations with the library's write and
//! the old whole-recording learning beside it, the page's render rate in headless Chromium with
//! the browser's own ceiling and the draw timed alone), never their timings.

mod common;

#[test]
fn bench_studio_quick_reports_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let chromium = common::tools::chromium();
    let out = common::semskill(
        dir.path(),
        &[
            "bench",
            "studio",
            "--quick",
            "--chromium",
            chromium.to_str().unwrap(),
        ],
    );
    let text = common::stdout(&out);
    assert!(out.status.success(), "{text}\n{}", common::stderr(&out));
    for line in [
        "bench studio: the paper cell",
        "physics (baseline)",
        "camera",
        "network update",
        "state JSON (GET /api/state): ",
        "frame loop rate: ",
        "stop → skill: the stop request to its reply",
        "of it write ms",
        "relearn all ms",
        "stop → skill: at most ",
        "page render rate: ",
        "the browser's ceiling here: ",
        "cached table, spots and reach: ",
    ] {
        assert!(text.contains(line), "no `{line}` in:\n{text}");
    }
    for skill in ["pick", "place", "stack", "unstack"] {
        assert!(
            text.lines()
                .any(|l| l.split_whitespace().next() == Some(skill)),
            "no stop → skill line for {skill}:\n{text}"
        );
    }
    // A 40-jog run: the frames it recorded are counted.
    let frames = text
        .lines()
        .find_map(|l| l.strip_prefix("frame loop: 40 jogs of 10 mm, "))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("no frame count in:\n{text}"));
    assert!(
        frames >= 40 * 2,
        "{frames} frames for 40 jogs of 0.1 s at 30 Hz"
    );
    // An option out of range is the user's error.
    let bad = common::semskill(dir.path(), &["bench", "studio", "--jogs", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", common::stderr(&bad));
}
