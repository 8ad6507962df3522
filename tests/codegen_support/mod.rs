//! Shared helpers of the code generator's integration tests: strategy, ablation and fixture
//! sources, a seeded generator of sensor vectors, and bit-exact command comparison.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use yawc_runtime::{Command, Sensors};

/// `strategies/<file>` of this checkout.
pub fn strategy_path(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("strategies")
        .join(file)
}

/// Every `strategies/*.yaw`, sorted, with its text.
pub fn strategy_sources() -> Vec<(String, String)> {
    yaw_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies"))
}

/// Every `strategies/ablation/*.yaw` (the report's ablation variants), sorted, with its text.
pub fn ablation_sources() -> Vec<(String, String)> {
    yaw_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies/ablation"))
}

/// Every text compiled into `yawc-strategies`: the strategies, the ablation variants and the
/// code generator's fixtures, in that order.
pub fn compiled_sources() -> Vec<(String, String)> {
    let mut sources = strategy_sources();
    sources.extend(ablation_sources());
    sources.extend(fixture_sources());
    sources
}

/// The code generator's fixtures `codegen/tests/fixtures/*.yaw`, sorted, with their text.
pub fn fixture_sources() -> Vec<(String, String)> {
    yaw_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("codegen/tests/fixtures"))
}

/// `codegen/tests/fixtures/<file>` of this checkout.
pub fn fixture_path(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("codegen/tests/fixtures")
        .join(file)
}

fn yaw_files(dir: &Path) -> Vec<(String, String)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("the directory exists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaw"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (
                name,
                std::fs::read_to_string(&p).expect("strategy readable"),
            )
        })
        .collect()
}

/// splitmix64: small, seeded, dependency-free.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }

    /// A value that is usually `x`, sometimes NaN, ±∞, 0 or huge (rate `p`).
    pub fn corrupt(&mut self, x: f64, p: f64) -> f64 {
        if !self.chance(p) {
            return x;
        }
        match self.next_u64() % 6 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => 1e300,
            _ => -x * 1e6,
        }
    }
}

/// A sensor vector a car at 0–40 m/s may produce (and somewhat beyond), each value corrupted
/// with probability `p_bad`.
pub fn random_sensors(rng: &mut Rng, p_bad: f64) -> Sensors {
    let mut s = Sensors {
        vx: rng.uniform(-1.0, 40.0),
        vy: rng.uniform(-3.0, 3.0),
        yaw_rate: rng.uniform(-1.0, 1.0),
        beta: rng.uniform(-0.3, 0.3),
        beta_dot: rng.uniform(-2.0, 2.0),
        ax: rng.uniform(-10.0, 10.0),
        ay: rng.uniform(-10.0, 10.0),
        delta_f: rng.uniform(-0.3, 0.3),
        vx_des: rng.uniform(0.0, 40.0),
        fz: [0.0; 4],
        mu: [0.0; 4],
        omega: [0.0; 4],
        alpha: [0.0; 4],
    };
    for i in 0..4 {
        s.fz[i] = rng.uniform(-100.0, 8000.0);
        s.mu[i] = rng.uniform(0.0, 1.2);
        s.omega[i] = rng.uniform(-20.0, 150.0);
        s.alpha[i] = rng.uniform(-0.2, 0.2);
    }
    s.vx = rng.corrupt(s.vx, p_bad);
    s.yaw_rate = rng.corrupt(s.yaw_rate, p_bad);
    s.beta = rng.corrupt(s.beta, p_bad);
    s.beta_dot = rng.corrupt(s.beta_dot, p_bad);
    s.delta_f = rng.corrupt(s.delta_f, p_bad);
    s.vx_des = rng.corrupt(s.vx_des, p_bad);
    for i in 0..4 {
        s.fz[i] = rng.corrupt(s.fz[i], p_bad);
        s.mu[i] = rng.corrupt(s.mu[i], p_bad);
        s.omega[i] = rng.corrupt(s.omega[i], p_bad);
        s.alpha[i] = rng.corrupt(s.alpha[i], p_bad);
    }
    s
}

/// A control period: usually 1 ms, sometimes odd (including 0, negative and NaN).
pub fn random_dt(rng: &mut Rng, p_bad: f64) -> f64 {
    if rng.chance(p_bad) {
        match rng.next_u64() % 4 {
            0 => 0.0,
            1 => -0.001,
            2 => f64::NAN,
            _ => rng.uniform(0.0001, 0.05),
        }
    } else {
        0.001
    }
}

/// Every field of a command as raw bits, so NaN == NaN and 0.0 != −0.0.
pub fn command_bits(c: &Command) -> [u64; 12] {
    [
        c.torque[0].to_bits(),
        c.torque[1].to_bits(),
        c.torque[2].to_bits(),
        c.torque[3].to_bits(),
        c.mu.to_bits(),
        c.yaw_rate_des.to_bits(),
        c.sideslip_des.to_bits(),
        c.correction.to_bits(),
        c.fx_des.to_bits(),
        c.mz_des.to_bits(),
        c.allocation_residual.to_bits(),
        u64::from(c.fallback),
    ]
}
