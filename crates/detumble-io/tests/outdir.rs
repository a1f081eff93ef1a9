//! Safe output directories ([`detumble_io::outdir`]): what a claim creates, refuses, removes and
//! keeps; the lock between threads and between processes, including a holder killed with
//! SIGKILL; a tampered manifest never reaching outside the directory.
//!
//! Tests needing a second process re-run this test binary on [`child_process`] with
//! `OUTDIR_CHILD_*` variables set; it prints one line on stderr saying what it did (stdout is
//! the test harness's) and, while it holds a claim, waits for its stdin to close.

use detumble_io::atomic::{TEMP_PREFIX, temp_path, write_via_temp};
use detumble_io::outdir::{LOCK_NAME, MANIFEST_NAME, Manifest, OutDir, OutDirError, read_manifest};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, Stdio};
use std::time::Duration;

const CHILD_DIR: &str = "OUTDIR_CHILD_DIR";
const CHILD_MODE: &str = "OUTDIR_CHILD_MODE";
const CHILD_GO: &str = "OUTDIR_CHILD_GO";

/// The second process (does nothing in a normal test run). Modes: `hold` claims, registers
/// `timeseries.csv`, leaves a half-written temporary of it and waits; `race` waits for the go
/// file, claims and reports `WON` (then waits) or `LOCKED <pid>`.
#[test]
fn child_process() {
    let (Ok(dir), Ok(mode)) = (std::env::var(CHILD_DIR), std::env::var(CHILD_MODE)) else {
        return;
    };
    let dir = PathBuf::from(dir);
    let me = std::process::id();
    // Never outlive a parent test that failed before closing our stdin.
    std::thread::spawn(|| {
        std::thread::sleep(Duration::from_secs(60));
        std::process::exit(3);
    });
    let out = match mode.as_str() {
        "hold" => {
            let out = OutDir::claim(&dir).unwrap();
            let dst = out.file("timeseries.csv").unwrap();
            let tmp = temp_path(&dst);
            std::fs::write(&tmp, "t_s,phase\n0.0,").unwrap();
            eprintln!(
                "CLAIMED {me} {}",
                tmp.file_name().unwrap().to_str().unwrap()
            );
            out
        }
        "race" => {
            let go = PathBuf::from(std::env::var(CHILD_GO).unwrap());
            while !go.exists() {
                std::thread::sleep(Duration::from_micros(200));
            }
            match OutDir::claim(&dir) {
                Ok(out) => {
                    eprintln!("WON {me}");
                    out
                }
                Err(OutDirError::Locked { pid, .. }) => {
                    eprintln!("LOCKED {}", pid.map_or(0, |p| p));
                    return;
                }
                Err(e) => {
                    eprintln!("ERROR {e}");
                    return;
                }
            }
        }
        m => panic!("unknown child mode {m}"),
    };
    let _ = std::io::stdin().read_to_end(&mut Vec::new());
    drop(out);
}

fn spawn_child(mode: &str, dir: &Path, go: Option<&Path>) -> (Child, BufReader<ChildStderr>) {
    let mut cmd = Command::new(std::env::current_exe().unwrap());
    cmd.args([
        "child_process",
        "--exact",
        "--nocapture",
        "--test-threads=1",
    ])
    .env(CHILD_DIR, dir)
    .env(CHILD_MODE, mode)
    .stdin(Stdio::piped())
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    if let Some(go) = go {
        cmd.env(CHILD_GO, go);
    }
    let mut child = cmd.spawn().unwrap();
    let report = BufReader::new(child.stderr.take().unwrap());
    (child, report)
}

/// The child's report, skipping anything else on its stderr.
fn report(lines: &mut BufReader<ChildStderr>) -> Vec<String> {
    for line in lines.lines() {
        let line = line.unwrap();
        let words: Vec<String> = line.split(' ').map(str::to_string).collect();
        if ["CLAIMED", "WON", "LOCKED", "ERROR"].contains(&words[0].as_str()) {
            return words;
        }
    }
    panic!("the child exited without a report");
}

fn manifest(dir: &Path) -> Manifest {
    read_manifest(dir).unwrap().expect("a manifest")
}

