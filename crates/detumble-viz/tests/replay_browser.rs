//! The standalone replay in a real browser: Debian's Chromium, headless, driven by chromedriver
//! over the W3C WebDriver HTTP protocol (a few requests, written here over a plain TCP socket).
//! Loads `replay.html` of the demo run from a file:// URL (no network), checks that the page
//! ran without script errors, that a screenshot is not blank, and that moving the scrubber
//! changes the scene, and that Play (at 8x) advances it. Then the replay of the spatial demo's
//! first push: no script errors, the momentum panel with its push, and a frame in the push that
//! draws the pushed face.
//!
//! Without Chromium or chromedriver the test is skipped with a message, unless
//! `DETUMBLE_REQUIRE_BROWSER=1` (set by `.ci/run`), which turns a missing browser into a failure.

mod common;

use base64::Engine;
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn find(names: &[&str], env: &str) -> Option<PathBuf> {
    // An explicit path wins, and is taken at its word: if it does not exist there is no browser.
    if let Ok(p) = std::env::var(env) {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var("PATH").unwrap_or_default();
    for n in names {
        for dir in path.split(':').chain(["/usr/bin", "/usr/local/bin"]) {
            let p = Path::new(dir).join(n);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// One WebDriver request; returns the JSON body.
fn http(port: u16, method: &str, path: &str, body: Option<&Value>) -> Value {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("connect to chromedriver");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    // Read the head, then exactly Content-Length bytes (chromedriver may keep the connection).
    let mut raw = Vec::new();
    let mut buf = [0u8; 65536];
    let head_end = loop {
        if let Some(i) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        let k = s.read(&mut buf).unwrap();
        assert!(
            k > 0,
            "{method} {path}: connection closed before the headers"
        );
        raw.extend_from_slice(&buf[..k]);
    };
    let head = String::from_utf8_lossy(&raw[..head_end]).to_ascii_lowercase();
    let len = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse::<usize>().ok());
    match len {
        Some(n) => {
            while raw.len() < head_end + n {
                let k = s.read(&mut buf).unwrap();
                assert!(k > 0, "{method} {path}: short body");
                raw.extend_from_slice(&buf[..k]);
            }
        }
        None => {
            s.read_to_end(&mut raw).unwrap();
        }
    }
    let payload = String::from_utf8_lossy(&raw[head_end..]).into_owned();
    serde_json::from_str(&payload).unwrap_or_else(|e| panic!("{method} {path}: {e}: {payload}"))
}

/// chromedriver and its session, stopped on drop (also when an assertion fails).
struct Driver {
    child: Child,
    port: u16,
    session: String,
    /// The browser's fresh profile directory; every browser process names it on its command line.
    profile: PathBuf,
}

/// Pids of the browser processes started with this profile (Linux /proc).
fn browser_pids(profile: &Path) -> Vec<String> {
    let needle = format!("--user-data-dir={}", profile.display());
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| {
            let pid = e.file_name().to_string_lossy().into_owned();
            let cmd = std::fs::read(e.path().join("cmdline")).ok()?;
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            (pid.bytes().all(|b| b.is_ascii_digit()) && cmd.contains(&needle)).then_some(pid)
        })
        .collect()
}

impl Drop for Driver {
    fn drop(&mut self) {
        // Ask chromedriver to close the browser, wait a little for the reply (it may keep the
        // connection open, so never read to the end), then stop chromedriver regardless.
        if !self.session.is_empty()
            && let Ok(mut s) = TcpStream::connect(("127.0.0.1", self.port))
        {
            let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
            let _ = write!(
                s,
                "DELETE /session/{} HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
                self.session
            );
            let _ = s.read(&mut [0u8; 4096]);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        // chromedriver answers before the browser has exited, and killing it orphans the browser:
        // wait for this profile's processes to go, then kill what is left so no test leaks them.
        let start = Instant::now();
        while !browser_pids(&self.profile).is_empty() && start.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(100));
        }
        let left = browser_pids(&self.profile);
        if !left.is_empty() {
            let _ = Command::new("kill").arg("-9").args(&left).status();
        }
    }
}

impl Driver {
    fn exec(&self, script: &str) -> Value {
        let v = http(
            self.port,
            "POST",
            &format!("/session/{}/execute/sync", self.session),
            Some(&json!({ "script": script, "args": [] })),
        );
        v["value"].clone()
    }

    fn screenshot(&self) -> Vec<u8> {
        let v = http(
            self.port,
            "GET",
            &format!("/session/{}/screenshot", self.session),
            None,
        );
        base64::engine::general_purpose::STANDARD
            .decode(v["value"].as_str().expect("screenshot data"))
            .expect("base64 PNG")
    }
}

#[test]
fn replay_plays_in_headless_chromium() {
    let required = std::env::var("DETUMBLE_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    let chromium = find(
        &["chromium", "chromium-browser", "google-chrome"],
        "DETUMBLE_CHROMIUM",
    );
    let driver = find(&["chromedriver"], "DETUMBLE_CHROMEDRIVER");
    let (Some(chromium), Some(driver_bin)) = (chromium, driver) else {
        assert!(
            !required,
            "DETUMBLE_REQUIRE_BROWSER=1 but chromium/chromedriver were not found"
        );
        // Straight to the process's stderr, past the test harness's capture, so that a plain
        // `cargo test` shows the skip.
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED replay_plays_in_headless_chromium: chromium and chromedriver not found \
             (apt-get install chromium chromium-driver; DETUMBLE_REQUIRE_BROWSER=1 makes this a failure)"
        );
        return;
    };
    // A run to replay: the demo scenario.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sc =
        detumble_io::scenario::load_scenario(&root.join("scenarios/planar_detumble.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    detumble_io::run::run(&sc, sc.controller.kind, &out, |_| {}).unwrap();
    detumble_viz::render_run(&out, &sc).unwrap();
    let html = out.join("replay.html");
    assert!(html.is_file());

    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let child = Command::new(&driver_bin)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromedriver");
    let profile = dir.path().join("profile");
    let mut d = Driver {
        child,
        port,
        session: String::new(),
        profile: profile.clone(),
    };
    let start = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "chromedriver did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let caps = json!({ "capabilities": { "alwaysMatch": {
        "browserName": "chrome",
        "goog:chromeOptions": {
            "binary": chromium.to_string_lossy(),
            "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update", "--disable-sync",
                     "--window-size=1100,1400", format!("--user-data-dir={}", profile.display())]
        }
    }}});
    let v = http(port, "POST", "/session", Some(&caps));
    d.session = v["value"]["sessionId"]
        .as_str()
        .unwrap_or_else(|| panic!("no session: {v}"))
        .to_string();
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    http(
        port,
        "POST",
        &format!("/session/{}/url", d.session),
        Some(&json!({ "url": url })),
    );

    let state =
        d.exec("return [window.__replayReady === true, window.__errors || ['no error hook']];");
    assert_eq!(state[0], true, "page did not finish drawing: {state}");
    assert_eq!(state[1], json!([]), "console/script errors: {}", state[1]);

    let shot = d.screenshot();
    let (_, _, n) = common::png_info(&shot);
    assert!(n > 20, "screenshot looks blank ({n} colours)");

    let before = d.exec("return document.getElementById('scene').toDataURL();");
    let moved = d.exec(
        "var s = document.getElementById('scrub'); s.value = String(Math.floor(Number(s.max) * 0.7)); \
         s.dispatchEvent(new Event('input')); return [s.value, document.getElementById('status').textContent];",
    );
    let after = d.exec("return document.getElementById('scene').toDataURL();");
    assert_ne!(
        before, after,
        "moving the scrubber did not change the scene ({moved})"
    );
    let status = moved[1].as_str().unwrap_or("");
    assert!(
        status.contains("DETUMBLE") || status.contains("FINISHED"),
        "{moved}"
    );
    let shot2 = d.screenshot();
    assert_ne!(shot, shot2, "screenshots identical after scrubbing");
    // Play at 8x from 10 %: the shown time moves on by itself.
    let start_status = d.exec(
        "var s = document.getElementById('scrub'); s.value = String(Math.floor(Number(s.max) * 0.1)); \
         s.dispatchEvent(new Event('input')); var v = document.getElementById('speed'); v.value = '8'; \
         v.dispatchEvent(new Event('change')); document.getElementById('play').click(); \
         return document.getElementById('status').textContent;",
    );
    std::thread::sleep(Duration::from_millis(800));
    let played = d.exec(
        "var st = document.getElementById('status').textContent; document.getElementById('play').click(); return st;",
    );
    assert_ne!(
        start_status, played,
        "playing did not advance the replay ({start_status} -> {played})"
    );
    let errors = d.exec("return window.__errors;");
    assert_eq!(errors, json!([]), "errors after interaction: {errors}");

    // The spatial demo's approach and first push.
    let mut sc =
        detumble_io::scenario::load_scenario(&root.join("scenarios/spatial_tumble.toml")).unwrap();
    sc.settings.duration = 8.0;
    let out = dir.path().join("spatial");
    detumble_io::run::run(&sc, sc.controller.kind, &out, |_| {}).unwrap();
    detumble_viz::render_run(&out, &sc).unwrap();
    let url = format!(
        "file://{}",
        out.join("replay.html").canonicalize().unwrap().display()
    );
    http(
        port,
        "POST",
        &format!("/session/{}/url", d.session),
        Some(&json!({ "url": url })),
    );
    let state = d.exec(
        "return [window.__replayReady === true, window.__errors || ['no error hook'],          D.scene.planar, D.pushes.length, !!D.series.l_abs, document.getElementById('series').height];",
    );
    assert_eq!(
        state[0], true,
        "spatial page did not finish drawing: {state}"
    );
    assert_eq!(state[1], json!([]), "console/script errors: {}", state[1]);
    assert_eq!(state[2], false, "{state}");
    assert!(state[3].as_u64().is_some_and(|n| n >= 1), "{state}");
    assert_eq!(
        (&state[4], &state[5]),
        (&json!(true), &json!(560)),
        "{state}"
    );
    // A frame in the push, drawn with and without its face mark: the mark shows.
    let pushed = d.exec(
        "var i = F.findIndex(function (f) { return f.face && f.face.pushing; }); if (i < 0) return null;          show(i); var a = sc.toDataURL(); var m = F[i].face; F[i].face = null; drawScene(i); var b = sc.toDataURL();          F[i].face = m; show(i); return [a !== b, m.label, statusEl.textContent];",
    );
    assert_eq!(pushed[0], true, "the pushed face does not show: {pushed}");
    assert_eq!(pushed[1], "-x", "{pushed}");
    let errors = d.exec("return window.__errors;");
    assert_eq!(errors, json!([]), "errors on the spatial replay: {errors}");
}
