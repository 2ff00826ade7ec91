//! A plan: every run of a study (scenario configurations and replicates),
//! the stable keys, the derived seeds and the shard partition.

use sha2::{Digest, Sha256};
use std::path::Path;

/// One scenario configuration: a base scenario with overrides applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The base scenario's name (built-in name or file stem).
    pub scenario: String,
    /// Extra descriptive columns (the thesis uses `experiment` and `team`).
    pub labels: Vec<(String, String)>,
    /// The varied parameters: dotted path and value. They are part of the key.
    pub params: Vec<(String, toml::Value)>,
    /// The scenario text after every override (validated).
    pub text: String,
    /// The name diagnostics use for this scenario.
    pub origin: String,
    /// SHA-256 of `text`, hex.
    pub sha256: String,
}

/// One run: a group and a replicate seed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Run {
    pub key: String,
    pub group: usize,
    /// The replicate number from the sweep's `seeds`.
    pub rep: u64,
    /// The simulation seed, derived from the key.
    pub seed: u64,
}

/// Every run of a sweep or experiment, in canonical order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The study that made the plan: its name (`sweep`, `compare`, ...),
    /// recorded in the manifest. The engine runs every plan alike.
    pub kind: String,
    pub name: String,
    pub description: String,
    /// The sweep file's text (or the thesis options), kept in the manifest.
    pub source: String,
    pub label_columns: Vec<String>,
    pub param_columns: Vec<String>,
    pub groups: Vec<Group>,
    /// Groups in order, each with its replicates in `seeds` order.
    pub runs: Vec<Run>,
    /// The analysis plan the study fixed before its runs (name, version,
    /// hash), recorded in the manifest; None for a study without one.
    pub analysis_plan: Option<String>,
}

/// How a parameter value is written in keys and CSV cells: strings bare,
/// everything else as inline TOML.
pub fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The stable key of a run: the base scenario, each varied parameter as
/// `path=value` (TOML inline syntax) and the replicate, joined by `;`.
pub fn run_key(scenario: &str, params: &[(String, toml::Value)], rep: u64) -> String {
    let mut k = scenario.to_string();
    for (p, v) in params {
        k.push(';');
        k.push_str(p);
        k.push('=');
        k.push_str(&v.to_string());
    }
    k.push_str(&format!(";seed={rep}"));
    k
}

fn hash64(domain: &str, key: &str) -> u64 {
    let mut h = Sha256::new();
    h.update(domain.as_bytes());
    h.update([0u8]);
    h.update(key.as_bytes());
    let d = h.finalize();
    u64::from_le_bytes(d[..8].try_into().expect("32-byte digest"))
}

/// The simulation seed of a run: 53 bits of SHA-256 of its key (53 so that
/// every tool reading the CSV, floats included, keeps it exact).
pub fn derive_seed(key: &str) -> u64 {
    hash64("forage-lab seed v1", key) & ((1u64 << 53) - 1)
}

/// Which shard (0-based, of `n`) a key belongs to.
pub fn shard_of(key: &str, n: u64) -> u64 {
    hash64("forage-lab shard v1", key) % n.max(1)
}

/// Hex SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// A shard `K/N` (1-based K, as written on the command line).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("shard `{s}`: write K/N, e.g. 2/8"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("shard `{s}`: K is not a number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard `{s}`: N is not a number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard `{s}`: need 1 <= K <= N"));
        }
        Ok(Shard { index: k, count: n })
    }

    pub fn contains(&self, key: &str) -> bool {
        shard_of(key, self.count) == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Plan {
    /// A hash over everything that determines the results: every key, its
    /// seed and the hash of its resolved scenario.
    pub fn sha256(&self) -> String {
        let mut s = String::new();
        for r in &self.runs {
            s.push_str(&format!(
                "{}\t{}\t{}\n",
                r.key, r.seed, self.groups[r.group].sha256
            ));
        }
        sha256_hex(s.as_bytes())
    }

    /// Builds runs for the groups (each with every replicate), in order.
    pub fn expand(mut self, reps: &[u64]) -> Plan {
        self.runs.clear();
        for (gi, g) in self.groups.iter().enumerate() {
            for &rep in reps {
                let key = run_key(&g.scenario, &g.params, rep);
                let seed = derive_seed(&key);
                self.runs.push(Run {
                    key,
                    group: gi,
                    rep,
                    seed,
                });
            }
        }
        self
    }

    /// Builds runs like [`Plan::expand`], but with **common random numbers**:
    /// a run's seed depends only on its base scenario and replicate, never on
    /// the varied parameters. Every configuration of one replicate then sees
    /// the same puck layout and the same robot start poses (both are drawn
    /// from the seed alone), so configurations can be compared pair by pair.
    /// The keys stay distinct (they still name the parameters).
    pub fn expand_paired(self, reps: &[u64]) -> Plan {
        self.expand_common(reps, |g| g.scenario.clone())
    }

    /// Common random numbers by block: every run of replicate r whose group
    /// has the same `block` gets the seed of `BLOCK;seed=r` (for
    /// [`Plan::expand_paired`] the block is the base scenario, so the seed
    /// is that of the scenario's own key).
    pub fn expand_common(self, reps: &[u64], block: impl Fn(&Group) -> String) -> Plan {
        let mut plan = self.expand(reps);
        for r in &mut plan.runs {
            r.seed = derive_seed(&format!("{};seed={}", block(&plan.groups[r.group]), r.rep));
        }
        plan
    }
}

/// Finds a base scenario: a file beside the sweep file, a file as given, or
/// a built-in. Returns (name, origin, text).
pub fn resolve_base(b: &str, dir: Option<&Path>) -> Result<(String, String, String), String> {
    let mut candidates = Vec::new();
    if let Some(d) = dir {
        candidates.push(d.join(b));
    }
    candidates.push(Path::new(b).to_path_buf());
    for c in candidates {
        if c.is_file() {
            let text = forage_scenario::read_text(&c, "scenario").map_err(|d| d.to_string())?;
            let name = c
                .file_stem()
                .map_or(b.to_string(), |s| s.to_string_lossy().into_owned());
            return Ok((name, c.display().to_string(), text));
        }
    }
    match forage_scenario::builtin(b) {
        Some(bi) => Ok((
            bi.name.to_string(),
            format!("{}.toml", bi.name),
            bi.text.to_string(),
        )),
        None => Err(format!(
            "`{b}` is neither a file nor a built-in scenario (see `forage list`)"
        )),
    }
}
