//! The bad-input corpus: runs every case of every `tests/corpus/<kind>/cases.toml` (repository
//! root) through the `detumble` binary and checks the input-error contract: the expected exit
//! code, every expected fragment on stderr, exactly one stderr line (for a failing case) naming
//! the input file, never a panic or a backtrace hint, and no case running past its timeout (a
//! hang or a runaway allocation is a failure, not a slow test).
//!
//! A case (all paths in `args` may use `{file}`, `{dir}`, `{root}`, `{tmp}`):
//!
//! ```toml
//! [[case]]
//! name = "duplicate_joint_names"               # unique in its cases.toml
//! file = "duplicate_joint_names.urdf"          # relative to the cases.toml directory
//! generate = "deep_nesting"                    # optional: write the input instead (see GENERATORS)
//! args = ["inspect", "--model", "{file}", "--state", "{root}/examples/planar_state.json"]
//! exit = 2                                     # expected exit code
//! fragment = ["joint 'j2'", "defined twice"]   # each must appear in stderr
//! stdout = ["\"H_b\""]                         # optional: each must appear in stdout
//! one_line = true                              # a failing case prints one stderr line (default)
//! names_file = true                            # ... which names the input file (default)
//! timeout_s = 20                               # default 20
//! ```
//!
//! `DETUMBLE_BIN=<path>` runs the corpus against another build of `detumble`.
//!
//! `{file}` is the case's file (absolute), or the generated one; `{dir}` the cases.toml
//! directory; `{root}` the repository root; `{tmp}` a fresh directory for this case. With both
//! `generate` and `file`, the generator reads `file` (e.g. wraps a target URDF in a scenario) and
//! the error must name `file`. Big inputs are generated, not committed.
//!
//! The cases files are read by a small TOML-subset reader below, not the `toml` crate: this
//! test may only use the CLI crate's existing dependencies. It reads `[[case]]` tables of
//! strings (basic and literal), integers, booleans and arrays (multi-line, trailing comma),
//! with comments, and refuses anything else with the line, so a case never silently means
//! something other than what it says. If `toml` becomes a dev-dependency, replace `mini_toml`
//! with `toml::from_str` into the same `Case`.

mod common;

