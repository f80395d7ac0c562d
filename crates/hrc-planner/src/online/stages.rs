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
    /// The address of the system's own coefficients that `c[k]` holds the bits of, when they
    /// came from the system's storage (`None`: from `scratch`, or not known). By the contract of
    /// [`LtvSystem::coefficients_ref`] they do not change while the system lives, so the same
    /// address is the same coefficients without comparing their 100 numbers (a third of the
    /// stage updates' instructions). [`StageData::forget_sources`] when the system is replaced.
    source: [Option<usize>; 3],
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
            source: [None; 3],
        })
    }

    /// Forgets where the coefficients came from (the system was replaced: a new one may live at
    /// a freed one's address). The coefficients themselves stay and are compared as usual.
    pub(super) fn forget_sources(&mut self) {
        self.source = [None; 3];
    }

    /// Stage `k`'s data for the coefficients of `system` at `(t, t_ref)` (rebuilt only when they
    /// changed; read by reference, so a cached region is not copied to be compared).
    #[inline(always)]
    pub(super) fn update(&mut self, k: usize, system: &dyn LtvSystem<N, M>, t: f64, t_ref: f64) {
        let scratch_at = &self.scratch as *const Coefficients<N, M> as usize;
        let c = system.coefficients_ref(t, t_ref, &mut self.scratch);
        let at = c as *const Coefficients<N, M> as usize;
        let held = (at != scratch_at).then_some(at);
        if held.is_some() && held == self.source[k] {
            return;
        }
        if !same_bits(&self.c[k], c) {
            self.c[k] = *c;
            self.h[k] = Hamiltonian::new(c);
        }
        self.source[k] = held;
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicBool, Ordering};

    /// Coefficients with every entry a function of `s` (and `R` positive definite).
    fn coefficients(s: f64) -> Coefficients<6, 2> {
        let mut c = Coefficients {
            A: nalgebra::SMatrix::from_fn(|i, j| s + (i * 6 + j) as f64 * 0.01),
            B: nalgebra::SMatrix::from_fn(|i, j| s - (i + j) as f64 * 0.1),
            Q: nalgebra::SMatrix::identity() * (1.0 + s),
            R: nalgebra::SMatrix::identity() * (2.0 + s),
            S: nalgebra::SMatrix::zeros(),
        };
        c.A[(0, 0)] = -s;
        c
    }

    /// A system that holds its coefficients (boxed), or, while `tuned`, writes other ones into
    /// `scratch` (the shape of `hrc_rt`'s run-time tuning).
    struct Held {
        own: Box<Coefficients<6, 2>>,
        tuned: AtomicBool,
    }

    impl LtvSystem<6, 2> for Held {
        fn coefficients(&self, _t: f64, _t_ref: f64) -> Coefficients<6, 2> {
            if self.tuned.load(Ordering::Relaxed) {
                coefficients(7.0)
            } else {
                *self.own
            }
        }
        fn coefficients_ref<'a>(
            &'a self,
            t: f64,
            t_ref: f64,
            scratch: &'a mut Coefficients<6, 2>,
        ) -> &'a Coefficients<6, 2> {
            if self.tuned.load(Ordering::Relaxed) {
                *scratch = self.coefficients(t, t_ref);
                scratch
            } else {
                &self.own
            }
        }
        fn breakpoints(&self) -> &[f64] {
            &[]
        }
    }

    fn bits(c: &Coefficients<6, 2>) -> Vec<u64> {
        [
            c.A.as_slice(),
            c.B.as_slice(),
            c.Q.as_slice(),
            c.R.as_slice(),
            c.S.as_slice(),
        ]
        .concat()
        .iter()
        .map(|v| v.to_bits())
        .collect()
    }

    /// `same_bits` is bit equality of all five matrices: equal coefficients (NaN included) are
    /// the same; one entry changed in any one matrix, a zero's sign, or two entries changed by
    /// the same bit pattern (in one matrix or in two, which an XOR of the differences would
    /// cancel) are not.
    #[test]
    fn same_bits_sees_every_difference() {
        let a = coefficients(0.5);
        assert!(same_bits(&a, &a));
        let mut nan = a;
        nan.Q[(2, 3)] = f64::NAN;
        assert!(same_bits(&nan, &nan.clone()));
        type Entry = fn(&mut Coefficients<6, 2>) -> &mut f64;
        let entries: [Entry; 5] = [
            |c| &mut c.A[(1, 4)],
            |c| &mut c.B[(5, 1)],
            |c| &mut c.Q[(0, 0)],
            |c| &mut c.R[(1, 0)],
            |c| &mut c.S[(3, 1)],
        ];
        let flip = |v: &mut f64| *v = f64::from_bits(v.to_bits() ^ 1);
        for (i, e) in entries.iter().enumerate() {
            let mut b = a;
            flip(e(&mut b));
            assert!(!same_bits(&a, &b), "matrix {i}");
            assert!(!same_bits(&b, &a), "matrix {i}");
            let mut z = a;
            *e(&mut z) = 0.0;
            let mut nz = a;
            *e(&mut nz) = -0.0;
            assert!(!same_bits(&z, &nz), "the sign of a zero in matrix {i}");
            for (j, f) in entries.iter().enumerate().skip(i + 1) {
                let mut c = a;
                flip(e(&mut c));
                flip(f(&mut c));
                assert!(!same_bits(&a, &c), "matrices {i} and {j}");
            }
        }
        let mut two = a;
        flip(&mut two.A[(0, 1)]);
        flip(&mut two.A[(2, 5)]);
        assert!(!same_bits(&a, &two), "two entries of one matrix");
    }

    /// Held, then written into `scratch` (tuned), then held again at the same address: each stage
    /// holds the coefficients it was given and their Hamiltonian data, the held address is kept
    /// only for the system's own coefficients, and a stage that last read `scratch` compares again.
    #[test]
    fn a_stage_keeps_the_source_of_held_coefficients_only() {
        let sys = Held {
            own: Box::new(coefficients(0.5)),
            tuned: AtomicBool::new(false),
        };
        let mut st = StageData::<6, 2>::empty();
        let check = |st: &StageData<6, 2>, k: usize, want: &Coefficients<6, 2>| {
            assert_eq!(bits(&st.c[k]), bits(want));
            let h = Hamiltonian::new(want);
            assert_eq!(format!("{:?}", st.h[k]), format!("{h:?}"));
        };
        let own_at = &*sys.own as *const Coefficients<6, 2> as usize;
        for k in 0..3 {
            st.update(k, &sys, 0.1, 0.1);
            check(&st, k, &sys.own);
            assert_eq!(st.source[k], Some(own_at));
            st.update(k, &sys, 0.2, 0.2);
            check(&st, k, &sys.own);
        }
        sys.tuned.store(true, Ordering::Relaxed);
        st.update(1, &sys, 0.3, 0.3);
        check(&st, 1, &coefficients(7.0));
        assert_eq!(st.source[1], None, "scratch is not a held source");
        sys.tuned.store(false, Ordering::Relaxed);
        st.update(1, &sys, 0.4, 0.4);
        check(&st, 1, &sys.own);
        assert_eq!(st.source[1], Some(own_at));
    }

    /// A system replaced by another whose coefficients sit at the freed one's address (the
    /// allocator reuses the block): after `forget_sources`, the stage compares and takes the new
    /// coefficients.
    #[test]
    fn forgotten_sources_take_a_new_system_at_a_reused_address() {
        let mut st = StageData::<6, 2>::empty();
        let first = Held {
            own: Box::new(coefficients(0.5)),
            tuned: AtomicBool::new(false),
        };
        st.update(0, &first, 0.0, 0.0);
        let first_at = st.source[0].expect("held");
        drop(first);
        // The same size class right after the free: glibc's allocator hands the block back.
        let second = Held {
            own: Box::new(coefficients(1.5)),
            tuned: AtomicBool::new(false),
        };
        let second_at = &*second.own as *const Coefficients<6, 2> as usize;
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        assert_eq!(second_at, first_at, "the freed block was not reused");
        st.forget_sources();
        assert_eq!(st.source, [None; 3]);
        st.update(0, &second, 0.0, 0.0);
        assert_eq!(bits(&st.c[0]), bits(&second.own));
        assert_eq!(st.source[0], Some(second_at));
    }
}
