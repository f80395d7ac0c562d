//! The kernel against the platform's `sincos` (glibc's, within 1 ulp of the exact value), on the
//! joint range, the whole reduced range, the multiples of π/2 and the octant edges (where the
//! reduction cancels and the quadrant changes), tiny and subnormal arguments.

use super::*;

/// Distance in units in the last place between two finite doubles (their order as integers).
fn ulps(a: f64, b: f64) -> u64 {
    let ord = |v: f64| {
        let b = v.to_bits() as i64;
        if b < 0 {
            i64::MIN - b
        } else {
            b
        }
    };
    ord(a).abs_diff(ord(b))
}

/// A fixed pseudo-random sequence in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The test arguments: the joint range, the reduced range, the multiples of π/2 and the edges
/// of its octants with their neighbours, tiny and subnormal magnitudes, both signs.
fn arguments() -> Vec<f64> {
    let mut rng = Lcg(7);
    let mut x = Vec::new();
    for _ in 0..300_000 {
        x.push((rng.next() - 0.5) * 4.0 * std::f64::consts::PI);
    }
    for _ in 0..100_000 {
        x.push((rng.next() - 0.5) * 2.0 * SIN_COS_MAX);
    }
    for _ in 0..50_000 {
        x.push((rng.next() - 0.5) * 10f64.powf(-300.0 * rng.next()));
    }
    let kmax = (SIN_COS_MAX / std::f64::consts::FRAC_PI_2) as i64;
    for k in -kmax..=kmax {
        for c in [k as f64, k as f64 + 0.5] {
            let v = c * std::f64::consts::FRAC_PI_2;
            x.extend([
                v,
                f64::from_bits(v.to_bits() + 1),
                f64::from_bits(v.to_bits().max(1) - 1),
            ]);
        }
    }
    x.extend([
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        SIN_COS_MAX,
        -SIN_COS_MAX,
    ]);
    x
}

/// The largest distance (ulp) from `f64::sin_cos` and the share of arguments where both values
/// are the same bits.
fn against_libm(x: &[f64]) -> (u64, f64) {
    let mut worst = 0;
    let mut same = 0usize;
    for &v in x {
        let (s, c) = sin_cos(v);
        let (se, ce) = v.sin_cos();
        worst = worst.max(ulps(s, se)).max(ulps(c, ce));
        same += usize::from(s.to_bits() == se.to_bits() && c.to_bits() == ce.to_bits());
    }
    (worst, same as f64 / x.len() as f64)
}

#[test]
fn within_one_ulp_of_libm_and_mostly_equal() {
    let x = arguments();
    assert!(x.len() > 1_200_000, "{}", x.len());
    let (worst, same) = against_libm(&x);
    assert!(worst <= 1, "worst {worst} ulp");
    // Measured: 92.6 % of all the arguments, 93.9 % of the joint range.
    assert!(same > 0.92, "equal bits on {same}");
    // The joint range alone.
    let (worst, same) = against_libm(&x[..300_000]);
    println!("joint range: worst {worst} ulp, same bits {same}");
    assert!(worst <= 1 && same > 0.935, "{worst} {same}");
}

/// `(x, [sin, cos] as hi + lo)` of `fixtures/robot/trig/reference.txt` (mpmath, 200 bits).
fn reference() -> Vec<(f64, [(f64, f64); 2])> {
    let text = include_str!("../../../../fixtures/robot/trig/reference.txt");
    let hex = |w: &str| f64::from_bits(u64::from_str_radix(w, 16).expect("hex bits"));
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let w: Vec<f64> = l.split_whitespace().map(hex).collect();
            (w[0], [(w[1], w[2]), (w[3], w[4])])
        })
        .collect()
}

/// `|v − (hi + lo)|` in ulp of `hi` (`v − hi` is exact: the two are within a factor of 2).
fn error_ulps(v: f64, (hi, lo): (f64, f64)) -> f64 {
    if hi == 0.0 {
        return if v == 0.0 { 0.0 } else { f64::INFINITY };
    }
    let a = hi.abs();
    let ulp = f64::from_bits(a.to_bits() + 1) - a;
    ((v - hi) - lo).abs() / ulp
}

#[test]
fn within_0_76_ulp_of_the_exact_values() {
    let r = reference();
    assert!(r.len() > 4000, "{}", r.len());
    let mut worst = 0.0f64;
    let mut rounded = 0usize;
    for &(x, [s, c]) in &r {
        let (ss, cc) = sin_cos(x);
        worst = worst.max(error_ulps(ss, s)).max(error_ulps(cc, c));
        rounded += usize::from(ss == s.0) + usize::from(cc == c.0);
        // sin(±0) = ±0: the sign is kept.
        if x == 0.0 {
            assert_eq!(ss.to_bits(), x.to_bits());
        }
    }
    let share = rounded as f64 / (2 * r.len()) as f64;
    println!("worst {worst} ulp, correctly rounded {share}");
    // Measured: 0.750 ulp, 96.6 % correctly rounded.
    assert!(worst < 0.76, "worst {worst} ulp");
    assert!(share > 0.96, "correctly rounded share {share}");
}

#[test]
fn lanes_are_the_scalar_bit_for_bit() {
    let mut x = arguments();
    x.extend([
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e6,
        -3e7,
        1e300,
        SIN_COS_MAX * 1.5,
    ]);
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    for chunk in x.chunks_exact(8) {
        let v: [f64; 8] = chunk.try_into().unwrap();
        let (mut s8, mut c8) = ([0.0; 8], [0.0; 8]);
        sin_cos_lanes(&v, &mut s8, &mut c8);
        let (mut s4, mut c4) = ([0.0; 4], [0.0; 4]);
        sin_cos_lanes(&[v[0], v[1], v[2], v[3]], &mut s4, &mut c4);
        for l in 0..8 {
            let (s, c) = sin_cos(v[l]);
            assert!(same(s8[l], s) && same(c8[l], c), "{:e}", v[l]);
            if l < 4 {
                assert!(same(s4[l], s) && same(c4[l], c), "{:e}", v[l]);
            }
        }
    }
}

/// Groups with any number of lanes beyond the reduced range, in any place: each such lane gets the
/// platform's call, the others the kernel.
#[test]
fn any_mix_of_lanes_beyond_the_range_is_handled_lane_by_lane() {
    // Far enough that the kernel itself would be wrong (k · PIO2_i no longer exact).
    let beyond = [1e300, 3e7, -1e22, 1e9];
    for mask in 0u32..16 {
        let x: [f64; 4] = std::array::from_fn(|l| {
            if mask >> l & 1 == 1 {
                beyond[l]
            } else {
                0.3 + l as f64
            }
        });
        let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
        sin_cos_lanes(&x, &mut s, &mut c);
        for l in 0..4 {
            let (se, ce) = if mask >> l & 1 == 1 {
                x[l].sin_cos()
            } else {
                sin_cos(x[l])
            };
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(
                same(s[l], se) && same(c[l], ce),
                "mask {mask:04b}, lane {l}"
            );
        }
    }
}

#[test]
fn beyond_the_reduced_range_it_is_the_platforms_call() {
    for x in [
        SIN_COS_MAX * (1.0 + f64::EPSILON),
        -2e5,
        1e6,
        1e300,
        f64::MAX,
    ] {
        let (s, c) = sin_cos(x);
        let (se, ce) = x.sin_cos();
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (se.to_bits(), ce.to_bits()),
            "{x:e}"
        );
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}