use detumble_io::urdf::MAX_URDF_BYTES;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn every_corpus_case_holds_the_input_error_contract() {
    let root = common::root().canonicalize().unwrap();
    let corpus = root.join("tests/corpus");
    let mut kinds: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap_or_else(|e| panic!("{}: {e}", corpus.display()))
        .map(|e| e.unwrap().path().join("cases.toml"))
        .filter(|p| p.is_file())
        .collect();
    kinds.sort();
    assert!(!kinds.is_empty(), "no tests/corpus/*/cases.toml");
    let mut failures = Vec::new();
    let mut count = 0;
    for cases_file in &kinds {
        let text = std::fs::read_to_string(cases_file).unwrap();
        let cases = mini_toml::parse(&text)
            .and_then(|tables| tables.into_iter().map(Case::from_table).collect())
            .unwrap_or_else(|e: String| panic!("{}: {e}", cases_file.display()));
        let cases: Vec<Case> = cases;
        assert!(!cases.is_empty(), "{}: no [[case]]", cases_file.display());
        let mut names = std::collections::HashSet::new();
        for case in &cases {
            assert!(
                names.insert(case.name.as_str()),
                "{}: case '{}' twice",
                cases_file.display(),
                case.name
            );
            count += 1;
            let dir = cases_file.parent().unwrap();
            if let Err(why) = run_case(case, dir, &root) {
                failures.push(format!("{} [{}]: {why}", cases_file.display(), case.name));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {count} corpus cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    println!("{count} corpus cases in {} kinds passed", kinds.len());
}

#[derive(Debug)]
struct Case {
    name: String,
    file: Option<String>,
    generate: Option<String>,
    args: Vec<String>,
    exit: i32,
    fragment: Vec<String>,
    stdout: Vec<String>,
    one_line: bool,
    names_file: bool,
    timeout_s: u64,
}

impl Case {
    fn from_table(t: mini_toml::Table) -> Result<Case, String> {
        use mini_toml::Value;
        let mut c = Case {
            name: String::new(),
            file: None,
            generate: None,
            args: Vec::new(),
            exit: -1,
            fragment: Vec::new(),
            stdout: Vec::new(),
            one_line: true,
            names_file: true,
            timeout_s: 20,
        };
        let (mut has_name, mut has_args, mut has_exit) = (false, false, false);
        for (key, value, line) in t {
            let bad = |want: &str| format!("line {line}: '{key}' must be {want}");
            let strings = |v: Value| match v {
                Value::Array(items) => items
                    .into_iter()
                    .map(|i| match i {
                        Value::Str(s) => Ok(s),
                        _ => Err(bad("an array of strings")),
                    })
                    .collect(),
                _ => Err(bad("an array of strings")),
            };
            match (key.as_str(), value) {
                ("name", Value::Str(s)) => (c.name, has_name) = (s, true),
                ("file", Value::Str(s)) => c.file = Some(s),
                ("generate", Value::Str(s)) => c.generate = Some(s),
                ("args", v) => (c.args, has_args) = (strings(v)?, true),
                ("exit", Value::Int(i)) => {
                    c.exit = i32::try_from(i).map_err(|_| bad("an exit code"))?;
                    has_exit = true;
                }
                ("fragment", v) => c.fragment = strings(v)?,
                ("stdout", v) => c.stdout = strings(v)?,
                ("one_line", Value::Bool(b)) => c.one_line = b,
                ("names_file", Value::Bool(b)) => c.names_file = b,
                ("timeout_s", Value::Int(i)) if i > 0 => c.timeout_s = i as u64,
                (
                    "name" | "file" | "generate" | "exit" | "one_line" | "names_file" | "timeout_s",
                    _,
                ) => return Err(bad("of another type")),
                _ => return Err(format!("line {line}: unknown key '{key}'")),
            }
        }
        if !(has_name && has_args && has_exit) {
            return Err(format!(
                "a [[case]] ({}) needs name, args and exit",
                if c.name.is_empty() {
                    "unnamed"
                } else {
                    &c.name
                }
            ));
        }
        Ok(c)
    }
}

/// Runs one case; `Err` says what broke the contract.
fn run_case(case: &Case, dir: &Path, root: &Path) -> Result<(), String> {
    let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
    let given = case.file.as_ref().map(|f| dir.join(f));
    if let Some(g) = &given {
        if !g.is_file() {
            return Err(format!("file {} does not exist", g.display()));
        }
    }
    let input = match &case.generate {
        Some(g) => Some(generate(g, given.as_deref(), tmp.path(), root)?),
        None => given.clone(),
    };
    let fill = |a: &str| {
        let mut a = a
            .replace("{root}", &root.display().to_string())
            .replace("{dir}", &dir.display().to_string())
            .replace("{tmp}", &tmp.path().display().to_string());
        if let Some(f) = &input {
            a = a.replace("{file}", &f.display().to_string());
        }
        a
    };
    let args: Vec<String> = case.args.iter().map(|a| fill(a)).collect();
    if args.iter().any(|a| a.contains("{file}")) {
        return Err("args use {file} but the case has no file or generate".into());
    }
    let (code, stdout, stderr) = run_with_timeout(&args, root, case.timeout_s)?;
    let short = |s: &str| s.chars().take(600).collect::<String>();
    let Some(code) = code else {
        return Err(format!(
            "killed by a signal (stack overflow? abort?); stderr: {}",
            short(&stderr)
        ));
    };
    if code != case.exit {
        return Err(format!(
            "exit code {code}, expected {}; stderr: {}",
            case.exit,
            short(&stderr)
        ));
    }
    for bad in ["panicked", "RUST_BACKTRACE", "stack overflow"] {
        if stderr.contains(bad) {
            return Err(format!("stderr contains '{bad}': {}", short(&stderr)));
        }
    }
    if case.exit != 0 {
        let lines = stderr.trim_end().lines().count();
        if case.one_line && lines != 1 {
            return Err(format!(
                "stderr has {lines} lines, expected one: {}",
                short(&stderr)
            ));
        }
        let named = given.as_ref().or(input.as_ref());
        if let (true, Some(f)) = (case.names_file, named) {
            let base = f.file_name().unwrap().to_string_lossy();
            if !stderr.contains(base.as_ref()) {
                return Err(format!("stderr does not name '{base}': {}", short(&stderr)));
            }
        }
    }
    for f in &case.fragment {
        if !stderr.contains(f.as_str()) {
            return Err(format!("'{f}' missing in stderr: {}", short(&stderr)));
        }
    }
    for f in &case.stdout {
        if !stdout.contains(f.as_str()) {
            return Err(format!(
                "'{f}' missing in stdout ({} bytes); stderr: {}",
                stdout.len(),
                short(&stderr)
            ));
        }
    }
    Ok(())
}

/// Runs the binary; `None` as code if a signal ended it. Output is drained by threads so a
/// chatty child cannot block on a full pipe.
fn run_with_timeout(
    args: &[String],
    root: &Path,
    timeout_s: u64,
) -> Result<(Option<i32>, String, String), String> {
    // DETUMBLE_BIN runs the corpus against another build (a release binary, an old commit).
    let bin = std::env::var_os("DETUMBLE_BIN").map_or_else(
        || PathBuf::from(env!("CARGO_BIN_EXE_detumble")),
        PathBuf::from,
    );
    let mut child = Command::new(&bin)
        .args(args)
        .current_dir(root)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", bin.display()))?;
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = r.read_to_end(&mut buf);
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let deadline = Instant::now() + Duration::from_secs(timeout_s);
    let status = loop {
        match child.try_wait().map_err(|e| e.to_string())? {
            Some(status) => break status,
            None if Instant::now() > deadline => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("still running after {timeout_s} s (killed)"));
            }
            None => std::thread::sleep(Duration::from_millis(10)),
        }
    };
    let (out, err) = (out.join().unwrap(), err.join().unwrap());
    Ok((status.code(), out, err))
}

/// The generators `generate = "..."` may name.
const GENERATORS: &[&str] = &[
    "deep_nesting",
    "deep_nesting_unclosed",
    "chain_10000_links",
    "chain_1001_joints",
    "chain_1000_joints",
    "same_name_links",
    "many_elements",
    "huge_file",
    "big_comment",
    "binary",
    "utf16",
    "bom",
    "target_scenario",
];

/// Writes the input of generator `name` into `tmp` and returns its path. `input` is the case's
/// own file, for generators that wrap one.
fn generate(name: &str, input: Option<&Path>, tmp: &Path, root: &Path) -> Result<PathBuf, String> {
    let planar = || std::fs::read_to_string(root.join("models/planar_chaser.urdf")).unwrap();
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#
        )
    };
    let joint = |k: usize, parent: &str, child: &str| {
        format!(
            r#"<joint name="j{k}" type="revolute"><origin xyz="1 0 0"/><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/></joint>"#
        )
    };
    // A chain base -> l1 -> ... -> l{n}, links then joints (or joints first).
    let chain = |n: usize, joints_first: bool| {
        let links: String = std::iter::once(link("base"))
            .chain((1..=n).map(|i| link(&format!("l{i}"))))
            .map(|l| l + "\n")
            .collect();
        let joints: String = (1..=n)
            .map(|i| {
                let parent = if i == 1 {
                    "base".into()
                } else {
                    format!("l{}", i - 1)
                };
                joint(i, &parent, &format!("l{i}")) + "\n"
            })
            .collect();
        let body = if joints_first {
            joints + &links
        } else {
            links + &joints
        };
        format!("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n{body}</robot>\n")
    };
    let (file, bytes): (&str, Vec<u8>) = match name {
        "deep_nesting" => {
            let n = 100_000;
            let text = format!(
                "<robot name=\"deep\"><link name=\"base\">{}{}</link></robot>\n",
                "<a>".repeat(n),
                "</a>".repeat(n)
            );
            ("deep_nesting.urdf", text.into_bytes())
        }
        "deep_nesting_unclosed" => {
            let text = format!("<robot name=\"deep\">{}", "<robot>".repeat(100_000));
            ("deep_nesting_unclosed.urdf", text.into_bytes())
        }
        "chain_10000_links" => ("chain_10000_links.urdf", chain(10_000, false).into_bytes()),
        "chain_1001_joints" => ("chain_1001_joints.urdf", chain(1_001, true).into_bytes()),
        "chain_1000_joints" => {
            // At the limit: 1,000 joints, 1,001 links. `{tmp}/state.json` matches it.
            let n = 1_000;
            let zeros = vec![0.0; n];
            let state = format!(
                r#"{{"R0":[0,0,0],"quat_wxyz":[1,0,0,0],"q":{q:?},"v0":[0,0,0],"w0":[0,0,0.01],"qd":{q:?}}}"#,
                q = zeros
            );
            std::fs::write(tmp.join("state.json"), state).map_err(|e| e.to_string())?;
            ("chain_1000_joints.urdf", chain(n, false).into_bytes())
        }
        "same_name_links" => {
            let links = "<link name=\"l\"/>\n".repeat(100_000);
            let text = format!("<robot name=\"same\">\n{links}</robot>\n");
            ("same_name_links.urdf", text.into_bytes())
        }
        "many_elements" => {
            let text = format!(
                "<robot name=\"many\">\n{}\n{}</robot>\n",
                link("base"),
                "<gazebo/>".repeat(100_001)
            );
            ("many_elements.urdf", text.into_bytes())
        }
        "huge_file" => {
            // 1 MiB over the size limit, most of it a comment.
            let text = format!(
                "<robot name=\"huge\"><!-- {} --></robot>\n",
                "x".repeat(MAX_URDF_BYTES + (1 << 20))
            );
            ("huge_file.urdf", text.into_bytes())
        }
        "big_comment" => {
            // The size limit exactly, nearly all of it a comment: a valid model must still
            // load (and quickly).
            let model = planar();
            let fill = MAX_URDF_BYTES - model.len() - "<!--  -->\n  ".len();
            let text = model.replacen(
                "<link name=\"base\">",
                &format!("<!-- {} -->\n  <link name=\"base\">", "x".repeat(fill)),
                1,
            );
            assert_eq!(text.len(), MAX_URDF_BYTES);
            ("big_comment.urdf", text.into_bytes())
        }
        "binary" => {
            // A PNG-like header, then deterministic noise: not UTF-8 from the first byte.
            let mut bytes = vec![0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
            let mut x: u32 = 0x1234_5678;
            bytes.extend((0..4096).map(|_| {
                x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (x >> 24) as u8
            }));
            ("binary.urdf", bytes)
        }
        "utf16" => {
            let mut bytes = vec![0xff, 0xfe];
            bytes.extend(planar().encode_utf16().flat_map(u16::to_le_bytes));
            ("utf16.urdf", bytes)
        }
        "bom" => {
            let mut bytes = "\u{feff}".as_bytes().to_vec();
            bytes.extend(planar().into_bytes());
            ("bom.urdf", bytes)
        }
        "target_scenario" => {
            // The shipped scenario with its target URDF swapped for the case's file: whatever
            // the scenario's other keys become, only the target can be at fault.
            let target = input.ok_or("target_scenario needs the case's file (a target URDF)")?;
            let src = std::fs::read_to_string(root.join("scenarios/planar_detumble.toml"))
                .map_err(|e| e.to_string())?;
            let models = root.join("models").display().to_string();
            let mut in_target = false;
            let mut swapped = false;
            let mut text = String::new();
            for line in src.lines() {
                let t = line.trim_start();
                if t.starts_with('[') {
                    in_target = t.starts_with("[target]");
                }
                let line = if in_target && !swapped && t.starts_with("urdf") {
                    swapped = true;
                    format!("urdf = '{}'", target.display())
                } else {
                    line.replace("\"../models/", &format!("\"{models}/"))
                };
                text.push_str(&line);
                text.push('\n');
            }
            if !swapped {
                return Err("scenarios/planar_detumble.toml has no [target] urdf = line".into());
            }
            ("scenario.toml", text.into_bytes())
        }
        other => {
            return Err(format!(
                "unknown generator '{other}' (known: {})",
                GENERATORS.join(", ")
            ));
        }
    };
    let path = tmp.join(file);
    std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
    Ok(path)
}

