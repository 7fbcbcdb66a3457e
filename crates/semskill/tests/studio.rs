//! End-to-end tests of `semskill studio` through the real binary: every endpoint over HTTP
//! (refused paths, bad uploads, two clients at once, garbage on the socket), the folder and
//! address options, and a real headless Chromium, driven over W3C WebDriver, checking the cell
//! view, teaching a pick, a place, a stack and an unstack with the page's own keys and clicks,
//! the live network followed, then a goal planned and its run streamed, a cube reset; and the
//! library learned stop by stop (with an undo and a delete) against the whole recording's.

#![allow(clippy::print_stdout, clippy::print_stderr)]

mod common;

use common::browser::{http, json_of, serve, spawn_studio, wait_for, Browser};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

fn post(addr: SocketAddr, action: &str, body: &Value) -> (u16, Value) {
    let (status, reply) = http(
        addr,
        "POST",
        &format!("/api/teach/{action}"),
        body.to_string().as_bytes(),
    );
    (status, json_of(&reply))
}

#[test]
fn every_endpoint_answers_and_refuses_what_it_must() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(root.path().join("secret.txt"), "SECRET").unwrap();
    std::os::unix::fs::symlink(root.path(), dir.join("link")).unwrap();
    let (_server, addr) = serve(&dir, &[]);

    let (status, page) = http(addr, "GET", "/", b"");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("semskill studio"));
    for asset in ["/assets/app.js", "/assets/view.js", "/assets/style.css"] {
        let (status, body) = http(addr, "GET", asset, b"");
        assert_eq!(status, 200, "{asset}");
        assert!(!body.is_empty(), "{asset}");
    }
    let (status, cell) = http(addr, "GET", "/api/cell", b"");
    assert_eq!(status, 200);
    assert_eq!(
        json_of(&cell)["cell"]["spots"].as_array().map(Vec::len),
        Some(3)
    );
    let (status, state) = http(addr, "GET", "/api/state", b"");
    assert_eq!(status, 200);
    let state = json_of(&state);
    assert!(state["error"].is_null(), "{state}");
    assert_eq!(state["teach"]["objects"].as_array().map(Vec::len), Some(3));
    let (_, files) = http(addr, "GET", "/api/files", b"");
    assert!(json_of(&files)["files"].to_string().contains("teach.jsonl"));
    let (status, recording) = http(addr, "GET", "/files/teach.jsonl", b"");
    assert_eq!(status, 200);
    assert!(recording.starts_with(b"{\"format\":\"semskill-demo\""));

    // The network page's endpoints: the live graph, a recording's timeline and any frame.
    let (status, svg) = http(addr, "GET", "/api/graph.svg", b"");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&svg).contains("<svg"));
    std::fs::copy(
        common::root().join("examples/paper-cell/demonstrations.jsonl"),
        dir.join("demo.jsonl"),
    )
    .unwrap();
    let (status, timeline) = http(addr, "GET", "/api/timeline?recording=demo.jsonl", b"");
    assert_eq!(status, 200);
    let timeline = json_of(&timeline);
    assert!(
        timeline["bars"]
            .to_string()
            .contains("(is_holding gripper cube_"),
        "{}",
        timeline["bars"]
    );
    assert!(timeline["events"].to_string().contains("\"stop\""));
    let (status, frame) = http(
        addr,
        "GET",
        "/api/frame?recording=demo.jsonl&index=300",
        b"",
    );
    assert_eq!(status, 200);
    let frame = json_of(&frame);
    assert_eq!(frame["teach"]["objects"].as_array().map(Vec::len), Some(3));
    assert!(frame["svg"].as_str().unwrap().contains("<svg"));
    for (bad, code) in [
        ("/api/frame?recording=demo.jsonl&index=99999999", 400),
        ("/api/frame?recording=demo.jsonl", 400),
        ("/api/timeline", 400),
        ("/api/timeline?recording=..%2Fsecret.txt", 404),
        ("/api/timeline?recording=link%2Fsecret.txt", 404),
    ] {
        let (status, body) = http(addr, "GET", bad, b"");
        assert_eq!(status, code, "{bad}: {}", String::from_utf8_lossy(&body));
        assert!(!String::from_utf8_lossy(&body).contains("SECRET"), "{bad}");
    }
    std::fs::write(dir.join("broken.jsonl"), "{\"format\":\"semskill-demo\"}\n").unwrap();
    let (status, body) = http(addr, "GET", "/api/timeline?recording=broken.jsonl", b"");
    assert_eq!(status, 400);
    assert!(json_of(&body)["error"]
        .as_str()
        .unwrap()
        .starts_with("broken.jsonl:1:"));

    // Paths out of DIR, however spelt: refused, the secret never served.
    for bad in [
        "/files/../secret.txt",
        "/files/%2e%2e/secret.txt",
        "/files/%2E%2E%2Fsecret.txt",
        "/files/..%2fsecret.txt",
        "/files//etc/passwd",
        "/files/%2Fetc%2Fpasswd",
        "/files/link/secret.txt",
        "/files/link%2Fsecret.txt",
        "/files/./teach.jsonl",
        "/files/%00",
        "/files/%zz",
        "/files/nothing-here",
    ] {
        let (status, body) = http(addr, "GET", bad, b"");
        assert!(matches!(status, 400 | 404), "{bad}: {status}");
        assert!(!String::from_utf8_lossy(&body).contains("SECRET"), "{bad}");
        assert!(json_of(&body)["error"].is_string(), "{bad}");
    }
    assert_eq!(http(addr, "GET", "/nowhere", b"").0, 404);
    assert_eq!(http(addr, "PUT", "/api/state", b"").0, 405);

    // Every teach action, and its refusals (named, with the state for the page).
    let (status, reply) = post(addr, "waypoint", &json!({}));
    assert_eq!(status, 400);
    assert!(
        reply["error"]
            .as_str()
            .unwrap()
            .contains("only inside a skill"),
        "{reply}"
    );
    assert_eq!(post(addr, "stop", &json!({})).0, 400);
    assert_eq!(post(addr, "undo", &json!({})).0, 400);
    assert_eq!(post(addr, "delete", &json!({"name": "pick"})).0, 400);
    assert_eq!(post(addr, "delete", &json!({})).0, 400);
    assert_eq!(post(addr, "fly", &json!({})).0, 400);
    assert_eq!(post(addr, "jog", &json!({"dx": "far"})).0, 400);
    let (status, reply) = post(addr, "jog", &json!({"dx": 5.0}));
    assert_eq!(status, 400);
    assert!(
        reply["error"].as_str().unwrap().contains("out of reach"),
        "{reply}"
    );
    let (status, _) = http(addr, "POST", "/api/teach/jog", b"{not json");
    assert_eq!(status, 400);
    for action in [
        "park", "home", "start", "waypoint", "gripper", "gripper", "stop",
    ] {
        let (status, reply) = post(addr, action, &json!({}));
        assert_eq!(status, 200, "{action}: {reply}");
    }
    let (status, reply) = post(addr, "jog", &json!({"dz": -0.02, "dyaw": 0.1}));
    assert_eq!(status, 200, "{reply}");
    let (status, reply) = post(addr, "reset", &json!({"object": "cube_red"}));
    assert_eq!(status, 200, "{reply}");
    assert_eq!(post(addr, "reset", &json!({"object": "cube_blue"})).0, 400);

    // Uploads: only recordings that read, under a new name inside DIR.
    let good =
        std::fs::read(common::root().join("examples/paper-cell/scene-spread.jsonl")).unwrap();
    assert_eq!(http(addr, "POST", "/api/upload", &good).0, 400, "no name");
    assert_eq!(http(addr, "POST", "/api/upload?name=x.txt", &good).0, 400);
    assert_eq!(
        http(addr, "POST", "/api/upload?name=..%2Fx.jsonl", &good).0,
        400
    );
    assert_eq!(
        http(addr, "POST", "/api/upload?name=link%2Fx.jsonl", &good).0,
        400
    );
    assert!(!root.path().join("x.jsonl").exists());
    let mut bad = good.clone();
    bad.extend_from_slice(b"{\"t\":\"soon\"}\n");
    let (status, reply) = http(addr, "POST", "/api/upload?name=bad.jsonl", &bad);
    assert_eq!(status, 400);
    let message = json_of(&reply)["error"].as_str().unwrap().to_string();
    assert!(
        message.starts_with("bad.jsonl:3:"),
        "the line is named: {message}"
    );
    assert!(!dir.join("bad.jsonl").exists(), "nothing written");
    let (status, reply) = http(addr, "POST", "/api/upload?name=spread.jsonl", &good);
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&reply));
    assert_eq!(std::fs::read(dir.join("spread.jsonl")).unwrap(), good);
    assert_eq!(
        http(addr, "POST", "/api/upload?name=spread.jsonl", &good).0,
        400,
        "no overwrite"
    );
    assert_eq!(
        http(addr, "POST", "/api/upload?name=teach.jsonl", &good).0,
        400
    );

    // Garbage on the socket: the server answers or closes, and keeps serving.
    for junk in [
        &b"\x00\x01\x02garbage\r\n\r\n"[..],
        b"GET\r\n\r\n",
        b"GET /files/%%%% HTTP/1.1\r\n\r\n",
    ] {
        let mut stream = TcpStream::connect(addr).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        let _ = stream.write_all(junk);
        let mut sink = Vec::new();
        let _ = stream.read_to_end(&mut sink);
    }
    assert_eq!(http(addr, "GET", "/api/state", b"").0, 200);
}

