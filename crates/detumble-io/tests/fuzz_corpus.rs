//! Replays the fuzz corpus on stable, so CI needs neither nightly nor cargo-fuzz: every file of
//! `fuzz/corpus/<target>/` (the minimised corpus) and `fuzz/regressions/<target>/` (the inputs
//! that once crashed or were slow, kept whatever `cargo fuzz cmin` thinks of them) goes
//! through the very calls the fuzz target makes (`fuzz/src/lib.rs`, included below), and must
//! not panic and must take less than [`LIMIT`].
//!
//! `FUZZ_CORPUS_VERBOSE=1 cargo test -p detumble-io --test fuzz_corpus -- --nocapture` lists
//! every input with its time and how far it got (loaded, or the first refusal).
//! `FUZZ_REPLAY_DIR=<dir>` replays `<dir>/<target>/` instead (a crash file from cargo-fuzz's
//! `artifacts/`, hand-made large inputs) on stable, without nightly.

#[path = "../../../fuzz/src/lib.rs"]
mod harness;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The fuzzers ran with `-timeout=1`: an input slower than this is a finding.
const LIMIT: Duration = Duration::from_secs(1);

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of `fuzz/<kind>/<target>/`, sorted (none if the directory does not exist).
fn files(kind: &str, target: &str) -> Vec<PathBuf> {
    let base = match std::env::var_os("FUZZ_REPLAY_DIR") {
        Some(dir) if kind == "corpus" => PathBuf::from(dir),
        Some(_) => return Vec::new(),
        None => fuzz_dir().join(kind),
    };
    let dir = base.join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = entries
        .map(|e| e.expect("readable corpus directory").path())
        .filter(|p| p.is_file())
        .collect();
    out.sort();
    out
}

/// Runs `f` on `data`, returning its time, or the panic's message.
fn timed(
    f: fn(&[u8]) -> harness::Outcome,
    data: &[u8],
) -> Result<(Duration, harness::Outcome), String> {
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| f(data)));
    let elapsed = start.elapsed();
    r.map(|o| (elapsed, o)).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_else(|| "a panic without a message".into())
    })
}