fn write_manifest(dir: &Path, files: &[&str]) {
    let m = Manifest {
        format: "detumble-run".into(),
        version: 1,
        pid: 1,
        started_unix_ms: 0,
        finished_unix_ms: Some(1),
        complete: true,
        files: files.iter().map(|s| s.to_string()).collect(),
    };
    std::fs::write(dir.join(MANIFEST_NAME), serde_json::to_string(&m).unwrap()).unwrap();
}

/// Every entry under `dir`, relative, sorted (`sub/` for directories).
fn tree(dir: &Path) -> Vec<String> {
    fn go(root: &Path, dir: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().to_str().unwrap().to_string();
            if p.symlink_metadata().unwrap().is_dir() {
                out.push(rel + "/");
                go(root, &p, out);
            } else {
                out.push(rel);
            }
        }
    }
    let mut v = Vec::new();
    go(dir, dir, &mut v);
    v.sort();
    v
}

/// A finished run that wrote `files` (each containing its own name).
fn finished_run(dir: &Path, files: &[&str]) {
    let out = OutDir::claim(dir).unwrap();
    for f in files {
        std::fs::write(out.file(f).unwrap(), f).unwrap();
    }
    out.finish().unwrap();
}

fn one_line(e: &OutDirError) -> String {
    let s = e.to_string();
    assert!(!s.contains('\n'), "not one line: {s}");
    s
}

#[test]
fn a_fresh_directory_is_created_locked_and_released_on_finish() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("a/b/out");
    let out = OutDir::claim(&dir).unwrap();
    assert_eq!(out.path(), dir);
    let m = manifest(&dir);
    assert_eq!((m.pid, m.complete), (std::process::id(), false));
    assert!(m.files.is_empty() && m.finished_unix_ms.is_none());
    let lock = std::fs::read_to_string(dir.join(LOCK_NAME)).unwrap();
    assert_eq!(lock.trim(), std::process::id().to_string());
    std::fs::write(out.file("summary.json").unwrap(), "{}").unwrap();
    out.finish().unwrap();
    let m = manifest(&dir);
    assert!(m.complete && m.finished_unix_ms.is_some());
    assert_eq!(m.files, ["summary.json"]);
    assert_eq!(
        tree(&dir),
        [MANIFEST_NAME, "summary.json"],
        "lock file left"
    );
}

#[test]
fn a_path_that_is_a_file_is_refused_in_one_line_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("out");
    std::fs::write(&file, "mine").unwrap();
    for (path, reason) in [
        (file.clone(), "exists and is not a directory"),
        (file.join("sub"), "a parent is not a directory"),
    ] {
        let e = OutDir::claim(&path).unwrap_err();
        let msg = one_line(&e);
        assert_eq!(msg, format!("{}: {reason}", path.display()));
        assert!(e.is_user_input());
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

#[test]
fn a_foreign_directory_like_dot_is_refused_and_left_exactly_as_it_was() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // What `--out .` in a project looks like, including names a run would write and a
    // user's file that looks like a temporary: without a manifest nothing is Detumble's.
    for f in [
        "Cargo.toml",
        "timeseries.csv",
        "notes/ideas.md",
        ".partial-draft.txt",
    ] {
        let p = dir.join(f);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, "user's").unwrap();
    }
    let before = tree(dir);
    let e = OutDir::claim(dir).unwrap_err();
    let msg = one_line(&e);
    assert!(matches!(e, OutDirError::Foreign { .. }), "{msg}");
    assert!(e.is_user_input());
    assert!(
        msg.starts_with(&format!("{}: not empty", dir.display())),
        "{msg}"
    );
    assert!(msg.contains("Cargo.toml") && msg.contains("notes"), "{msg}");
    assert_eq!(tree(dir), before, "a refused claim changed the directory");
    for f in ["Cargo.toml", "timeseries.csv", ".partial-draft.txt"] {
        assert_eq!(std::fs::read_to_string(dir.join(f)).unwrap(), "user's");
    }
}

#[test]
fn a_long_list_of_foreign_files_is_cut_short() {
    let tmp = tempfile::tempdir().unwrap();
    for i in 0..20 {
        std::fs::write(tmp.path().join(format!("f{i:02}")), "").unwrap();
    }
    let msg = one_line(&OutDir::claim(tmp.path()).unwrap_err());
    assert_eq!(msg.matches(", f").count(), 4, "five names: {msg}");
    assert!(msg.contains(", …"), "{msg}");
}