/// `semskill studio ARGS` run in `cwd`: its URL line, the state it answers, and all it wrote on
/// stderr once ended.
fn studio_in(cwd: &Path, args: &[&str]) -> (String, u16, String) {
    let args: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    let (mut child, line, addr) = spawn_studio(Some(cwd), &args, Stdio::piped());
    // Asked on the loopback whatever address it serves on (`--host` may be any).
    let (status, _) = http(
        format!("127.0.0.1:{}", addr.port()).parse().unwrap(),
        "GET",
        "/api/state",
        b"",
    );
    let _ = child.kill();
    let _ = child.wait();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut stderr)
        .expect("stderr reads");
    (line, status, stderr)
}

#[test]
fn the_folder_defaults_to_the_current_one_is_created_and_another_address_is_warned_about() {
    let root = tempfile::tempdir().unwrap();
    let (line, status, stderr) = studio_in(root.path(), &["--port", "0"]);
    assert!(
        line.contains(" at http://127.0.0.1:"),
        "the loopback by default: {line}"
    );
    assert_eq!(status, 200);
    assert!(
        root.path().join("teach.jsonl").is_file(),
        "DIR defaults to the current folder"
    );
    assert!(!stderr.contains("warning"), "{stderr}");

    let (line, status, stderr) =
        studio_in(root.path(), &["new/ws", "--port", "0", "--host", "0.0.0.0"]);
    assert!(line.contains(" at http://0.0.0.0:"), "{line}");
    assert_eq!(status, 200);
    assert!(
        root.path().join("new/ws/teach.jsonl").is_file(),
        "DIR is created when absent"
    );
    assert!(
        stderr.contains("semskill: warning: --host 0.0.0.0: whoever reaches this address can drive the studio and read every file of new/ws"),
        "{stderr}"
    );
}

#[test]
fn two_clients_at_once_share_one_session_and_one_valid_recording() {
    let root = tempfile::tempdir().unwrap();
    let (_server, addr) = serve(root.path(), &[]);
    let clients: Vec<_> = [0.01, -0.01]
        .into_iter()
        .map(|dy| {
            std::thread::spawn(move || {
                for _ in 0..10 {
                    let (status, reply) = post(addr, "jog", &json!({ "dy": dy }));
                    assert_eq!(status, 200, "{reply}");
                    assert_eq!(http(addr, "GET", "/api/state", b"").0, 200);
                }
            })
        })
        .collect();
    for c in clients {
        c.join().expect("a client");
    }
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let lines = json_of(&state)["teach"]["lines"].as_u64().unwrap() as usize;
    let text = std::fs::read_to_string(root.path().join("teach.jsonl")).unwrap();
    assert_eq!(text.lines().count(), lines, "every frame flushed, in order");
    let output = common::semskill(
        root.path(),
        &[
            "scene",
            "teach.jsonl",
            "--at",
            &format!("line:{lines}"),
            "-o",
            "s.jsonl",
        ],
    );
    assert!(output.status.success(), "{}", common::stderr(&output));
}

