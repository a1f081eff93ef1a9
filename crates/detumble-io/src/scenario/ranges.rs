//! Every number of a scenario, checked before anything is built: finite, and within the range
//! its unit allows ([`RULES`], by key name or unit suffix; the README's table is this table).
//! The ranges are wide (a spacecraft is not 10⁸ kg, nor a rate 10⁴ deg/s): they catch typos
//! and hostile input that would otherwise run as physics (`mass = 1e-300`, `omega = 1e308`).
//!
//! Owns the walk over the parsed TOML document and the table; knows nothing of what the keys
//! build.

/// One range: keys it applies to (an exact key name, or a unit suffix starting with `_`), the
/// bounds of the value (or of its absolute value), and the unit for messages.
#[derive(Debug, Clone, Copy)]
pub struct Rule {
    /// Key name (`friction_mu`) or unit suffix (`_kg`).
    pub key: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// Bounds apply to |value|.
    pub abs: bool,
    /// Unit, for messages.
    pub unit: &'static str,
}

const fn r(key: &'static str, min: f64, max: f64, abs: bool, unit: &'static str) -> Rule {
    Rule {
        key,
        min,
        max,
        abs,
        unit,
    }
}

/// The ranges, first match wins: exact key names, then unit suffixes. Numbers under no rule
/// must still be finite and within ±1e12.
pub const RULES: &[Rule] = &[
    r("friction_mu", 0.0, 10.0, false, ""),
    r("restitution", 0.0, 1.0, false, ""),
    r("free_damping_ratio", 0.0, 100.0, false, ""),
    r("inner_zeta", 0.0, 100.0, false, ""),
    r("finish_fraction", 0.0, 1.0, false, ""),
    r("reach_fraction", 0.0, 1.0, false, ""),
    r("sigma_min", 0.0, 1e3, false, ""),
    r("exponent", 1.0, 1.5, false, ""),
    r("hunt_crossley_damping_s_m", 0.0, 1e3, false, "s/m"),
    r("slip_velocity_m_s", 1e-9, 10.0, false, "m/s"),
    r("tip_radius_m", 0.0, 1.0, false, "m"),
    r("box_half_extents_m", 1e-3, 1e3, false, "m"),
    r("dt_s", 1e-7, 1.0, false, "s"),
    r("duration_s", 1e-6, 1e7, false, "s"),
    r("control_period_s", 1e-7, 10.0, false, "s"),
    r("stiffness_n_m", 1e-6, 1e15, false, "N/m"),
    r("contact_stiffness_n_m", 1e-6, 1e15, false, "N/m"),
    r("damping_n_s_m", 0.0, 1e12, false, "N s/m"),
    r("contact_damping_n_s_m", 0.0, 1e12, false, "N s/m"),
    r("tau_max", 0.0, 1e7, false, "N m"),
    r("torque_limit_nm", 0.0, 1e7, false, "N m"),
    r("log_every", 1.0, 1e12, false, ""),
    r("kp_nm_rad", 0.0, 1e9, false, "N m/rad"),
    r("kd_nm_s_rad", 0.0, 1e9, false, "N m s/rad"),
    r("inner_omega_rad_s", 0.0, 1e5, false, "rad/s"),
    r("omega_n_rad_s", 0.0, 1e5, false, "rad/s"),
    r("check_every", 1.0, 1e12, false, ""),
    r("_kg", 1e-3, 1e7, false, "kg"),
    r("_kg_m2", 0.0, 1e9, true, "kg m^2"),
    r("_deg_s", 0.0, 1e3, true, "deg/s"),
    r("_rad_s", 0.0, 1e3f64.to_radians(), true, "rad/s"),
    r("_deg", 0.0, 1e4, true, "deg"),
    r("_rad", 0.0, 1e4f64.to_radians(), true, "rad"),
    r("_m_s2", 0.0, 1e3, true, "m/s^2"),
    r("_m_s", 0.0, 1e3, true, "m/s"),
    r("_m", 0.0, 1e4, true, "m"),
    r("_s", 0.0, 1e7, false, "s"),
    r("_n", 0.0, 1e6, true, "N"),
];

/// The rule for a key name, if any.
pub fn rule_for(key: &str) -> Option<&'static Rule> {
    RULES
        .iter()
        .find(|r| !r.key.starts_with('_') && r.key == key)
        .or_else(|| {
            RULES
                .iter()
                .find(|r| r.key.starts_with('_') && key.ends_with(r.key))
        })
}

/// Bound for numbers under no rule.
const ANY: f64 = 1e12;

/// Checks every number of the document; `Err((key path, reason))` for the first bad one.
pub fn check(doc: &toml::Table) -> Result<(), (String, String)> {
    for (k, v) in doc {
        walk(v, k, k)?;
    }
    Ok(())
}

fn walk(v: &toml::Value, path: &str, key: &str) -> Result<(), (String, String)> {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                walk(v, &format!("{path}.{k}"), k)?;
            }
            Ok(())
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                walk(v, &format!("{path}[{i}]"), key)?;
            }
            Ok(())
        }
        toml::Value::Float(x) => number(*x, path, key),
        toml::Value::Integer(i) => number(*i as f64, path, key),
        _ => Ok(()),
    }
}

