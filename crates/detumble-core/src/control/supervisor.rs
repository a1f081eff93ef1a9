//! The phase machine and watchdogs of the target-frame controllers (method.md 4.9):
//! APPROACH -> DETUMBLE -> FINISHED, or ABORT with a reason (a refusal of a point that would
//! spin the target up, tangential error, reach, a near-singular J*, a torque over its limit),
//! and back to APPROACH when the contact is lost. After FINISHED or ABORT the joints are held
//! where they were.
//!
//! Owns the phase, the event times and the held joint angles; reads the watchdog thresholds.
//! Knows nothing of how the commands are made.

use super::config::WatchdogConfig;
use super::{End, Phase};
use nalgebra::DVector;

/// When the push is over (DETUMBLE -> FINISHED).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FinishRule {
    /// On the sign change `ω_t·τ_u ≥ 0` (push schedule A; the stiff baseline).
    SignChange,
    /// On the sign change, or once `|ω_t| < finish_fraction |ω_0|` (push schedule B).
    SpinBelow,
    /// Never (the inertial baseline knows nothing of the spin).
    Never,
}

/// Why a target-frame controller stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum AbortReason {
    /// The push at the chosen point would spin the target up (`ω_t·τ_u ≥ 0`).
    WrongSide {
        /// `ω_t·τ_u`, rad/s m.
        spin_dot: f64,
    },
    /// Tangential error beyond the limit.
    TangentialError {
        /// |y|, m.
        error: f64,
    },
    /// Tip beyond the allowed fraction of the arm's reach.
    Reach {
        /// |p_h - p_1|, m.
        distance: f64,
        /// Limit, m.
        limit: f64,
    },
    /// J* near singular.
    Singular {
        /// σ_min of the task rows.
        sigma_min: f64,
    },
    /// A joint torque beyond its limit.
    TorqueSaturation {
        /// Joint index (1-based).
        joint: usize,
        /// Torque asked for.
        torque: f64,
    },
}

impl std::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            AbortReason::WrongSide { spin_dot } => write!(
                f,
                "refused: pushing at the contact point would spin the target up \
                 (omega_t . tau_u = {spin_dot:.3e} >= 0); put the point on the face's advancing side"
            ),
            AbortReason::TangentialError { error } => {
                write!(f, "tangential error {:.1} mm over the limit", error * 1e3)
            }
            AbortReason::Reach { distance, limit } => {
                write!(
                    f,
                    "out of reach: |p_h - p_1| = {distance:.3} m > {limit:.3} m"
                )
            }
            AbortReason::Singular { sigma_min } => {
                write!(
                    f,
                    "generalized Jacobian near singular (sigma_min = {sigma_min:.2e})"
                )
            }
            AbortReason::TorqueSaturation { joint, torque } => {
                write!(f, "joint {joint} torque {torque:.1} over its limit")
            }
        }
    }
}

/// What the DETUMBLE watchdogs decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Watch {
    /// Go on.
    Keep,
    /// Contact lost: restart the approach from this gap, m.
    Restart(f64),
    /// Aborted.
    Stopped,
}

/// The phase machine.
#[derive(Debug, Clone)]
pub struct Supervisor {
    phase: Phase,
    rule: FinishRule,
    finish_fraction: f64,
    wd: WatchdogConfig,
    touch_force: f64,
    sync_s: f64,
    /// |p_h - p_1| limit, m.
    reach_limit: f64,
    started: bool,
    t_phase: f64,
    touched: bool,
    t_touch: f64,
    omega0: f64,
    lost_since: Option<f64>,
    q_hold: DVector<f64>,
    abort: Option<AbortReason>,
    /// The end to report on this sample.
    pending: Option<End>,
}