#[test]
fn a_bad_recording_in_the_folder_is_shown_with_the_clis_message() {
    let root = tempfile::tempdir().unwrap();
    let header =
        std::fs::read_to_string(common::root().join("examples/paper-cell/scene-spread.jsonl"))
            .unwrap();
    let first = header.lines().next().unwrap();
    std::fs::write(
        root.path().join("teach.jsonl"),
        format!("{first}\n{{\"t\":\"x\"}}\n"),
    )
    .unwrap();
    let cli = common::semskill(root.path(), &["learn", "teach.jsonl", "-o", "out"]);
    assert_eq!(cli.status.code(), Some(2));
    let (_server, addr) = serve(root.path(), &[]);
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let error = json_of(&state)["error"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert!(error.starts_with("teach.jsonl:2:"), "{error}");
    assert!(
        common::stderr(&cli).contains(&error),
        "the CLI's message: {error} vs {}",
        common::stderr(&cli)
    );
    let (status, _) = post(addr, "jog", &json!({"dz": 0.01}));
    assert_eq!(status, 409);
    assert_eq!(
        http(addr, "GET", "/api/graph.svg", b"").0,
        409,
        "no live network"
    );
    let bad_cell = common::semskill(
        root.path(),
        &["studio", ".", "--cell", "missing.toml", "--port", "0"],
    );
    assert_eq!(bad_cell.status.code(), Some(2));
}

/// The person at the page: jogs in the largest steps first, with the arrow and page keys, or
/// (`clicks` set) with the page's on-screen jog buttons and its three buttons.
struct Teacher<'a> {
    browser: &'a Browser,
    clicks: std::cell::Cell<bool>,
}

const STEPS_MM: [(i64, usize); 4] = [(50, 4), (10, 3), (5, 2), (1, 1)];