#[test]
fn the_previous_runs_files_and_their_directories_are_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    finished_run(
        dir,
        &[
            "timeseries.csv",
            "animation.gif",
            "plots/spin.png",
            "hybrid/plots/spin.svg",
        ],
    );
    let out = OutDir::claim(dir).unwrap();
    assert_eq!(
        tree(dir),
        [MANIFEST_NAME, LOCK_NAME],
        "the previous run survived"
    );
    let m = manifest(dir);
    assert!(m.files.is_empty() && !m.complete);
    drop(out);
}

#[test]
fn a_run_directory_with_unlisted_files_is_refused_and_nothing_is_deleted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    finished_run(dir, &["timeseries.csv", "plots/spin.png"]);
    std::fs::write(dir.join("mine.txt"), "user's").unwrap();
    std::fs::write(dir.join("plots/extra.png"), "user's").unwrap();
    let before = tree(dir);
    let m_before = manifest(dir);
    let e = OutDir::claim(dir).unwrap_err();
    let msg = one_line(&e);
    assert!(matches!(e, OutDirError::Unlisted { .. }), "{msg}");
    assert!(msg.contains("mine.txt, plots/extra.png"), "{msg}");
    // Not even the listed files: nothing is removed unless the whole directory is explained.
    assert_eq!(tree(dir), before);
    assert_eq!(manifest(dir), m_before);
}

#[test]
fn a_users_empty_directory_in_a_run_directory_stays() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    finished_run(dir, &["timeseries.csv"]);
    std::fs::create_dir(dir.join("keep")).unwrap();
    drop(OutDir::claim(dir).unwrap());
    assert_eq!(tree(dir), [MANIFEST_NAME, "keep/"]);
}

#[test]
fn stale_temporaries_of_any_process_are_removed_where_a_manifest_exists() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    finished_run(dir, &["timeseries.csv", "plots/spin.png"]);
    for f in [
        ".partial-4242-0-timeseries.csv",
        "plots/.partial-4242-1-spin.png",
        ".partial-replay.html",
    ] {
        std::fs::write(dir.join(f), "half").unwrap();
    }
    drop(OutDir::claim(dir).unwrap());
    assert_eq!(tree(dir), [MANIFEST_NAME]);
}

#[test]
fn what_a_claim_killed_before_its_first_manifest_leaves_is_not_foreign() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join(LOCK_NAME), "4242\n").unwrap();
    std::fs::write(dir.join(format!(".partial-4242-0-{MANIFEST_NAME}")), "{").unwrap();
    drop(OutDir::claim(dir).unwrap());
    assert_eq!(tree(dir), [MANIFEST_NAME]);
}

#[test]
fn a_second_claim_while_the_first_is_held_fails_naming_the_pid_even_in_one_process() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let first = OutDir::claim(&dir).unwrap();
    let path = first.file("timeseries.csv").unwrap();
    std::fs::write(&path, "first").unwrap();
    let e = OutDir::claim(&dir).unwrap_err();
    let me = std::process::id();
    assert!(
        matches!(e, OutDirError::Locked { pid: Some(p), .. } if p == me),
        "{e:?}"
    );
    assert!(e.is_user_input());
    let msg = one_line(&e);
    assert!(msg.starts_with(&dir.display().to_string()), "{msg}");
    assert!(msg.contains(&format!("pid {me}")), "{msg}");
    assert!(matches!(
        OutDir::amend(&dir).unwrap_err(),
        OutDirError::Locked { .. }
    ));
    // The failed claims touched nothing of the holder's.
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "first");
    assert_eq!(manifest(&dir).files, ["timeseries.csv"]);
    drop(first);
    drop(OutDir::claim(&dir).unwrap());
}

#[test]
fn dropping_without_finish_releases_cleans_own_temporaries_and_stays_incomplete() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = OutDir::claim(dir).unwrap();
    std::fs::write(out.file("timeseries.csv").unwrap(), "rows").unwrap();
    let half = temp_path(&out.file("plots/spin.png").unwrap());
    std::fs::write(&half, "half").unwrap();
    drop(out);
    assert!(!half.exists(), "own temporary left after an error");
    let m = manifest(dir);
    assert!(!m.complete && m.finished_unix_ms.is_none());
    assert_eq!(m.files, ["timeseries.csv", "plots/spin.png"]);
    assert!(!dir.join(LOCK_NAME).exists());
    drop(OutDir::claim(dir).unwrap());
    assert_eq!(tree(dir), [MANIFEST_NAME]);
}