fn number(x: f64, path: &str, key: &str) -> Result<(), (String, String)> {
    if !x.is_finite() {
        return Err((path.into(), format!("must be a finite number (got {x})")));
    }
    let Some(rule) = rule_for(key) else {
        if x.abs() > ANY {
            return Err((path.into(), format!("{x:e} is beyond ±{ANY:e}")));
        }
        return Ok(());
    };
    let v = if rule.abs { x.abs() } else { x };
    if v < rule.min || v > rule.max {
        let unit = if rule.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", rule.unit)
        };
        let range = if rule.abs {
            format!("|value| <= {:e}{unit}", rule.max)
        } else {
            format!("{:e} to {:e}{unit}", rule.min, rule.max)
        };
        return Err((path.into(), format!("{x:e} is out of range ({range})")));
    }
    Ok(())
}

/// The table in Markdown (`| key or unit suffix | allowed | unit |`), rules in the order they
/// are tried, and a last row for numbers under no rule. The README's table is this text
/// (`crates/detumble-cli/tests/docs_are_true.rs` checks it).
pub fn markdown() -> String {
    let mut out = String::from("| key or unit suffix | allowed | unit |\n|---|---|---|\n");
    for r in RULES {
        let range = if r.abs {
            format!("\\|x\\| ≤ {}", number_text(r.max))
        } else {
            format!("{} ≤ x ≤ {}", number_text(r.min), number_text(r.max))
        };
        out.push_str(&format!("| `{}` | {range} | {} |\n", r.key, r.unit));
    }
    out.push_str(&format!(
        "| any other number | \\|x\\| ≤ {} |  |\n",
        number_text(ANY)
    ));
    out
}

/// A bound as a reader wants it: `0`, `1`, `10`, `1000`, `1e-3`, `1e7`, `1.5`; a converted
/// bound (`1e3 deg/s` in rad/s) to four digits, `17.45…`.
fn number_text(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    let exp: i32 = exp.parse().expect("an integer exponent");
    let plain = (-2..=3).contains(&exp);
    if mantissa.len() <= 4 {
        if plain { format!("{x}") } else { sci }
    } else if plain {
        let digits = (3 - exp).max(0) as usize;
        format!("{x:.digits$}…")
    } else {
        let m = format!("{x:.3e}");
        m.replacen('e', "…e", 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(s: &str) -> toml::Table {
        s.parse().unwrap()
    }

    #[test]
    fn names_the_key_path_of_the_first_bad_number() {
        let e = check(&doc("[t.initial]\nomega_deg_s = [0.0, 0.0, nan]\n")).unwrap_err();
        assert_eq!(e.0, "t.initial.omega_deg_s[2]");
        assert!(e.1.contains("finite"), "{}", e.1);
        let e = check(&doc("[target]\nmass_kg = 1e-300\n")).unwrap_err();
        assert_eq!(e.0, "target.mass_kg");
        assert!(e.1.contains("kg"), "{}", e.1);
        let e = check(&doc("[c]\nyaw_deg = 1e308\n")).unwrap_err();
        assert!(e.1.contains("deg"), "{}", e.1);
        assert!(
            check(&doc(
                "[c]\nomega_deg_s = [0.0, 0.0, 5.0]\nyaw_deg = -30.0\n"
            ))
            .is_ok()
        );
        let e = check(&doc("[sim]\ndt_s = 1e-300\n")).unwrap_err();
        assert_eq!(e.0, "sim.dt_s");
        assert!(check(&doc("[x]\nwhatever = 1e13\n")).is_err());
    }

    #[test]
    fn exact_names_win_over_suffixes() {
        assert_eq!(
            rule_for("slip_velocity_m_s").unwrap().key,
            "slip_velocity_m_s"
        );
        assert_eq!(rule_for("v_b_w_m_s").unwrap().key, "_m_s");
        assert_eq!(rule_for("r_w_m").unwrap().key, "_m");
        assert_eq!(rule_for("accel_m_s2").unwrap().key, "_m_s2");
        assert!(markdown().contains("`_kg`"));
    }

    #[test]
    fn bounds_read_as_written() {
        let t = |x: f64| number_text(x);
        assert_eq!(t(0.0), "0");
        assert_eq!(t(1.0), "1");
        assert_eq!(t(1e3), "1000");
        assert_eq!(t(1e4), "1e4");
        assert_eq!(t(1e-3), "1e-3");
        assert_eq!(t(1e-9), "1e-9");
        assert_eq!(t(1.5), "1.5");
        assert_eq!(t(0.5), "0.5");
        assert_eq!(t(1e3f64.to_radians()), "17.45…");
        assert_eq!(t(1e4f64.to_radians()), "174.5…");
        assert_eq!(t(std::f64::consts::PI * 1e5), "3.142…e5");
        let md = markdown();
        assert!(md.contains("| `_kg` | 1e-3 ≤ x ≤ 1e7 | kg |"), "{md}");
        assert!(md.contains("| `_deg_s` | \\|x\\| ≤ 1000 | deg/s |"), "{md}");
        assert!(
            md.ends_with("| any other number | \\|x\\| ≤ 1e12 |  |\n"),
            "{md}"
        );
    }
}
