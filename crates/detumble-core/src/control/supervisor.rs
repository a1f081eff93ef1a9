//! The phase machine and watchdogs of the target-frame controllers (method.md 4.9,
//! method-3d.md §3): the push cycle SELECT -> APPROACH -> DETUMBLE (the push) -> RELEASE ->
//! SELECT ..., ending FINISHED (the spin is below `finish_fraction` of the initial spin),
//! STALLED (spin is left and no point reaches `eta_min` for `max_wait_s`) or ABORT with a
//! reason (a refusal of a point that would spin the target up, tangential error, reach, a
//! near-singular J*, a torque or joint over its limit). A contact lost during a push goes back
//! to APPROACH.
//!
//! Owns the phase, the event times and the held joint angles; reads the thresholds. Knows
//! nothing of how commands are made.

use super::config::{SelectConfig, WatchdogConfig};
use super::{End, Phase};
use nalgebra::DVector;

/// When a push is over.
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
    /// A joint beyond its position limit.
    JointPosition {
        /// Joint index (1-based).
        joint: usize,
        /// Its position, rad or m.
        q: f64,
    },
    /// A joint beyond its velocity limit.
    JointVelocity {
        /// Joint index (1-based).
        joint: usize,
        /// Its rate.
        qd: f64,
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
            AbortReason::JointPosition { joint, q } => {
                write!(f, "joint {joint} at {q:.4} beyond its position limit")
            }
            AbortReason::JointVelocity { joint, qd } => {
                write!(f, "joint {joint} rate {qd:.4} beyond its velocity limit")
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

/// What ended a push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushEnd {
    /// The push goes on.
    Going,
    /// The job is done: FINISHED.
    Finished,
    /// Spin is left: RELEASE.
    Release,
}

/// The phase machine.
#[derive(Debug, Clone)]
pub struct Supervisor {
    phase: Phase,
    rule: FinishRule,
    finish_fraction: f64,
    wd: WatchdogConfig,
    sel: SelectConfig,
    touch_force: f64,
    sync_s: f64,
    /// |p_h - p_1| limit, m.
    reach_limit: f64,
    started: bool,
    t_phase: f64,
    touched: bool,
    t_touch: f64,
    /// Descend at once (after a contact lost mid-push).
    resume: bool,
    omega0: f64,
    lost_since: Option<f64>,
    eta_low_since: Option<f64>,
    pushes: usize,
    q_hold: DVector<f64>,
    /// The joints are already held (see [`Supervisor::hold_at`]): a stop keeps that hold.
    holding: bool,
    abort: Option<AbortReason>,
    /// The end to report on this sample.
    pending: Option<End>,
    /// Since when the spin has not fallen below [`PROGRESS`] of what it was then: (t, spin).
    progress: Option<(f64, f64)>,
    /// How long the spin must stay at or below the finish spin, s, and since when it has.
    finish_hold: f64,
    below_since: Option<f64>,
    /// The last sample a finish check saw, s, and the sampling period (a gap restarts the
    /// hold).
    below_seen: f64,
    period: f64,
}

/// A spin below this fraction of the reference counts as progress (see
/// [`Supervisor::progress_gate`]).
pub const PROGRESS: f64 = 0.9;

impl Supervisor {
    /// A supervisor for an arm of `n` joints whose reach is `reach_max` m; the job is done
    /// below `finish_fraction` of the initial spin.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        n: usize,
        rule: FinishRule,
        finish_fraction: f64,
        wd: WatchdogConfig,
        sel: SelectConfig,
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
            sel,
            touch_force,
            sync_s,
            started: false,
            t_phase: 0.0,
            touched: false,
            t_touch: 0.0,
            resume: false,
            omega0: 0.0,
            lost_since: None,
            eta_low_since: None,
            pushes: 0,
            q_hold: DVector::zeros(n),
            holding: false,
            abort: None,
            pending: None,
            progress: None,
            finish_hold: 0.0,
            below_since: None,
            below_seen: f64::NEG_INFINITY,
            period: 0.0,
        }
    }

    /// The spin must stay at or below the finish spin for `hold` s before FINISHED, on
    /// every sample of period `period` s.
    pub fn with_finish_hold(mut self, hold: f64, period: f64) -> Self {
        self.finish_hold = hold;
        self.period = period;
        self
    }

    /// Whether the spin counts as gone at `t`: at or below the finish spin (`strict`: below)
    /// on every sample for the finish hold (with no hold: this sample).
    pub(super) fn spin_gone(&mut self, spin: f64, t: f64, strict: bool) -> bool {
        let limit = self.finish_spin();
        // A sample no check saw (a phase without one) breaks the hold: it must be unbroken.
        let gap = t - self.below_seen > 1.5 * self.period;
        self.below_seen = t;
        if gap {
            self.below_since = None;
        }
        if !(if strict { spin < limit } else { spin <= limit }) {
            self.below_since = None;
            return false;
        }
        t - *self.below_since.get_or_insert(t) >= self.finish_hold
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Whether the controller has stopped (FINISHED, STALLED or ABORT).
    pub fn stopped(&self) -> bool {
        matches!(self.phase, Phase::Finished | Phase::Stalled | Phase::Abort)
    }

    /// Whether [`Supervisor::start`] was called.
    pub fn started(&self) -> bool {
        self.started
    }

    /// The first sample at time `t` with initial spin |ω_0|; `select` starts in SELECT (the
    /// controller chooses the first point) instead of APPROACH.
    pub fn start(&mut self, t: f64, omega0: f64, select: bool) {
        self.started = true;
        self.t_phase = t;
        self.omega0 = omega0;
        if select {
            self.phase = Phase::Select;
        }
    }

    /// Time of the first touch-down, if any.
    pub fn touchdown_time(&self) -> Option<f64> {
        self.touched.then_some(self.t_touch)
    }

    /// Pushes started so far.
    pub fn pushes(&self) -> usize {
        self.pushes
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

    /// The spin at or below which the job is done, rad/s.
    pub fn finish_spin(&self) -> f64 {
        self.finish_fraction * self.omega0
    }

    fn stop(
        &mut self,
        phase: Phase,
        q: &DVector<f64>,
        end: End,
        reason: Option<AbortReason>,
    ) -> bool {
        self.phase = phase;
        self.abort = reason;
        if !self.holding {
            self.q_hold.copy_from(q);
        }
        self.pending = Some(end);
        false
    }

    fn abort(&mut self, q: &DVector<f64>, reason: AbortReason) -> bool {
        self.stop(
            Phase::Abort,
            q,
            End::Aborted(reason.to_string()),
            Some(reason),
        )
    }

    /// FINISHED (returns false).
    pub fn finish(&mut self, q: &DVector<f64>) -> bool {
        self.stop(Phase::Finished, q, End::Finished, None)
    }

    /// STALLED with the spin left (returns false).
    pub fn stall(&mut self, q: &DVector<f64>, spin: f64, why: &str) -> bool {
        let ratio = if self.omega0 > 0.0 {
            spin / self.omega0
        } else {
            0.0
        };
        let msg = format!("{why}; {ratio:.3} of the initial spin is left");
        self.stop(Phase::Stalled, q, End::Stalled(msg), None)
    }

    /// APPROACH checks: refuses a point that would spin the target up (a fixed point, before
    /// the first touch-down: `refuse`), finishes if the spin is gone, and goes back to SELECT if
    /// the point stopped braking after a contact. Returns false when the approach is over.
    pub fn approach_gate(
        &mut self,
        spin: f64,
        spin_dot: f64,
        refuse: bool,
        t: f64,
        q: &DVector<f64>,
    ) -> bool {
        if refuse && !self.touched && spin > 0.0 && spin_dot >= 0.0 {
            return self.abort(q, AbortReason::WrongSide { spin_dot });
        }
        if self.spin_gone(spin, t, false) {
            return self.finish(q);
        }
        if self.touched && spin_dot >= 0.0 {
            self.select(t);
            return false;
        }
        true
    }

    /// Whether the approach descends now (after the synchronisation time, or at once after a
    /// contact lost mid-push).
    pub fn descend(&self, t: f64) -> bool {
        self.resume || t - self.t_phase >= self.sync_s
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
        if !self.resume {
            self.pushes += 1;
        }
        self.resume = false;
        self.lost_since = None;
        self.eta_low_since = None;
        true
    }

    /// DETUMBLE: does the push go on? Ends by the finish rule, or when the braking efficiency
    /// `eta` has stayed below `eta_min` for `hold_s`; then FINISHED if the spin is gone, else
    /// RELEASE.
    pub fn contact_gate(
        &mut self,
        spin: f64,
        spin_dot: f64,
        eta: f64,
        t: f64,
        q: &DVector<f64>,
    ) -> PushEnd {
        let gone = self.spin_gone(spin, t, self.rule == FinishRule::SpinBelow);
        let by_rule = match self.rule {
            FinishRule::SignChange => spin_dot >= 0.0,
            FinishRule::SpinBelow => gone || spin_dot >= 0.0,
            FinishRule::Never => false,
        };
        let by_eta = self.rule != FinishRule::Never && {
            if eta < self.sel.eta_min {
                let since = *self.eta_low_since.get_or_insert(t);
                t - since >= self.sel.hold_s
            } else {
                self.eta_low_since = None;
                false
            }
        };
        if !(by_rule || by_eta) {
            return PushEnd::Going;
        }
        if gone {
            self.finish(q);
            PushEnd::Finished
        } else {
            self.phase = Phase::Release;
            self.t_phase = t;
            PushEnd::Release
        }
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
                self.resume = true;
                restart = Watch::Restart(gap);
            }
        } else {
            self.lost_since = None;
        }
        if tangential > self.wd.max_tangential_m {
            self.abort(q, AbortReason::TangentialError { error: tangential });
            return Watch::Stopped;
        }
        restart
    }

    /// Time spent in the current phase (RELEASE, SELECT), s.
    pub fn in_phase(&self, t: f64) -> f64 {
        t - self.t_phase
    }

    /// Keeps the joints at `q` (a planar push that ends with spin left waits with the joints
    /// held, as the planar method stops).
    pub fn hold_at(&mut self, q: &DVector<f64>) {
        self.q_hold.copy_from(q);
        self.holding = true;
    }

    /// RELEASE or APPROACH -> SELECT.
    pub fn select(&mut self, t: f64) {
        self.phase = Phase::Select;
        self.t_phase = t;
    }

    /// SELECT -> APPROACH (a point was chosen; the transit and synchronisation start now).
    pub fn approach(&mut self, t: f64) {
        self.phase = Phase::Approach;
        self.t_phase = t;
        self.resume = false;
        self.holding = false;
    }

    /// SELECT checks: FINISHED if the spin is gone, STALLED after `max_wait_s` without a
    /// point. Returns false when the controller stopped.
    pub fn select_gate(&mut self, spin: f64, t: f64, q: &DVector<f64>) -> bool {
        if self.spin_gone(spin, t, false) {
            return self.finish(q);
        }
        if t - self.t_phase > self.sel.max_wait_s {
            let why = format!(
                "no reachable point brakes the spin with efficiency eta >= {} for {} s",
                self.sel.eta_min, self.sel.max_wait_s
            );
            return self.stall(q, spin, &why);
        }
        true
    }

    /// Progress watchdog of a push cycle that may go on forever (a chosen point that keeps
    /// recovering a little efficiency): STALLED when the spin has not fallen by 10 % for
    /// `max_wait_s`. Returns false when the controller stopped.
    pub fn progress_gate(&mut self, spin: f64, t: f64, q: &DVector<f64>) -> bool {
        let (t0, s0) = *self.progress.get_or_insert((t, spin));
        if spin < PROGRESS * s0 {
            self.progress = Some((t, spin));
            return true;
        }
        if t - t0 > self.sel.max_wait_s {
            let mut why = format!(
                "the spin fell by less than {:.0} % in {} s",
                (1.0 - PROGRESS) * 100.0,
                self.sel.max_wait_s
            );
            // Most often SELECT has been waiting all along: say for what.
            if self.phase == Phase::Select {
                why += &format!(
                    " (waiting since {:.1} s for a reachable point with eta >= {})",
                    self.t_phase, self.sel.eta_min
                );
            }
            return self.stall(q, spin, &why);
        }
        true
    }

    /// Reach watchdog. Returns false when the controller stopped.
    pub fn reach_gate(&mut self, reach: f64, q: &DVector<f64>) -> bool {
        if reach > self.reach_limit {
            let reason = AbortReason::Reach {
                distance: reach,
                limit: self.reach_limit,
            };
            return self.abort(q, reason);
        }
        true
    }

    /// Joint position and velocity watchdogs against each joint's `(lower, upper, velocity)`.
    /// Returns false when the controller stopped.
    pub fn joint_gate(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        limits: &[(f64, f64, f64)],
    ) -> bool {
        for (j, &(lo, hi, v)) in limits.iter().enumerate() {
            if q[j] < lo || q[j] > hi {
                return self.abort(
                    q,
                    AbortReason::JointPosition {
                        joint: j + 1,
                        q: q[j],
                    },
                );
            }
            if qd[j].abs() > v {
                return self.abort(
                    q,
                    AbortReason::JointVelocity {
                        joint: j + 1,
                        qd: qd[j],
                    },
                );
            }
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
            return self.abort(q, AbortReason::Singular { sigma_min });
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
            return self.abort(q, reason);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sup(rule: FinishRule) -> Supervisor {
        let mut s = Supervisor::new(
            3,
            rule,
            0.005,
            WatchdogConfig::default(),
            SelectConfig::default(),
            0.05,
            1.0,
            2.5,
        );
        s.start(0.0, 0.1, false);
        s
    }

    fn q() -> DVector<f64> {
        DVector::from_vec(vec![0.1, 0.2, 0.3])
    }

    /// With a finish hold, a spin that dips under the finish spin for less than the hold (a
    /// noisy reading) does not end the job; one that stays under it does, after the hold.
    #[test]
    fn a_finish_hold_ignores_a_dip_and_finishes_after_the_hold() {
        let mut s = sup(FinishRule::SpinBelow).with_finish_hold(0.2, 0.2);
        let (below, above) = (0.1 * 0.004, 0.1 * 0.006);
        assert!(
            s.select_gate(below, 1.0, &q()),
            "one sample under is not enough"
        );
        assert!(s.select_gate(above, 1.1, &q()));
        assert!(s.select_gate(below, 1.25, &q()));
        assert!(
            s.select_gate(below, 1.4, &q()),
            "0.15 s under: still waiting"
        );
        assert!(!s.select_gate(below, 1.5, &q()), "0.25 s under: FINISHED");
        assert_eq!(s.phase(), Phase::Finished);
        // A sample no check saw breaks the hold too.
        let mut s = sup(FinishRule::SpinBelow).with_finish_hold(0.2, 0.05);
        let at = |k: u32| f64::from(k) * 0.05;
        for k in 20..23 {
            assert!(
                s.select_gate(below, at(k), &q()),
                "under for {} s",
                at(k - 20)
            );
        }
        // Samples 23 and 24 unseen, then under again: 0.2 s from sample 25 on.
        for k in 25..29 {
            assert!(
                s.select_gate(below, at(k), &q()),
                "a gap: the hold starts again"
            );
        }
        let done = !s.select_gate(below, at(29), &q()) || !s.select_gate(below, at(30), &q());
        assert!(done, "0.2-0.25 s under after the gap: FINISHED");
        // No hold (the default): the first sample under finishes.
        let mut s = sup(FinishRule::SpinBelow);
        assert!(!s.select_gate(below, 1.0, &q()));
        assert_eq!(s.phase(), Phase::Finished);
    }

    #[test]
    fn refuses_a_point_that_spins_the_target_up() {
        let mut s = sup(FinishRule::SpinBelow);
        assert!(!s.approach_gate(0.1, 1e-3, true, 0.0, &q()));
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
        assert!(s.approach_gate(0.1, -0.03, true, 0.0, &q()));
        assert!(!s.descend(0.5) && s.descend(1.0));
        assert!(!s.touchdown(0.04, 1.2));
        assert!(s.touchdown(0.06, 1.3));
        assert_eq!(
            (s.phase(), s.touchdown_time()),
            (Phase::Detumble, Some(1.3))
        );
        assert_eq!(s.contact_gate(0.05, -0.01, 1.0, 1.4, &q()), PushEnd::Going);
        // λ = 0 with a gap: back to APPROACH only after lost_time_s, then descend at once.
        assert_eq!(s.contact_watch(0.0, 0.01, 0.0, 2.0, &q()), Watch::Keep);
        assert_eq!(
            s.contact_watch(0.0, 0.01, 0.0, 2.3, &q()),
            Watch::Restart(0.01)
        );
        assert_eq!(s.phase(), Phase::Approach);
        assert!(s.descend(2.3));
        assert!(s.touchdown(1.0, 2.4));
        assert_eq!(
            s.touchdown_time(),
            Some(1.3),
            "the first touch-down is kept"
        );
        assert_eq!(s.pushes(), 1, "a resumed contact is the same push");
        assert_eq!(s.contact_watch(1.0, 0.0, 0.03, 2.5, &q()), Watch::Stopped);
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::TangentialError { .. })
        ));
    }

    #[test]
    fn a_push_ends_finished_or_released_and_a_wait_ends_stalled() {
        // Schedule B: the spin below the threshold finishes.
        let mut b = sup(FinishRule::SpinBelow);
        b.touchdown(1.0, 0.0);
        assert_eq!(
            b.contact_gate(0.0004, -0.001, 1.0, 1.0, &q()),
            PushEnd::Finished
        );
        assert_eq!(b.take_end(), Some(End::Finished));
        // Sign change with spin left: RELEASE, then SELECT, then STALLED after max_wait_s.
        let mut a = sup(FinishRule::SignChange);
        a.touchdown(1.0, 0.0);
        assert_eq!(a.contact_gate(0.05, -0.001, 1.0, 1.0, &q()), PushEnd::Going);
        assert_eq!(a.contact_gate(0.05, 0.0, -1.0, 1.1, &q()), PushEnd::Release);
        assert_eq!(a.phase(), Phase::Release);
        a.select(1.6);
        assert!(a.select_gate(0.05, 5.0, &q()));
        assert!(!a.select_gate(0.05, 6.7, &q()));
        assert_eq!(a.phase(), Phase::Stalled);
        assert!(
            matches!(a.take_end(), Some(End::Stalled(r)) if r.contains("0.500 of the initial spin"))
        );
        // Low efficiency for hold_s ends a push too.
        let mut e = sup(FinishRule::SpinBelow);
        e.touchdown(1.0, 0.0);
        assert_eq!(e.contact_gate(0.05, -1e-4, 0.1, 1.0, &q()), PushEnd::Going);
        assert_eq!(
            e.contact_gate(0.05, -1e-4, 0.1, 1.25, &q()),
            PushEnd::Release
        );
        let mut never = sup(FinishRule::Never);
        never.touchdown(1.0, 0.0);
        assert_eq!(
            never.contact_gate(0.0, 1.0, -1.0, 9.0, &q()),
            PushEnd::Going
        );
    }

    #[test]
    fn solve_and_joint_watchdogs() {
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
        let inf = f64::INFINITY;
        let lim = [(-1.0, 1.0, inf), (-inf, 0.15, inf), (-inf, inf, inf)];
        let mut s = sup(FinishRule::SignChange);
        assert!(!s.joint_gate(&q(), &q(), &lim));
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::JointPosition { joint: 2, .. })
        ));
        let mut s = sup(FinishRule::SignChange);
        let lim = [(-inf, inf, 0.15); 3];
        assert!(!s.joint_gate(&q(), &q(), &lim));
        assert!(matches!(
            s.abort_reason(),
            Some(AbortReason::JointVelocity { joint: 2, .. })
        ));
    }
}