impl Teacher<'_> {
    fn gripper(&self) -> [f64; 3] {
        let p = &self.browser.state()["teach"]["gripper_p"];
        [0, 1, 2].map(|i| p[i].as_f64().expect("a coordinate"))
    }

    fn object(&self, id: &str) -> [f64; 3] {
        let state = self.browser.state();
        let o = state["teach"]["objects"]
            .as_array()
            .expect("objects")
            .iter()
            .find(|o| o["id"] == json!(id))
            .cloned()
            .unwrap_or_else(|| panic!("no {id}"));
        [0, 1, 2].map(|i| o["p"][i].as_f64().expect("a coordinate"))
    }

    /// Jogs one axis (0 x, 1 y, 2 z) to `target` metres, to the millimetre.
    fn axis(&self, axis: usize, target: f64) {
        let mut delta = ((target - self.gripper()[axis]) * 1000.0).round() as i64;
        let (plus, minus) = [
            ("\u{E013}", "\u{E015}"),
            ("\u{E012}", "\u{E014}"),
            ("\u{E00E}", "\u{E00F}"),
        ][axis];
        let (plus_button, minus_button) = [("x+", "x-"), ("y+", "y-"), ("z+", "z-")][axis];
        for (size, option) in STEPS_MM {
            let n = delta.abs() / size;
            if n == 0 {
                continue;
            }
            self.browser
                .click(&format!("#step-mm option:nth-child({option})"));
            if self.clicks.get() {
                let button = if delta > 0 { plus_button } else { minus_button };
                for _ in 0..n {
                    self.browser.click(&format!("[data-jog=\"{button}\"]"));
                }
                self.browser.idle();
            } else {
                let key = if delta > 0 { plus } else { minus };
                self.browser.keys(&key.repeat(n as usize));
            }
            delta -= delta.signum() * n * size;
        }
    }

    fn go(&self, to: [f64; 3]) {
        self.axis(0, to[0]);
        self.axis(1, to[1]);
        self.axis(2, to[2]);
    }

    /// A key, or with `clicks` the on-screen button the key stands for.
    fn press(&self, key: &str) {
        if !self.clicks.get() {
            self.browser.keys(key);
            return;
        }
        let button = match key {
            "s" => "#startstop",
            "g" => "#gripper",
            "w" => "#waypoint",
            "p" => "#park",
            "h" => "#home",
            other => panic!("no on-screen button for {other}"),
        };
        self.browser.click(button);
        self.browser.idle();
    }

    /// Waits until the teach page's live graph shows (or no longer shows) the gripper holding
    /// `cube`: an edge labelled is_holding.
    fn live_holding(&self, cube: &str, holding: bool) {
        wait_for(
            self.browser,
            &format!(
                "const g = document.querySelector('#live-graph svg'); return !!g && !!g.querySelector('g.edge[data-predicate=\"is_holding\"][data-to=\"{cube}\"]') === {holding};"
            ),
            &format!("the live graph never showed is_holding {cube} = {holding}"),
        );
    }

    /// The held cube's centre above the TCP (it hangs in the fingers as grasped).
    fn hanging(&self, cube: &str) -> f64 {
        self.object(cube)[2] - self.gripper()[2]
    }

    fn grasp(&self, cube: &str, waypoints: bool) {
        let c = self.object(cube);
        self.go([c[0], c[1], c[2] + 0.1]);
        if waypoints {
            self.press("w");
        }
        self.axis(2, c[2] - 0.003);
        self.press("g");
        if waypoints {
            self.press("w");
        }
        self.axis(2, c[2] + 0.1);
        if waypoints {
            self.press("w");
        }
    }

    /// Releases the held cube with its bottom 3 mm above `surface` (x, y, z of the surface).
    fn release(&self, cube: &str, surface: [f64; 3]) {
        let hang = self.hanging(cube);
        let centre = surface[2] + 0.025 + 0.003;
        self.go([surface[0], surface[1], centre - hang + 0.1]);
        self.press("w");
        self.axis(2, centre - hang);
        self.press("g");
        self.press("w");
        self.axis(2, centre - hang + 0.1);
        self.press("w");
    }

    fn skill(&self, name: &str) -> (String, String) {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let found = self.browser.script(&format!(
                "const s = document.querySelector('#skill-{name}'); return s ? [s.querySelector('.add').textContent, s.querySelector('.del').textContent] : null;"
            ));
            if let Some([add, del]) = found.as_array().map(|a| [a[0].clone(), a[1].clone()]) {
                return (
                    add.as_str().unwrap().to_string(),
                    del.as_str().unwrap().to_string(),
                );
            }
            assert!(
                Instant::now() < deadline,
                "skill {name} never appeared: {}",
                self.browser.state()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// The teach page's cell view draws what the issue asks of it: each cube in its name's colour
/// (an unnamed object in its class's), the gripper open or closed, the node frames and the
/// reach on demand. Each drawn alone (the same state but the one thing) into the page's canvas
/// and compared, then the page's own drawing restored.
fn check_the_cell_view(browser: &Browser) {
    let seen = browser.script(
        r#"
        const v = window.studio.view, st = v.state, c = v.canvas, ctx = v.ctx;
        const keep = [v.state, v.showFrames, v.showReach];
        const hash = () => { const d = ctx.getImageData(0, 0, c.width, c.height).data; let h = 0; for (let i = 0; i < d.length; i += 3) h = (h * 31 + d[i]) >>> 0; return h; };
        const drawn = (state, frames, reach) => { v.state = state; v.showFrames = frames; v.showReach = reach; v.draw(); return hash(); };
        const base = drawn(st, false, false);
        const out = {
          again: drawn(st, false, false) === base,
          frames: drawn(st, true, false) !== base,
          reach: drawn(st, false, true) !== base,
          gripper: drawn({ ...st, gripper_closed: !st.gripper_closed }, false, false) !== base,
          nodes: st.nodes.length,
          colours: {},
        };
        drawn({ ...st, gripper_p: null }, false, false);
        for (const o of st.objects) {
          const p = v.project([o.p[0], o.p[1], o.p[2] + o.size_m[2] / 2]);
          out.colours[o.id] = [...ctx.getImageData(Math.round(p[0]), Math.round(p[1]), 1, 1).data];
        }
        const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
        out.byClass = same(colourOf("part_1", "widget"), colourOf("part_2", "widget")) && PALETTE.some((p) => same(p, colourOf("part_1", "widget")));
        out.nameWins = same(colourOf("part_red", "widget"), NAMED_COLOURS.red);
        [v.state, v.showFrames, v.showReach] = keep;
        v.draw();
        return out;
        "#,
    );
    for what in ["again", "frames", "reach", "gripper", "byClass", "nameWins"] {
        assert_eq!(seen[what], json!(true), "the cell view: {what}: {seen}");
    }
    assert!(seen["nodes"].as_u64().unwrap_or(0) >= 4, "{seen}");
    let rgb = |id: &str| -> [i64; 4] {
        let c = &seen["colours"][id];
        [0, 1, 2, 3].map(|i| c[i].as_i64().unwrap_or_else(|| panic!("{id}: {seen}")))
    };
    let [r, g, b, a] = rgb("cube_red");
    assert!(a == 255 && r > 2 * g && r > 2 * b, "red: {seen}");
    let [r, g, b, _] = rgb("cube_green");
    assert!(g > 2 * r && g > 2 * b, "green: {seen}");
    let [r, g, b, _] = rgb("cube_yellow");
    assert!(r > 3 * b && g > 3 * b, "yellow: {seen}");
}

/// A mouse drag across the teach page's view orbits it and the wheel zooms it, then both are
/// undone the same way (the later screenshots keep their viewpoint).
fn orbit_and_zoom(browser: &Browser) {
    let view = browser.element("#view");
    let origin = json!({ common::browser::ELEMENT: view });
    let camera = || {
        let c = browser
            .script("const v = window.studio.view; return [v.azimuth, v.elevation, v.distance];");
        [0, 1, 2].map(|i| c[i].as_f64().expect("a number"))
    };
    let drag = |dx: i64, dy: i64| {
        let moves = json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
            {"type": "pointerMove", "duration": 0, "origin": origin, "x": 0, "y": 0},
            {"type": "pointerDown", "button": 0},
            {"type": "pointerMove", "duration": 200, "origin": origin, "x": dx, "y": dy},
            {"type": "pointerUp", "button": 0},
        ]}]});
        browser.call("POST", "/actions", &moves);
        browser.call("DELETE", "/actions", &json!({}));
    };
    let wheel = |dy: i64| {
        let scroll = json!({"actions": [{"type": "wheel", "id": "wheel", "actions": [
            {"type": "scroll", "duration": 0, "origin": origin, "x": 0, "y": 0, "deltaX": 0, "deltaY": dy},
        ]}]});
        browser.call("POST", "/actions", &scroll);
        browser.call("DELETE", "/actions", &json!({}));
    };
    let before = camera();
    drag(100, 30);
    let orbited = camera();
    assert!(
        (orbited[0] - (before[0] - 1.0)).abs() < 1e-6 && (orbited[1] - (before[1] + 0.3)).abs() < 1e-6,
        "a drag 100 px right and 30 px down orbits by -1 rad and tilts by 0.3 rad: {before:?} -> {orbited:?}"
    );
    assert_eq!(orbited[2], before[2]);
    wheel(120);
    let zoomed = camera();
    assert!(
        (zoomed[2] / before[2] - 1.1).abs() < 1e-9,
        "the wheel zooms out: {before:?} -> {zoomed:?}"
    );
    drag(-100, -30);
    wheel(-120);
    let back = camera();
    assert!(
        (back[0] - before[0]).abs() < 1e-6 && (back[1] - before[1]).abs() < 1e-6,
        "{back:?}"
    );
    assert!((back[2] / before[2] - 0.99).abs() < 1e-9, "{back:?}");
}

