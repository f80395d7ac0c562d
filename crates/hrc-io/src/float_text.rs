//! [`push_f64`]: a number's text in the result files, exactly as Rust's `{}` (`Display`) writes an
//! `f64`, without `Display`'s formatting machinery or a `String` per number.
//!
//! `Display` writes the shortest decimal digits that read back to the same `f64` (the nearest
//! of them; on an exact tie the upper one), laid out without an exponent: `1`, `0.1`, `-0`, `0.0000001`, `100000000000000000000`,
//! and `NaN`, `inf`, `-inf`. Ryū (`ryu` crate; Adams, "Ryū: fast float-to-string conversion",
//! PLDI 2018) computes the same shortest digits but for exact ties (it takes the even one); its text (`1.0`, `1e-7`, `1e20`) is re-laid out
//! here the way `Display` lays them out, and `Display` itself writes the numbers where the two could
//! differ (`may_differ_from_display`). `crates/hrc-io/tests/float_text.rs` compares the two on
//! every class of value, on millions of random bit patterns and on the values that could tie; the
//! CSVs of `hrc run` on the paper, Panda and online scenarios and of `hrc replay` were
//! `cmp`-identical to the build before (docs/BENCHMARKS.md, "The numbers in the CSVs").

/// Appends `x` as `format!("{x}")` would write it.
pub fn push_f64(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if may_differ_from_display(x) {
        use std::io::Write;
        // Writing to a Vec<u8> cannot fail.
        let _ = write!(out, "{x}");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(x).as_bytes();
    // Without an exponent (1e-5 ≤ |x| < 1e16) Ryū's layout is Display's, but for the `.0` of an
    // integer.
    // (`contains` on bytes is the vectorized search; the position is looked up only for the rare
    // exponent form.)
    let e = if text.contains(&b'e') {
        text.iter().rposition(|&c| c == b'e')
    } else {
        None
    };
    let Some(e) = e else {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    };
    // With an exponent, which here is only |x| < 1e-5 (from 1e15 up `Display` wrote it above), Ryū
    // writes `d.ddde-x` or `de-x` (no leading or trailing zero digit); `Display` writes
    // `0.` followed by x − 1 zeros and the digits.
    let zeros = -parse_exponent(&text[e + 1..]) - 1;
    let (negative, mantissa) = match text[..e].split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, &text[..e]),
    };
    debug_assert!(zeros >= 5, "Ryū writes an exponent below 1e-5 only");
    if negative {
        out.push(b'-');
    }
    out.extend_from_slice(b"0.");
    out.extend(std::iter::repeat_n(b'0', zeros.max(0) as usize));
    // `d` or `d.ddd`: the first digit, then the ones after the point.
    if let Some((first, rest)) = mantissa.split_first() {
        out.push(*first);
        out.extend_from_slice(rest.get(1..).unwrap_or_default());
    }
}

/// Whether Ryū's digits may differ from `Display`'s, so that `Display` writes `x` (finite).
///
/// They differ only where the choice is not unique: the exact value of `x` midway between two
/// shortest candidates (Ryū takes the even digit, `Display` the upper one: `-840847321408031.25`
/// is `…031.2` and `…031.3`), or a candidate on the edge of `x`'s rounding interval. A midpoint
/// has one digit more than the candidates, at most 18 significant digits, so the exact decimal
/// significand of `x = m·2^e` (`m` odd) — `m·5^−e` for `e < 0` — is below 10¹⁸; an interval edge
/// `(2M ± 1)·2^(E−1)` (`M` the 53-bit significand) has at most 17 digits only when `|x| ≥ 2^51`.
/// Integers below 10¹⁵ are exact in at most 15 digits and need neither.
fn may_differ_from_display(x: f64) -> bool {
    let a = x.abs();
    if a >= 1e15 {
        return true;
    }
    if a == 0.0 {
        return false;
    }
    let bits = a.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    if e >= 0 {
        return false;
    }
    let k = (-e) as u32;
    k <= 25 && u128::from(m) * 5u128.pow(k) < 10u128.pow(18)
}

/// The exponent of Ryū's `e±x` (at most three digits for an `f64`).
fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |e, &c| e * 10 + i32::from(c - b'0'))
}

/// Comma-separated fields of one CSV row in one reused buffer: each [`CsvRow::number`] or
/// [`CsvRow::text`] appends a field; [`CsvRow::fields`] gives them to `csv::Writer::write_record`.
/// No allocation once the buffers have grown to the longest row.
#[derive(Debug, Default, Clone)]
pub struct CsvRow {
    bytes: Vec<u8>,
    ends: Vec<usize>,
}

impl CsvRow {
    /// An empty row.
    pub fn new() -> Self {
        Self::default()
    }

    /// Empties the row, keeping its buffers.
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.ends.clear();
    }

    /// Appends `x` as a field, written as [`push_f64`] writes it.
    pub fn number(&mut self, x: f64) {
        push_f64(&mut self.bytes, x);
        self.ends.push(self.bytes.len());
    }

    /// Appends `text` as a field.
    pub fn text(&mut self, text: &str) {
        self.bytes.extend_from_slice(text.as_bytes());
        self.ends.push(self.bytes.len());
    }

    /// The fields in order.
    pub fn fields(&self) -> impl Iterator<Item = &[u8]> + '_ {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts
            .zip(self.ends.iter().copied())
            .map(|(a, b)| &self.bytes[a..b])
    }
}