/// The TOML subset the cases files are written in (see the module doc).
mod mini_toml {
    /// A value.
    #[derive(Debug)]
    pub enum Value {
        Str(String),
        Int(i64),
        Bool(bool),
        Array(Vec<Value>),
    }

    /// One `[[case]]`: keys in order, with their line.
    pub type Table = Vec<(String, Value, usize)>;

    /// Every `[[case]]` table of `text`.
    pub fn parse(text: &str) -> Result<Vec<Table>, String> {
        let mut p = Parser {
            chars: text.chars().collect(),
            at: 0,
            line: 1,
        };
        let mut tables: Vec<Table> = Vec::new();
        loop {
            p.skip_blank();
            let Some(c) = p.peek() else {
                return Ok(tables);
            };
            let line = p.line;
            if c == '[' {
                let header = p.until_eol();
                if header.trim() != "[[case]]" {
                    return Err(format!(
                        "line {line}: only [[case]] tables are supported, not {}",
                        header.trim()
                    ));
                }
                tables.push(Vec::new());
                continue;
            }
            let key = p.key()?;
            p.skip_spaces();
            if p.next() != Some('=') {
                return Err(format!("line {line}: expected '=' after '{key}'"));
            }
            let value = p.value()?;
            p.end_of_line()?;
            let table = tables
                .last_mut()
                .ok_or_else(|| format!("line {line}: '{key}' before the first [[case]]"))?;
            if table.iter().any(|(k, _, _)| *k == key) {
                return Err(format!("line {line}: '{key}' twice in one case"));
            }
            table.push((key, value, line));
        }
    }

