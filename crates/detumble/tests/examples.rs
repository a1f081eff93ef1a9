//! The examples run as part of the tests: `examples/custom_controller.rs` (a controller the
//! example defines, in the core's loop) writes the same files as `detumble run`.

#[allow(dead_code)]
#[path = "../../../examples/custom_controller.rs"]
mod custom_controller;

#[test]
fn custom_controller_example_writes_every_output_of_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = custom_controller::run(dir.path()).unwrap();
    assert_eq!(s.controller, "tip_pd");
    for f in [
        "timeseries.csv",
        "diagnostics.csv",
        "summary.json",
        "animation.gif",
        "replay.html",
        "plots/spin.png",
        "plots/contact_force.png",
        "plots/conservation.svg",
    ] {
        let p = dir.path().join(f);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
            "{f}"
        );
    }
    // The same timeseries contract as `detumble run`, and the example's telemetry column.
    let ts = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    assert_eq!(header, detumble::io::run::csv_header(3).join(","));
    let diag = std::fs::read_to_string(dir.path().join("diagnostics.csv")).unwrap();
    assert!(diag.lines().next().unwrap().ends_with(",tip_error_m"));
    assert!(
        ts.contains(",PUSH,"),
        "the phase column carries the custom phase"
    );
    // It is a real controller: it pushes, brakes some of the spin, and the run's own
    // invariants hold whatever the controller does.
    assert!(
        s.contact_impulse_n_s > 0.5,
        "impulse {}",
        s.contact_impulse_n_s
    );
    assert!(s.spin_ratio.unwrap() < 0.9, "spin ratio {:?}", s.spin_ratio);
    assert!(s.momentum_drift.p_rel < 1e-9 && s.momentum_drift.l_rel < 1e-9);
    assert!(s.energy_balance_rel < 1e-4);
    let read = detumble::Summary::from_json(
        &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(read, s);
}
