//! The studio on the kitting cell through the real binary and a headless Chromium: its state
//! JSON carries the classes' shapes and containers, a cylinder carried into a tray over the
//! teach API rests inside it, the cell view draws cylinders and open trays without a
//! JavaScript error, and the page's screenshot becomes docs/studio/kitting.png
//! (`UPDATE_SCREENSHOTS=1`).

mod common;

use common::browser::{http, json_of, serve, wait_for, Browser};
use serde_json::{json, Value};
use std::net::SocketAddr;

fn post(addr: SocketAddr, action: &str, body: &Value) -> Value {
    let (status, reply) = http(
        addr,
        "POST",
        &format!("/api/teach/{action}"),
        body.to_string().as_bytes(),
    );
    let reply = json_of(&reply);
    assert_eq!(status, 200, "{action}: {reply}");
    reply
}

fn object(state: &Value, id: &str) -> Value {
    state["teach"]["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .find(|o| o["id"] == json!(id))
        .cloned()
        .unwrap_or_else(|| panic!("no {id} in {state}"))
}

fn p(value: &Value) -> [f64; 3] {
    [0, 1, 2].map(|i| value["p"][i].as_f64().expect("a coordinate"))
}

/// Jogs the gripper to `to` (world, metres) in steps of at most 20 mm, z first when rising.
fn go(addr: SocketAddr, to: [f64; 3]) -> Value {
    let mut state = json_of(&http(addr, "GET", "/api/state", b"").1);
    for axis in [2, 0, 1, 2] {
        loop {
            let at = state["teach"]["gripper_p"][axis].as_f64().expect("gripper");
            let delta = to[axis] - at;
            if delta.abs() < 5e-4 {
                break;
            }
            let step = delta.clamp(-0.02, 0.02);
            let key = ["dx", "dy", "dz"][axis];
            state = post(addr, "jog", &json!({ key: step }));
            let now = state["teach"]["gripper_p"][axis].as_f64().expect("gripper");
            assert!(
                (now - at).abs() > 1e-5,
                "the jog toward {to:?} stopped at {state}"
            );
        }
    }
    state
}

#[test]
fn the_kitting_cell_shows_cylinders_and_open_trays_with_a_part_inside() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    let cell = common::root().join("examples/cells/kitting.toml");
    let (_server, addr) = serve(&dir, &["--cell", cell.to_str().expect("a UTF-8 path")]);

    let state = json_of(&http(addr, "GET", "/api/state", b"").1);
    assert_eq!(object(&state, "cylinder_1")["shape"], "cylinder");
    assert_eq!(object(&state, "cube_1")["shape"], "box");
    assert_eq!(object(&state, "tray_1")["container"]["capacity"], 1);

    // Carry cylinder 1 from spot b into tray 1, then park out of the way.
    let c = p(&object(&state, "cylinder_1"));
    go(addr, [c[0], c[1], c[2] + 0.1]);
    go(addr, [c[0], c[1], c[2] - 0.003]);
    let grasped = post(addr, "gripper", &json!({}));
    assert_eq!(grasped["teach"]["held"], "cylinder_1", "{grasped}");
    let state = go(addr, [c[0], c[1], c[2] + 0.1]);
    let hang =
        p(&object(&state, "cylinder_1"))[2] - state["teach"]["gripper_p"][2].as_f64().unwrap();
    let tray = p(&object(&state, "tray_1"));
    // The cylinder's bottom 3 mm above the tray's 8 mm floor.
    let centre = tray[2] - 0.015 + 0.008 + 0.025 + 0.003;
    go(addr, [tray[0], tray[1], centre - hang + 0.1]);
    go(addr, [tray[0], tray[1], centre - hang]);
    post(addr, "gripper", &json!({}));
    go(addr, [tray[0], tray[1], centre - hang + 0.1]);
    let state = post(addr, "park", &json!({}));
    let inside = p(&object(&state, "cylinder_1"));
    assert!(
        (inside[0] - tray[0]).abs() < 0.01 && (inside[1] - tray[1]).abs() < 0.01,
        "{inside:?} in the tray at {tray:?}"
    );
    assert!(
        (inside[2] - (tray[2] - 0.015 + 0.008 + 0.025)).abs() < 3e-3,
        "{inside:?} on the floor"
    );

    let browser = Browser::start();
    browser.open(
        &format!("http://{addr}/"),
        "window.studio && window.studio.state && window.studio.state.teach",
    );
    // The page has the shapes and has drawn them.
    wait_for(
        &browser,
        "const o = window.studio.state.teach.objects; return o.some((x) => x.shape === 'cylinder') && o.some((x) => x.container && x.container.capacity === 1);",
        "the page's state never carried the shapes",
    );
    let classes = browser.script("return window.studio.cell.classes.tray.container.inner_m;");
    assert_eq!(classes, json!([0.11, 0.11]));
    let png = browser.screenshot("kitting.png");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        let docs = common::root().join("docs/studio");
        std::fs::create_dir_all(&docs).unwrap();
        std::fs::copy(&png, docs.join("kitting.png")).unwrap();
    }
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
}