#[test]
fn finish_lists_only_the_files_that_were_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = OutDir::claim(tmp.path()).unwrap();
    std::fs::write(out.file("a.csv").unwrap(), "").unwrap();
    out.file("never.csv").unwrap();
    out.finish().unwrap();
    assert_eq!(manifest(tmp.path()).files, ["a.csv"]);
}

#[test]
fn every_file_is_in_the_manifest_on_disk_before_it_exists() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = OutDir::claim(dir).unwrap();
    let dst = out.file("plots/spin.png").unwrap();
    assert_eq!(dst, dir.join("plots/spin.png"));
    assert!(!dst.exists() && dir.join("plots").is_dir());
    assert_eq!(manifest(dir).files, ["plots/spin.png"]);
    let csv = out.sub("hybrid").unwrap().file("timeseries.csv").unwrap();
    write_via_temp(
        &csv,
        |tmp| {
            // At the last moment before the name appears, a kill would leave it listed.
            assert!(
                manifest(dir)
                    .files
                    .contains(&"hybrid/timeseries.csv".into())
            );
            std::fs::write(tmp, "rows")
        },
        |e| e,
    )
    .unwrap();
    // Registering again neither duplicates nor rewrites anything.
    out.file("plots/spin.png").unwrap();
    assert_eq!(out.files(), ["plots/spin.png", "hybrid/timeseries.csv"]);
    assert_eq!(manifest(dir).files, out.files());
}

#[test]
fn names_that_leave_the_directory_or_hit_its_bookkeeping_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = OutDir::claim(tmp.path()).unwrap();
    let sub = out.sub("hybrid").unwrap();
    let abs = tmp.path().join("x");
    for bad in [
        out.file("../x"),
        out.file(&abs),
        out.file(""),
        out.file(".partial-1-0-x.csv"),
        out.file(MANIFEST_NAME),
        out.file(LOCK_NAME),
        sub.file("../../x"),
        out.sub("..").map(|v| v.path()),
    ] {
        let e = bad.unwrap_err();
        assert!(
            matches!(e, OutDirError::BadName { .. }) && !e.is_user_input(),
            "{e:?}"
        );
        one_line(&e);
    }
    out.file("a.csv").unwrap();
    assert!(out.file("a.csv/b").is_err(), "a file inside a file");
    out.file("d/e.csv").unwrap();
    assert!(out.file("d").is_err(), "a file over a directory");
    assert_eq!(out.files(), ["a.csv", "d/e.csv"]);
}

#[test]
fn a_tampered_manifest_never_deletes_outside_the_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let victim = tmp.path().join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let outside = tmp.path().join("outside");
    std::fs::create_dir(&outside).unwrap();
    std::fs::write(outside.join("x.csv"), "precious").unwrap();
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).unwrap();

    for listed in ["../victim.txt", victim.to_str().unwrap(), "./a", "a//b"] {
        write_manifest(&dir, &[listed]);
        let e = OutDir::claim(&dir).unwrap_err();
        assert!(
            matches!(e, OutDirError::BadManifest { .. }),
            "{listed}: {e:?}"
        );
        assert!(e.is_user_input());
        one_line(&e);
    }
    // A listed symlink, and a listed file behind a symlinked directory: neither is followed,
    // both are refused as not the run's.
    std::os::unix::fs::symlink(&victim, dir.join("link.csv")).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("sub")).unwrap();
    write_manifest(&dir, &["link.csv", "sub/x.csv"]);
    let e = OutDir::claim(&dir).unwrap_err();
    assert!(
        matches!(&e, OutDirError::Unlisted { files, .. } if files == &["link.csv", "sub"]),
        "{e:?}"
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(
        std::fs::read_to_string(outside.join("x.csv")).unwrap(),
        "precious"
    );
    assert!(dir.join("link.csv").symlink_metadata().is_ok());
    // A manifest that is itself a symlink is not read.
    std::fs::remove_file(dir.join(MANIFEST_NAME)).unwrap();
    std::fs::remove_file(dir.join("link.csv")).unwrap();
    std::fs::remove_file(dir.join("sub")).unwrap();
    let elsewhere = tmp.path().join("m.json");
    write_manifest(tmp.path(), &["victim.txt"]);
    std::fs::rename(tmp.path().join(MANIFEST_NAME), &elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, dir.join(MANIFEST_NAME)).unwrap();
    assert!(matches!(
        OutDir::claim(&dir).unwrap_err(),
        OutDirError::BadManifest { .. }
    ));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(
        tree(&dir),
        [MANIFEST_NAME],
        "a refused claim left its lock file"
    );
}

