//! The Gaussian radial-basis-function network `φ(z)` of eq. `kappa`.

use crate::error::{bad, Result};
use crate::settings::{RbfLayout, RbfSettings};

/// A Gaussian RBF network with `m` nodes on inputs of dimension `d`:
///
/// ```text
/// φ_j(z) = exp(−‖z − c_j‖² / (2 b_j²)),   j = 1 … m,   0 < φ_j ≤ 1
/// ```
///
/// `c_j ∈ ℝᵈ` are the centres and `b_j > 0` the widths (same units as `z`: rad, rad/s, mixed for
/// `z = [e, ė, e_c]`). The paper (eq. `kappa`) states only `m = 20`; the layout is a setting
/// ([`RbfSettings`]). Evaluation allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct RbfNetwork {
    dim: usize,
    /// Centres, row-major `m × d`.
    centers: Vec<f64>,
    /// `1 / (2 b_j²)` for each node.
    inv_two_b2: Vec<f64>,
    widths: Vec<f64>,
    /// `Some((c_0, Δ))` when the centres are `c_j = (c_0 + jΔ)·1` with one common width: `φ` is then
    /// evaluated with 3 exponentials and a product recurrence instead of `m` exponentials.
    diagonal: Option<(f64, f64)>,
}

/// The `k`-th element (1-based) of the van der Corput sequence in base `base`, in `[0, 1)`.
fn radical_inverse(mut k: usize, base: usize) -> f64 {
    let mut f = 1.0;
    let mut r = 0.0;
    while k > 0 {
        f /= base as f64;
        r += f * (k % base) as f64;
        k /= base;
    }
    r
}

const PRIMES: [usize; 32] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97,
    101, 103, 107, 109, 113, 127, 131,
];

impl RbfNetwork {
    /// Builds the network for inputs of dimension `dim` (= 3n for `z = [e, ė, e_c]`) from validated
    /// settings. Layouts:
    /// - `diagonal`: `c_j = (−r + 2r (j−1)/(m−1)) · 1` (every input coordinate equal; the usual choice
    ///   in the neuro-adaptive literature), `r = center_range`;
    /// - `origin`: every `c_j = 0`;
    /// - `halton`: a deterministic Halton point set filling `[−r, r]ᵈ` (bases 2, 3, 5, …);
    /// - `explicit_centers` (if given, `m` rows of length `d`) overrides the layout.
    ///
    /// Widths: `b_j = width` for all nodes, or `explicit_widths` (length `m`).
    pub fn new(s: &RbfSettings, dim: usize) -> Result<Self> {
        let m = s.nodes;
        let mut centers = vec![0.0; m * dim];
        if let Some(ec) = &s.explicit_centers {
            if ec.len() != m {
                return Err(bad(
                    "controller.rbf.explicit_centers",
                    format!("{} rows", ec.len()),
                    format!("{m} rows (one per node)"),
                ));
            }
            for (j, row) in ec.iter().enumerate() {
                if row.len() != dim {
                    return Err(bad(
                        format!("controller.rbf.explicit_centers[{j}]"),
                        format!("{} entries", row.len()),
                        format!("{dim} entries (z = [e, ė, e_c] has 3n components)"),
                    ));
                }
                centers[j * dim..(j + 1) * dim].copy_from_slice(row);
            }
        } else {
            let r = s.center_range;
            for j in 0..m {
                for i in 0..dim {
                    centers[j * dim + i] = match s.layout {
                        RbfLayout::Diagonal => {
                            if m == 1 {
                                0.0
                            } else {
                                -r + 2.0 * r * j as f64 / (m - 1) as f64
                            }
                        }
                        RbfLayout::Origin => 0.0,
                        RbfLayout::Halton => {
                            -r + 2.0 * r * radical_inverse(j + 1, PRIMES[i % PRIMES.len()])
                        }
                    };
                }
            }
        }
        let widths = match &s.explicit_widths {
            Some(w) => {
                if w.len() != m {
                    return Err(bad(
                        "controller.rbf.explicit_widths",
                        format!("{} entries", w.len()),
                        format!("{m} entries (one per node)"),
                    ));
                }
                w.clone()
            }
            None => vec![s.width; m],
        };
        let uniform = widths.iter().all(|w| *w == widths[0]);
        let diagonal =
            (s.explicit_centers.is_none() && s.layout == RbfLayout::Diagonal && uniform && m >= 2)
                .then(|| {
                    let r = s.center_range;
                    (-r, 2.0 * r / (m - 1) as f64)
                });
        Ok(Self {
            dim,
            centers,
            inv_two_b2: widths.iter().map(|b| 0.5 / (b * b)).collect(),
            widths,
            diagonal,
        })
    }

    /// Number of nodes `m`.
    pub fn nodes(&self) -> usize {
        self.widths.len()
    }
    /// Input dimension `d`.
    pub fn input_dim(&self) -> usize {
        self.dim
    }
    /// Centre `c_j` (length `d`).
    pub fn center(&self, j: usize) -> &[f64] {
        &self.centers[j * self.dim..(j + 1) * self.dim]
    }
    /// Width `b_j`.
    pub fn width(&self, j: usize) -> f64 {
        self.widths[j]
    }

    /// Writes `φ(z)` into `phi` (length `m`). `z` has length `d`. No allocation.
    ///
    /// # Panics
    /// If the lengths are wrong.
    #[inline]
    pub fn eval(&self, z: &[f64], phi: &mut [f64]) {
        assert_eq!(z.len(), self.dim, "RbfNetwork::eval: z length");
        assert_eq!(phi.len(), self.nodes(), "RbfNetwork::eval: phi length");
        if let Some((c0, delta)) = self.diagonal {
            // ‖z − c_j 1‖² = ‖z‖² − 2 c_j Σz + d c_j², so ln φ_j = a_j is quadratic in j:
            // φ_{j+1} = φ_j ρ_j, ρ_{j+1} = ρ_j s with s = exp(−2 d Δ² k), k = 1/(2b²).
            let k = self.inv_two_b2[0];
            let d = self.dim as f64;
            let (mut z2, mut sz) = (0.0, 0.0);
            for zi in z {
                z2 += zi * zi;
                sz += zi;
            }
            let a = |c: f64| -(z2 - 2.0 * c * sz + d * c * c) * k;
            let m = phi.len();
            let (a0, a1, al) = (a(c0), a(c0 + delta), a(c0 + (m - 1) as f64 * delta));
            // Safe when no term underflows (a ≥ −700 at both ends; a is concave in j).
            if a0 > -700.0 && al > -700.0 {
                let mut p = a0.exp();
                let mut rho = (a1 - a0).exp();
                let s = (-2.0 * d * delta * delta * k).exp();
                for v in phi.iter_mut() {
                    *v = p;
                    p *= rho;
                    rho *= s;
                }
                return;
            }
        }
        for (j, (p, c)) in phi
            .iter_mut()
            .zip(self.centers.chunks_exact(self.dim))
            .enumerate()
        {
            let mut d2 = 0.0;
            for (zi, ci) in z.iter().zip(c) {
                let d = zi - ci;
                d2 += d * d;
            }
            *p = (-d2 * self.inv_two_b2[j]).exp();
        }
    }
}
