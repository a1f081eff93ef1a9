//! Which parameters run K gets. The grid keys form a full factorial of `cells` cells, the first
//! grid key (in file order) varying slowest; run K is sample `K mod runs` of cell `K div runs`
//! (cell-major). Its random keys are drawn, in file order, from ChaCha stream K of the
//! campaign seed, and its noise seed is the campaign's noise base plus K: everything about run
//! K follows from (campaign seed, K) alone, so any subset of runs (a shard, `--only K`) is
//! drawn exactly as in the whole campaign.
//!
//! Owns the index arithmetic and the draws; no file, no scenario.

use super::file::{CampaignDef, Dist};
use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// Noise seeds stay below this (the scenario range table's bound for numbers under no rule).
pub const SEED_SPAN: u64 = 1_000_000_000_000;
/// Most draws of a truncated normal before it gives up and takes the nearest end (never
/// reached in practice: the truncation keeps at least 1e-3 of the mass, so 10^5 draws miss
/// with probability e^-100).
const MAX_REJECTIONS: usize = 100_000;

/// One run's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Realised {
    /// Run index K.
    pub index: u64,
    /// Its noise seed (`uncertainty.seed`).
    pub seed: u64,
    /// One value per `[vary]` key, in file order.
    pub values: Vec<toml::Value>,
}

/// The runs of a campaign.
#[derive(Debug, Clone)]
pub struct Plan {
    def: CampaignDef,
    /// Grid sizes of the grid keys, in file order.
    grid_sizes: Vec<u64>,
    cells: u64,
    noise_base: u64,
}

/// SplitMix64: spreads a seed (1, 2, 3, ...) over the whole range.
fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform number in [0, 1).
fn unit(rng: &mut ChaCha20Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn std_normal(rng: &mut ChaCha20Rng) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]: a finite logarithm
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A grid value as the scenario takes it.
pub fn grid_value(v: &serde_json::Value) -> toml::Value {
    match v {
        serde_json::Value::Bool(b) => toml::Value::Boolean(*b),
        serde_json::Value::String(s) => toml::Value::String(s.clone()),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        serde_json::Value::Array(a) => toml::Value::Array(a.iter().map(grid_value).collect()),
        // Refused when the campaign is read.
        other => toml::Value::String(other.to_string()),
    }
}

impl Plan {
    /// The plan of a checked campaign.
    pub fn new(def: &CampaignDef) -> Self {
        let grid_sizes: Vec<u64> = def
            .vary
            .iter()
            .filter_map(|v| match &v.dist {
                Dist::Grid(g) => Some(g.len() as u64),
                _ => None,
            })
            .collect();
        Self {
            cells: grid_sizes.iter().product(),
            grid_sizes,
            noise_base: splitmix(def.seed ^ 0x6e6f_6973_6500_0000) % SEED_SPAN,
            def: def.clone(),
        }
    }

    /// The campaign.
    pub fn def(&self) -> &CampaignDef {
        &self.def
    }

    /// Grid cells (1 without grid keys).
    pub fn cells(&self) -> u64 {
        self.cells
    }

    /// Runs of the whole campaign.
    pub fn total(&self) -> u64 {
        self.cells * self.def.runs
    }

    /// The grid indices of cell `c`, one per grid key in file order (the first slowest).
    pub fn cell_digits(&self, mut c: u64) -> Vec<u64> {
        let mut d = vec![0; self.grid_sizes.len()];
        for (slot, n) in d.iter_mut().zip(&self.grid_sizes).rev() {
            *slot = c % n;
            c /= n;
        }
        d
    }

