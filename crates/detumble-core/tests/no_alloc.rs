//! The step loop allocates nothing: a counting global allocator sees zero allocations over 1000
//! RK4 steps (allocation-counter's global allocator) (4 forward-dynamics evaluations each) plus J*/H*/c* after warm-up.

mod common;

use detumble_core::algo::{forward, generalized, momentum};
use detumble_core::integrate::{ChaserRk4, rk4_step};
use detumble_core::{ChaserData, ChaserLoads};
use nalgebra::{DVector, Vector6};
#[test]
fn no_alloc_in_step_loop() {
    let model = common::chain3d(7, &[3], 12);
    let mut d = ChaserData::new(&model);
    let mut ws = ChaserRk4::new(&model);
    let mut s = common::random_state(&model, 1, false);
    let mut loads = ChaserLoads::zeros(&model);
    loads.tau = DVector::from_element(7, 0.5);
    loads.f_h_w = Vector6::new(1.0, 0.0, -1.0, 0.1, 0.0, 0.0);
    for _ in 0..10 {
        rk4_step(&model, &mut d, &mut ws, &mut s, &loads, 1e-3).unwrap();
    }
    let mut acc = 0.0;
    let info = allocation_counter::measure(|| {
        for _ in 0..1000 {
            rk4_step(&model, &mut d, &mut ws, &mut s, &loads, 1e-3).unwrap();
            forward::evaluate(&model, &mut d, &s);
            generalized::generalized(&model, &mut d, &s);
            acc += momentum::momentum_energy(&model, &d).kinetic_energy;
        }
    });
    assert!(acc.is_finite());
    assert_eq!(info.count_total, 0, "allocations in the step loop");
    // The counter works: a Vec allocates.
    let probe = allocation_counter::measure(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert!(probe.count_total >= 1);
}

/// The world loop with the hybrid controller (update, observe, step) allocates nothing, through
/// approach, touch-down and detumbling (the planar scenario, 6 s).
#[test]
fn no_alloc_in_world_loop_with_hybrid_controller() {
    use detumble_core::control::tuning::ImpedanceDerivation;
    use detumble_core::control::{Controller, HybridConfig, HybridController, Measurement, Phase};
    use detumble_core::sim::{self, WorldData};
    use nalgebra::{Matrix3, Vector3};
    let (model, mut s) = common::planar_world(20.0, 0.0, 5.0);
    let imp = ImpedanceDerivation::from_restitution(5.0, 0.1, 3.0, 1e4, 20.0, false).unwrap();
    let cfg = HybridConfig::section6(
        Vector3::new(-0.5, 0.3, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
        imp,
        150.0,
        Matrix3::from_diagonal(&Vector3::new(12.5, 17.0, 20.5)),
        1e-3,
    );
    let mut c = HybridController::new(&model.chaser, cfg).unwrap();
    let mut d = WorldData::new(&model, &s);
    let mut tau = DVector::zeros(3);
    let mut o = sim::observe(&model, &mut d, &s);
    let mut detumbled = false;
    let info = allocation_counter::measure(|| {
        for _ in 0..6000 {
            let m = Measurement {
                state: &s,
                contact_force_w: o.contact.force_on_tip_w,
            };
            c.update(&m, &mut tau);
            detumbled |= c.phase() == Phase::Detumble;
            sim::step_observed(&model, &mut d, &mut s, &tau, 1e-3).unwrap();
            o = sim::observe(&model, &mut d, &s);
        }
    });
    assert!(detumbled, "the loop must reach DETUMBLE");
    assert_eq!(info.count_total, 0, "allocations in the world loop");
}