fn assert_lists(name: &str, (add, del): &(String, String), adds: &[&str], dels: &[&str]) {
    for a in adds {
        assert!(add.contains(a), "{name}: add {add:?} lacks {a}");
    }
    for d in dels {
        assert!(del.contains(d), "{name}: delete {del:?} lacks {d}");
    }
}

/// A mouse drag on the task page's view, from the top of cube `from` to `onto` (a spot's
/// centre or a cube's top), through the WebDriver Actions API: a person's press, move and
/// release.
fn drag_onto(browser: &Browser, from: &str, onto: &str) {
    let at = |id: &str| -> [i64; 2] {
        let p = browser.script(&format!(
            "const c = document.getElementById('task-view'), r = c.getBoundingClientRect(), p = window.studioTask.screenOf('{id}'); return p && [r.left + p[0] * r.width / c.width, r.top + p[1] * r.height / c.height];"
        ));
        let coordinate = |i: usize| {
            p[i].as_f64()
                .unwrap_or_else(|| panic!("{id} is not in the task view: {p}"))
        };
        [coordinate(0).round() as i64, coordinate(1).round() as i64]
    };
    let (a, b) = (at(from), at(onto));
    let middle = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2 - 40];
    let moves = json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
        {"type": "pointerMove", "duration": 0, "origin": "viewport", "x": a[0], "y": a[1]},
        {"type": "pointerDown", "button": 0},
        {"type": "pointerMove", "duration": 250, "origin": "viewport", "x": middle[0], "y": middle[1]},
        {"type": "pointerMove", "duration": 250, "origin": "viewport", "x": b[0], "y": b[1]},
        {"type": "pointerUp", "button": 0},
    ]}]});
    browser.call("POST", "/actions", &moves);
    browser.call("DELETE", "/actions", &json!({}));
}

/// The network page's *live* view follows the teach session while another client teaches: a
/// second client (this test, over HTTP, as another tab would) puts the held yellow cube down on
/// the table off the spots, and the page's graph loses its is_holding edge.
fn follow_the_live_network(browser: &Browser, addr: SocketAddr) {
    let edge = "#net-graph svg g.edge[data-predicate=\"is_holding\"][data-to=\"cube_yellow\"]";
    browser.click("#net-live");
    wait_for(
        browser,
        &format!("return document.getElementById('net-readout').textContent === 'live' && !!document.querySelector('{edge}');"),
        "the live view never showed the held cube",
    );
    // Both drawings in the page (this one and the teach page's): ids stay unique, so each
    // edge's arrowhead (url(#…)) is its own drawing's marker.
    assert_eq!(
        browser.script("const ids = [...document.querySelectorAll('[id]')].map((e) => e.id); return ids.filter((id, i) => ids.indexOf(id) !== i);"),
        json!([]),
        "duplicate ids in the page"
    );
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let mut other = HttpTeacher {
        addr,
        state: json_of(&state),
    };
    let g = HttpTeacher::point(&other.state["teach"]["gripper_p"]);
    let hang = other.object("cube_yellow")[2] - g[2];
    let low = 0.028 - hang;
    other.go([0.45, -0.32, low + 0.1]);
    other.go([0.45, -0.32, low]);
    other.act("gripper", &json!({}));
    other.go([0.45, -0.32, low + 0.1]);
    other.act("park", &json!({}));
    wait_for(
        browser,
        &format!("return !document.querySelector('{edge}') && !!document.querySelector('#net-graph svg') && window.studioNetwork.live && window.studioNetwork.view.state.gripper_closed === false;"),
        "the live view did not follow the other client's release",
    );
}

/// The task page again, with its other sources: the teach cell now (after the reset, the
/// cell's initial arrangement) as the initial, the goal downloaded before (`task/goal.jsonl`,
/// listed since) as the goal; without `place` that goal has no plan, and the page says why and
/// which skill to demonstrate.
fn the_task_pages_other_sources_and_no_plan(browser: &Browser) {
    browser.click("#nav-task");
    browser.click("#init-current");
    wait_for(
        browser,
        "const v = (id) => document.getElementById(id).value; return v('init-cube_yellow') === 'spot_a' && v('init-cube_red') === 'spot_b' && v('init-cube_green') === 'spot_c';",
        "the teach cell now was not taken as the initial arrangement",
    );
    wait_for(
        browser,
        "return !!document.querySelector('#goal-scene option[value=\"task/goal.jsonl\"]');",
        "the downloaded goal scene was never listed",
    );
    browser.click("#goal-scene option[value=\"task/goal.jsonl\"]");
    browser.click("#goal-from-scene");
    wait_for(
        browser,
        "const v = (id) => document.getElementById(id).value; return v('goal-cube_yellow') === 'cube_red' && v('goal-cube_green') === 'spot_a';",
        "the goal scene was not read into the goal arrangement",
    );
    browser.click("#task-plan");
    wait_for(
        browser,
        "const t = window.studioTask; return !t.busy && !!t.ran && t.ran.status === 'unsolvable' && !document.getElementById('task-why').hidden;",
        "no explanation shown for a goal without place",
    );
    let why = browser.script("return document.getElementById('task-why').textContent;");
    let why = why.as_str().unwrap_or_default();
    assert!(why.starts_with("no plan: "), "{why}");
    assert!(why.contains("place"), "which skill to demonstrate: {why}");
    assert!(
        why.contains("is_occupying_spot"),
        "the planner's explanation: {why}"
    );
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
}

