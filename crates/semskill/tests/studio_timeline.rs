//! End-to-end test of the studio's network timeline through the real binary: the hysteresis
//! band of each candidate (between its thresholds, dwelling) beside the bars of what the
//! network believed, for a recording where one cube hovers in the band and then lands, and
//! another hovers in it and never becomes true; and in a headless Chromium, a scrub's reply
//! that comes back after *live* was clicked left undrawn.

mod common;

use serde_json::{json, Value};
use std::fmt::Write as _;
use std::net::SocketAddr;
use std::path::Path;

use common::browser::{wait_for, Browser, Running};

fn serve(dir: &Path) -> (Running, SocketAddr) {
    common::browser::serve(dir, &[])
}

/// A GET; the reply's status and its body as JSON (`null` when it is not JSON).
fn get(addr: SocketAddr, path: &str) -> (u16, Value) {
    let (status, reply) = common::browser::http(addr, "GET", path, b"");
    (
        status,
        serde_json::from_slice(&reply).unwrap_or(Value::Null),
    )
}

const CUBE_HALF: f64 = 0.025;
const HOVER_GAP_M: f64 = 0.030;

/// 5 s at 30 Hz over the paper's spots: `c1` 100 mm above spot_b for 1 s, then 30 mm above it
/// (between enter 20 mm and leave 35 mm, below the 27.5 mm midpoint: false) for 2 s, then
/// resting on it; `c2` 30 mm above spot_c all along.
fn hover_recording() -> String {
    let spot = |id: &str, y: f64| {
        format!(
            r#"{{"id":"{id}","pose":{{"p":[0.45,{y},0.0],"q":[0.0,0.0,0.0,1.0]}},"size":[0.08,0.08]}}"#
        )
    };
    let mut text = format!(
        r#"{{"format":"semskill-demo","version":1,"gripper":{{"id":"gripper"}},"spots":[{},{},{}],"classes":{{"cube":{{"size":[0.05,0.05,0.05]}}}}}}"#,
        spot("spot_a", -0.15),
        spot("spot_b", 0.0),
        spot("spot_c", 0.15)
    );
    text.push('\n');
    let object = |id: &str, y: f64, z: f64| {
        format!(
            r#"{{"id":"{id}","class":"cube","pose":{{"p":[0.45,{y},{z}],"q":[0.0,0.0,0.0,1.0]}}}}"#
        )
    };
    for k in 0..150 {
        let t = k as f64 / 30.0;
        let gap = if k < 30 {
            0.1
        } else if k < 90 {
            HOVER_GAP_M
        } else {
            0.0
        };
        writeln!(
            text,
            r#"{{"t":{t},"gripper":{{"pose":{{"p":[0.3,0.0,0.4],"q":[1.0,0.0,0.0,0.0]}},"closed":false}},"objects":[{},{}]}}"#,
            object("c1", 0.0, CUBE_HALF + gap),
            object("c2", 0.15, CUBE_HALF + HOVER_GAP_M)
        )
        .unwrap();
    }
    text
}

fn spans(value: &Value) -> Vec<[f64; 2]> {
    value
        .as_array()
        .expect("spans")
        .iter()
        .map(|s| [s[0].as_f64().unwrap(), s[1].as_f64().unwrap()])
        .collect()
}

fn total(spans: &[[f64; 2]]) -> f64 {
    spans.iter().map(|[a, b]| b - a).sum()
}