    /// Run `k`'s parameters (`k < total()`).
    pub fn realise(&self, k: u64) -> Realised {
        let digits = self.cell_digits(k / self.def.runs);
        let mut grid = digits.into_iter();
        let mut rng = ChaCha20Rng::seed_from_u64(self.def.seed);
        rng.set_stream(k);
        let values = self
            .def
            .vary
            .iter()
            .map(|v| match &v.dist {
                Dist::Grid(g) => grid_value(&g[grid.next().unwrap_or(0) as usize]),
                Dist::Uniform([lo, hi]) => toml::Value::Float(lo + (hi - lo) * unit(&mut rng)),
                Dist::Normal {
                    normal: [m, sd],
                    truncate,
                } => {
                    let x = match truncate {
                        None => m + sd * std_normal(&mut rng),
                        Some([lo, hi]) => (0..MAX_REJECTIONS)
                            .map(|_| m + sd * std_normal(&mut rng))
                            .find(|x| x >= lo && x <= hi)
                            .unwrap_or_else(|| m.clamp(*lo, *hi)),
                    };
                    toml::Value::Float(x)
                }
            })
            .collect();
        Realised {
            index: k,
            seed: (self.noise_base + k) % SEED_SPAN,
            values,
        }
    }

    /// The edits that make run `r`'s scenario: every varied key, then the noise seed.
    pub fn edits(&self, r: &Realised) -> Vec<(String, toml::Value)> {
        let mut e: Vec<(String, toml::Value)> = self
            .def
            .vary
            .iter()
            .zip(&r.values)
            .map(|(v, x)| (v.key.clone(), x.clone()))
            .collect();
        e.push((
            "uncertainty.seed".into(),
            toml::Value::Integer(r.seed as i64),
        ));
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::file::parse;

    fn plan() -> Plan {
        Plan::new(
            &parse(
                r#"
scenario = "s.toml"
runs = 3
seed = 7
[vary]
"a.x" = { grid = [1, 2] }
"a.u" = { uniform = [2.0, 8.0] }
"a.y" = { grid = ["p", "q", "r"] }
"a.n" = { normal = [0.0, 1.0], truncate = [-0.5, 0.5] }
"#,
                "c.toml",
                "c",
            )
            .unwrap(),
        )
    }

    #[test]
    fn cell_major_full_factorial_first_key_slowest() {
        let p = plan();
        assert_eq!((p.cells(), p.total()), (6, 18));
        assert_eq!(p.cell_digits(0), [0, 0]);
        assert_eq!(p.cell_digits(1), [0, 1]);
        assert_eq!(p.cell_digits(3), [1, 0]);
        assert_eq!(p.cell_digits(5), [1, 2]);
        // Runs 0, 1, 2 share cell 0; run 3 starts cell 1.
        let r: Vec<Realised> = (0..18).map(|k| p.realise(k)).collect();
        for x in &r[..3] {
            assert_eq!(x.values[0], toml::Value::Integer(1));
            assert_eq!(x.values[2], toml::Value::String("p".into()));
        }
        assert_eq!(r[3].values[2], toml::Value::String("q".into()));
        assert_eq!(r[17].values[0], toml::Value::Integer(2));
        assert_eq!(r[17].values[2], toml::Value::String("r".into()));
        for x in &r {
            let u = x.values[1].as_float().unwrap();
            let n = x.values[3].as_float().unwrap();
            assert!((2.0..8.0).contains(&u) && (-0.5..=0.5).contains(&n));
        }
        let seeds: std::collections::HashSet<u64> = r.iter().map(|x| x.seed).collect();
        assert_eq!(seeds.len(), 18, "every run has its own noise seed");
    }

    #[test]
    fn a_run_depends_on_the_campaign_seed_and_its_index_alone() {
        let p = plan();
        // The same run drawn alone, in another order, or by another plan of the same campaign.
        let q = Plan::new(p.def());
        assert_eq!(p.realise(11), q.realise(11));
        let backwards: Vec<Realised> = (0..18).rev().map(|k| q.realise(k)).collect();
        assert_eq!(backwards[18 - 1 - 4], p.realise(4));
        assert_ne!(p.realise(0).values[1], p.realise(1).values[1]);
        let mut other = p.def().clone();
        other.seed = 8;
        assert_ne!(
            Plan::new(&other).realise(0).values[1],
            p.realise(0).values[1]
        );
        let e = p.edits(&p.realise(2));
        assert_eq!(e.last().unwrap().0, "uncertainty.seed");
        assert_eq!(e[0].0, "a.x");
    }
}