impl Supervisor {
    /// A supervisor for an arm of `n` joints whose reach is `reach_max` m; the job is done
    /// below `finish_fraction` of the initial spin.
    pub fn new(
        n: usize,
        rule: FinishRule,
        finish_fraction: f64,
        wd: WatchdogConfig,
        touch_force: f64,
        sync_s: f64,
        reach_max: f64,
    ) -> Self {
        Self {
            phase: Phase::Approach,
            rule,
            finish_fraction,
            reach_limit: wd.reach_fraction * reach_max,
            wd,
            touch_force,
            sync_s,
            started: false,
            t_phase: 0.0,
            touched: false,
            t_touch: 0.0,
            omega0: 0.0,
            lost_since: None,
            q_hold: DVector::zeros(n),
            abort: None,
            pending: None,
        }
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Whether [`Supervisor::start`] was called.
    pub fn started(&self) -> bool {
        self.started
    }

    /// The first sample: time `t` and the initial spin |ω_0|.
    pub fn start(&mut self, t: f64, omega0: f64) {
        self.started = true;
        self.t_phase = t;
        self.omega0 = omega0;
    }

    /// Time of the first touch-down, if any.
    pub fn touchdown_time(&self) -> Option<f64> {
        self.touched.then_some(self.t_touch)
    }

    /// Why the controller aborted, if it did.
    pub fn abort_reason(&self) -> Option<AbortReason> {
        self.abort
    }

    /// Joint angles to hold after a stop.
    pub fn q_hold(&self) -> &DVector<f64> {
        &self.q_hold
    }

    /// The end event of this sample (taken once).
    pub fn take_end(&mut self) -> Option<End> {
        self.pending.take()
    }

    fn stop(&mut self, phase: Phase, q: &DVector<f64>, reason: Option<AbortReason>) -> bool {
        self.phase = phase;
        self.abort = reason;
        self.q_hold.copy_from(q);
        self.pending = Some(match reason {
            Some(r) => End::Aborted(r.to_string()),
            None => End::Finished,
        });
        false
    }

    /// APPROACH checks: refuses a point that would spin the target up (before the first
    /// touch-down), finishes if the spin is already gone or the sign changed after a contact.
    /// Returns false when the controller stopped.
    pub fn approach_gate(&mut self, spin: f64, spin_dot: f64, q: &DVector<f64>) -> bool {
        if !self.touched && spin > 0.0 && spin_dot >= 0.0 {
            return self.stop(Phase::Abort, q, Some(AbortReason::WrongSide { spin_dot }));
        }
        if spin <= self.finish_fraction * self.omega0 || (self.touched && spin_dot >= 0.0) {
            return self.stop(Phase::Finished, q, None);
        }
        true
    }

    /// Whether the approach descends now (after the synchronisation time, or after a contact).
    pub fn descend(&self, t: f64) -> bool {
        self.touched || t - self.t_phase >= self.sync_s
    }

    /// APPROACH -> DETUMBLE once the measured push exceeds the touch-down threshold. Returns
    /// true on the transition.
    pub fn touchdown(&mut self, lambda: f64, t: f64) -> bool {
        if lambda <= self.touch_force {
            return false;
        }
        self.phase = Phase::Detumble;
        if !self.touched {
            self.touched = true;
            self.t_touch = t;
        }
        self.lost_since = None;
        true
    }

    /// DETUMBLE -> FINISHED by the finish rule. Returns false when the controller stopped.
    pub fn contact_gate(&mut self, spin: f64, spin_dot: f64, q: &DVector<f64>) -> bool {
        let done = match self.rule {
            FinishRule::SignChange => spin_dot >= 0.0,
            FinishRule::SpinBelow => spin < self.finish_fraction * self.omega0 || spin_dot >= 0.0,
            FinishRule::Never => false,
        };
        if done {
            return self.stop(Phase::Finished, q, None);
        }
        true
    }

    /// DETUMBLE watchdogs of a law that tracks the point: a contact lost for longer than
    /// `lost_time_s` sends the controller back to APPROACH ([`Watch::Restart`] at the measured
    /// gap); a tangential error over the limit aborts ([`Watch::Stopped`]).
    pub fn contact_watch(
        &mut self,
        lambda: f64,
        gap: f64,
        tangential: f64,
        t: f64,
        q: &DVector<f64>,
    ) -> Watch {
        let mut restart = Watch::Keep;
        if lambda <= 0.0 && gap > self.wd.lost_gap_m {
            let since = *self.lost_since.get_or_insert(t);
            if t - since > self.wd.lost_time_s {
                self.phase = Phase::Approach;
                restart = Watch::Restart(gap);
            }
        } else {
            self.lost_since = None;
        }
        if tangential > self.wd.max_tangential_m {
            self.stop(
                Phase::Abort,
                q,
                Some(AbortReason::TangentialError { error: tangential }),
            );
            return Watch::Stopped;
        }
        restart
    }

    /// Reach watchdog. Returns false when the controller stopped.
    pub fn reach_gate(&mut self, reach: f64, q: &DVector<f64>) -> bool {
        if reach > self.reach_limit {
            let reason = AbortReason::Reach {
                distance: reach,
                limit: self.reach_limit,
            };
            return self.stop(Phase::Abort, q, Some(reason));
        }
        true
    }

    /// Watchdogs on the solve: a singular task Gram matrix, σ_min(J*) under its threshold, a
    /// torque over its limit or not finite. Returns false when the controller stopped.
    pub fn solve_gate(
        &mut self,
        solved: bool,
        sigma_min: f64,
        tau: &DVector<f64>,
        q: &DVector<f64>,
    ) -> bool {
        if !solved || sigma_min < self.wd.sigma_min {
            return self.stop(Phase::Abort, q, Some(AbortReason::Singular { sigma_min }));
        }
        if let Some((j, t)) = tau
            .iter()
            .enumerate()
            .find(|(_, t)| t.abs() > self.wd.tau_max || !t.is_finite())
        {
            let reason = AbortReason::TorqueSaturation {
                joint: j + 1,
                torque: *t,
            };
            return self.stop(Phase::Abort, q, Some(reason));
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sup(rule: FinishRule) -> Supervisor {
        let mut s = Supervisor::new(3, rule, 0.005, WatchdogConfig::default(), 0.05, 1.0, 2.5);
        s.start(0.0, 0.1);
        s
    }

    fn q() -> DVector<f64> {
        DVector::from_vec(vec![0.1, 0.2, 0.3])
    }

    #[test]
    fn refuses_a_point_that_spins_the_target_up() {
        let mut s = sup(FinishRule::SpinBelow);
        assert!(!s.approach_gate(0.1, 1e-3, &q()));
        assert_eq!(s.phase(), Phase::Abort);
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::WrongSide { .. })
        ));
        assert!(matches!(s.take_end(), Some(End::Aborted(r)) if r.contains("refused")));
        assert!(s.take_end().is_none(), "an end is reported once");
        assert_eq!(s.q_hold(), &q());
    }

