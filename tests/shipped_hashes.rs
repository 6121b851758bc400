//! Every shipped scenario's result, held bit for bit: a change that moves any number of any
//! shipped experiment fails here. `tests/data/shipped_hashes.tsv` holds, per scenario, an
//! FNV-1a hash of the f64 bit patterns of (1) the final state q, q̇ and the divergence flag,
//! (2) the metrics and (3) the whole record (t, q, q̇, u, output, reference, error, energy).
//!
//! The file is rewritten only on purpose, with the reason in the commit message:
//! `FLEXARM_UPDATE_HASHES=1 cargo test --release --test shipped_hashes`.

use flexarm::{simulate_toml, SimResult};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const TABLE: &str = "tests/data/shipped_hashes.tsv";

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64s(&mut self, xs: &[f64]) {
        self.word(xs.len() as u64);
        for x in xs {
            self.word(x.to_bits());
        }
    }
    fn opt(&mut self, x: Option<f64>) {
        match x {
            None => self.word(u64::MAX),
            Some(v) => self.word(v.to_bits()),
        }
    }
}

fn scenario_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            // Only runnable scenarios: a file of another kind (e.g. a table beside them) has
            // no `[plant]`.
            std::fs::read_to_string(p).is_ok_and(|t| t.contains("[plant"))
        })
        .collect();
    v.sort();
    v
}

fn hashes(r: &SimResult) -> [u64; 3] {
    let rows = r.t.len();
    let last = |t: &flexarm::Table| {
        if rows == 0 {
            Vec::new()
        } else {
            t.row(rows - 1).to_vec()
        }
    };
    let mut fin = Fnv::new();
    fin.f64s(&last(&r.q));
    fin.f64s(&last(&r.qd));
    fin.word(u64::from(r.diverged));
    fin.opt(r.diverged_at);

    let m = &r.metrics;
    let mut met = Fnv::new();
    met.f64s(&[
        m.max_error,
        m.rms_error,
        m.error_2norm,
        m.peak_torque,
        m.final_energy,
    ]);
    met.opt(m.settling_time);

    let mut rec = Fnv::new();
    rec.f64s(&r.t);
    for t in [&r.q, &r.qd, &r.u, &r.tip, &r.reference, &r.error] {
        rec.word(t.columns as u64);
        rec.f64s(&t.data);
    }
    rec.f64s(&r.energy);
    [fin.0, met.0, rec.0]
}

#[test]
fn every_shipped_scenario_is_bit_identical_to_the_recorded_hashes() {
    let mut now = BTreeMap::new();
    for path in scenario_files() {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = simulate_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        now.insert(name, hashes(&r));
    }
    assert!(
        now.len() >= 27,
        "only {} shipped scenarios found",
        now.len()
    );
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(TABLE);
    let render = |m: &BTreeMap<String, [u64; 3]>| {
        let mut s = String::from("# scenario\tfinal_state\tmetrics\trecord\n");
        for (k, [a, b, c]) in m {
            s.push_str(&format!("{k}\t{a:016x}\t{b:016x}\t{c:016x}\n"));
        }
        s
    };
    if std::env::var_os("FLEXARM_UPDATE_HASHES").is_some() {
        std::fs::write(&file, render(&now)).unwrap_or_else(|e| panic!("{TABLE}: {e}"));
        return;
    }
    let held = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{TABLE}: {e}"));
    let mut want = BTreeMap::new();
    for line in held
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let f: Vec<&str> = line.split('\t').collect();
        assert_eq!(f.len(), 4, "{TABLE}: bad line {line:?}");
        let h = |s: &str| u64::from_str_radix(s, 16).unwrap_or_else(|e| panic!("{s}: {e}"));
        want.insert(f[0].to_string(), [h(f[1]), h(f[2]), h(f[3])]);
    }
    let mut moved = Vec::new();
    for (name, got) in &now {
        match want.get(name) {
            None => moved.push(format!("{name}: no recorded hash (new scenario?)")),
            Some(w) => {
                for (i, what) in ["final state", "metrics", "record"].iter().enumerate() {
                    if w[i] != got[i] {
                        moved.push(format!("{name}: {what} moved"));
                    }
                }
            }
        }
    }
    for name in want.keys().filter(|k| !now.contains_key(*k)) {
        moved.push(format!("{name}: recorded but no longer shipped"));
    }
    assert!(
        moved.is_empty(),
        "shipped results changed:\n  {}\n(if on purpose: FLEXARM_UPDATE_HASHES=1, and say why in the commit)",
        moved.join("\n  ")
    );
}
