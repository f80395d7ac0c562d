//! The simulated human's measurement chain: reaction/sensor delay (ring buffer), white Gaussian noise
//! (seeded), and the robot's first-order filter. All allocation-free after construction. And the
//! human agents of the closed loop ([`PrescribedHuman`], [`ImpedanceHuman`]).

use nalgebra::SVector;

mod agents;

pub use agents::{
    world_xyz, HumanDriveFrom, HumanImpedance, ImpedanceHuman, ImpedanceSettings, PoseSource,
    PrescribedHuman,
};

/// A small seeded pseudo-random generator: xoshiro256** (Blackman & Vigna), seeded by SplitMix64.
/// Deterministic on every platform; `stream` separates independent sequences from one seed (the sweep
/// seeds run `i` with `(seed, i)`). Normal deviates by the Box–Muller transform.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

fn splitmix(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator for `(seed, stream)`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut x = seed ^ splitmix(&mut stream.wrapping_mul(0xD1B5_4A32_D192_ED03).clone());
        let mut s = [0u64; 4];
        for v in &mut s {
            *v = splitmix(&mut x);
        }
        if s == [0; 4] {
            s[0] = 1;
        }
        Self { s, spare: None }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let r = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        r
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi]`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A standard normal deviate (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// The force measurement seen by the robot:
///
/// ```text
/// z_k = f_h(t_k − d) + n_k,   n_k ~ N(0, σ² I)           (delay d = round(delay/dt) ticks)
/// y_k = y_{k−1} + a (z_k − y_{k−1}),  a = 1 − e^{−2π f_c dt}   (a = 1 without filter), y_0 = z_0
/// ```
///
/// Before `d` ticks have passed the oldest sample (the initial force) is repeated.
#[derive(Debug, Clone)]
pub struct ForceSensor<const N: usize = 2> {
    ring: Vec<SVector<f64, N>>,
    head: usize,
    filled: usize,
    sigma: f64,
    a: f64,
    y: SVector<f64, N>,
    started: bool,
    rng: Rng,
}

impl<const N: usize> ForceSensor<N> {
    /// A sensor with `delay_ticks` of delay, noise `sigma` (N), filter cut-off `filter_hz` (0 = none)
    /// at sample period `dt` (s), noise generator `rng`.
    pub fn new(delay_ticks: usize, sigma: f64, filter_hz: f64, dt: f64, rng: Rng) -> Self {
        let a = if filter_hz > 0.0 {
            1.0 - (-std::f64::consts::TAU * filter_hz * dt).exp()
        } else {
            1.0
        };
        Self {
            ring: vec![SVector::zeros(); delay_ticks + 1],
            head: 0,
            filled: 0,
            sigma,
            a,
            y: SVector::zeros(),
            started: false,
            rng,
        }
    }

    /// Records the true force of this tick and returns the measurement (N). Allocation-free.
    #[inline]
    pub fn measure(&mut self, f_true: &SVector<f64, N>) -> SVector<f64, N> {
        let n = self.ring.len();
        self.ring[self.head] = *f_true;
        self.filled = (self.filled + 1).min(n);
        // The oldest stored sample: d ticks ago once the ring is full, else the first one.
        let oldest = if self.filled == n {
            (self.head + 1) % n
        } else {
            0
        };
        let delayed = self.ring[oldest];
        self.head = (self.head + 1) % n;
        let mut z = delayed;
        if self.sigma > 0.0 {
            for i in 0..N {
                z[i] += self.sigma * self.rng.normal();
            }
        }
        if self.started {
            self.y += (z - self.y) * self.a;
        } else {
            self.y = z;
            self.started = true;
        }
        self.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_ring_returns_the_sample_d_ticks_ago() {
        let mut s = ForceSensor::new(3, 0.0, 0.0, 1e-3, Rng::new(1, 0));
        let out: Vec<f64> = (0..8)
            .map(|k| s.measure(&nalgebra::Vector2::new(k as f64, 0.0))[0])
            .collect();
        assert_eq!(out, vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn normal_deviates_have_unit_variance() {
        let mut r = Rng::new(7, 3);
        let n = 200_000;
        let (mut m, mut v) = (0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            m += z;
            v += z * z;
        }
        m /= n as f64;
        v = v / n as f64 - m * m;
        assert!(m.abs() < 0.01 && (v - 1.0).abs() < 0.01, "{m} {v}");
    }

    #[test]
    fn streams_differ_and_repeat() {
        let a: Vec<u64> = (0..4).map(|_| Rng::new(5, 1).next_u64()).collect();
        assert!(a.iter().all(|x| *x == a[0]));
        assert_ne!(Rng::new(5, 1).next_u64(), Rng::new(5, 2).next_u64());
    }
}
