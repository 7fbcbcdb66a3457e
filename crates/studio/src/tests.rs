//! Unit tests of the studio's request handling, without a socket.

use super::*;

fn studio(dir: &std::path::Path) -> Studio {
    let config = StudioConfig::embedded(
        dir.to_path_buf(),
        Cell::paper().expect("cell"),
        "the embedded paper cell",
    );
    Studio::new(&config).expect("studio")
}

/// The reply has `status`; its body is shown when not.
fn assert_status(reply: &Reply, status: u16) {
    assert_eq!(
        reply.status,
        status,
        "{}",
        String::from_utf8_lossy(&reply.body)
    );
}

#[test]
fn requests_map_to_replies_and_paths_stay_in_the_folder() {
    let root = tempfile::tempdir().unwrap();
    let s = studio(root.path());
    assert_eq!(s.handle("GET", "/", b"").status, 200);
    assert_eq!(s.handle("GET", "/files/teach.jsonl", b"").status, 200);
    for bad in [
        "/files/../x",
        "/files/%2e%2e/x",
        "/files//etc/passwd",
        "/files/%2Fetc%2Fpasswd",
        "/files/%zz",
    ] {
        let reply = s.handle("GET", bad, b"");
        assert!(matches!(reply.status, 400 | 404), "{bad}: {}", reply.status);
    }
    assert_eq!(s.handle("DELETE", "/api/state", b"").status, 405);
    assert_eq!(
        s.handle("POST", "/api/teach/jog", b"{\"dx\":\"far\"}")
            .status,
        400
    );
    assert_eq!(s.handle("POST", "/api/teach/fly", b"").status, 400);
    let reply = s.handle("POST", "/api/teach/jog", b"{\"dz\":-0.01}");
    assert_status(&reply, 200);
}

#[test]
fn the_live_graph_has_the_ids_the_page_asks_for() {
    let root = tempfile::tempdir().unwrap();
    let s = studio(root.path());
    let svg = |url: &str| {
        let reply = s.handle("GET", url, b"");
        (
            reply.status,
            String::from_utf8_lossy(&reply.body).into_owned(),
        )
    };
    let (status, plain) = svg("/api/graph.svg");
    assert_eq!(status, 200, "{plain}");
    assert!(plain.contains("<marker id=\"arrow\""), "{plain}");
    let (status, live) = svg("/api/graph.svg?id_prefix=live-");
    assert_eq!(status, 200, "{live}");
    assert!(live.contains("<marker id=\"live-arrow\""), "{live}");
    assert!(
        !live.contains("\"arrow\"") && !live.contains("url(#arrow)"),
        "{live}"
    );
    assert_eq!(live.replace("live-arrow", "arrow"), plain);
    // Only what keeps an id valid and url(#…) unquoted.
    for bad in [
        "a%20b",
        "a(b)",
        "%22",
        &"x".repeat(MAX_ID_PREFIX + 1),
        "%zz",
    ] {
        let (status, reply) = svg(&format!("/api/graph.svg?id_prefix={bad}"));
        assert_eq!(status, 400, "{bad}: {reply}");
    }
}

#[test]
fn decoding_refuses_malformed_escapes() {
    assert_eq!(percent_decode("a%20b").unwrap(), "a b");
    assert!(percent_decode("%").is_err());
    assert!(percent_decode("%ff").is_err());
}

#[test]
fn the_study_endpoints_refuse_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let s = studio(root.path());
    let progress = s.handle("GET", "/api/study/progress", b"");
    assert_eq!(progress.status, 200);
    let progress: Value = serde_json::from_slice(&progress.body).unwrap();
    assert_eq!(progress["state"], "idle", "{progress}");
    for body in [
        &b"{"[..],
        b"{\"seed\": -1}",
        b"{\"runs\": true}",
        b"[]",
        b"[2, 1]",
    ] {
        let reply = s.handle("POST", "/api/study/start", body);
        assert_status(&reply, 400);
    }
    for teachers in [0, 9] {
        let reply = s.handle(
            "POST",
            "/api/study/start",
            format!("{{\"teachers\": {teachers}}}").as_bytes(),
        );
        assert_eq!(reply.status, 400);
        let message: Value = serde_json::from_slice(&reply.body).unwrap();
        assert_eq!(
            message["error"],
            format!("--teachers: {teachers} is not in 1..=8 (the study has eight teachers)")
        );
    }
    assert!(!root.path().join("study").exists(), "nothing written");
    assert_eq!(s.handle("GET", "/api/study/runs", b"").status, 409);
    assert_eq!(
        s.handle("GET", "/api/study/run?teacher=1&problem=1_2", b"")
            .status,
        409
    );
    assert_eq!(s.handle("GET", "/api/study/run?teacher=1", b"").status, 400);
    assert_eq!(
        s.handle("GET", "/api/study/run?teacher=x&problem=1_2", b"")
            .status,
        400
    );
    assert_eq!(s.handle("PUT", "/api/study/start", b"").status, 405);
}

#[test]
fn a_step_is_failed_ok_or_not_run() {
    assert_eq!(task::checks(3, 3, None), ["ok", "ok", "ok"]);
    assert_eq!(task::checks(3, 2, Some(2)), ["ok", "failed", "not_run"]);
    assert_eq!(task::checks(2, 0, Some(1)), ["failed", "not_run"]);
    assert!(task::checks(0, 0, None).is_empty());
}

