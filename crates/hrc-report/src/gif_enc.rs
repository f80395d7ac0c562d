//! GIF encoding of the arm animation: a fixed 256-colour palette (a 6×6×6 colour cube plus 40
//! greys), so frames need no per-frame colour quantisation; after the first frame only the
//! rectangle that changed is stored.

use crate::error::{ReportError, Result};
use std::borrow::Cow;

/// A looping GIF of `count` frames of `w × h` px in the fixed palette: frame `k` is `bg` (RGB)
/// with `draw(k, buffer)` drawn over it; after the first frame only the changed rectangle is
/// stored; every frame shows for `delay` (1/100 s), the last one for 1.5 s.
pub(crate) fn encode_frames(
    bg: &[u8],
    (w, h): (u32, u32),
    delay: u16,
    count: usize,
    mut draw: impl FnMut(usize, &mut [u8]) -> Result<()>,
) -> Result<Vec<u8>> {
    let pal = gif_palette();
    let lut = build_lut(&pal);
    let flat: Vec<u8> = pal.iter().flatten().copied().collect();
    let enc_err = |e: gif::EncodingError| ReportError::Encode(e.to_string());
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &flat).map_err(enc_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(enc_err)?;
        let mut buf = bg.to_vec();
        let mut prev: Option<Vec<u8>> = None;
        for k in 0..count {
            buf.copy_from_slice(bg);
            draw(k, &mut buf)?;
            let idx: Vec<u8> = buf
                .chunks_exact(3)
                .map(|c| palette_index(&lut, c))
                .collect();
            let frame = match &prev {
                None => gif::Frame {
                    width: w as u16,
                    height: h as u16,
                    buffer: Cow::Borrowed(&idx),
                    delay,
                    ..gif::Frame::default()
                },
                Some(p) => changed_rect(p, &idx, w as usize, h as usize, delay),
            };
            let frame = if k + 1 == count {
                gif::Frame {
                    delay: 150,
                    ..frame
                }
            } else {
                frame
            };
            enc.write_frame(&frame).map_err(enc_err)?;
            prev = Some(idx);
        }
    }
    Ok(out)
}

/// The fixed GIF palette: a 6×6×6 cube (levels 0, 51, …, 255) then 40 greys.
pub(crate) fn gif_palette() -> Vec<[u8; 3]> {
    let mut p = Vec::with_capacity(256);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.push([r * 51, g * 51, b * 51]);
            }
        }
    }
    for k in 0..40u32 {
        let v = ((k + 1) * 255 / 41) as u8;
        p.push([v, v, v]);
    }
    p
}

/// 15-bit RGB → palette index, nearest of the cube and the grey ramp.
pub(crate) fn build_lut(pal: &[[u8; 3]]) -> Vec<u8> {
    let mut lut = vec![0u8; 1 << 15];
    for (key, slot) in lut.iter_mut().enumerate() {
        let c = [
            (((key >> 10) & 31) * 255 / 31) as i32,
            (((key >> 5) & 31) * 255 / 31) as i32,
            ((key & 31) * 255 / 31) as i32,
        ];
        let lv = |v: i32| ((v + 25) / 51).clamp(0, 5);
        let cube = (lv(c[0]) * 36 + lv(c[1]) * 6 + lv(c[2])) as usize;
        let mean = (c[0] + c[1] + c[2]) / 3;
        let grey = 216 + ((mean * 41 / 255 - 1).clamp(0, 39)) as usize;
        let d = |i: usize| -> i32 { (0..3).map(|k| (pal[i][k] as i32 - c[k]).pow(2)).sum() };
        *slot = if d(grey) < d(cube) {
            grey as u8
        } else {
            cube as u8
        };
    }
    lut
}

/// Palette index of an RGB pixel: exact for cube colours (the drawing colours), else the LUT.
pub(crate) fn palette_index(lut: &[u8], c: &[u8]) -> u8 {
    if c[0] % 51 == 0 && c[1] % 51 == 0 && c[2] % 51 == 0 {
        (c[0] / 51) * 36 + (c[1] / 51) * 6 + c[2] / 51
    } else {
        lut[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)]
    }
}

/// The smallest rectangle of `cur` that differs from `prev` (at least 1×1), as a frame that keeps
/// the previous picture elsewhere.
pub(crate) fn changed_rect(
    prev: &[u8],
    cur: &[u8],
    w: usize,
    h: usize,
    delay: u16,
) -> gif::Frame<'static> {
    let (mut x0, mut x1, mut y0, mut y1) = (w, 0, h, 0);
    for y in 0..h {
        let (a, b) = (&prev[y * w..(y + 1) * w], &cur[y * w..(y + 1) * w]);
        if a == b {
            continue;
        }
        let first = a.iter().zip(b).position(|(p, q)| p != q).unwrap_or(0);
        let last = w
            - 1
            - a.iter()
                .rev()
                .zip(b.iter().rev())
                .position(|(p, q)| p != q)
                .unwrap_or(0);
        x0 = x0.min(first);
        x1 = x1.max(last);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 || y0 > y1 {
        (x0, x1, y0, y1) = (0, 0, 0, 0);
    }
    let (rw, rh) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut buffer = Vec::with_capacity(rw * rh);
    for y in y0..=y1 {
        buffer.extend_from_slice(&cur[y * w + x0..y * w + x1 + 1]);
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: rw as u16,
        height: rh as u16,
        buffer: Cow::Owned(buffer),
        delay,
        dispose: gif::DisposalMethod::Keep,
        ..gif::Frame::default()
    }
}
