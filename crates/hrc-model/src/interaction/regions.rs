//! The coefficients of an [`InteractionSystem`] on the time regions where every parameter schedule
//! is constant (inside the phases of `[phases]`, outside their blend windows), computed once: the
//! planner and the online tick evaluate the coefficients at every Runge–Kutta stage, and there
//! the impedance inverse `M⁻¹` and the products of [`InteractionSystem::compute`] would give the
//! same numbers each time.

use super::InteractionSystem;
use crate::schedule::MatrixSchedule;
use crate::system::Coefficients;

/// Most knots (the union over all schedules) for which the regions are cached: the cache holds
/// one [`Coefficients`] per region (1.8 kB for `n_e = 3`), so at most about 120 kB per system. A
/// model with more knots computes its coefficients at every call, as without the cache.
const MAX_KNOTS: usize = 63;

/// The regions of `t_ref` between consecutive knots of all schedules and, for each region on which
/// every schedule is constant, the coefficients there.
#[derive(Debug, Clone, Default)]
pub(super) struct RegionCache<const N: usize, const M: usize> {
    /// The union of the schedules' knots, sorted, without repeats.
    knots: Vec<f64>,
    /// Region `r` is `t_ref` with `knots.partition_point(|k| k <= t_ref) == r` (`knots.len() + 1`
    /// regions; empty when there are more than [`MAX_KNOTS`] knots).
    coefficients: Vec<Option<Coefficients<N, M>>>,
}

impl<const N: usize, const M: usize> RegionCache<N, M> {
    /// The cache of `system`, whose schedules are `schedules`.
    pub(super) fn of(system: &InteractionSystem<N, M>, schedules: &[&MatrixSchedule]) -> Self {
        let mut knots: Vec<f64> = schedules
            .iter()
            .flat_map(|s| s.knots().iter().copied())
            .collect();
        knots.sort_by(|a, b| a.total_cmp(b));
        knots.dedup();
        if knots.len() > MAX_KNOTS {
            return Self::default();
        }
        // A `t_ref` inside region r: the knot that starts it (−∞ for the region before the first).
        let coefficients = (0..=knots.len())
            .map(|r| {
                let t_ref = if r == 0 {
                    f64::NEG_INFINITY
                } else {
                    knots[r - 1]
                };
                let constant = schedules
                    .iter()
                    .all(|s| s.is_constant_on_piece(s.piece(t_ref)));
                let t = if t_ref.is_finite() { t_ref } else { 0.0 };
                constant.then(|| system.compute(t, t_ref))
            })
            .collect();
        Self {
            knots,
            coefficients,
        }
    }

