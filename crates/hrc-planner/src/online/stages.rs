//! [`StageData`]: the coefficients and Hamiltonian data the online tick keeps per stage time.

use hrc_model::{Coefficients, LtvSystem};

use crate::sweep::Hamiltonian;

/// The coefficients and Hamiltonian data of the last tick's three stage times (`t`, `t + dt/2`,
/// `t + dt`). [`Hamiltonian::new`] is a function of the coefficients alone, so a stage whose
/// coefficients equal those of the same stage of the previous tick (a constant phase) keeps its
/// Hamiltonian data: the same numbers, without the `R⁻¹`, `B R⁻¹ Bᵀ` products.
pub(super) struct StageData<const N: usize, const M: usize> {
    pub(super) c: [Coefficients<N, M>; 3],
    pub(super) h: [Hamiltonian<N, M>; 3],
    /// Where [`LtvSystem::coefficients_ref`] writes coefficients that the system does not hold.
    scratch: Coefficients<N, M>,
}

impl<const N: usize, const M: usize> StageData<N, M> {
    /// No stage known yet (NaN coefficients equal nothing).
    pub(super) fn empty() -> Box<Self> {
        let nan = Coefficients {
            A: nalgebra::SMatrix::from_element(f64::NAN),
            B: nalgebra::SMatrix::from_element(f64::NAN),
            Q: nalgebra::SMatrix::from_element(f64::NAN),
            R: nalgebra::SMatrix::from_element(f64::NAN),
            S: nalgebra::SMatrix::from_element(f64::NAN),
        };
        let h = Hamiltonian::new(&nan);
        Box::new(Self {
            c: [nan; 3],
            h: [h; 3],
            scratch: nan,
        })
    }

    /// Stage `k`'s data for the coefficients of `system` at `(t, t_ref)` (rebuilt only when they
    /// changed; read by reference, so a cached region is not copied to be compared).
    #[inline(always)]
    pub(super) fn update(&mut self, k: usize, system: &dyn LtvSystem<N, M>, t: f64, t_ref: f64) {
        let c = system.coefficients_ref(t, t_ref, &mut self.scratch);
        if !same_bits(&self.c[k], c) {
            self.c[k] = *c;
            self.h[k] = Hamiltonian::new(c);
        }
    }
}

/// True when `a` and `b` hold the same bits (so `-0.0` differs from `0.0`, and a NaN equals itself).
#[inline(always)]
fn same_bits<const N: usize, const M: usize>(
    a: &Coefficients<N, M>,
    b: &Coefficients<N, M>,
) -> bool {
    // The OR of the XORs, without an early exit (vectorizes; equal is the common case).
    let diff = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .fold(0u64, |d, (p, q)| d | (p.to_bits() ^ q.to_bits()))
    };
    (diff(a.A.as_slice(), b.A.as_slice())
        | diff(a.B.as_slice(), b.B.as_slice())
        | diff(a.Q.as_slice(), b.Q.as_slice())
        | diff(a.R.as_slice(), b.R.as_slice())
        | diff(a.S.as_slice(), b.S.as_slice()))
        == 0
}
