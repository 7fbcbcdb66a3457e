//! The studio tests' harness: `semskill studio` started on a folder, HTTP/1.1 requests sent as
//! given, and a headless Chromium driven over W3C WebDriver (chromedriver started and ended
//! here), its screenshots and its JavaScript console; shared by `studio.rs` and
//! `studio_study.rs`.

use super::tools;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A process started by a test, killed (by its handle) when the test ends.
pub struct Running(pub Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `semskill studio DIR --port 0`, and the address it printed.
pub fn serve(dir: &Path, extra: &[&str]) -> (Running, SocketAddr) {
    let mut args = vec![
        dir.as_os_str(),
        std::ffi::OsStr::new("--port"),
        std::ffi::OsStr::new("0"),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let (child, _, addr) = spawn_studio(None, &args, Stdio::inherit());
    (Running(child), addr)
}

/// `semskill studio ARGS` (in `cwd`, if given, with its stderr to `stderr`): the process, the
/// URL line it printed first and the address in that line.
pub fn spawn_studio(
    cwd: Option<&Path>,
    args: &[&std::ffi::OsStr],
    stderr: Stdio,
) -> (Child, String, SocketAddr) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_semskill"));
    if let Some(cwd) = cwd {
        command.current_dir(cwd);
    }
    let mut child = command
        .arg("studio")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(stderr)
        .spawn()
        .expect("the semskill binary runs");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("the URL line");
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|rest| rest.split('/').next())
        .and_then(|a| a.parse().ok())
        .unwrap_or_else(|| panic!("no URL in {line:?}"));
    (child, line, addr)
}

/// One HTTP/1.1 request on a fresh connection, the path sent exactly as given.
pub fn http(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> (u16, Vec<u8>) {
    try_http(addr, method, path, body)
        .unwrap_or_else(|e| panic!("{method} {path} on {addr}: no reply: {e}"))
}

/// [`http`] that reports a failure instead of panicking (for clean-up in `Drop`, where a panic
/// during unwinding aborts the test binary and loses the first panic's message).
pub fn try_http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    body: &[u8],
) -> std::io::Result<(u16, Vec<u8>)> {
    let mut stream = TcpStream::connect(addr)?;
    stream.set_read_timeout(Some(Duration::from_secs(120)))?;
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    stream.write_all(body)?;
    // Read until the reply is whole: a peer may keep the connection open (chromedriver does).
    let mut raw = Vec::new();
    let mut buf = [0u8; 65536];
    loop {
        if reply_complete(&raw) {
            break;
        }
        let n = stream.read(&mut buf)?;
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
    }
    Ok(parse_reply(&raw))
}

pub fn reply_complete(raw: &[u8]) -> bool {
    let Some(split) = raw.windows(4).position(|w| w == b"\r\n\r\n") else {
        return false;
    };
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    let body = &raw[split + 4..];
    if let Some(length) = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse::<usize>().ok())
    {
        return body.len() >= length;
    }
    head.contains("transfer-encoding: chunked") && body.ends_with(b"0\r\n\r\n")
}

pub fn parse_reply(raw: &[u8]) -> (u16, Vec<u8>) {
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no header end in {:?}", String::from_utf8_lossy(raw)));
    let head = String::from_utf8_lossy(&raw[..split]).to_string();
    let status: u16 = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status");
    let mut body = raw[split + 4..].to_vec();
    if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        let mut out = Vec::new();
        let mut rest = body.as_slice();
        loop {
            let end = rest
                .windows(2)
                .position(|w| w == b"\r\n")
                .expect("chunk size");
            let size = usize::from_str_radix(String::from_utf8_lossy(&rest[..end]).trim(), 16)
                .expect("hex size");
            if size == 0 {
                break;
            }
            out.extend_from_slice(&rest[end + 2..end + 2 + size]);
            rest = &rest[end + 4 + size..];
        }
        body = out;
    }
    (status, body)
}

pub fn json_of(body: &[u8]) -> Value {
    serde_json::from_slice(body)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(body)))
}

/// W3C WebDriver over HTTP, against chromedriver (which this test starts and ends).
pub struct Browser {
    pub driver: SocketAddr,
    pub session: String,
    _chromedriver: Running,
    _profile: tempfile::TempDir,
}

pub const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

