//! The docs stay true: every path ARCHITECTURE.md names exists, .ci/run runs the exact test
//! command the README gives, and the README's tables of input ranges and exit codes are the
//! ones the code generates.

mod common;

use common::root;

#[test]
fn architecture_paths_exist() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut checked = 0;
    for (i, part) in text.split('`').enumerate() {
        let looks_like_path = i % 2 == 1
            && [
                "crates/",
                "models/",
                "scripts/",
                "tests/",
                "examples/",
                "fuzz/",
                "python/",
                "deploy/",
                "campaigns/",
                "scenarios/",
                "docs/",
                "assets/",
                ".ci/",
            ]
            .iter()
            .any(|p| part.starts_with(p));
        if looks_like_path {
            assert!(
                root().join(part).exists(),
                "ARCHITECTURE.md names '{part}', which does not exist"
            );
            checked += 1;
        }
    }
    assert!(checked >= 50, "only {checked} paths found");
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

/// The README's generated tables: the documented input ranges
/// (`detumble_io::scenario::ranges::markdown()`) and the exit codes (`detumble --help`, whose
/// text is `EXIT_CODES` in `main.rs`). Each sits between an opening comment that starts with
/// its marker and a closing `<!-- end of ... -->`; `DETUMBLE_UPDATE_DOCS=1` rewrites them.
#[test]
fn readme_tables_are_the_generated_ones() {
    let path = root().join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let help = common::detumble(&["--help"]);
    assert!(help.status.success());
    let help = String::from_utf8(help.stdout).unwrap();
    let tables = [
        (
            "<!-- ranges:",
            "<!-- end of ranges -->",
            detumble_io::scenario::ranges::markdown(),
        ),
        (
            "<!-- exit codes:",
            "<!-- end of exit codes -->",
            exit_code_table(&help),
        ),
    ];
    let mut text = readme.clone();
    let mut stale = Vec::new();
    for (open, close, table) in &tables {
        let start = text
            .find(open)
            .unwrap_or_else(|| panic!("README.md lacks the marker '{open}'"));
        let body = start
            + text[start..]
                .find("-->\n")
                .unwrap_or_else(|| panic!("README.md: '{open}' is not closed"))
            + 4;
        let end = body
            + text[body..]
                .find(close)
                .unwrap_or_else(|| panic!("README.md lacks '{close}' after '{open}'"));
        if text[body..end] != **table {
            stale.push(*open);
            text.replace_range(body..end, table);
        }
    }
    if stale.is_empty() {
        return;
    }
    if std::env::var_os("DETUMBLE_UPDATE_DOCS").is_some_and(|v| v == "1") {
        std::fs::write(&path, text).unwrap();
        eprintln!("README.md: rewrote {stale:?}");
        return;
    }
    panic!(
        "README.md's generated tables {stale:?} differ from the code (the input ranges are \
         detumble_io::scenario::ranges::RULES, the exit codes EXIT_CODES in \
         crates/detumble-cli/src/main.rs, shown by `detumble --help`). Regenerate them with\n\n    \
         DETUMBLE_UPDATE_DOCS=1 cargo test -p detumble-cli --test docs_are_true\n\nand commit \
         README.md. The README would read:\n\n{}",
        tables
            .iter()
            .map(|t| t.2.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// The exit codes of `detumble --help` (`  CODE  meaning` lines after `Exit codes:`) as a
/// Markdown table. A line that does not start with a code (wrapped in `EXIT_CODES`, or by
/// clap, which wraps at 100 columns when its `wrap_help` feature is on, as a workspace build's
/// feature unification makes it) continues the meaning before it.
fn exit_code_table(help: &str) -> String {
    let (_, codes) = help
        .split_once("Exit codes:\n")
        .expect("`detumble --help` lists the exit codes");
    let mut rows: Vec<(String, String)> = Vec::new();
    for line in codes.lines().take_while(|l| !l.trim().is_empty()) {
        assert!(
            line.chars().count() <= 100,
            "keep every line of EXIT_CODES (crates/detumble-cli/src/main.rs) within 100 columns, where clap wraps `--help`: '{line}'"
        );
        let (head, rest) = line
            .trim()
            .split_once(char::is_whitespace)
            .unwrap_or((line.trim(), ""));
        match (head.parse::<u8>(), rows.last_mut()) {
            (Ok(_), _) => rows.push((head.to_string(), rest.trim().to_string())),
            (Err(_), Some((_, meaning))) => {
                meaning.push(' ');
                meaning.push_str(line.trim());
            }
            (Err(_), None) => panic!("not an exit code: '{line}'"),
        }
    }
    assert!(rows.len() >= 6, "only {} exit codes in --help", rows.len());
    let mut out = String::from("| code | meaning |\n|---:|---|\n");
    for (code, meaning) in &rows {
        out.push_str(&format!("| {code} | {meaning} |\n"));
    }
    out
}
