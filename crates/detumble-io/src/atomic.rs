//! Atomic output files, one convention for every file Detumble writes (CSV, JSON, plots, GIF,
//! HTML): the content goes to a temporary beside the destination (same directory, so the
//! rename is atomic), named by [`temp_path`], and is renamed to the destination only once
//! complete. An interrupted run therefore never leaves a file under its final name that is
//! half written; a failed write removes its temporary.
//!
//! Owns the naming and the rename, nothing of what is written.

use std::path::{Path, PathBuf};

/// What every temporary's name starts with.
pub const TEMP_PREFIX: &str = ".partial-";

/// The temporary of `dst`: `.partial-NAME` beside it. Hidden, and it keeps the extension, which
/// writers that pick a format from the file name (plotters' PNG/SVG backends) need.
pub fn temp_path(dst: &Path) -> PathBuf {
    let name = dst.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    dst.with_file_name(format!("{TEMP_PREFIX}{name}"))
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
        assert!(!temp_path(&dst).exists());
    }

    #[test]
    fn a_new_file_appears_only_complete_and_keeps_its_extension() {
        let dir = tempfile::tempdir().unwrap();
        let dst = dir.path().join("replay.html");
        assert_eq!(temp_path(&dst).extension().unwrap(), "html");
        write_via_temp(
            &dst,
            |tmp| {
                std::fs::write(tmp, b"<html>").unwrap();
                assert!(!dst.exists(), "visible before it is complete");
                Ok::<(), String>(())
            },
            |e| e.to_string(),
        )
        .unwrap();
        assert_eq!(std::fs::read(&dst).unwrap(), b"<html>");
        assert!(!temp_path(&dst).exists());
    }
}
