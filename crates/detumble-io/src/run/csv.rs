//! The CSV files of a run: `timeseries.csv` (the documented column contract) and
//! `diagnostics.csv` (work and impulse integrals, target-frame controllers' telemetry). Rows are formatted with `ryu` into a reused
//! buffer: `write!` per value was half the run time.

use detumble_core::control::{Phase, Telemetry};
use detumble_core::sim::{Observation, WorldState};
use nalgebra::DVector;
use std::io::Write;

/// CSV header for a chaser with `n` joints (the documented column contract, in order).
pub fn csv_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = vec!["t_s".into(), "phase".into()];
    let xyz = |p: &str, u: &str| ["x", "y", "z"].map(|a| format!("{p}_{a}{u}"));
    h.extend(xyz("r_b_w", "_m"));
    h.extend(["w", "x", "y", "z"].map(|a| format!("quat_b_w_{a}")));
    h.extend(xyz("v_b_w", "_m_s"));
    h.extend(xyz("omega_b_w", "_rad_s"));
    h.extend((1..=n).map(|k| format!("q_{k}_rad")));
    h.extend((1..=n).map(|k| format!("qd_{k}_rad_s")));
    h.extend((1..=n).map(|k| format!("tau_{k}_nm")));
    h.extend(xyz("p_e_w", "_m"));
    h.extend(xyz("r_t_w", "_m"));
    h.extend(["w", "x", "y", "z"].map(|a| format!("quat_t_w_{a}")));
    h.extend(xyz("v_t_w", "_m_s"));
    h.extend(xyz("omega_t_w", "_rad_s"));
    h.push("gap_m".into());
    h.extend(xyz("f_c_w", "_n"));
    h.extend(xyz("p_c_w", "_m"));
    h.extend(["x", "y", "z"].map(|a| format!("n_c_w_{a}")));
    h.extend(xyz("P_w", "_n_s"));
    h.extend(xyz("L_w", "_n_m_s"));
    h.push("T_j".into());
    h
}

/// Header of `diagnostics.csv`: the work and impulse integrals (RK4 states) and, for
/// target-frame controllers, their telemetry at the sample (empty otherwise).
pub const DIAG_HEADER: &str = "t_s,phase,w_act_j,w_contact_j,impulse_n_s,gap_m,z_cmd_m,tangential_error_m,orientation_error_rad,f_ref_n,lambda_n,spin_dot_rad_m_s,sigma_min,reach_m";

/// A reused row formatter.
#[derive(Debug, Default)]
pub struct RowWriter {
    line: String,
    vals: Vec<f64>,
}

impl RowWriter {
    fn emit(&mut self, out: &mut impl Write, t: f64, phase: Phase) -> std::io::Result<()> {
        let mut fmt = ryu::Buffer::new();
        self.line.clear();
        self.line.push_str(fmt.format(t));
        self.line.push(',');
        self.line.push_str(phase.label());
        for x in self.vals.iter() {
            self.line.push(',');
            // Negative zero and non-finite values print as the CSV readers expect.
            let x = *x + 0.0;
            if x.is_finite() {
                self.line.push_str(fmt.format_finite(x))
            } else if x.is_nan() {
                // Not applicable: an empty field.
            } else {
                self.line.push_str(if x > 0.0 { "inf" } else { "-inf" })
            }
        }
        self.line.push('\n');
        out.write_all(self.line.as_bytes())
    }

    /// One `timeseries.csv` row.
    pub fn state_row(
        &mut self,
        out: &mut impl Write,
        phase: Phase,
        s: &WorldState,
        tau: &DVector<f64>,
        o: &Observation,
    ) -> std::io::Result<()> {
        let v = &mut self.vals;
        v.clear();
        let c = &s.chaser;
        v.extend(c.r_b_w.iter());
        v.extend([c.quat_b_w.w, c.quat_b_w.i, c.quat_b_w.j, c.quat_b_w.k]);
        v.extend(
            c.v_b_w
                .iter()
                .chain(c.omega_b_w.iter())
                .chain(c.q.iter())
                .chain(c.qd.iter())
                .chain(tau.iter()),
        );
        v.extend(o.tip_pos_w.iter());
        let t = &s.target;
        v.extend(t.r_b_w.iter());
        v.extend([t.quat_b_w.w, t.quat_b_w.i, t.quat_b_w.j, t.quat_b_w.k]);
        v.extend(t.v_b_w.iter().chain(t.omega_b_w.iter()));
        v.push(-o.contact.prox.depth);
        v.extend((-o.contact.force_on_tip_w).iter());
        v.extend(
            o.contact
                .prox
                .point_w
                .iter()
                .chain(o.contact.prox.normal_w.iter()),
        );
        v.extend(o.p_w.iter().chain(o.l_w.iter()));
        v.push(o.kinetic_energy);
        self.emit(out, s.t, phase)
    }

    /// One `diagnostics.csv` row.
    pub fn diag_row(
        &mut self,
        out: &mut impl Write,
        s: &WorldState,
        phase: Phase,
        m: Option<&Telemetry>,
    ) -> std::io::Result<()> {
        self.vals.clear();
        self.vals
            .extend([s.acc.w_act, s.acc.w_contact, s.acc.impulse]);
        match m {
            Some(m) => self.vals.extend([
                m.gap,
                m.z_cmd,
                m.tangential_error,
                m.orientation_error,
                m.f_ref,
                m.lambda,
                m.spin_dot,
                m.sigma_min,
                m.reach,
            ]),
            None => self.vals.extend([f64::NAN; 9]),
        }
        self.emit(out, s.t, phase)
    }
}