/// The task page, after the four skills: a goal set by dragging cubes in the view, planned,
/// run in the simulated cell with every step checked green, and the program downloaded as
/// `semskill program` writes it.
fn set_a_goal_by_dragging_plan_and_run(browser: &Browser, dir: &Path) {
    browser.click("#nav-task");
    wait_for(
        browser,
        "return !!(window.studioTask && window.studioTask.cell && window.studioTask.screenOf('cube_yellow'));",
        "the task page never drew its view",
    );
    browser.click("#edit-goal");
    browser.screenshot("task-start.png");
    drag_onto(browser, "cube_yellow", "cube_red");
    drag_onto(browser, "cube_green", "spot_a");
    let goal = browser.script("return window.studioTask.arr.goal;");
    assert_eq!(
        goal["cube_yellow"], "cube_red",
        "the drags set the goal: {goal}"
    );
    assert_eq!(
        goal["cube_green"], "spot_a",
        "the drags set the goal: {goal}"
    );
    assert_eq!(
        browser.script("return document.getElementById('goal-cube_yellow').value;"),
        "cube_red",
        "the goal table follows the view"
    );
    browser.click("#task-plan");
    wait_for(
        browser,
        "const t = window.studioTask; return !t.busy && !!t.ran && t.ran.status === 'solved';",
        "no plan for the dragged goal",
    );
    browser.click("#task-run");
    // Streamed as it runs: the first step green while the last is not yet checked.
    wait_for(
        browser,
        "const c = [...document.querySelectorAll('#task-steps li')].map((li) => li.className); return c.length >= 2 && c[0] === 'ok' && c[c.length - 1] !== 'ok' && window.studioTask.busy;",
        "the run was not streamed: never a step green while a later one was not yet checked",
    );
    wait_for(
        browser,
        "const t = window.studioTask; return !t.busy && !!t.ran && t.ran.checks !== undefined;",
        "the run never ended",
    );
    let classes = browser.script(
        "return [...document.querySelectorAll('#task-steps li')].map((li) => li.className);",
    );
    let classes = classes.as_array().expect("steps");
    assert!(classes.len() >= 2, "{classes:?}");
    assert!(
        classes.iter().all(|c| c == "ok"),
        "every step checked green: {classes:?}; {}",
        browser.script("return window.studioTask.ran;")
    );
    let task_png = browser.screenshot("task.png");
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        std::fs::copy(&task_png, common::root().join("docs/studio/task.png")).unwrap();
    }
    browser.click("#task-download");
    wait_for(
        browser,
        "const t = window.studioTask; return !t.busy && !!t.made && !!t.made.program;",
        "the task program was not made",
    );
    let program = dir.join("task/semskill_task.drl");
    let cli = common::semskill(
        dir,
        &[
            "program",
            "--skills",
            "skills.json",
            "--plan",
            "task/plan.txt",
            "--scene",
            "task/scene.jsonl",
            "--goal",
            "task/goal.jsonl",
        ],
    );
    assert!(cli.status.success(), "{}", common::stderr(&cli));
    assert!(
        std::fs::read(&program).unwrap() == cli.stdout,
        "the downloaded program is semskill program's"
    );
}

