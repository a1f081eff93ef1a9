//! Atomic output files, one convention for every file Detumble writes (CSV, JSON, plots, GIF,
//! HTML): the content goes to a temporary beside the destination (same directory, so the
//! rename is atomic), named by [`temp_path`], and is renamed to the destination only once
//! complete. An interrupted run therefore never leaves a file under its final name that is
//! half written; a failed write removes its temporary.
//!
//! Temporary names are unique per process and per writer (`.partial-<pid>-<n>-NAME`), so two
//! writers of one destination never share a temporary: the last rename wins with a whole file
//! instead of both interleaving into one. Temporaries a killed run leaves behind are removed by
//! the next claim of the directory ([`crate::outdir`]), which finds them by [`TEMP_PREFIX`].
//!
//! Owns the naming and the rename, nothing of what is written.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// What every temporary's name starts with.
pub const TEMP_PREFIX: &str = ".partial-";

/// Numbers the temporaries of this process (the pid alone would not separate two writers in
/// one process, e.g. two threads or a retry while an old temporary still exists).
static NEXT_TEMP: AtomicU64 = AtomicU64::new(0);

/// The start of every temporary this process names: `.partial-<pid>-`. [`crate::outdir`]
/// sweeps its own leftovers by it without touching another process's.
pub(crate) fn own_temp_prefix() -> String {
    format!("{TEMP_PREFIX}{}-", std::process::id())
}

/// Whether a file name is a temporary's (of any process).
pub fn is_temp_name(name: &str) -> bool {
    name.starts_with(TEMP_PREFIX)
}

/// A fresh temporary for `dst`: `.partial-<pid>-<n>-NAME` beside it, a new `n` on every call.
/// Hidden, and it keeps the name's end and so its extension, which writers that pick a format
/// from the file name (plotters' PNG/SVG backends) need.
pub fn temp_path(dst: &Path) -> PathBuf {
    let name = dst.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let n = NEXT_TEMP.fetch_add(1, Ordering::Relaxed);
    dst.with_file_name(format!("{}{n}-{name}", own_temp_prefix()))
}

/// Writes `dst` through `write(tmp)`, then renames the temporary to `dst`. If `write` fails the
/// temporary is removed and `dst` (if it existed) is untouched; `rename_err` turns a failed
/// rename into the caller's error type.
pub fn write_via_temp<E>(
    dst: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    rename_err: impl FnOnce(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = temp_path(dst);
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, dst).map_err(rename_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_previous_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let dst = dir.path().join("plot.png");
        std::fs::write(&dst, b"old").unwrap();
        let r: Result<(), String> = write_via_temp(
            &dst,
            |tmp| {
                std::fs::write(tmp, b"half").unwrap();
                Err("interrupted".into())
            },
            |e| e.to_string(),
        );
        assert!(r.is_err());
        assert_eq!(std::fs::read(&dst).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["plot.png"]);
    }

    #[test]
    fn a_new_file_appears_only_complete_and_keeps_its_extension() {
        let dir = tempfile::tempdir().unwrap();
        let dst = dir.path().join("replay.html");
        write_via_temp(
            &dst,
            |tmp| {
                assert_eq!(tmp.extension().unwrap(), "html");
                assert_eq!(tmp.parent(), dst.parent(), "a rename across directories");
                std::fs::write(tmp, b"<html>").unwrap();
                assert!(!dst.exists(), "visible before it is complete");
                Ok::<(), String>(())
            },
            |e| e.to_string(),
        )
        .unwrap();
        assert_eq!(std::fs::read(&dst).unwrap(), b"<html>");
        assert_eq!(names(dir.path()), ["replay.html"]);
    }

    #[test]
    fn every_writer_gets_its_own_temporary() {
        let dst = Path::new("/out/timeseries.csv");
        let (a, b) = (temp_path(dst), temp_path(dst));
        assert_ne!(a, b);
        for t in [&a, &b] {
            let name = t.file_name().unwrap().to_str().unwrap();
            assert!(name.starts_with(&own_temp_prefix()), "{name}");
            assert!(
                is_temp_name(name) && name.ends_with("-timeseries.csv"),
                "{name}"
            );
            assert_eq!(t.parent(), dst.parent());
        }
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }
}
