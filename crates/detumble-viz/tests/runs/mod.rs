//! Run directories for the validation and degenerate-input tests: a short real run made once
//! per test binary and copied for each test, helpers to rewrite its CSV columns, and a time
//! limit that turns a hang into a failure.
// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use detumble_io::scenario::{Scenario, load_scenario};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn planar() -> Scenario {
    load_scenario(&root().join("scenarios/planar_detumble.toml")).unwrap()
}

/// The files of a 0.05 s planar run (50 rows), made once.
fn base() -> &'static Path {
    static BASE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &BASE
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("base");
            let mut sc = planar();
            sc.settings.duration = 0.05;
            detumble_io::run::run(&sc, sc.controller.kind, &out, |_| {}).unwrap();
            (dir, out)
        })
        .1
}

/// A fresh copy of the short run: (guard, run directory).
pub fn short_run() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    std::fs::create_dir(&out).unwrap();
    for f in ["timeseries.csv", "diagnostics.csv", "summary.json"] {
        std::fs::copy(base().join(f), out.join(f)).unwrap();
    }
    (dir, out)
}

/// Rewrites a file's text.
pub fn edit(path: &Path, f: impl FnOnce(String) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(text)).unwrap();
}

/// Rewrites the fields of a CSV file: `f(column name, row index, field)`.
pub fn map_fields(path: &Path, f: impl Fn(&str, usize, &str) -> String) {
    edit(path, |text| {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect();
        let mut out = header.join(",") + "\n";
        for (i, line) in lines.enumerate() {
            let row: Vec<String> = line
                .split(',')
                .zip(&header)
                .map(|(v, h)| f(h, i, v))
                .collect();
            out += &(row.join(",") + "\n");
        }
        out
    });
}

/// Runs `f` on another thread and fails the test if it takes longer than `secs` (a hang would
/// otherwise hang the test suite rather than fail it).
pub fn within<T: Send + 'static>(
    secs: u64,
    what: &str,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(v) => v,
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("{what}: still running after {secs} s")
        }
        Err(e) => panic!("{what}: the thread panicked ({e})"),
    }
}
