//! What `render_run` writes for a run, checked on the files themselves: every plot as a PNG of
//! 1200x800 that is not blank and an SVG with the scenario/controller title; a GIF within the
//! frame and size budgets whose frames change; a self-contained replay.html within its size
//! budget that loads nothing from the network; no temporary file left behind. Also a 3D run
//! (oblique view), the spatial demo's first push (the face in focus and the angular-momentum
//! arrow drawn, the momentum plot with its push) and the errors for a directory that is not a
//! run.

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

const PLOTS: [&str; 7] = [
    "spin",
    "angular_momentum",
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
    let l = std::fs::read_to_string(out.join("plots/angular_momentum.svg")).unwrap();
    assert!(l.contains("N m s") && l.contains("|L_t|") && l.contains("push (the face pushed"));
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

/// The spatial demo's approach and first push (8 s of it): the target's |L| is constant before
/// the push (torque-free, so the momentum is computed right), the face is aimed at during the
/// approach and pushed during the push of `summary.json`, and drawing the mark changes the
/// frame in its colour; the momentum plot shades the push and names its face.
#[test]
fn a_spatial_run_marks_the_face_and_the_angular_momentum() {
    use detumble_viz::anim::{colours, draw_frame, height_for};
    let mut sc = load_scenario(&root().join("scenarios/spatial_tumble.toml")).unwrap();
    sc.settings.duration = 8.0;
    let (_d, out, r) = render(&sc);
    let tr = detumble_viz::Trace::read_for(&out, &sc).unwrap();
    let push = tr.pushes.first().expect("a push in summary.json").clone();
    assert_eq!(push.face, "-x");
    let m = detumble_viz::marks::target_momentum(&tr, &sc.model.target.body.base.inertia);
    let before: Vec<f64> = tr
        .t()
        .iter()
        .zip(&m.l_w)
        .filter(|(t, _)| **t < push.t_start - 0.1)
        .map(|(_, l)| l.norm())
        .collect();
    let l0 = before[0];
    assert!(l0 > 1.0 && before.len() > 100, "{l0}");
    for l in &before {
        assert!(
            (l - l0).abs() < 1e-6 * l0,
            "|L| {l} vs {l0} before the push"
        );
    }
    // Body components rotate in a non-principal tumble; their norm is |L|.
    assert!((m.l_body[0].norm() - l0).abs() < 1e-9 * l0);

    let scene = detumble_viz::scene::frames(&tr, &sc, 300).unwrap();
    assert!(!scene.planar);
    let aimed = &scene.frames[1];
    let f = aimed
        .face
        .as_ref()
        .expect("a face aimed at during the approach");
    assert!(!f.pushing && f.label == "-x" && f.point.is_some() && f.outline.len() == 4);
    let (i, pushed) = scene
        .frames
        .iter()
        .enumerate()
        .find(|(_, g)| g.t > push.t_start + 0.5 && g.t < push.t_end)
        .expect("a frame in the push");
    let f = pushed.face.as_ref().expect("the pushed face");
    assert!(f.pushing && f.label == "-x");
    // The arrow: from the CoM, as long as 1.3 body axes at the start, shorter after the push.
    let len = |a: &[[f64; 2]; 2]| (a[1][0] - a[0][0]).hypot(a[1][1] - a[0][1]);
    let arrow0 = scene.frames[0].momentum.expect("an L arrow");
    let com = scene.frames[0].target_axes[0];
    assert!((arrow0[0][0] - com[0]).hypot(arrow0[0][1] - com[1]) < 1e-9);
    let last = scene.frames.last().unwrap();
    assert!(last.l_norm < 0.8 * l0 && len(&last.momentum.unwrap()) < 0.8 * len(&arrow0));

    // The mark in the picture: the frame drawn without it differs, where it differs mostly in
    // the mark's blue-green.
    let painter = detumble_viz::text::Painter::new().unwrap();
    let (w, h) = (720, height_for(&scene, 720));
    let with = draw_frame(&scene, i, "t", &painter, w, h).unwrap();
    let mut bare = scene.clone();
    bare.frames[i].face = None;
    let without = draw_frame(&bare, i, "t", &painter, w, h).unwrap();
    let (mut changed, mut tinted) = (0, 0);
    // Below the text lines (the second one names the face).
    let below = 60 * w as usize;
    for (a, b) in with.pixels()[below..]
        .iter()
        .zip(&without.pixels()[below..])
    {
        if a != b {
            changed += 1;
            let [fr, fg, fb] = colours::FACE;
            let (r, g, bl) = (
                i32::from(a.red()),
                i32::from(a.green()),
                i32::from(a.blue()),
            );
            let toward = |now: i32, was: u8, want: u8| {
                (now - i32::from(was)) * (i32::from(want) - i32::from(was)) >= 0
            };
            if toward(r, b.red(), fr) && toward(g, b.green(), fg) && toward(bl, b.blue(), fb) {
                tinted += 1;
            }
        }
    }
    assert!(changed > 500, "the face mark changed {changed} pixels");
    // All but the white of the ring around the point.
    assert!(
        tinted * 10 > changed * 8,
        "{tinted} of {changed} toward the mark's colour"
    );

    let png = out.join("plots/angular_momentum.png");
    assert!(r.files.contains(&png));
    let (_, _, colours) = png_info(&png);
    assert!(colours > 20);
    let svg = std::fs::read_to_string(out.join("plots/angular_momentum.svg")).unwrap();
    assert!(
        svg.contains("L_t x (body)") && svg.contains(">\n-x\n<"),
        "no push label"
    );
    let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(html.contains("\"pushing\":true") && html.contains("\"l_abs\""));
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