    struct Parser {
        chars: Vec<char>,
        at: usize,
        line: usize,
    }

    impl Parser {
        fn peek(&self) -> Option<char> {
            self.chars.get(self.at).copied()
        }

        fn next(&mut self) -> Option<char> {
            let c = self.peek()?;
            self.at += 1;
            if c == '\n' {
                self.line += 1;
            }
            Some(c)
        }

        fn skip_spaces(&mut self) {
            while matches!(self.peek(), Some(' ' | '\t')) {
                self.next();
            }
        }

        /// Spaces, newlines and comments.
        fn skip_blank(&mut self) {
            loop {
                match self.peek() {
                    Some(' ' | '\t' | '\r' | '\n') => {
                        self.next();
                    }
                    Some('#') => {
                        self.until_eol();
                    }
                    _ => return,
                }
            }
        }

        fn until_eol(&mut self) -> String {
            let mut s = String::new();
            while let Some(c) = self.peek() {
                if c == '\n' {
                    break;
                }
                s.push(c);
                self.next();
            }
            s
        }

        fn end_of_line(&mut self) -> Result<(), String> {
            self.skip_spaces();
            match self.peek() {
                None | Some('\n' | '\r') => Ok(()),
                Some('#') => {
                    self.until_eol();
                    Ok(())
                }
                Some(c) => Err(format!(
                    "line {}: unexpected '{c}' after a value",
                    self.line
                )),
            }
        }

