//! `push_f64` writes exactly what `format!("{x}")` writes, on every class of `f64` and on random
//! bit patterns; `CsvRow` gives the fields back in order.

use hrc_io::{push_f64, CsvRow};

fn text(x: f64) -> String {
    let mut out = Vec::new();
    push_f64(&mut out, x);
    String::from_utf8(out).unwrap()
}

fn same(x: f64) {
    assert_eq!(text(x), format!("{x}"), "bits {:#018x}", x.to_bits());
}

/// SplitMix64 (Steele, Lea, Flood 2014): a fixed, dependency-free stream of bit patterns.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

#[test]
fn special_values_and_layouts_are_displays() {
    for (x, want) in [
        (0.0, "0"),
        (-0.0, "-0"),
        (1.0, "1"),
        (-1.5, "-1.5"),
        (0.1, "0.1"),
        (1e-7, "0.0000001"),
        (1e20, "100000000000000000000"),
        (123456.789, "123456.789"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        assert_eq!(text(x), want);
        same(x);
    }
    for x in [
        f64::MIN_POSITIVE,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        5e-324,
        -5e-324,
        1.0 / 3.0,
        2.0f64.sqrt(),
        std::f64::consts::PI,
        9007199254740993.0,
        0.30000000000000004,
    ] {
        same(x);
    }
}

#[test]
fn every_power_of_ten_and_its_neighbours_are_displays() {
    for e in -324..=308 {
        let x: f64 = format!("1e{e}").parse().unwrap();
        for b in [x.to_bits().wrapping_sub(1), x.to_bits(), x.to_bits() + 1] {
            let y = f64::from_bits(b);
            same(y);
            same(-y);
        }
    }
}

#[test]
fn integers_and_short_decimals_are_displays() {
    for k in -20_000..=20_000 {
        same(k as f64);
        same(k as f64 / 1000.0);
        same(k as f64 * 1e-9);
        same(k as f64 * 1e13);
    }
}

/// Random bit patterns (all exponents, subnormals and NaN payloads included) and random values of
/// the magnitudes the CSVs hold.
#[test]
fn random_values_are_displays() {
    let mut r = SplitMix(0x5eed);
    for _ in 0..1_000_000 {
        same(f64::from_bits(r.next()));
        let u = (r.next() >> 11) as f64 / (1u64 << 53) as f64;
        same((u - 0.5) * 200.0);
        same((u - 0.5) * 1e-3);
    }
}

/// Where the shortest digits are a choice: exact midpoints between two shortest candidates (Ryū
/// takes the even digit, `Display` the upper: `-840847321408031.25`) and candidates on the edge of
/// the rounding interval, i.e. values with few significant bits and large integers.
#[test]
fn ties_and_interval_edges_are_displays() {
    // -840847321408031.25 exactly (a multiple of its ulp, 0.125).
    let tie = f64::from_bits(0xc307_e5f8_2f39_10fa);
    assert_eq!(tie * 4.0, -3363389285632125.0);
    assert_eq!(text(tie), "-840847321408031.3");
    let mut r = SplitMix(7);
    for k in 0..=60 {
        for _ in 0..20_000 {
            let m = r.next() >> (11 + r.next() % 40);
            let x = m as f64 / 2f64.powi(k);
            same(x);
            same(-x);
        }
    }
    for _ in 0..200_000 {
        let m = (r.next() >> 11) | (1 << 52);
        let e = (r.next() % 40) as i32;
        same(m as f64 * 2f64.powi(e));
    }
}

#[test]
fn a_row_gives_its_fields_in_order_and_reuses_its_buffers() {
    let mut row = CsvRow::new();
    row.number(1.5);
    row.text("ok");
    row.number(f64::NAN);
    let fields: Vec<&[u8]> = row.fields().collect();
    assert_eq!(fields, [&b"1.5"[..], b"ok", b"NaN"]);
    row.clear();
    assert_eq!(row.fields().count(), 0);
    row.number(-0.0);
    assert_eq!(row.fields().collect::<Vec<_>>(), [&b"-0"[..]]);
}
