//! What `render_run` writes for a run, checked on the files themselves: every plot as a PNG of
//! 1200x800 that is not blank and an SVG with the scenario/controller title; a GIF within the
//! frame and size budgets whose frames change; a self-contained replay.html within its size
//! budget that loads nothing from the network; no temporary file left behind. Also a 3D run
//! (oblique view) and the errors for a directory that is not a run.

mod common;

use detumble_io::scenario::{Scenario, load_scenario};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `sc` into a fresh directory and renders it.
fn render(sc: &Scenario) -> (tempfile::TempDir, PathBuf, detumble_viz::Rendered) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    detumble_io::run::run(sc, sc.controller.kind, &out, |_| {}).unwrap();
    let r = detumble_viz::render_run(&out, sc).unwrap();
    (dir, out, r)
}

fn png_info(path: &Path) -> (u32, u32, usize) {
    common::png_info(&std::fs::read(path).unwrap())
}

/// Frame count and the first and last frame's pixels of a GIF.
fn gif_frames(path: &Path) -> (usize, Vec<u8>, Vec<u8>, u16) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts
        .read_info(std::fs::File::open(path).unwrap())
        .expect("a GIF");
    let width = d.width();
    let (mut n, mut first, mut last) = (0, Vec::new(), Vec::new());
    while let Some(f) = d.read_next_frame().unwrap() {
        if n == 0 {
            first = f.buffer.to_vec();
        }
        last = f.buffer.to_vec();
        n += 1;
    }
    (n, first, last, width)
}

fn no_partial_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        assert!(
            !name.starts_with(detumble_io::atomic::TEMP_PREFIX),
            "left behind: {name}"
        );
        if e.path().is_dir() {
            no_partial_files(&e.path());
        }
    }
}

const PLOTS: [&str; 6] = [
    "spin",
    "contact_force",
    "tip_error",
    "joint_torques",
    "base_drift",
    "conservation",
];

#[test]
fn planar_demo_renders_plots_gif_and_replay_within_budget() {
    let sc = load_scenario(&root().join("scenarios/planar_detumble.toml")).unwrap();
    let (_d, out, r) = render(&sc);
    for name in PLOTS {
        let png = out.join("plots").join(format!("{name}.png"));
        let (w, h, colours) = png_info(&png);
        assert_eq!((w, h), (1200, 800), "{name}");
        assert!(colours > 20, "{name}.png looks blank ({colours} colours)");
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{name}.svg");
        assert!(
            svg.contains("planar_detumble / hybrid"),
            "{name}.svg has no title"
        );
        assert!(r.files.contains(&png), "{name} not reported");
    }
    // Units on the axes of the key plots.
    let spin = std::fs::read_to_string(out.join("plots/spin.svg")).unwrap();
    assert!(spin.contains("time (s)") && spin.contains("rad/s"));
    assert!(spin.contains("touch-down") && spin.contains("FINISHED"));
    let force = std::fs::read_to_string(out.join("plots/contact_force.svg")).unwrap();
    assert!(force.contains("force (N)") && force.contains("F_ref"));

    let gif = out.join("animation.gif");
    let size = std::fs::metadata(&gif).unwrap().len();
    assert!(size < 5_000_000, "animation.gif is {size} bytes");
    let (frames, first, last, width) = gif_frames(&gif);
    assert!(
        (100..=detumble_viz::anim::MAX_FRAMES).contains(&frames),
        "{frames} frames"
    );
    assert_eq!(u32::from(width), detumble_viz::anim::WIDTH);
    assert_ne!(first, last, "the animation does not move");

    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(
        html.len() < 10_000_000,
        "replay.html is {} bytes",
        html.len()
    );
    for pattern in [
        "src=\"http",
        "href=\"http",
        "url(http",
        "fetch(",
        "XMLHttpRequest",
        "import ",
        "src=\"//",
    ] {
        assert!(
            !html.contains(pattern),
            "replay.html reaches out: {pattern}"
        );
    }
    assert!(html.contains("planar_detumble"));
    no_partial_files(&out);
}

#[test]
fn tumbling_3d_run_renders_with_the_oblique_view() {
    let mut sc = load_scenario(&root().join("scenarios/passive_impact.toml")).unwrap();
    // Tumble about all three axes: the run leaves the plane.
    sc.initial.target.omega_b_w = nalgebra::Vector3::new(0.04, -0.03, 0.0873);
    sc.settings.duration = 2.0;
    let (_d, out, _r) = render(&sc);
    let frames = detumble_viz::scene::frames(
        &detumble_viz::Trace::read(&out).unwrap(),
        &sc,
        detumble_viz::anim::MAX_FRAMES,
    )
    .unwrap();
    assert!(!frames.planar, "a 3D run must not use the top view");
    let (n, first, last, _) = gif_frames(&out.join("animation.gif"));
    assert!(n > 10 && first != last);
    for name in PLOTS.iter().filter(|n| **n != "tip_error") {
        let (_, _, colours) = png_info(&out.join("plots").join(format!("{name}.png")));
        assert!(colours > 20, "{name}");
    }
    // No target-frame task: no tip-error plot rather than an empty one.
    assert!(!out.join("plots/tip_error.png").exists());
    no_partial_files(&out);
}

#[test]
fn a_directory_that_is_not_a_run_is_a_clear_error() {
    let sc = load_scenario(&root().join("scenarios/planar_detumble.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = detumble_viz::render_run(dir.path(), &sc)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("timeseries.csv") || e.contains("summary.json"),
        "{e}"
    );
    // A truncated CSV: the error names the file and the line.
    let (_d, out, _) = {
        let mut short = sc.clone();
        short.settings.duration = 0.05;
        render(&short)
    };
    let ts = out.join("timeseries.csv");
    let text = std::fs::read_to_string(&ts).unwrap();
    let cut: String = text.lines().take(5).collect::<Vec<_>>().join("\n") + "\n0.1,APPROACH,1.0\n";
    std::fs::write(&ts, cut).unwrap();
    let e = detumble_viz::render_run(&out, &sc).unwrap_err().to_string();
    assert!(e.contains("timeseries.csv"), "{e}");
    assert!(e.contains("line 6") || e.contains(":6"), "{e}");
}