#[test]
fn the_bench_endpoint_answers_only_a_server_started_by_the_bench() {
    let root = tempfile::tempdir().unwrap();
    let mut s = studio(root.path());
    let figure = br#"{"fps": 59.9, "frames": 300, "seconds": 5}"#;
    assert_eq!(s.handle("POST", "/api/bench/render", figure).status, 404);
    let reports = s.accept_bench_reports();
    assert_eq!(s.handle("POST", "/api/bench/render", b"[1]").status, 400);
    assert_eq!(s.handle("POST", "/api/bench/render", figure).status, 200);
    let got = reports.lock().unwrap().clone();
    assert_eq!(got.len(), 1);
    assert_eq!(got[0]["frames"], 300);
}

fn kitting_cell() -> Cell {
    let text = include_str!("../../../examples/cells/kitting.toml");
    Cell::from_toml_str(text, "kitting.toml").expect("kitting cell")
}

fn kitting_studio(dir: &std::path::Path) -> Studio {
    let config = StudioConfig::embedded(dir.to_path_buf(), kitting_cell(), "kitting.toml");
    Studio::new(&config).expect("studio")
}

#[test]
fn a_scene_with_a_part_in_a_tray_reads_as_the_arrangement_that_put_it_there() {
    let root = tempfile::tempdir().unwrap();
    let cell = kitting_cell();
    let mut placements = cell.initial_arrangement().placements;
    for p in &mut placements {
        if p.object == "cylinder_1" {
            p.on = "tray_1".into();
        }
    }
    let arrangement = sim::Arrangement::new(placements);
    let (_, text) =
        exec::study::perceive_arrangement(&cell, &arrangement, 1, &exec::RunOptions::default())
            .expect("perceived");
    std::fs::write(root.path().join("scene.jsonl"), text).expect("writes the scene");
    let s = kitting_studio(root.path());
    let reply = s.handle("GET", "/api/task/scene?path=scene.jsonl", b"");
    assert_status(&reply, 200);
    let got: Value = serde_json::from_slice(&reply.body).expect("json");
    assert_eq!(got["unplaced"], json!([]), "{got}");
    let mut read: Vec<(String, String)> = got["placements"]
        .as_array()
        .expect("placements")
        .iter()
        .map(|p| {
            (
                p["object"].as_str().unwrap().into(),
                p["on"].as_str().unwrap().into(),
            )
        })
        .collect();
    read.sort();
    let mut expected: Vec<(String, String)> = arrangement
        .placements
        .iter()
        .map(|p| (p.object.clone(), p.on.clone()))
        .collect();
    expected.sort();
    assert_eq!(read, expected);
}

#[test]
fn the_state_json_carries_each_objects_shape_and_container() {
    let root = tempfile::tempdir().unwrap();
    let s = kitting_studio(root.path());
    let reply = s.handle("GET", "/api/state", b"");
    assert_eq!(reply.status, 200);
    let state: Value = serde_json::from_slice(&reply.body).expect("json");
    let objects = state["teach"]["objects"].as_array().expect("objects");
    let of = |id: &str| {
        objects
            .iter()
            .find(|o| o["id"] == id)
            .unwrap_or_else(|| panic!("{id} in {objects:?}"))
    };
    assert_eq!(of("cube_1")["shape"], "box");
    assert_eq!(of("cube_1")["container"], Value::Null);
    assert_eq!(of("cylinder_1")["shape"], "cylinder");
    assert_eq!(of("cylinder_1")["size_m"], json!([0.04, 0.04, 0.05]));
    assert_eq!(of("tray_2")["shape"], "box");
    assert_eq!(
        of("tray_2")["container"],
        json!({"inner_m": [0.11, 0.11], "depth_m": 0.022, "capacity": 1})
    );
}

#[test]
fn every_asset_the_page_names_is_served_by_the_studio_and_none_names_another_host() {
    let root = tempfile::tempdir().unwrap();
    let s = studio(root.path());
    let page = String::from_utf8(s.handle("GET", "/", b"").body).expect("UTF-8");
    let mut named = Vec::new();
    for attribute in ["src=\"", "href=\""] {
        for rest in page.split(attribute).skip(1) {
            named.push(rest.split('"').next().unwrap_or_default().to_string());
        }
    }
    let fetched: Vec<&String> = named
        .iter()
        .filter(|url| !url.starts_with('#') && !url.starts_with("data:"))
        .collect();
    // The five scripts and the stylesheet.
    assert_eq!(fetched.len(), 6, "{named:?}");
    for url in fetched {
        assert!(url.starts_with("/assets/"), "{url}: not the studio's own");
        let reply = s.handle("GET", url, b"");
        assert_eq!(reply.status, 200, "{url}");
        assert!(!reply.body.is_empty(), "{url}");
    }
    // Nothing loads from elsewhere at run time: no absolute URL, no CSS import or url(), no
    // module loaded by name, no socket to another host.
    for (name, text) in [
        ("index.html", INDEX_HTML),
        ("app.js", APP_JS),
        ("view.js", VIEW_JS),
        ("network.js", NETWORK_JS),
        ("task.js", TASK_JS),
        ("study.js", STUDY_JS),
        ("style.css", STYLE_CSS),
    ] {
        for needle in [
            "http:",
            "https:",
            "ws:",
            "wss:",
            "//cdn",
            "@import",
            "import(",
            "importScripts",
        ] {
            assert!(!text.contains(needle), "{name} holds {needle}");
        }
        // url(#id) names a marker of the page's own SVG; any other url( would fetch.
        for (at, _) in text.match_indices("url(") {
            let target = text[at + 4..].trim_start_matches(['"', '\'']);
            assert!(
                target.starts_with('#'),
                "{name} holds url( to something other than its own fragment: {}",
                &text[at..(at + 40).min(text.len())]
            );
        }
    }
}
