//! `detumble sweep CAMPAIGN.toml --out DIR` and `detumble merge DIR... --out DIR`: read and
//! validate a campaign (every run realised and loaded before the first starts: bad input exits
//! 2 naming the file and the key), claim the output directory, run the selected runs on a
//! thread pool with a progress bar (runs done, success so far, ETA; on a terminal only), write
//! the tables (`results.csv`, `results.parquet`, `campaign.json`, `summary.txt`) and the plots,
//! and print the success rate and the timings. A failing or invalid run is a row, never a
//! crash of the campaign: every row and output is written first, then the command exits 3 if
//! a run was invalid (4 if one could not run at all: a panic), as `detumble run` would; a
//! merge too. SIGINT/SIGTERM stop it (exit 130) keeping the runs done.

use crate::Failure;
use detumble_io::LoadError;
use detumble_io::campaign::results::Part;
use detumble_io::campaign::runs::{RunOptions, run_all, run_dir};
use detumble_io::campaign::summary::Stats;
use detumble_io::campaign::{Campaign, CampaignInfo, Table, merge, results, write_tables};
use detumble_io::outdir::{OutDir, OutDirError, OutView};
use detumble_io::run::OutputError;
use detumble_io::scenario::{ControllerKind, MAX_OUTPUT_BYTES};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The options of `detumble sweep`.
pub(crate) struct Sweep {
    pub campaign: PathBuf,
    pub out: PathBuf,
    pub jobs: Option<usize>,
    pub shard: Option<String>,
    pub only: Option<u64>,
    pub quiet: bool,
    pub controller: Option<String>,
    pub keep_timeseries: bool,
    pub allow_large: bool,
}

fn input(field: &str, reason: String) -> Failure {
    Failure::Input(LoadError::Field {
        file: "command line".into(),
        field: field.into(),
        reason,
    })
}

fn other(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Other(e.into())
}

fn dir_failure(e: OutDirError) -> Failure {
    if e.is_user_input() {
        input("--out", e.to_string())
    } else {
        other(e)
    }
}

fn output_failure(e: OutputError) -> Failure {
    match e {
        OutputError::Dir(d) => dir_failure(d),
        e => other(e),
    }
}