        fn key(&mut self) -> Result<String, String> {
            let mut k = String::new();
            while let Some(c) = self.peek() {
                if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                    k.push(c);
                    self.next();
                } else {
                    break;
                }
            }
            if k.is_empty() {
                return Err(format!("line {}: expected a bare key", self.line));
            }
            Ok(k)
        }

        fn value(&mut self) -> Result<Value, String> {
            self.skip_spaces();
            let line = self.line;
            match self.peek() {
                Some('"') => self.basic_string().map(Value::Str),
                Some('\'') => {
                    self.next();
                    let mut s = String::new();
                    loop {
                        match self.next() {
                            Some('\'') => return Ok(Value::Str(s)),
                            Some('\n') | None => {
                                return Err(format!("line {line}: unterminated string"));
                            }
                            Some(c) => s.push(c),
                        }
                    }
                }
                Some('[') => {
                    self.next();
                    let mut items = Vec::new();
                    loop {
                        self.skip_blank();
                        if self.peek() == Some(']') {
                            self.next();
                            return Ok(Value::Array(items));
                        }
                        items.push(self.value()?);
                        self.skip_blank();
                        match self.next() {
                            Some(',') => {}
                            Some(']') => return Ok(Value::Array(items)),
                            _ => return Err(format!("line {}: expected ',' or ']'", self.line)),
                        }
                    }
                }
                _ => {
                    let mut word = String::new();
                    while let Some(c) = self.peek() {
                        if c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '+' {
                            word.push(c);
                            self.next();
                        } else {
                            break;
                        }
                    }
                    match word.as_str() {
                        "true" => Ok(Value::Bool(true)),
                        "false" => Ok(Value::Bool(false)),
                        w => w.replace('_', "").parse().map(Value::Int).map_err(|_| {
                            format!(
                                "line {line}: unsupported value '{w}' (strings, integers, booleans, arrays)"
                            )
                        }),
                    }
                }
            }
        }

        fn basic_string(&mut self) -> Result<String, String> {
            let line = self.line;
            self.next();
            let mut s = String::new();
            loop {
                match self.next() {
                    Some('"') => return Ok(s),
                    Some('\\') => {
                        let c = match self.next() {
                            Some('"') => '"',
                            Some('\\') => '\\',
                            Some('n') => '\n',
                            Some('t') => '\t',
                            Some('r') => '\r',
                            Some(u @ ('u' | 'U')) => {
                                let n = if u == 'u' { 4 } else { 8 };
                                let hex: String = (0..n).filter_map(|_| self.next()).collect();
                                u32::from_str_radix(&hex, 16)
                                    .ok()
                                    .and_then(char::from_u32)
                                    .ok_or_else(|| format!("line {line}: bad \\{u}{hex}"))?
                            }
                            other => {
                                return Err(format!("line {line}: unsupported escape \\{other:?}"));
                            }
                        };
                        s.push(c);
                    }
                    Some('\n') | None => return Err(format!("line {line}: unterminated string")),
                    Some(c) => s.push(c),
                }
            }
        }
    }
}
