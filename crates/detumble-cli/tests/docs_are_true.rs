//! The docs stay true: every path ARCHITECTURE.md names exists, and .ci/run runs the exact test
//! command the README gives.

mod common;

use common::root;

#[test]
fn architecture_paths_exist() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut checked = 0;
    for (i, part) in text.split('`').enumerate() {
        let looks_like_path = i % 2 == 1
            && (part.starts_with("crates/")
                || ["models/", "scripts/", "tests/"]
                    .iter()
                    .any(|p| part.starts_with(p)));
        if looks_like_path {
            assert!(
                root().join(part).exists(),
                "ARCHITECTURE.md names '{part}', which does not exist"
            );
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} paths found");
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    let cmd = "cargo test --workspace";
    assert!(
        readme.lines().take(25).any(|l| l.trim() == cmd),
        "README's first screen lacks '{cmd}'"
    );
    assert!(
        ci.lines().any(|l| l.trim() == cmd),
        ".ci/run does not run '{cmd}'"
    );
}