impl Browser {
    pub fn start() -> Browser {
        let port = free_port();
        let chromedriver = Running(
            Command::new(tools::chromedriver())
                .arg(format!("--port={port}"))
                // STUDIO_DRIVER_LOG=FILE keeps chromedriver's verbose log, for a test that hangs.
                .args(
                    std::env::var("STUDIO_DRIVER_LOG")
                        .map(|p| vec!["--verbose".to_string(), format!("--log-path={p}")])
                        .unwrap_or_default(),
                )
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("chromedriver runs"),
        );
        let driver: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let ready = TcpStream::connect(driver).is_ok()
                && json_of(&http(driver, "GET", "/status", b"").1)["value"]["ready"] == json!(true);
            if ready {
                break;
            }
            assert!(Instant::now() < deadline, "chromedriver did not get ready");
            std::thread::sleep(Duration::from_millis(100));
        }
        let profile = tempfile::tempdir().unwrap();
        let args = [
            "--headless".to_string(),
            "--no-sandbox".to_string(),
            "--disable-gpu".to_string(),
            "--disable-quic".to_string(),
            "--no-first-run".to_string(),
            "--disable-background-networking".to_string(),
            "--disable-component-update".to_string(),
            "--disable-sync".to_string(),
            "--window-size=1600,1100".to_string(),
            format!("--user-data-dir={}", profile.path().display()),
        ];
        let capabilities = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            // Navigation returns at once and the test waits for the page's own state, which
            // is what a person waits for (a slow asset then fails on the state it leaves).
            "pageLoadStrategy": "none",
            "goog:chromeOptions": {"binary": tools::chromium(), "args": args},
            "goog:loggingPrefs": {"browser": "ALL"},
        }}});
        let (status, body) = http(
            driver,
            "POST",
            "/session",
            capabilities.to_string().as_bytes(),
        );
        let reply = json_of(&body);
        assert_eq!(status, 200, "a session: {reply}");
        let session = reply["value"]["sessionId"]
            .as_str()
            .expect("a session id")
            .to_string();
        Browser {
            driver,
            session,
            _chromedriver: chromedriver,
            _profile: profile,
        }
    }

    /// Opens `url` and waits until `ready` (a script expression) is true. With the page load
    /// strategy "none" a script may run before the page exists and fail: that is waited out too.
    pub fn open(&self, url: &str, ready: &str) {
        self.call("POST", "/url", &json!({ "url": url }));
        let deadline = Instant::now() + Duration::from_secs(120);
        let script = json!({"script": format!("return !!({ready});"), "args": []});
        loop {
            let path = format!("/session/{}/execute/sync", self.session);
            let reply = http(self.driver, "POST", &path, script.to_string().as_bytes());
            if reply.0 == 200 && json_of(&reply.1)["value"] == json!(true) {
                return;
            }
            assert!(Instant::now() < deadline, "{url}: never got to {ready}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    #[allow(clippy::print_stderr)]
    pub fn call(&self, method: &str, path: &str, body: &Value) -> Value {
        let path = format!("/session/{}{path}", self.session);
        // STUDIO_TRACE=1 shows the conversation, for a test that hangs.
        if std::env::var_os("STUDIO_TRACE").is_some() {
            eprintln!(
                "webdriver: {method} {path} {}",
                body.to_string().chars().take(120).collect::<String>()
            );
        }
        let (status, reply) = http(self.driver, method, &path, body.to_string().as_bytes());
        let reply = json_of(&reply);
        assert_eq!(status, 200, "{method} {path}: {reply}");
        reply["value"].clone()
    }

    pub fn script(&self, js: &str) -> Value {
        self.call("POST", "/execute/sync", &json!({"script": js, "args": []}))
    }

    pub fn element(&self, css: &str) -> String {
        let found = self.call(
            "POST",
            "/element",
            &json!({"using": "css selector", "value": css}),
        );
        found[ELEMENT].as_str().expect("an element").to_string()
    }

    pub fn click(&self, css: &str) {
        let id = self.element(css);
        self.call("POST", &format!("/element/{id}/click"), &json!({}));
    }

    /// Keys typed on the cell view, as a person would; waits until the page has sent them all.
    pub fn keys(&self, text: &str) {
        let id = self.element("#view");
        self.call(
            "POST",
            &format!("/element/{id}/value"),
            &json!({"text": text}),
        );
        self.idle();
    }

    pub fn idle(&self) {
        let deadline = Instant::now() + Duration::from_secs(120);
        while self.script("return window.studio === undefined || window.studio.busy();")
            != json!(false)
        {
            assert!(Instant::now() < deadline, "the page stayed busy");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    pub fn state(&self) -> Value {
        self.script("return window.studio.state;")
    }

    pub fn screenshot(&self, name: &str) -> PathBuf {
        let data = self.call("GET", "/screenshot", &json!({}));
        let png = base64_decode(data.as_str().expect("base64"));
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("studio-screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, &png).unwrap();
        path
    }

    pub fn severe_console_messages(&self) -> Vec<String> {
        let log = self.call("POST", "/se/log", &json!({"type": "browser"}));
        log.as_array()
            .expect("a log")
            .iter()
            .filter(|e| e["level"] == json!("SEVERE"))
            .map(|e| e["message"].as_str().unwrap_or_default().to_string())
            .collect()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = try_http(
            self.driver,
            "DELETE",
            &format!("/session/{}", self.session),
            b"",
        );
    }
}

pub fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let clean: Vec<u8> = text
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .collect();
    let mut out = Vec::with_capacity(clean.len() * 3 / 4);
    for chunk in clean.chunks(4) {
        let mut n = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            n |= u32::from(value(*c)) << (18 - 6 * i);
        }
        out.push((n >> 16) as u8);
        if chunk.len() > 2 {
            out.push((n >> 8) as u8);
        }
        if chunk.len() > 3 {
            out.push(n as u8);
        }
    }
    out
}

/// Waits until `js` returns true in the page.
pub fn wait_for(browser: &Browser, js: &str, what: &str) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while browser.script(js) != json!(true) {
        assert!(Instant::now() < deadline, "{what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}