    /// The coefficients at `(t, t_ref)` when every schedule is constant on the region of `t_ref`
    /// and `t` is not NaN: the bits [`InteractionSystem::compute`] gives there.
    #[inline]
    pub(super) fn get(&self, t: f64, t_ref: f64) -> Option<&Coefficients<N, M>> {
        if t.is_nan() || self.coefficients.is_empty() {
            return None;
        }
        let r = self.knots.partition_point(|&k| k <= t_ref);
        self.coefficients[r].as_ref()
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use crate::schedule::{Interp, MatrixSchedule};
    use crate::system::LtvSystem;
    use crate::{Cost, Human, Impedance, InteractionModel};

    fn id(n: usize, s: f64) -> MatrixSchedule {
        MatrixSchedule::constant(DMatrix::identity(n, n) * s)
    }

    /// A planar model with two smooth phase blends on `M` and `K`, a `Hold` piece on `B` (which
    /// jumps at its end), a schedule on `Kp` whose middle piece is constant, and `−0.0` entries in a
    /// constant-looking piece of `ke` (which must not be cached).
    fn phased() -> InteractionModel {
        let m = |a: f64| DMatrix::from_row_slice(2, 2, &[a, 0.0, 0.0, a]);
        let k = |a: f64| DMatrix::from_row_slice(2, 2, &[a, 0.5, 0.0, 0.2]);
        let sched = |what: &str, times: Vec<f64>, v: Vec<DMatrix<f64>>, i: Interp| {
            MatrixSchedule::new(what, times, v, i).unwrap()
        };
        let neg0 = DMatrix::from_row_slice(2, 2, &[1.0, -0.0, -0.0, 1.0]);
        let sym = |a: f64, d: f64| DMatrix::from_row_slice(2, 2, &[a, a, a, d]);
        InteractionModel::new(
            2,
            Impedance {
                M: sched("M", vec![2.25, 2.75], vec![m(5.0), m(8.0)], Interp::Smooth),
                B: sched("B", vec![1.0, 1.2], vec![m(40.0), m(30.0)], Interp::Hold),
                K: sched("K", vec![5.75, 6.25], vec![k(1.0), k(3.0)], Interp::Smooth),
            },
            Human {
                // Equal first entries (column-major [a, a, a, d]), the two knots differing only in
                // the last: a piece that only a comparison of whole matrices sees varying.
                Kd: sched(
                    "Kd",
                    vec![8.5, 9.0],
                    vec![sym(0.2, 0.5), sym(0.2, 0.6)],
                    Interp::Linear,
                ),
                Kp: sched(
                    "Kp",
                    vec![0.5, 1.5, 3.0, 3.5],
                    vec![m(1.0), m(2.0), m(2.0), m(1.5)],
                    Interp::Linear,
                ),
                ke: sched(
                    "ke",
                    vec![7.0, 8.0],
                    vec![neg0.clone(), neg0],
                    Interp::Linear,
                ),
            },
            Cost {
                Q: MatrixSchedule::constant(DMatrix::identity(6, 6)),
                R: id(2, 1.0),
                S: None,
            },
        )
        .unwrap()
    }

    /// Every `(t, t_ref)` pair: the knots themselves, their neighbours one ulp away, points inside
    /// every piece and beyond the ends, and `t ≠ t_ref` on both sides of a knot.
    #[test]
    fn cached_coefficients_are_the_computed_ones_bit_for_bit() {
        let model = phased();
        let sys = model.system::<6, 2>().unwrap();
        assert!(!sys.is_time_invariant());
        let mut times = vec![-1.0, 0.0, 9.0, 100.0, f64::NEG_INFINITY, f64::INFINITY];
        for &k in &sys.cache.knots {
            times.extend([k, k.next_down(), k.next_up()]);
        }
        for i in 0..=220 {
            times.push(-0.5 + i as f64 * 0.05);
        }
        let (mut cached, mut computed) = (0, 0);
        for &t_ref in &times {
            for &t in &[t_ref, t_ref - 0.01, t_ref + 0.01, 0.0, f64::NAN] {
                let got = sys.coefficients(t, t_ref);
                let want = sys.compute(t, t_ref);
                let bits = |c: &crate::system::Coefficients<6, 2>| {
                    let mut v: Vec<u64> = Vec::new();
                    for m in [
                        c.A.as_slice(),
                        c.B.as_slice(),
                        c.Q.as_slice(),
                        c.R.as_slice(),
                    ] {
                        v.extend(m.iter().map(|x| x.to_bits()));
                    }
                    v.extend(c.S.iter().map(|x| x.to_bits()));
                    v
                };
                assert_eq!(bits(&got), bits(&want), "t = {t}, t_ref = {t_ref}");
                // By reference: the same bits, the cache's own coefficients where it holds them
                // (no copy into the scratch), the scratch elsewhere.
                let mut scratch = want;
                scratch.A[(0, 0)] = 7.5;
                let scratch_at: *const crate::system::Coefficients<6, 2> = &scratch;
                let by_ref = sys.coefficients_ref(t, t_ref, &mut scratch);
                assert_eq!(
                    bits(by_ref),
                    bits(&want),
                    "by reference, t = {t}, t_ref = {t_ref}"
                );
                let held = sys.cache.get(t, t_ref).is_some();
                assert_eq!(
                    std::ptr::eq(by_ref, scratch_at),
                    !held,
                    "t = {t}, t_ref = {t_ref}"
                );
                if held {
                    cached += 1;
                } else {
                    computed += 1;
                }
            }
        }
        // Both paths were taken: the phases' insides come from the cache, the blends do not.
        assert!(
            cached > 100 && computed > 100,
            "{cached} cached, {computed} computed"
        );
    }

    /// Which regions are cached: the held ends and constant interior pieces, not the blend windows,
    /// not `B`'s held piece (its two values differ), not `ke`'s piece with `−0.0`, and no NaN time.
    #[test]
    fn only_the_regions_where_every_schedule_is_constant_are_cached() {
        let sys = phased().system::<6, 2>().unwrap();
        let c = &sys.cache;
        assert!(
            c.get(0.2, 0.2).is_some(),
            "before every knot: the held first values"
        );
        assert!(c.get(1.0, 1.0).is_none(), "Kp ramps on [0.5, 1.5]");
        assert!(
            c.get(1.6, 1.1).is_none(),
            "B's held piece [1, 1.2) has two different values"
        );
        assert!(
            c.get(2.0, 2.0).is_some(),
            "Kp's constant middle piece, the rest held"
        );
        assert!(c.get(2.5, 2.5).is_none(), "inside M's blend");
        assert!(
            c.get(4.5, 4.5).is_some(),
            "between the blends, every schedule is constant"
        );
        assert!(c.get(6.0, 6.0).is_none(), "inside K's blend");
        assert!(c.get(7.5, 7.5).is_none(), "ke's piece holds -0.0");
        assert!(
            c.get(8.7, 8.7).is_none(),
            "Kd's last entry ramps on [8.5, 9]"
        );
        assert!(c.get(9.5, 9.5).is_some(), "after every knot");
        assert!(c.get(f64::NAN, 9.0).is_none());
    }

    /// A model with more knots than the cache takes (63 in the union of all schedules) computes
    /// every call (bounded memory); one with exactly 63 is cached.
    #[test]
    fn too_many_knots_leave_the_cache_empty() {
        let with_kd_knots = |n: usize| {
            let mut model = phased();
            model.human.Kd = if n == 0 {
                id(2, 0.2)
            } else {
                let times: Vec<f64> = (0..n).map(|i| 20.0 + i as f64 * 0.01).collect();
                let values = vec![DMatrix::identity(2, 2) * 0.2; n];
                MatrixSchedule::new("Kd", times, values, Interp::Linear).unwrap()
            };
            model.system::<6, 2>().unwrap()
        };
        let others = with_kd_knots(0).cache.knots.len();
        let at_limit = with_kd_knots(super::MAX_KNOTS - others);
        assert_eq!(at_limit.cache.knots.len(), super::MAX_KNOTS);
        assert!(at_limit.cache.get(4.5, 4.5).is_some());
        let beyond = with_kd_knots(super::MAX_KNOTS - others + 1);
        assert!(beyond.cache.coefficients.is_empty());
        assert!(beyond.cache.get(4.5, 4.5).is_none());
    }
}
