//! Edits of a scenario document by dotted key path, as campaigns and the Python package give
//! them: `target.initial.omega_deg_s[2] = 3.0`, `uncertainty.delay_s = 0.01`. Missing tables
//! are created (a key the scenario leaves at its default may be set); setting one form of a
//! value removes its alternatives (`omega_deg_s` replaces `omega_rad_s`), so an edit never
//! makes a scenario give both.
//!
//! Owns the path syntax and the document surgery; what the keys mean is the loader's.

/// Keys that are alternative forms of one value: setting one removes the others of its group
/// from the same table.
pub const ALTERNATIVES: &[&[&str]] = &[
    &["omega_deg_s", "omega_rad_s", "omega_body_deg_s"],
    &["quat_wxyz", "yaw_deg", "rpy_deg"],
    &["q_deg", "q_rad"],
    &["damping_n_s_m", "restitution"],
];

/// One step of a path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

fn parse(path: &str) -> Result<Vec<Step>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!("'{part}' is not a key (letters, digits, _)"));
        }
        out.push(Step::Key(name.into()));
        let mut rest = rest;
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| format!("'{part}': an index is [number]"))?;
            let i = rest[1..close]
                .parse::<usize>()
                .map_err(|_| format!("'{part}': '{}' is not an index", &rest[1..close]))?;
            out.push(Step::Index(i));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

/// Sets `path` to `value` in `doc`. Errors say why (an index past the end of an array, a path
/// through a value that is not a table or array, an array the scenario leaves unset).
pub fn set(doc: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let steps = parse(path)?;
    let mut cur = doc;
    let mut i = 0;
    loop {
        let Step::Key(key) = &steps[i] else {
            unreachable!("parse puts a key first")
        };
        let last_key = steps[i + 1..].iter().all(|s| matches!(s, Step::Index(_)));
        if last_key {
            let indices: Vec<usize> = steps[i + 1..]
                .iter()
                .map(|s| match s {
                    Step::Index(k) => *k,
                    Step::Key(_) => unreachable!(),
                })
                .collect();
            if let Some(group) = ALTERNATIVES.iter().find(|g| g.contains(&key.as_str())) {
                for other in group.iter().filter(|o| **o != key) {
                    cur.remove(*other);
                }
            }
            if indices.is_empty() {
                cur.insert(key.clone(), value);
                return Ok(());
            }
            let mut slot = cur.get_mut(key).ok_or_else(|| {
                format!("'{key}' is not set in the scenario; give the whole array, not one entry")
            })?;
            for k in indices {
                let arr = slot
                    .as_array_mut()
                    .ok_or_else(|| format!("'{key}' is not an array"))?;
                let len = arr.len();
                slot = arr.get_mut(k).ok_or_else(|| {
                    format!("index {k} is out of range ('{key}' has {len} entries)")
                })?;
            }
            *slot = value;
            return Ok(());
        }
        let entry = cur
            .entry(key.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = entry
            .as_table_mut()
            .ok_or_else(|| format!("'{key}' is not a table"))?;
        i += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> toml::Table {
        "[target.initial]\nomega_rad_s = [0.0, 0.0, 0.1]\nr_w_m = [2.7, 0.0, 0.0]\n"
            .parse()
            .unwrap()
    }

    #[test]
    fn sets_entries_creates_tables_and_drops_alternatives() {
        let mut d = doc();
        set(&mut d, "target.initial.r_w_m[1]", 0.5.into()).unwrap();
        assert_eq!(d["target"]["initial"]["r_w_m"][1].as_float(), Some(0.5));
        set(
            &mut d,
            "target.initial.omega_deg_s",
            toml::Value::Array(vec![1.0.into(); 3]),
        )
        .unwrap();
        assert!(d["target"]["initial"].get("omega_rad_s").is_none());
        set(&mut d, "uncertainty.delay_s", 0.01.into()).unwrap();
        assert_eq!(d["uncertainty"]["delay_s"].as_float(), Some(0.01));
    }

    #[test]
    fn bad_paths_say_why() {
        let mut d = doc();
        let e = set(&mut d, "target.initial.r_w_m[3]", 1.0.into()).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = set(&mut d, "target.initial.v_w_m_s[0]", 1.0.into()).unwrap_err();
        assert!(e.contains("not set"), "{e}");
        assert!(set(&mut d, "target..x", 1.0.into()).is_err());
        assert!(set(&mut d, "target.initial.r_w_m[x]", 1.0.into()).is_err());
        let e = set(&mut d, "target.initial.r_w_m.x", 1.0.into()).unwrap_err();
        assert!(e.contains("not a table"), "{e}");
    }
}