/// `I/N` of `--shard`.
fn parse_shard(s: &str) -> Result<(u64, u64), Failure> {
    let bad = || input("--shard", format!("'{s}' is not I/N with 0 <= I < N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Which runs this invocation makes, and what part of the campaign that is.
fn select(a: &Sweep, total: u64) -> Result<(Part, Vec<u64>), Failure> {
    match (&a.shard, a.only) {
        (Some(_), Some(_)) => Err(input("--only", "give --only or --shard, not both".into())),
        (Some(s), None) => {
            let (i, n) = parse_shard(s)?;
            Ok((
                Part::Shard { shard: i, count: n },
                (i..total).step_by(n as usize).collect(),
            ))
        }
        (None, Some(k)) if k >= total => Err(input(
            "--only",
            format!(
                "run {k} does not exist: the campaign has runs 0..{}",
                total - 1
            ),
        )),
        (None, Some(k)) => Ok((Part::Only { index: k }, vec![k])),
        (None, None) => Ok((Part::All, (0..total).collect())),
    }
}

fn bar(quiet: bool, len: u64) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len).with_message("success 0/0");
    pb.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {msg}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_prefix("sweep");
    pb
}

/// Writes the tables and plots of `table` into the claimed `view`; returns the statistics.
fn outputs(view: &OutView<'_>, info: &CampaignInfo, table: &Table) -> Result<Stats, Failure> {
    let stats = write_tables(view, info, table).map_err(output_failure)?;
    for f in detumble_viz::campaign::plot_files(&stats) {
        view.file(&f).map_err(dir_failure)?;
    }
    detumble_viz::campaign::campaign_plots(&stats, &view.path().join("plots")).map_err(other)?;
    Ok(stats)
}

/// The command's verdict on a table whose every output is written: exit 4 if a run could not
/// run at all (`error` rows), else 3 if a run was invalid, else 0.
fn verdict(table: &Table, out: &Path) -> Result<(), Failure> {
    let Some(col) = table.col("outcome") else {
        return Ok(());
    };
    let count = |o: &str| table.rows.iter().filter(|r| r[col].text() == o).count();
    let (errors, invalid) = (count(results::ERROR_OUTCOME), count("invalid"));
    let csv = out.join("results.csv");
    if errors > 0 {
        return Err(other(anyhow::anyhow!(
            "{errors} of {} runs could not run (outcome error); every row, with its reason, is in {}",
            table.rows.len(),
            csv.display()
        )));
    }
    if invalid > 0 {
        return Err(Failure::Invalid(format!(
            "{invalid} of {} runs invalid (a guard found its own invariants broken); every row, with its reason, is in {}",
            table.rows.len(),
            csv.display()
        )));
    }
    Ok(())
}

fn print_success(stats: &Stats) {
    let r = &stats.overall;
    println!(
        "success: {}/{} = {} (95 % Wilson interval)",
        r.k,
        r.n,
        r.text()
    );
}

pub(crate) fn sweep(a: &Sweep) -> Result<(), Failure> {
    let started = Instant::now();
    let kind = a
        .controller
        .as_deref()
        .map(|c| {
            c.parse::<ControllerKind>()
                .map_err(|r| input("--controller", r))
        })
        .transpose()?;
    let c = Campaign::load(&a.campaign, kind)?;
    let total = c.plan.total();
    let (part, indices) = select(a, total)?;
    let jobs = match a.jobs {
        Some(0) => return Err(input("--jobs", "must be >= 1".into())),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let bytes = c.validate(jobs, &indices)?;
    let keep = a.keep_timeseries || a.only.is_some();
    if keep && bytes > MAX_OUTPUT_BYTES && !a.allow_large {
        return Err(input(
            "--keep-timeseries",
            format!(
                "the runs would write about {:.1} GB of CSV (limit {:.0} GB); raise sim.log_every, run fewer, or pass --allow-large",
                bytes / 1e9,
                MAX_OUTPUT_BYTES / 1e9
            ),
        ));
    }
    let validated = started.elapsed().as_secs_f64();
    let dir = OutDir::claim(&a.out).map_err(dir_failure)?;
    let view = dir.view();
    let pb = bar(a.quiet, indices.len() as u64);
    let (done_n, ok_n) = (AtomicU64::new(0), AtomicU64::new(0));
    let on_done = |ok: bool| {
        let n = done_n.fetch_add(1, Ordering::Relaxed) + 1;
        let k = ok_n.fetch_add(u64::from(ok), Ordering::Relaxed) + u64::from(ok);
        pb.set_message(format!(
            "success {k}/{n} ({:.0} %)",
            100.0 * k as f64 / n as f64
        ));
        pb.inc(1);
    };
    let opts = RunOptions {
        jobs,
        keep: keep.then_some(&view),
        interrupt: Some(crate::run::interrupt_flag()),
    };
    let done = run_all(&c, &indices, &opts, &on_done).map_err(output_failure)?;
    pb.finish_and_clear();
    let after_runs = Instant::now();
    if let (Some(k), false) = (a.only, done.interrupted) {
        // `--only K` gives every output of `detumble run`: the pictures too.
        let sc = c.scenario_of(&c.plan.realise(k))?;
        let sub = view.sub(run_dir(k)).map_err(dir_failure)?;
        if let Err(e) =
            detumble_viz::render_into(&sub, &sc, &detumble_viz::RenderOptions::default())
        {
            let outcome = &done.rows[0][c.def.vary.len() + 2];
            // A run cut short may have too little to draw; its row says why.
            if matches!(
                outcome.text().as_str(),
                "finished" | "stalled" | "aborted" | "timeout"
            ) {
                return Err(other(anyhow::anyhow!(
                    "{}: pictures: {e}",
                    sub.path().display()
                )));
            }
        }
    }
    let table = Table {
        columns: results::columns(&c.def),
        rows: done.rows,
    };
    let info = c.info(part, table.rows.len() as u64);
    let stats = outputs(&view, &info, &table)?;
    dir.finish().map_err(dir_failure)?;
    if !a.quiet {
        let n = table.rows.len();
        println!(
            "campaign {}: {n} of {total} runs in {:.2} s on {jobs} thread(s) ({:.0} runs/min); validation {validated:.2} s, tables and plots {:.2} s, total {:.2} s",
            c.def.name,
            done.seconds,
            n as f64 / done.seconds.max(1e-9) * 60.0,
            after_runs.elapsed().as_secs_f64(),
            started.elapsed().as_secs_f64()
        );
        print_success(&stats);
        println!(
            "outputs: {} ({}, plots/)",
            a.out.display(),
            detumble_io::campaign::table_files().join(", ")
        );
    }
    if done.interrupted {
        return Err(Failure::Interrupted(format!(
            "interrupted after {} of {} runs; their rows are in {}",
            table.rows.len(),
            indices.len(),
            a.out.join("results.csv").display()
        )));
    }
    verdict(&table, &a.out)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

pub(crate) fn merge_cmd(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<(), Failure> {
    if let Some(d) = dirs.iter().find(|d| same_dir(d, out)) {
        return Err(input(
            "--out",
            format!(
                "{} is one of the directories to merge; choose another",
                d.display()
            ),
        ));
    }
    let (info, table) = merge::merge(dirs)?;
    let dir = OutDir::claim(out).map_err(dir_failure)?;
    let stats = outputs(&dir.view(), &info, &table)?;
    dir.finish().map_err(dir_failure)?;
    if !quiet {
        println!(
            "merged {} directories: {} runs of campaign {} ({})",
            dirs.len(),
            table.rows.len(),
            info.campaign.name,
            info.hash
        );
        print_success(&stats);
        println!("outputs: {}", out.display());
    }
    verdict(&table, out)
}
