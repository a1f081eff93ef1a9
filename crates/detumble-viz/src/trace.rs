//! A run read back from its files: `timeseries.csv` (the output contract), `diagnostics.csv`
//! (work integrals, controller telemetry) and `summary.json`. Every picture is made from these files, so
//! any figure can be remade from a run directory.

use crate::VizError;
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

/// Columns of one CSV file, by header name.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column values (numbers; the `phase` column is kept apart).
    pub cols: HashMap<String, Vec<f64>>,
    /// The `phase` column.
    pub phase: Vec<String>,
    /// Number of rows.
    pub rows: usize,
}

impl Table {
    /// Parses CSV text with a header row; `phase` is text, every other field a number.
    pub fn parse(text: &str, file: &str) -> Result<Self, VizError> {
        let mut lines = text.lines();
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| VizError::Input(format!("{file}: empty")))?
            .split(',')
            .collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
        let mut phase = Vec::new();
        let pcol = header.iter().position(|h| *h == "phase");
        for (i, line) in lines.enumerate() {
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != header.len() {
                return Err(VizError::Input(format!(
                    "{file}: line {}: {} fields, header has {}",
                    i + 2,
                    fields.len(),
                    header.len()
                )));
            }
            for (k, f) in fields.iter().enumerate() {
                if Some(k) == pcol {
                    phase.push(f.to_string());
                } else {
                    let v = if f.is_empty() {
                        f64::NAN
                    } else {
                        f.parse::<f64>().map_err(|_| {
                            VizError::Input(format!(
                                "{file}: line {}: '{f}' is not a number",
                                i + 2
                            ))
                        })?
                    };
                    cols[k].push(v);
                }
            }
        }
        let rows = phase.len().max(cols.first().map_or(0, Vec::len));
        let cols = header
            .iter()
            .zip(cols)
            .filter(|(h, _)| **h != "phase")
            .map(|(h, c)| (h.to_string(), c))
            .collect();
        Ok(Self { cols, phase, rows })
    }

    /// A column, or an error naming it.
    pub fn col(&self, name: &str) -> Result<&[f64], VizError> {
        self.cols
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| VizError::Input(format!("missing column '{name}'")))
    }
}

/// Everything a run directory holds that the pictures need.
#[derive(Debug, Clone)]
pub struct Trace {
    /// `timeseries.csv`.
    pub series: Table,
    /// `diagnostics.csv`.
    pub diag: Table,
    /// `summary.json`.
    pub summary: Value,
    /// Number of joints (from the `q_k_rad` columns).
    pub n_joints: usize,
}

impl Trace {
    /// Reads a run directory.
    pub fn read(dir: &Path) -> Result<Self, VizError> {
        let read = |name: &str| {
            let p = dir.join(name);
            std::fs::read_to_string(&p)
                .map_err(|e| VizError::Input(format!("{}: {e}", p.display())))
        };
        let path = |name: &str| dir.join(name).display().to_string();
        let series = Table::parse(&read("timeseries.csv")?, &path("timeseries.csv"))?;
        let diag = Table::parse(&read("diagnostics.csv")?, &path("diagnostics.csv"))?;
        let summary: Value = serde_json::from_str(&read("summary.json")?)
            .map_err(|e| VizError::Input(format!("{}: {e}", path("summary.json"))))?;
        let n_joints = (1..)
            .take_while(|k| series.cols.contains_key(&format!("q_{k}_rad")))
            .count();
        // Check the whole output contract once here, so that drawing code can index columns
        // without a missing one turning into a panic.
        let check = |table: &Table, file: &str, names: &mut dyn Iterator<Item = String>| {
            for name in names {
                if name != "phase" && !table.cols.contains_key(&name) {
                    return Err(VizError::Input(format!(
                        "{}: missing column '{name}' (not a Detumble run file?)",
                        dir.join(file).display()
                    )));
                }
            }
            Ok(())
        };
        check(
            &series,
            "timeseries.csv",
            &mut detumble_io::run::csv_header(n_joints).into_iter(),
        )?;
        check(
            &diag,
            "diagnostics.csv",
            &mut detumble_io::run::DIAG_FIXED.iter().map(|s| s.to_string()),
        )?;
        if series.rows < 2 {
            return Err(VizError::Input(format!(
                "{}: {} data rows; a picture needs at least 2",
                dir.join("timeseries.csv").display(),
                series.rows
            )));
        }
        Ok(Self {
            series,
            diag,
            summary,
            n_joints,
        })
    }

    /// Time column.
    pub fn t(&self) -> &[f64] {
        self.col("t_s")
    }

    /// A `timeseries.csv` column. [`Trace::read`] checked the whole contract, so a contract name
    /// is always there; any other name gives an empty slice.
    pub fn col(&self, name: &str) -> &[f64] {
        self.series.cols.get(name).map_or(&[], Vec::as_slice)
    }

    /// A `diagnostics.csv` column; the controller's telemetry columns (e.g. `gap_m`) exist only
    /// for controllers that report them: an empty slice otherwise.
    pub fn diag_col(&self, name: &str) -> &[f64] {
        self.diag.cols.get(name).map_or(&[], Vec::as_slice)
    }

    /// The three columns `{prefix}_{x,y,z}{suffix}` (e.g. `omega_t_w`, `_rad_s`).
    pub fn xyz(&self, prefix: &str, suffix: &str) -> [&[f64]; 3] {
        ["x", "y", "z"].map(|a| self.col(&format!("{prefix}_{a}{suffix}")))
    }

    /// Contact push per row, N: λ = -f_c · n (the logged force acts on the target and points
    /// into it, against the outward normal).
    pub fn push_n(&self) -> Vec<f64> {
        let f = self.xyz("f_c_w", "_n");
        let n = self.xyz("n_c_w", "");
        (0..self.series.rows)
            .map(|i| -(0..3).map(|k| f[k][i] * n[k][i]).sum::<f64>())
            .collect()
    }

    /// Where tip-error pictures end: shortly (5 % of the run) after FINISHED, because after it
    /// the tip backs away on purpose and its growing error would flatten the DETUMBLE part.
    /// `None` when the run never finished.
    pub fn error_window_end(&self) -> Option<f64> {
        let t = self.t();
        let (t0, t1) = (*t.first()?, *t.last()?);
        self.event("t_finished_s")
            .map(|tf| t1.min(tf + 0.05 * (t1 - t0)))
    }

    /// Target |ω| per row, rad/s.
    pub fn spin(&self) -> Vec<f64> {
        let w = self.xyz("omega_t_w", "_rad_s");
        (0..self.series.rows)
            .map(|i| (0..3).map(|k| w[k][i] * w[k][i]).sum::<f64>().sqrt())
            .collect()
    }

    /// Scenario and controller names for titles.
    pub fn label(&self) -> String {
        format!(
            "{} / {}",
            self.summary["scenario"].as_str().unwrap_or("scenario"),
            self.summary["controller"].as_str().unwrap_or("controller")
        )
    }

    /// A summary time (`t_touchdown_s`, `t_finished_s`).
    pub fn event(&self, key: &str) -> Option<f64> {
        self.summary[key].as_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_phase_and_reports_bad_rows() {
        let t = Table::parse("t_s,phase,x\n0,A,1.5\n0.1,B,-2\n", "x.csv").unwrap();
        assert_eq!(t.rows, 2);
        assert_eq!(t.phase, ["A", "B"]);
        assert_eq!(t.col("x").unwrap().len(), 2);
        assert!(t.col("y").is_err());
        let e = Table::parse("t_s,x\n0,zz\n", "x.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("zz"), "{e}");
    }
}
