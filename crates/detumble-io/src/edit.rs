//! Edits of a scenario document by dotted key path, as campaigns and the Python package give
//! them: `target.initial.omega_deg_s[2] = 3.0`, `uncertainty.delay_s = 0.01`. Missing tables
//! are created (a key the scenario leaves at its default may be set, one entry of a vector
//! whose default is zero too: [`ZERO_VECTORS`]); setting one form of a value removes its
//! alternatives (`omega_deg_s` replaces `omega_body_deg_s`), so an edit never makes a scenario
//! give both.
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

/// Vectors (by dotted path) that a scenario may leave out, meaning zero: an entry of one may
/// be set (`target.initial.v_w_m_s[1]`), the others then zero. Not when an alternative form
/// gives the value (`omega_body_deg_s` for `omega_deg_s`): that is not zero, and is refused.
pub const ZERO_VECTORS: &[(&str, usize)] = &[
    ("chaser.tip_offset_m", 3),
    ("chaser.initial.r_b_w_m", 3),
    ("chaser.initial.v_b_w_m_s", 3),
    ("chaser.initial.omega_deg_s", 3),
    ("chaser.initial.omega_rad_s", 3),
    ("chaser.initial.rpy_deg", 3),
    ("target.initial.r_w_m", 3),
    ("target.initial.v_w_m_s", 3),
    ("target.initial.omega_deg_s", 3),
    ("target.initial.omega_rad_s", 3),
    ("target.initial.omega_body_deg_s", 3),
    ("target.initial.rpy_deg", 3),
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
            let group = ALTERNATIVES.iter().find(|g| g.contains(&key.as_str()));
            let others = || {
                group
                    .into_iter()
                    .flat_map(|g| g.iter())
                    .filter(|o| **o != key)
            };
            if indices.is_empty() {
                for other in others() {
                    cur.remove(*other);
                }
                cur.insert(key.clone(), value);
                return Ok(());
            }
            if !cur.contains_key(key) {
                // One entry of a value the scenario gives in another form: which entry of that
                // form it would be is not a question of syntax.
                if let Some(given) = others().find(|o| cur.contains_key(**o)) {
                    return Err(format!(
                        "'{key}' is not set in the scenario, which gives '{given}' instead: vary an entry of '{given}', or the whole '{key}' (a grid of arrays)"
                    ));
                }
                let path: Vec<&str> = steps[..=i]
                    .iter()
                    .filter_map(|s| match s {
                        Step::Key(k) => Some(k.as_str()),
                        Step::Index(_) => None,
                    })
                    .collect();
                let path = path.join(".");
                match ZERO_VECTORS.iter().find(|(p, _)| *p == path) {
                    Some((_, n)) if indices.len() == 1 => {
                        cur.insert(key.clone(), toml::Value::Array(vec![0.0.into(); *n]));
                    }
                    _ => {
                        return Err(format!(
                            "'{key}' is not set in the scenario; give the whole array, not one entry"
                        ));
                    }
                }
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
    fn an_entry_of_a_zero_default_vector_may_be_set_not_one_of_another_form() {
        let mut d = doc();
        set(&mut d, "target.initial.v_w_m_s[1]", 0.5.into()).unwrap();
        assert_eq!(
            d["target"]["initial"]["v_w_m_s"],
            toml::Value::Array(vec![0.0.into(), 0.5.into(), 0.0.into()])
        );
        set(&mut d, "chaser.initial.rpy_deg[2]", 10.0.into()).unwrap();
        assert_eq!(d["chaser"]["initial"]["rpy_deg"][2].as_float(), Some(10.0));
        // The scenario's tumble is omega_rad_s: omega_deg_s[2] alone would drop the rest.
        let e = set(&mut d, "target.initial.omega_deg_s[2]", 3.0.into()).unwrap_err();
        assert!(e.contains("gives 'omega_rad_s' instead"), "{e}");
        assert!(d["target"]["initial"].get("omega_rad_s").is_some());
        // The whole vector replaces its other form.
        let mut d = doc();
        set(
            &mut d,
            "target.initial.omega_body_deg_s",
            toml::Value::Array(vec![1.0.into(); 3]),
        )
        .unwrap();
        assert!(d["target"]["initial"].get("omega_rad_s").is_none());
        set(&mut d, "target.initial.omega_body_deg_s[0]", 2.0.into()).unwrap();
        assert_eq!(
            d["target"]["initial"]["omega_body_deg_s"][0].as_float(),
            Some(2.0)
        );
    }

    #[test]
    fn bad_paths_say_why() {
        let mut d = doc();
        let e = set(&mut d, "target.initial.r_w_m[3]", 1.0.into()).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = set(&mut d, "chaser.initial.q_deg[0]", 1.0.into()).unwrap_err();
        assert!(e.contains("not set"), "{e}");
        let e = set(&mut d, "target.initial.v_w_m_s[3]", 1.0.into()).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        assert!(set(&mut d, "target..x", 1.0.into()).is_err());
        assert!(set(&mut d, "target.initial.r_w_m[x]", 1.0.into()).is_err());
        let e = set(&mut d, "target.initial.r_w_m.x", 1.0.into()).unwrap_err();
        assert!(e.contains("not a table"), "{e}");
    }
}