#[test]
fn a_person_teaches_pick_place_stack_unstack_in_headless_chromium() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    let (server, addr) = serve(&dir, &[]);
    let browser = Browser::start();
    browser.open(
        &format!("http://{addr}/"),
        "window.studio && window.studio.state && window.studio.state.teach",
    );
    let shots = |name: &str| browser.screenshot(name);
    shots("teach-start.png");
    check_the_cell_view(&browser);
    orbit_and_zoom(&browser);
    let t = Teacher {
        browser: &browser,
        clicks: std::cell::Cell::new(false),
    };
    t.live_holding("cube_yellow", false);

    // Yaw: a turn with the key, and back with the on-screen button, in the page's 15° steps.
    let yaw = || {
        t.browser.state()["teach"]["gripper_yaw_rad"]
            .as_f64()
            .expect("yaw")
    };
    let yaw0 = yaw();
    t.press("q");
    assert!(
        (yaw() - yaw0 - 15f64.to_radians()).abs() < 1e-3,
        "q turns by 15°: {yaw0} -> {}",
        yaw()
    );
    browser.click("[data-jog=\"yaw-\"]");
    browser.idle();
    assert!((yaw() - yaw0).abs() < 1e-3, "yaw− turns back: {}", yaw());

    // Pick the yellow cube off spot a.
    t.press("p");
    t.press("s");
    t.grasp("cube_yellow", true);
    t.live_holding("cube_yellow", true);
    t.press("p");
    t.press("s");
    let pick = t.skill("pick");
    assert_lists(
        "pick",
        &pick,
        &["is_holding"],
        &["is_gripper_empty", "is_occupying_spot"],
    );
    shots("teach-pick.png");
    // The rest of what the page shows of the skill: Π⁺ / Π⁻ / Π⁼, the nodes of interest, the
    // frame and the decision-tree branch that chose it, the DRL def.
    let shown = browser.script(
        "const s = document.querySelector('#skill-pick'), t = (c) => s.querySelector(c).textContent; return [t('.pi-plus'), t('.pi-minus'), t('.pi-eq'), t('.noi'), t('.frame'), t('.pddl'), t('.code')];",
    );
    let text = |i: usize| shown[i].as_str().unwrap_or_default().to_string();
    assert!(
        text(0).contains("(is_holding gripper cube_yellow)"),
        "Π⁺: {shown}"
    );
    assert!(
        text(1).contains("(is_occupying_spot cube_yellow spot_a)"),
        "Π⁻: {shown}"
    );
    assert!(
        text(2).contains("(is_occupying_spot cube_red spot_b)"),
        "Π⁼: {shown}"
    );
    assert!(
        text(3).contains("cube_yellow"),
        "nodes of interest: {shown}"
    );
    assert!(
        text(4).contains("decision-tree branch: grasped"),
        "frame: {shown}"
    );
    assert!(
        text(5).trim_start().starts_with("(:action pick"),
        "PDDL: {shown}"
    );
    assert!(text(6).contains("def pick("), "DRL: {shown}");

    // Place it back on spot a, with the on-screen buttons only (jogs, start/stop, gripper,
    // waypoint, park), as a person with a mouse would.
    let spot_a = [0.45, -0.15, 0.0];
    t.clicks.set(true);
    t.press("s");
    assert_eq!(
        browser.script("return document.getElementById('startstop').textContent;"),
        "stop",
        "the start/stop button says what it does next"
    );
    t.release("cube_yellow", spot_a);
    t.live_holding("cube_yellow", false);
    t.press("p");
    t.press("s");
    t.clicks.set(false);
    let place = t.skill("place");
    assert_lists(
        "place",
        &place,
        &["is_occupying_spot", "is_gripper_empty"],
        &["is_holding"],
    );

    // Take it again outside a skill, then stack it on the red cube.
    t.grasp("cube_yellow", false);
    t.press("p");
    t.press("s");
    let red = t.object("cube_red");
    t.release("cube_yellow", [red[0], red[1], red[2] + 0.025]);
    t.press("p");
    t.press("s");
    let stack = t.skill("stack");
    assert_lists(
        "stack",
        &stack,
        &["is_stacked_on", "is_gripper_empty"],
        &["is_holding", "is_clear_from_top"],
    );
    shots("teach-stack.png");

    // Unstack it.
    t.press("s");
    t.grasp("cube_yellow", true);
    t.press("p");
    t.press("s");
    let unstack = t.skill("unstack");
    assert_lists(
        "unstack",
        &unstack,
        &["is_holding", "is_clear_from_top"],
        &["is_stacked_on", "is_gripper_empty"],
    );
    browser.click("#show-frames");
    let teach_png = shots("teach.png");
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        let docs = common::root().join("docs/studio");
        std::fs::create_dir_all(&docs).unwrap();
        std::fs::copy(&teach_png, docs.join("teach.png")).unwrap();
    }
    // The network page: the teach recording's timeline, scrubbed to its middle.
    browser.click("#nav-network");
    let deadline = Instant::now() + Duration::from_secs(120);
    while browser.script("return !!(window.studioNetwork && window.studioNetwork.timeline);")
        != json!(true)
    {
        assert!(Instant::now() < deadline, "the timeline never loaded");
        std::thread::sleep(Duration::from_millis(50));
    }
    browser.click("#timeline");
    let deadline = Instant::now() + Duration::from_secs(120);
    while browser.script("return document.querySelector('#net-graph svg') !== null && window.studioNetwork.shown > 0;") != json!(true) {
        assert!(Instant::now() < deadline, "scrubbing did not draw the network");
        std::thread::sleep(Duration::from_millis(50));
    }
    let network_png = shots("network.png");
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        std::fs::copy(&network_png, common::root().join("docs/studio/network.png")).unwrap();
    }
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");

    // The recording written while teaching, fed to `semskill learn`: the same library bytes.
    let learned = common::semskill(&dir, &["learn", "teach.jsonl", "-o", "learned"]);
    assert!(learned.status.success(), "{}", common::stderr(&learned));
    for file in ["domain.pddl", "skills.drl", "skills.json"] {
        let studio = std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let cli = std::fs::read(dir.join("learned").join(file)).unwrap();
        assert!(
            studio == cli,
            "{file}: the studio's differs from semskill learn's"
        );
    }
    let text = std::fs::read_to_string(dir.join("domain.pddl")).unwrap();
    for action in ["pick", "place", "stack", "unstack"] {
        assert!(
            text.contains(&format!("(:action {action}\n")),
            "{action} in {text}"
        );
    }

    // After the comparison: what follows adds frames (outside any skill) to the recording.
    follow_the_live_network(&browser, addr);

    set_a_goal_by_dragging_plan_and_run(&browser, &dir);
    let severe = browser.severe_console_messages();
    assert!(severe.is_empty(), "JavaScript console errors: {severe:#?}");
    // Offline: everything the page loaded came from the studio itself.
    let foreign = browser.script(
        "return performance.getEntriesByType('resource').map((e) => e.name).filter((n) => !n.startsWith(location.origin + '/') && !n.startsWith('blob:') && !n.startsWith('data:'));",
    );
    assert_eq!(foreign, json!([]), "resources from elsewhere");

    // A cube set back by hand with the reset button (the yellow one, put down off the spots
    // by the second client above): back on spot a, as the camera saw it.
    browser.click("#nav-teach");
    assert_eq!(
        browser.script("return document.getElementById('reset-object').value;"),
        "cube_yellow"
    );
    browser.click("#reset");
    wait_for(
        &browser,
        "return !window.studio.busy() && window.studio.state.teach.triplets.includes('(is_occupying_spot cube_yellow spot_a)');",
        "the reset cube was never seen back on spot a",
    );

    // Delete `place` with its button and undo `unstack` with the undo button (then `stack` with
    // the key): gone from the page and the library, and still gone when the studio is started
    // again on the folder.
    browser.click("#nav-teach");
    browser.click("#skill-place .delete");
    let deadline = Instant::now() + Duration::from_secs(120);
    while browser.script("return document.querySelector('#skill-place') === null;") != json!(true) {
        assert!(Instant::now() < deadline, "place was not deleted");
        std::thread::sleep(Duration::from_millis(50));
    }
    let text = std::fs::read_to_string(dir.join("domain.pddl")).unwrap();
    assert!(!text.contains("(:action place\n"), "{text}");
    // Undo with its on-screen button: the skill learned last (unstack) goes too.
    browser.click("#undo");
    wait_for(
        &browser,
        "return document.querySelector('#skill-unstack') === null && document.getElementById('status').textContent === 'deleted `unstack`';",
        "the undo button did not delete unstack",
    );
    let text = std::fs::read_to_string(dir.join("domain.pddl")).unwrap();
    assert!(!text.contains("(:action unstack\n"), "{text}");
    assert!(
        text.contains("(:action stack\n"),
        "one undo, one skill: {text}"
    );
    the_task_pages_other_sources_and_no_plan(&browser);
    // Undo with its key (u): now the last kept skill (stack) goes.
    browser.click("#nav-teach");
    t.press("u");
    wait_for(
        &browser,
        "return document.querySelector('#skill-stack') === null && document.getElementById('status').textContent === 'deleted `stack`';",
        "the u key did not undo stack",
    );
    let text = std::fs::read_to_string(dir.join("domain.pddl")).unwrap();
    assert!(!text.contains("(:action stack\n"), "{text}");
    drop(browser);
    drop(server);
    let (_again, addr) = serve(&dir, &[]);
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let state = json_of(&state);
    let names: Vec<&str> = state["learned"]["skills"]
        .as_array()
        .expect("skills")
        .iter()
        .filter_map(|s| s["name"].as_str())
        .collect();
    assert_eq!(names, ["pick"], "{state}");
}

