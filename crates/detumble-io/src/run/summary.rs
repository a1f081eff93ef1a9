//! `summary.json` of a run: the fields of the output contract, the impedance derivation, and
//! the measured acceptance checks (method.md section 7) under `checks`.

use super::checks::{Monitor, impulse_relations};
use crate::scenario::Scenario;
use detumble_core::control::{Controller, Phase, PushSchedule};
use detumble_core::sim::WorldState;
use nalgebra::Vector3;
use serde_json::{Value, json};

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn impedance_json(ctrl: &dyn Controller, sc: &Scenario) -> Value {
    let Some(d) = ctrl.impedance() else {
        return Value::Null;
    };
    let i = d.impedance;
    let mut v = json!({
        "M_d": i.mass,
        "D_d": i.damping,
        "K_d": i.stiffness,
        "zeta_contact": d.zeta_contact,
        "zeta_free": d.zeta_free,
        "omega_contact_rad_s": d.omega_contact,
        "contact_stiffness_n_m": d.contact_stiffness,
        "contact_damping_n_s_m": d.contact_damping,
    });
    if let (Some(e), Some(model)) = (d.restitution, d.restitution_model) {
        v["derived_from"] = json!({
            "restitution": e,
            "free_damping_ratio": d.zeta_free,
            "restitution_model": model,
            "formula": "zeta_c from e (formula: -ln e / sqrt(pi^2 + ln^2 e); clamped: 1-DOF push-only impact); K_d = k_c / ((zeta_f/zeta_c)^2 - 1); D_d = 2 zeta_c sqrt((K_d + k_c) M_d) - c_c (method.md 4.8)",
        });
    }
    if let Some(cfg) = &sc.controller.hybrid {
        v["push"] = match cfg.push {
            PushSchedule::Constant { force } => json!({ "schedule": "constant", "F_0_n": force }),
            PushSchedule::Saturated { f_max, t_d } => {
                let tu = cfg.contact_point_t.cross(&(-cfg.normal_t));
                let inv = cfg.target_inertia_t.try_inverse().unwrap_or_default();
                json!({ "schedule": "saturated", "F_max_n": f_max, "T_d_s": t_d,
                        "k_omega_n_s_m": 1.0 / (t_d * tu.dot(&(inv * tu))) })
            }
        };
        v["z_ref_per_newton_m"] = json!(-(1.0 / i.stiffness + 1.0 / d.contact_stiffness));
    }
    v
}

/// The summary of a finished (or stopped) run.
pub fn build(
    sc: &Scenario,
    ctrl: &dyn Controller,
    mon: &Monitor,
    s: &WorldState,
    wall: f64,
    sim_error: Option<String>,
) -> Value {
    let o0 = mon.initial();
    let omega0 = mon.omega0;
    let w0 = omega0.norm();
    let p_scale = o0.p_w.norm().max(s.acc.impulse).max(1e-300);
    let l_scale = o0.l_w.norm().max(1e-300);
    let e_scale = o0.kinetic_energy.max(mon.max_wact).max(1e-300);
    let abort = ctrl.abort_reason().map(|r| r.to_string());
    let (outcome, reason) = match (&sim_error, &abort, mon.finished) {
        (Some(e), _, _) => ("aborted", Some(format!("simulation stopped: {e}"))),
        (None, Some(r), _) => ("aborted", Some(r.clone())),
        (None, None, Some(_)) if ctrl.phase() == Phase::Finished => ("finished", None),
        _ => ("timeout", None),
    };
    let ratio = |x: f64| if w0 > 0.0 { json!(x / w0) } else { Value::Null };
    let ir = impulse_relations(
        &sc.initial,
        s,
        sc.model.target.body.base.mass,
        &sc.model.target.body.base.inertia,
        mon.tau_u_t(),
    );
    let opt = |x: Option<f64>| x.map_or(Value::Null, |v| json!(v));
    json!({
        "scenario": sc.name,
        "controller": ctrl.name(),
        "outcome": outcome,
        "abort_reason": reason,
        "t_touchdown_s": mon.touchdown,
        "t_finished_s": mon.finished,
        "t_end_s": s.t,
        "omega0_t_w_rad_s": v3(&omega0),
        "omega_final_t_w_rad_s": v3(&s.target.omega_b_w),
        "spin_ratio": ratio(s.target.omega_b_w.norm()),
        "peak_contact_force_n": mon.peak,
        "contact_impulse_n_s": s.acc.impulse,
        "contact_losses": mon.losses,
        "max_tangential_error_m": opt(mon.max_y),
        "max_orientation_error_rad": opt(mon.max_eo),
        "momentum_drift": { "P_rel": mon.dp / p_scale, "L_rel": mon.dl / l_scale },
        "energy_balance_rel": mon.de / e_scale,
        "impedance": impedance_json(ctrl, sc),
        "checks": {
            "tracking_errors_over": if ctrl.impedance().is_some() { "DETUMBLE" } else { "contact" },
            "min_contact_force_n": if mon.min_lambda.is_finite() { json!(mon.min_lambda) } else { Value::Null },
            "max_target_force_along_normal_n": if mon.max_pull.is_finite() { json!(mon.max_pull) } else { Value::Null },
            "steps_with_force_but_no_penetration": mon.force_without_contact,
            "peak_contact_force_detumble_n": mon.peak_detumble,
            "longest_contact_gap_s": mon.longest_gap,
            "spin_ratio_at_finished": mon.spin_at_finish.map(|x| x / w0),
            "max_spin_ratio_after_finished": mon.max_spin_after_finish.map(|x| x / w0),
            "time_to_finished_s": match (mon.touchdown, mon.finished) { (Some(a), Some(b)) => json!(b - a), _ => Value::Null },
            "target_rot_energy_max_rise_j": mon.ke_rot_max_rise,
            "max_reach_m": opt(mon.max_reach),
            "min_sigma_jstar": opt(mon.min_sigma),
            "impulse_angular_rel": ir.angular_rel,
            "impulse_linear_rel": ir.linear_rel,
            "impulse_nominal_lever_rel": opt(ir.nominal_rel),
        },
        "contact": sc.contact_note,
        "dt_s": sc.dt,
        "wall_time_s": wall,
        "real_time_factor": if wall > 0.0 { json!(s.t / wall) } else { Value::Null },
        "detumble_version": env!("CARGO_PKG_VERSION"),
    })
}
