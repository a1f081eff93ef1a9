//! The two-body world: chaser + tumbling target + tip contact, integrated by classical RK4 at a
//! fixed step. Owns the coupled derivative (contact re-evaluated at every stage, joint torques
//! held), the energy/momentum bookkeeping integrated alongside the state, and the per-step
//! observation used for logging. Must not know about files or controllers' internals: the
//! caller samples a [`crate::control::Controller`] once per control period and passes the held
//! torque to [`step`].

mod world;

pub use world::{
    Accumulators, ContactSample, Observation, StepError, WorldData, WorldModel, WorldState,
    observe, step, step_observed,
};
