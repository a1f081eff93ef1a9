//! `detumble merge`: the result directories of shards of one campaign (each with
//! `campaign.json` and `results.csv`) joined into the table the unsharded campaign gives. Refuses
//! directories of different campaigns (their `hash`es differ), a run found twice, and runs found
//! nowhere, naming the directories and the runs.
//!
//! Owns the checks of a merge; reads, never writes (the caller writes the merged outputs).

use super::results::{CampaignInfo, Cell, FORMAT, FORMAT_VERSION, Part, Table};
use crate::error::LoadError;
use std::path::{Path, PathBuf};

/// A result directory as read.
#[derive(Debug, Clone)]
pub struct ResultDir {
    /// The directory.
    pub dir: PathBuf,
    /// Its `campaign.json`.
    pub info: CampaignInfo,
    /// Its `results.csv`.
    pub table: Table,
}

/// How many missing runs an error lists.
const SHOWN: usize = 8;

fn read(dir: &Path, name: &str) -> Result<(String, String), LoadError> {
    let p = dir.join(name);
    let file = p.display().to_string();
    let text = std::fs::read_to_string(&p).map_err(|e| LoadError::Read {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    Ok((text, file))
}

/// Reads one result directory.
pub fn read_dir(dir: &Path) -> Result<ResultDir, LoadError> {
    let (text, file) = read(dir, "campaign.json")?;
    let info: CampaignInfo = serde_json::from_str(&text).map_err(|e| LoadError::Syntax {
        location: format!("{file}:{}:{}", e.line(), e.column()),
        reason: crate::error::first_line(&e.to_string()),
    })?;
    if info.format != FORMAT || info.format_version != FORMAT_VERSION {
        return Err(LoadError::Field {
            file,
            field: "format".into(),
            reason: format!(
                "{} version {} is not a campaign directory this detumble reads ({FORMAT} version {FORMAT_VERSION})",
                info.format, info.format_version
            ),
        });
    }
    let (csv, csv_file) = read(dir, "results.csv")?;
    let table = Table::from_csv(&csv, &info.columns).map_err(|reason| LoadError::Structure {
        file: csv_file,
        element: "results".into(),
        reason,
    })?;
    Ok(ResultDir {
        dir: dir.to_path_buf(),
        info,
        table,
    })
}

/// Joins `dirs` into the campaign's whole table, rows by index, with its `campaign.json`
/// (`part`: merged from `dirs`).
pub fn merge(dirs: &[PathBuf]) -> Result<(CampaignInfo, Table), LoadError> {
    let parts = dirs
        .iter()
        .map(|d| read_dir(d))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = parts.first() else {
        return Err(LoadError::Field {
            file: "command line".into(),
            field: "DIR".into(),
            reason: "give the result directories to merge".into(),
        });
    };
    let json = |p: &ResultDir| p.dir.join("campaign.json").display().to_string();
    for p in &parts[1..] {
        if p.info.hash != first.info.hash {
            return Err(LoadError::Field {
                file: json(p),
                field: "hash".into(),
                reason: format!(
                    "{} is not of the campaign of {} ({}): they cannot be merged",
                    p.info.hash,
                    json(first),
                    first.info.hash
                ),
            });
        }
    }
    let total = first.info.total_runs;
    let mut owner: Vec<Option<usize>> = vec![None; total as usize];
    let mut rows: Vec<Option<Vec<Cell>>> = vec![None; total as usize];
    for (pi, p) in parts.iter().enumerate() {
        for r in &p.table.rows {
            let k = match r.first() {
                Some(Cell::Int(k)) if *k >= 0 && (*k as u64) < total => *k as usize,
                other => {
                    return Err(LoadError::Structure {
                        file: p.dir.join("results.csv").display().to_string(),
                        element: "index".into(),
                        reason: format!("{other:?} is not a run of this campaign (0..{total})"),
                    });
                }
            };
            if let Some(o) = owner[k] {
                return Err(LoadError::Structure {
                    file: p.dir.join("results.csv").display().to_string(),
                    element: format!("run {k}"),
                    reason: format!(
                        "is also in {}: a run may be merged once",
                        parts[o].dir.display()
                    ),
                });
            }
            owner[k] = Some(pi);
            rows[k] = Some(r.clone());
        }
    }
    let missing: Vec<usize> = (0..total as usize)
        .filter(|k| owner[*k].is_none())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(SHOWN).map(|k| k.to_string()).collect();
        let more = if missing.len() > SHOWN { ", …" } else { "" };
        return Err(LoadError::Field {
            file: "command line".into(),
            field: "DIR".into(),
            reason: format!(
                "runs {}{more} ({} of {total}) are in none of the directories: merge every shard",
                shown.join(", "),
                missing.len()
            ),
        });
    }
    let mut info = first.info.clone();
    info.part = Part::Merged {
        from: dirs.iter().map(|d| d.display().to_string()).collect(),
    };
    info.runs_here = total;
    let table = Table {
        columns: info.columns.clone(),
        rows: rows.into_iter().flatten().collect(),
    };
    Ok((info, table))
}