    #[test]
    fn phases_follow_touchdown_finish_and_lost_contact() {
        let mut s = sup(FinishRule::SpinBelow);
        assert!(s.approach_gate(0.1, -0.03, &q()));
        assert!(!s.descend(0.5) && s.descend(1.0));
        assert!(!s.touchdown(0.04, 1.2));
        assert!(s.touchdown(0.06, 1.3));
        assert_eq!(
            (s.phase(), s.touchdown_time()),
            (Phase::Detumble, Some(1.3))
        );
        assert!(s.contact_gate(0.05, -0.01, &q()));
        // λ = 0 with a gap: back to APPROACH only after lost_time_s.
        assert_eq!(s.contact_watch(0.0, 0.01, 0.0, 2.0, &q()), Watch::Keep);
        assert_eq!(
            s.contact_watch(0.0, 0.01, 0.0, 2.3, &q()),
            Watch::Restart(0.01)
        );
        assert_eq!(s.phase(), Phase::Approach);
        assert!(s.touchdown(1.0, 2.4));
        assert_eq!(
            s.touchdown_time(),
            Some(1.3),
            "the first touch-down is kept"
        );
        assert_eq!(s.contact_watch(1.0, 0.0, 0.03, 2.5, &q()), Watch::Stopped);
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::TangentialError { .. })
        ));
    }

    #[test]
    fn finish_rules_and_solve_watchdogs() {
        let mut b = sup(FinishRule::SpinBelow);
        assert!(!b.contact_gate(0.0004, -0.001, &q()));
        assert_eq!(b.take_end(), Some(End::Finished));
        let mut a = sup(FinishRule::SignChange);
        assert!(a.contact_gate(0.0004, -0.001, &q()));
        assert!(!a.contact_gate(0.0004, 0.0, &q()));
        let mut never = sup(FinishRule::Never);
        assert!(never.contact_gate(0.0, 1.0, &q()));
        let mut s = sup(FinishRule::SignChange);
        assert!(s.solve_gate(true, 0.3, &q(), &q()));
        assert!(!s.solve_gate(true, 1e-4, &q(), &q()));
        let mut s = sup(FinishRule::SignChange);
        let tau = DVector::from_vec(vec![1.0, 600.0, 0.0]);
        assert!(!s.solve_gate(true, 0.3, &tau, &q()));
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::TorqueSaturation { joint: 2, .. })
        ));
        let mut s = sup(FinishRule::SignChange);
        assert!(!s.reach_gate(2.4, &q()));
    }
}