#[test]
fn a_lock_file_that_is_a_symlink_is_refused_and_its_target_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("target.txt");
    std::fs::write(&target, "precious").unwrap();
    let dir = tmp.path().join("out");
    finished_run(&dir, &["a.csv"]);
    std::os::unix::fs::symlink(&target, dir.join(LOCK_NAME)).unwrap();
    let e = OutDir::claim(&dir).unwrap_err();
    assert!(e.is_user_input(), "{e:?}");
    assert!(one_line(&e).contains(LOCK_NAME));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "precious");
    assert!(dir.join("a.csv").exists());
}

#[test]
fn manifests_of_another_format_or_version_or_malformed_are_not_trusted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    finished_run(dir, &["a.csv"]);
    let good = std::fs::read_to_string(dir.join(MANIFEST_NAME)).unwrap();
    for text in [
        good.replace("\"version\": 1", "\"version\": 2"),
        good.replace("detumble-run", "something-else"),
        "{\"files\": [\"a.csv\"]}".into(),
        "not json".into(),
    ] {
        std::fs::write(dir.join(MANIFEST_NAME), &text).unwrap();
        let e = OutDir::claim(dir).unwrap_err();
        assert!(
            matches!(e, OutDirError::BadManifest { .. }),
            "{text}: {e:?}"
        );
        one_line(&e);
        assert!(dir.join("a.csv").exists());
    }
}

#[test]
fn io_errors_carry_the_os_reason_once() {
    let e = OutDirError::Io {
        path: "/out/timeseries.csv".into(),
        action: "write",
        error: std::io::Error::from_raw_os_error(28),
    };
    let msg = one_line(&e);
    assert!(
        msg.starts_with("/out/timeseries.csv: cannot write: "),
        "{msg}"
    );
    assert_eq!(msg.matches("os error 28").count(), 1, "{msg}");
    // Nothing to print it a second time in an error chain (`{:#}`).
    assert!(std::error::Error::source(&e).is_none());
    assert!(!e.is_user_input());
}

#[test]
fn compare_owns_its_subdirectories_and_a_rerun_removes_them_all() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = OutDir::claim(dir).unwrap();
    for c in ["hybrid", "pid"] {
        let run = out.sub(c).unwrap();
        assert_eq!(run.path(), dir.join(c));
        for f in ["timeseries.csv", "plots/spin.png"] {
            std::fs::write(run.file(f).unwrap(), f).unwrap();
        }
    }
    std::fs::write(out.file("comparison.csv").unwrap(), "").unwrap();
    out.finish().unwrap();
    assert_eq!(manifest(dir).files.len(), 5);
    // One controller's directory is not a run directory of its own.
    assert!(matches!(
        OutDir::claim(dir.join("hybrid")).unwrap_err(),
        OutDirError::Foreign { .. }
    ));
    // A plain run into the comparison's directory replaces all of it.
    finished_run(dir, &["timeseries.csv"]);
    assert_eq!(tree(dir), [MANIFEST_NAME, "timeseries.csv"]);
}

#[test]
fn amend_adds_to_a_run_keeps_its_files_and_finds_the_run_above_a_subdirectory() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cmp");
    finished_run(&dir, &["comparison.csv", "hybrid/timeseries.csv"]);
    std::fs::write(dir.join("hybrid/.partial-4242-0-replay.html"), "half").unwrap();
    let out = OutDir::amend(dir.join("hybrid")).unwrap();
    assert_eq!(out.root(), dir.canonicalize().unwrap());
    assert_eq!(out.path(), dir.canonicalize().unwrap().join("hybrid"));
    assert!(!manifest(&dir).complete, "complete while amending");
    assert!(!dir.join("hybrid/.partial-4242-0-replay.html").exists());
    std::fs::write(out.file("animation.gif").unwrap(), "gif").unwrap();
    out.finish().unwrap();
    let m = manifest(&dir);
    assert!(m.complete);
    assert_eq!(
        m.files,
        [
            "comparison.csv",
            "hybrid/timeseries.csv",
            "hybrid/animation.gif"
        ]
    );
    assert!(dir.join("comparison.csv").exists());

    // An interrupted run stays incomplete after an amend.
    let out = OutDir::claim(&dir).unwrap();
    std::fs::write(out.file("timeseries.csv").unwrap(), "").unwrap();
    drop(out);
    OutDir::amend(&dir).unwrap().finish().unwrap();
    assert!(!manifest(&dir).complete);

    // Not run directories: a plain one, a subdirectory the manifest above does not list.
    let plain = tmp.path().join("plain");
    std::fs::create_dir(&plain).unwrap();
    std::fs::create_dir(dir.join("other")).unwrap();
    for p in [plain, dir.join("other"), tmp.path().join("missing")] {
        let e = OutDir::amend(&p).unwrap_err();
        assert!(
            matches!(e, OutDirError::NotARun { .. }) && e.is_user_input(),
            "{e:?}"
        );
    }
}