fn replay(target: &str, f: fn(&[u8]) -> harness::Outcome) {
    let verbose = std::env::var_os("FUZZ_CORPUS_VERBOSE").is_some();
    let corpus = files("corpus", target);
    // An empty or moved corpus must not pass as "nothing failed".
    assert!(
        !corpus.is_empty(),
        "no corpus for {target} in {}",
        fuzz_dir().join("corpus").display()
    );
    let mut failures = Vec::new();
    let (mut total, mut slowest) = (Duration::ZERO, (Duration::ZERO, PathBuf::new()));
    for path in corpus.iter().chain(&files("regressions", target)) {
        let data = std::fs::read(path).expect("readable corpus file");
        let mut run = timed(f, &data);
        // One slow run may be the machine (other builds on the cores), not the input: the
        // input fails only if a second run is slow too.
        if matches!(&run, Ok((t, _)) if *t >= LIMIT) {
            run = timed(f, &data);
        }
        match run {
            Err(msg) => failures.push(format!("{}: panicked: {msg}", path.display())),
            Ok((t, outcome)) => {
                if t >= LIMIT {
                    failures.push(format!("{}: took {t:?} (limit {LIMIT:?})", path.display()));
                }
                total += t;
                if t > slowest.0 {
                    slowest = (t, path.clone());
                }
                if verbose {
                    let what = match outcome {
                        Ok(()) => "ok".to_string(),
                        Err(e) => format!("refused: {}", e.lines().next().unwrap_or_default()),
                    };
                    eprintln!("{target} {:>9.3?} {}: {what}", t, path.display());
                }
            }
        }
    }
    eprintln!(
        "{target}: {} inputs in {total:?}, slowest {:?} ({})",
        corpus.len() + files("regressions", target).len(),
        slowest.0,
        slowest.1.display()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn scenario_corpus_loads_without_panic_or_hang() {
    replay("scenario", harness::scenario);
}

#[test]
fn urdf_corpus_loads_without_panic_or_hang() {
    replay("urdf", harness::urdf);
}

#[test]
fn state_corpus_loads_without_panic_or_hang() {
    replay("state", harness::state);
}

/// Runs one generated input through `f`, asserting no panic and less than [`LIMIT`] (twice,
/// as in [`replay`], before blaming the input for a busy machine).
fn fast(name: &str, f: fn(&[u8]) -> harness::Outcome, text: &str) -> harness::Outcome {
    let mut run = timed(f, text.as_bytes());
    if matches!(&run, Ok((t, _)) if *t >= LIMIT) {
        run = timed(f, text.as_bytes());
    }
    let (t, outcome) = run.unwrap_or_else(|msg| panic!("{name}: panicked: {msg}"));
    eprintln!("{name}: {} bytes in {t:?}", text.len());
    assert!(t < LIMIT, "{name}: took {t:?} (limit {LIMIT:?})");
    outcome
}

/// The inputs at the loaders' size limits that the fuzzers' `-max_len` cannot reach, made
/// here rather than committed (they are up to a megabyte each): the slow inputs found by hand
/// while fuzzing, each refused or loaded within [`LIMIT`] since its bound.
#[test]
fn largest_inputs_within_the_limits_are_fast() {
    let passive =
        std::fs::read_to_string(fuzz_dir().join("../scenarios/passive_impact_inline.toml"))
            .expect("the shipped inline scenario");
    // The scenario without its inline chain (from [chaser.base] to [chaser.initial]), whose
    // q then defaults to zeros for any number of links; the chain goes at the end.
    let (before, rest) = passive
        .split_once("[chaser.base]")
        .expect("a [chaser.base] table");
    let (_, after) = rest
        .split_once("[chaser.initial]")
        .expect("a [chaser.initial] table");
    let head =
        format!("{before}[chaser.initial]{after}").replace("q_deg = [67.23, -105.70, 38.47]", "");
    let link = |k: usize| {
        format!(
            "\n[[chaser.links]]\nname = \"l{k}\"\njoint = \"revolute\"\norigin_xyz_m = [0.01, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\nmass_kg = 1.0\ncom_m = [0.005, 0.0, 0.0]\ninertia_kg_m2 = [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]]\n"
        )
    };
    let base = "\n[chaser.base]\nmass_kg = 200.0\ninertia_kg_m2 = [[30.0, 0.0, 0.0], [0.0, 30.0, 0.0], [0.0, 0.0, 40.0]]\n";
    let chain = |n: usize| {
        let mut t = head
            .replace("tip = \"link3\"", &format!("tip = \"l{}\"", n - 1))
            .replace(
                "r_w_m = [2.7, 0.0, 0.0]",
                &format!("r_w_m = [{}, 0.0, 0.0]", 0.01 * n as f64 + 3.0),
            );
        t.push_str(base);
        for k in 0..n {
            t.push_str(&link(k));
        }
        t
    };
    // An inline chain of as many links as a scenario's text allows (54 s before the bound).
    let mut n = 100;
    while chain(n * 2).len() <= detumble_io::scenario::MAX_TEXT {
        n *= 2;
    }
    let longest = chain(n);
    let refused = fast(
        "scenario: longest inline chain",
        harness::scenario,
        &longest,
    );
    assert!(
        refused.as_ref().is_err_and(|e| e.contains("at most")),
        "{n} links: {refused:?}"
    );
    // The longest chain allowed loads, and quickly.
    let allowed = chain(detumble_io::inline_chaser::MAX_INLINE_LINKS);
    fast(
        "scenario: inline chain at the limit",
        harness::scenario,
        &allowed,
    )
    .expect("a chain at the limit loads");
    // A polytope target with the most faces allowed (the boundedness check is O(F³)).
    let faces: Vec<String> = (0..detumble_core::target::MAX_FACES)
        .map(|i| {
            let f = detumble_core::target::MAX_FACES as f64;
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / f;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
            format!("[{}, {}, {z}, 0.5]", r * phi.cos(), r * phi.sin())
        })
        .collect();
    let polytope = passive.replace(
        "box_half_extents_m = [0.5, 0.4, 0.3]",
        &format!("faces = [{}]", faces.join(", ")),
    );
    fast(
        "scenario: polytope at MAX_FACES",
        harness::scenario,
        &polytope,
    )
    .expect("a polytope target at the face limit loads");
    // A URDF declaring namespaces by the ten thousand on <robot> (elements × declarations:
    // 28 s at the size limit before the bound).
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let ns: Vec<String> = (0..20_000)
        .map(|i| format!("xmlns:n{i}=\"urn:n{i}\""))
        .collect();
    let urdf = format!(
        "<robot name=\"r\" {}><link name=\"base\">{inertial}</link>{}</robot>",
        ns.join(" "),
        "<gazebo/>".repeat(1000)
    );
    let refused = fast("urdf: 20,000 namespace declarations", harness::urdf, &urdf);
    assert!(
        refused.as_ref().is_err_and(|e| e.contains("namespace")),
        "{refused:?}"
    );
    // A 1,000-joint chain, the joint limit, as a chaser with its last link as the tip: one
    // loader call (the harness makes three, each about a third of a second here).
    let mut chain = format!("<robot name=\"c\"><link name=\"l0\">{inertial}</link>");
    for k in 1..=detumble_io::urdf::limits::MAX_JOINTS {
        chain.push_str(&format!(
            "<link name=\"l{k}\">{inertial}</link><joint name=\"j{k}\" type=\"revolute\"><origin xyz=\"0.1 0 0\"/><parent link=\"l{}\"/><child link=\"l{k}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>",
            k - 1
        ));
    }
    chain.push_str("</robot>");
    let chaser_with_tip: fn(&[u8]) -> harness::Outcome = |data| {
        let text = std::str::from_utf8(data).map_err(|e| e.to_string())?;
        let tip = format!("l{}", detumble_io::urdf::limits::MAX_JOINTS);
        detumble_io::urdf::chaser_from_str(text, "chain.urdf", Some(&tip))
            .map(drop)
            .map_err(|e| e.to_string())
    };
    fast("urdf: chain at MAX_JOINTS", chaser_with_tip, &chain).expect("the chain loads");
    // Files of exactly the size limit in the two slowest ways measured (fuzz/README.md: at the
    // old 16 MiB limit 2.0 s and 2.8 s per load): ignored elements with long attributes (a
    // quarter of the element limit here, whose cost is per element: the element limit itself,
    // 0.4 s in release, is timed by fuzz/time_limit_inputs.py), and one <mass value> padded
    // with spaces. One loader call each.
    let chaser: fn(&[u8]) -> harness::Outcome = |data| {
        let text = std::str::from_utf8(data).map_err(|e| e.to_string())?;
        detumble_io::urdf::chaser_from_str(text, "big.urdf", None)
            .map(drop)
            .map_err(|e| e.to_string())
    };
    let max = detumble_io::urdf::MAX_URDF_BYTES;
    let link = format!("<link name=\"base\">{inertial}</link>");
    let elements = detumble_io::urdf::limits::MAX_ELEMENTS / 4;
    let head = format!("<robot name=\"r\">{link}");
    let attr = (max - head.len() - "</robot>".len()) / elements - "<gazebo a=\"\"/>".len();
    let mut big = head + &format!("<gazebo a=\"{}\"/>", "x".repeat(attr)).repeat(elements);
    big.push_str(&" ".repeat(max - big.len() - "</robot>".len()));
    big.push_str("</robot>");
    assert_eq!(big.len(), max);
    fast("urdf: ignored elements at the size limit", chaser, &big)
        .expect("a model padded with ignored elements loads");
    let unpadded = format!("<robot name=\"r\">{link}</robot>");
    let padded = unpadded.replacen(
        "<mass value=\"",
        &format!("<mass value=\"{}", " ".repeat(max - unpadded.len())),
        1,
    );
    assert_eq!(padded.len(), max);
    let _ = fast(
        "urdf: <mass value> padded to the size limit",
        chaser,
        &padded,
    );
    let over = format!("{padded} ");
    let refused = fast("urdf: one byte over the size limit", chaser, &over);
    assert!(
        refused.as_ref().is_err_and(|e| e.contains("larger than")),
        "{refused:?}"
    );
    // A state with a million joint angles.
    let q = vec!["0.1"; 1_000_000].join(",");
    let state = format!(
        "{{\"R0\":[0,0,0],\"quat_wxyz\":[1,0,0,0],\"q\":[{q}],\"v0\":[0,0,0],\"w0\":[0,0,0],\"qd\":[0,0,0]}}"
    );
    assert!(fast("state: a million joint angles", harness::state, &state).is_err());
}