/// A teacher over HTTP, each move one jog to the target (the teach page's requests).
struct HttpTeacher {
    addr: SocketAddr,
    state: Value,
}

impl HttpTeacher {
    fn act(&mut self, action: &str, body: &Value) -> Value {
        let (status, reply) = post(self.addr, action, body);
        assert_eq!(status, 200, "{action}: {reply}");
        self.state = reply.clone();
        reply
    }

    fn point(v: &Value) -> [f64; 3] {
        [0, 1, 2].map(|i| v[i].as_f64().expect("a number"))
    }

    fn object(&self, id: &str) -> [f64; 3] {
        let objects = self.state["teach"]["objects"].as_array().expect("objects");
        let o = objects.iter().find(|o| o["id"] == id).expect("the object");
        HttpTeacher::point(&o["p"])
    }

    fn go(&mut self, to: [f64; 3]) {
        let p = HttpTeacher::point(&self.state["teach"]["gripper_p"]);
        self.act(
            "jog",
            &json!({ "dx": to[0] - p[0], "dy": to[1] - p[1], "dz": to[2] - p[2] }),
        );
    }

    /// Grasps `cube` from above, with waypoints when inside a skill.
    fn grasp(&mut self, cube: &str, waypoints: bool) {
        let c = self.object(cube);
        let wp = |t: &mut HttpTeacher| {
            if waypoints {
                t.act("waypoint", &json!({}));
            }
        };
        self.go([c[0], c[1], c[2] + 0.1]);
        wp(self);
        self.go([c[0], c[1], c[2] - 0.003]);
        self.act("gripper", &json!({}));
        wp(self);
        self.go([c[0], c[1], c[2] + 0.1]);
        wp(self);
    }

    /// Releases the held `cube` with its bottom 3 mm above `surface`, with waypoints.
    fn release(&mut self, cube: &str, surface: [f64; 3]) {
        let g = HttpTeacher::point(&self.state["teach"]["gripper_p"]);
        let hang = self.object(cube)[2] - g[2];
        let low = surface[2] + 0.028 - hang;
        self.go([surface[0], surface[1], low + 0.1]);
        self.act("waypoint", &json!({}));
        self.go([surface[0], surface[1], low]);
        self.act("gripper", &json!({}));
        self.act("waypoint", &json!({}));
        self.go([surface[0], surface[1], low + 0.1]);
        self.act("waypoint", &json!({}));
    }

    fn stop(&mut self, expected: &str) {
        self.act("park", &json!({}));
        let reply = self.act("stop", &json!({}));
        assert_eq!(reply["message"], format!("learned `{expected}`"), "{reply}");
    }
}

const LIBRARY: [&str; 3] = ["domain.pddl", "skills.drl", "skills.json"];

/// The library files in `dir`, or None for each one absent.
fn library_in(dir: &Path) -> Vec<Option<Vec<u8>>> {
    LIBRARY
        .iter()
        .map(|f| std::fs::read(dir.join(f)).ok())
        .collect()
}

/// A studio started afresh on a copy of the folder (the recording and the deleted list, read
/// from their first line) writes the same library as the one that learned stop by stop.
fn assert_fresh_studio_agrees(dir: &Path, step: &str) {
    let copy = tempfile::tempdir().unwrap();
    for file in ["teach.jsonl", ".semskill-studio-deleted.json"] {
        if dir.join(file).exists() {
            std::fs::copy(dir.join(file), copy.path().join(file)).unwrap();
        }
    }
    let (_fresh, addr) = serve(copy.path(), &[]);
    assert_eq!(http(addr, "GET", "/api/state", b"").0, 200);
    assert_eq!(
        library_in(copy.path()),
        library_in(dir),
        "{step}: the library learned at each stop differs from the whole recording's"
    );
}

/// `semskill learn` over the recording writes the studio's library byte for byte.
fn assert_learn_agrees(dir: &Path, step: &str) {
    let out = format!("learned-{step}");
    let learned = common::semskill(dir, &["learn", "teach.jsonl", "-o", &out]);
    assert!(learned.status.success(), "{}", common::stderr(&learned));
    assert_eq!(
        library_in(&dir.join(&out)),
        library_in(dir),
        "{step}: the studio's library differs from semskill learn's"
    );
}

#[test]
fn skills_learned_stop_by_stop_with_an_undo_and_a_delete_are_the_whole_recordings() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ws");
    let (_server, addr) = serve(&dir, &[]);
    let (_, state) = http(addr, "GET", "/api/state", b"");
    let mut t = HttpTeacher {
        addr,
        state: json_of(&state),
    };
    t.act("park", &json!({}));
    t.act("start", &json!({}));
    t.grasp("cube_yellow", true);
    t.stop("pick");
    assert_learn_agrees(&dir, "pick");
    t.act("start", &json!({}));
    t.release("cube_yellow", [0.45, -0.15, 0.0]);
    t.stop("place");
    assert_learn_agrees(&dir, "place");
    assert_fresh_studio_agrees(&dir, "place");

    let reply = t.act("undo", &json!({}));
    assert_eq!(reply["message"], "deleted `place`", "{reply}");
    assert_fresh_studio_agrees(&dir, "undo");
    t.grasp("cube_yellow", false);
    t.act("park", &json!({}));
    t.act("start", &json!({}));
    let red = t.object("cube_red");
    t.release("cube_yellow", [red[0], red[1], red[2] + 0.025]);
    t.stop("stack");
    assert_fresh_studio_agrees(&dir, "stack");

    let reply = t.act("delete", &json!({ "name": "pick" }));
    assert_eq!(reply["message"], "deleted `pick`", "{reply}");
    assert_fresh_studio_agrees(&dir, "delete");
    t.act("start", &json!({}));
    t.grasp("cube_yellow", true);
    t.stop("unstack");
    assert_fresh_studio_agrees(&dir, "unstack");
    let names: Vec<String> = t.state["learned"]["skills"]
        .as_array()
        .expect("skills")
        .iter()
        .filter_map(|s| s["name"].as_str().map(String::from))
        .collect();
    assert_eq!(names, ["stack", "unstack"], "{}", t.state["learned"]);
}
