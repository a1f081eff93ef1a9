//! The `[contact]` section of a scenario: the normal law (Kelvin–Voigt with damping given or
//! derived from a restitution coefficient, or Hunt–Crossley) and the reduced mass that
//! derivation uses.

use crate::error::LoadError;
use detumble_core::algo::forward;
use detumble_core::contact::{ContactLaw, damping_for_restitution, detect};
use detumble_core::target::TargetModel;
use detumble_core::{ChaserData, ChaserLoads, ChaserModel, ChaserState};
use nalgebra::{Matrix3, Vector3, Vector6};
use serde::Deserialize;

#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub(super) enum LawKind {
    KelvinVoigt,
    HuntCrossley,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ContactSec {
    pub(super) law: LawKind,
    pub(super) stiffness_n_m: f64,
    pub(super) damping_n_s_m: Option<f64>,
    restitution: Option<f64>,
    hunt_crossley_damping_s_m: Option<f64>,
    exponent: Option<f64>,
    #[serde(default)]
    pub(super) friction_mu: f64,
    pub(super) slip_velocity_m_s: Option<f64>,
}

/// The normal law of `c` and a note on how its damping was obtained (for the summary).
pub(super) fn build_law(
    c: &ContactSec,
    chaser: &ChaserModel,
    chaser_state: &ChaserState,
    target: &TargetModel,
    target_state: &ChaserState,
    tip_radius: f64,
    err: &dyn Fn(&str, String) -> LoadError,
) -> Result<(ContactLaw, serde_json::Value), LoadError> {
    let m_eff = effective_mass(chaser, chaser_state, target, target_state, tip_radius);
    let (law, contact_note) = match c.law {
        LawKind::KelvinVoigt => {
            let (damping, note) = match (c.damping_n_s_m, c.restitution) {
                (Some(d), None) if d >= 0.0 => (d, serde_json::json!({ "damping_n_s_m": d })),
                (None, Some(e)) if e > 0.0 && e <= 1.0 => {
                    let d = damping_for_restitution(e, c.stiffness_n_m, m_eff);
                    (
                        d,
                        serde_json::json!({ "damping_n_s_m": d, "from_restitution": e, "effective_mass_kg": m_eff,
                        "formula": "zeta = -ln e / sqrt(pi^2 + ln^2 e), c = 2 zeta sqrt(k m*) (no-clamp formula, method.md 3.3)" }),
                    )
                }
                (Some(_), Some(_)) => {
                    return Err(err(
                        "contact",
                        "give damping_n_s_m or restitution, not both".into(),
                    ));
                }
                (Some(_), None) => return Err(err("contact.damping_n_s_m", "must be >= 0".into())),
                (None, Some(_)) => {
                    return Err(err("contact.restitution", "must be in (0, 1]".into()));
                }
                (None, None) => {
                    return Err(err(
                        "contact",
                        "kelvin_voigt needs damping_n_s_m or restitution".into(),
                    ));
                }
            };
            (
                ContactLaw::KelvinVoigt {
                    stiffness: c.stiffness_n_m,
                    damping,
                },
                note,
            )
        }
        LawKind::HuntCrossley => {
            let damping = c.hunt_crossley_damping_s_m.unwrap_or(0.0);
            let exponent = c.exponent.unwrap_or(1.5);
            let exponent_ok = (exponent - 1.0).abs() < 1e-12 || (exponent - 1.5).abs() < 1e-12;
            if !(damping >= 0.0 && exponent_ok) {
                return Err(err(
                    "contact",
                    "hunt_crossley needs hunt_crossley_damping_s_m >= 0 and exponent 1 or 1.5"
                        .into(),
                ));
            }
            (
                ContactLaw::HuntCrossley {
                    stiffness: c.stiffness_n_m,
                    damping,
                    exponent,
                },
                serde_json::json!({ "hunt_crossley_damping_s_m": damping, "exponent": exponent }),
            )
        }
    };
    Ok((law, contact_note))
}

/// Reduced mass along the initial contact normal: target `1/m + (r×n)ᵀ I⁻¹ (r×n)` and the limp
/// chaser tip `n · (J H⁻¹ Jᵀ n)` (from one forward-dynamics solve with a unit tip force at rest).
fn effective_mass(
    chaser: &ChaserModel,
    cs: &ChaserState,
    target: &TargetModel,
    ts: &ChaserState,
    r: f64,
) -> f64 {
    let mut d = ChaserData::new(chaser);
    let mut rest = cs.clone();
    rest.v_b_w = Vector3::zeros();
    rest.omega_b_w = Vector3::zeros();
    rest.qd.fill(0.0);
    forward::evaluate(chaser, &mut d, &rest);
    let a_t = *ts.quat_b_w.to_rotation_matrix().matrix();
    let prox = detect(&target.geometry, &ts.r_b_w, &a_t, &d.tip_pos_w, r);
    let n = prox.normal_w;
    let mut loads = ChaserLoads::zeros(chaser);
    loads.f_h_w = Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0);
    let tip_inv = match forward::solve_accelerations(chaser, &mut d, &loads) {
        Ok(()) => {
            let acc = &d.j_tip * &d.udot;
            Vector3::new(acc[0], acc[1], acc[2]).dot(&n)
        }
        Err(_) => 0.0,
    };
    let i_w = a_t * target.body.base.inertia * a_t.transpose();
    let rn = (prox.point_w - ts.r_b_w).cross(&n);
    let target_inv = 1.0 / target.body.base.mass
        + rn.dot(&(i_w.try_inverse().unwrap_or_else(Matrix3::zeros) * rn));
    1.0 / (tip_inv + target_inv)
}