#[test]
fn the_timeline_carries_each_candidates_hysteresis_band() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("hover.jsonl"), hover_recording()).unwrap();
    let (_server, addr) = serve(dir.path());
    let (status, timeline) = get(addr, "/api/timeline?recording=hover.jsonl");
    assert_eq!(status, 200, "{timeline}");
    let band = |triplet: &str| -> Option<Value> {
        timeline["bands"]
            .as_array()
            .expect("bands")
            .iter()
            .find(|b| b["triplet"] == triplet)
            .cloned()
    };
    let bar = |triplet: &str| -> Option<Vec<[f64; 2]>> {
        timeline["bars"]
            .as_array()
            .expect("bars")
            .iter()
            .find(|b| b["triplet"] == triplet)
            .map(|b| spans(&b["spans"]))
    };

    // c1: in the band while it hovers, then dwelling, then true.
    let c1 = band("(is_occupying_spot c1 spot_b)").expect("c1's band");
    let between = spans(&c1["between"]);
    let dwelling = spans(&c1["dwelling"]);
    assert!(
        between.iter().all(|[a, b]| *a >= 0.9 && *b <= 3.1),
        "{between:?}"
    );
    assert!(total(&between) > 1.5, "{between:?}");
    assert_eq!(dwelling.len(), 1, "{dwelling:?}");
    let held = bar("(is_occupying_spot c1 spot_b)").expect("c1 lands on spot_b");
    assert_eq!(held.len(), 1, "{held:?}");
    assert_eq!(
        held[0][0], dwelling[0][1],
        "the bar starts as the dwell ends"
    );
    assert!(dwelling[0][0] >= between.last().unwrap()[1]);

    // c2: in the band the whole recording, never true: a band and no bar.
    let c2 = band("(is_occupying_spot c2 spot_c)").expect("c2's band");
    let between = spans(&c2["between"]);
    assert_eq!(between, [[0.0, 149.0 / 30.0]], "{c2}");
    assert!(spans(&c2["dwelling"]).is_empty());
    assert!(bar("(is_occupying_spot c2 spot_c)").is_none());
    // Only the two hovering candidates stand in a band.
    assert_eq!(timeline["bands"].as_array().unwrap().len(), 2, "{timeline}");
}

/// The network page scrubbed, then *live* clicked before the frame's reply came back: when it
/// comes, the live view stays (readout, drawing, the frame shown). The reply is held in the
/// page, by the test wrapping the page's `fetch` for `/api/frame`, so the server is as it ships.
#[test]
fn a_scrub_reply_that_comes_after_live_was_clicked_is_dropped() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("hover.jsonl"), hover_recording()).unwrap();
    let (_server, addr) = serve(dir.path());
    let browser = Browser::start();
    browser.open(
        &format!("http://{addr}/#network"),
        "window.studioNetwork && window.studioNetwork.shown === 0 && document.querySelector('#net-graph svg')",
    );
    // From now on each frame reply waits for late.release(); late.done is set one task after
    // the page read the reply, when the page's code after that read has run.
    browser.script(
        "const real = window.fetch; window.late = { held: 0, done: false };
         window.fetch = async (url, options) => {
           if (!String(url).startsWith('/api/frame')) return real(url, options);
           window.late.held += 1;
           await new Promise((resolve) => { window.late.release = resolve; });
           const reply = await real(url, options), read = reply.json.bind(reply);
           reply.json = () => read().then((v) => { setTimeout(() => { window.late.done = true; }, 0); return v; });
           return reply;
         };",
    );
    browser.script(
        "const s = document.getElementById('scrub'); s.value = '60'; s.dispatchEvent(new Event('input'));",
    );
    wait_for(
        &browser,
        "return window.late.held === 1;",
        "the scrub never asked for its frame",
    );
    browser.click("#net-live");
    let live = "!!document.querySelector('#net-graph svg [id^=\"net-live-\"]')";
    wait_for(
        &browser,
        &format!("return document.getElementById('net-readout').textContent === 'live' && {live};"),
        "the live view never showed",
    );
    browser.script("window.late.release();");
    wait_for(
        &browser,
        "return window.late.done;",
        "the held frame reply was never read",
    );
    let shown = browser.script(&format!(
        "const n = window.studioNetwork; return {{ readout: document.getElementById('net-readout').textContent, live: n.live, shown: n.shown, drawing: {live} }};"
    ));
    assert_eq!(
        shown,
        json!({ "readout": "live", "live": true, "shown": 0, "drawing": true }),
        "the late frame drawn over the live view"
    );
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
}