#[test]
fn threads_claiming_one_directory_at_once_exactly_one_wins() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("race");
    let n = 8;
    let start = std::sync::Barrier::new(n);
    let done = std::sync::Barrier::new(n);
    let results: Vec<Result<(), OutDirError>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|_| {
                s.spawn(|| {
                    start.wait();
                    let r = OutDir::claim(&dir);
                    // The winner holds on until every thread has tried.
                    done.wait();
                    r.map(drop)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let me = std::process::id();
    assert_eq!(
        results.iter().filter(|r| r.is_ok()).count(),
        1,
        "{results:?}"
    );
    for r in results.iter().filter_map(|r| r.as_ref().err()) {
        assert!(
            matches!(r, OutDirError::Locked { pid: Some(p), .. } if *p == me),
            "{r:?}"
        );
    }
}

#[test]
fn processes_claiming_one_directory_at_once_exactly_one_wins() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("race");
    let go = tmp.path().join("go");
    let mut children: Vec<_> = (0..4)
        .map(|_| spawn_child("race", &dir, Some(&go)))
        .collect();
    std::fs::write(&go, "").unwrap();
    let reports: Vec<Vec<String>> = children.iter_mut().map(|(_, out)| report(out)).collect();
    let winners: Vec<&Vec<String>> = reports.iter().filter(|r| r[0] == "WON").collect();
    assert_eq!(winners.len(), 1, "{reports:?}");
    for r in reports.iter().filter(|r| r[0] != "WON") {
        assert_eq!(r[..], ["LOCKED".to_string(), winners[0][1].clone()]);
    }
    for (mut child, _) in children {
        drop(child.stdin.take());
        assert!(child.wait().unwrap().success());
    }
    assert!(!dir.join(LOCK_NAME).exists());
}

#[test]
fn a_holder_killed_with_sigkill_releases_the_lock_and_the_next_claim_cleans_up() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let (mut child, mut lines) = spawn_child("hold", &dir, None);
    let r = report(&mut lines);
    assert_eq!(r[0], "CLAIMED");
    let pid: u32 = r[1].parse().unwrap();
    assert_eq!(pid, child.id());

    // Temporaries are per process: the child's name for the file is not ours.
    let child_tmp = &r[2];
    let ours = temp_path(&dir.join("timeseries.csv"));
    let ours = ours.file_name().unwrap().to_str().unwrap();
    assert!(
        child_tmp.starts_with(&format!("{TEMP_PREFIX}{pid}-")),
        "{child_tmp}"
    );
    assert!(child_tmp.ends_with("-timeseries.csv") && ours.ends_with("-timeseries.csv"));
    assert_ne!(child_tmp, ours);

    let e = OutDir::claim(&dir).unwrap_err();
    assert!(
        matches!(e, OutDirError::Locked { pid: Some(p), .. } if p == pid),
        "{e:?}"
    );
    // What the holder's manifest says before it dies: the file, listed before it exists.
    let m = manifest(&dir);
    assert_eq!((m.pid, m.complete), (pid, false));
    assert_eq!(m.files, ["timeseries.csv"]);
    assert!(!dir.join("timeseries.csv").exists() && dir.join(child_tmp).exists());

    child.kill().unwrap(); // SIGKILL: no destructor, no cleanup of its own
    child.wait().unwrap();
    let out = OutDir::claim(&dir).unwrap();
    assert_eq!(tree(&dir), [MANIFEST_NAME, LOCK_NAME]);
    assert_eq!(manifest(&dir).pid, std::process::id());
    drop(out);
}
