//! Runtime target-feature dispatch ([`pulp`]) of scalar code: the dynamics and gravity passes and
//! the redundancy law of `hrc-robot`, and the planner's right-hand sides, stage combinations,
//! error norms, sampling and online tick run through it. (The batch RNEA, `hrc_robot::batch`, computes in pulp's explicit lanes and keeps
//! pulp's own `Arch` order: there AVX-512's eight lanes pay.)
//!
//! An operation is a [`pulp::WithSimd`] whose `with_simd` is `#[inline(always)]`, with everything
//! it calls inlined into it: it is then compiled twice, for AVX2+FMA (x86-64-v3) and for the
//! baseline, and the copy for the CPU's features is picked at run time. No `target-cpu`, no
//! `unsafe`. The arithmetic is the same in both copies (Rust never contracts `a * b + c` into a
//! fused multiply-add, and VEX-encoded scalar and packed operations round as SSE2's do), so both
//! give the same bits; what changes is the encoding (three-operand instructions, fewer register
//! copies) and how wide the vectorizer packs.
//!
//! Only two copies, not pulp's four (`Arch::dispatch` adds AVX-512 and a second AVX2 one): on
//! x86-64 a CPU without AVX2+FMA has no AVX-512 either, so pulp's choice there is the baseline
//! anyway, and AVX-512 first was no faster on the project's machine (docs/BENCHMARKS.md). Each
//! copy of an inlined operation costs compile time.

/// Runs `op` compiled for AVX2+FMA when the CPU has it, else for the baseline (on other
/// architectures, pulp's choice).
#[inline(always)]
pub fn dispatch<O: pulp::WithSimd>(op: O) -> O::Output {
    #[cfg(target_arch = "x86_64")]
    return dispatch_with(pulp::x86::V3::try_new(), op);
    #[cfg(not(target_arch = "x86_64"))]
    pulp::Arch::new().dispatch(op)
}

/// [`dispatch`] with the AVX2+FMA level given (`None`: the CPU lacks it, the baseline copy runs).
/// Public so that tests can run both copies on a machine that has AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn dispatch_with<O: pulp::WithSimd>(v3: Option<pulp::x86::V3>, op: O) -> O::Output {
    match v3 {
        Some(v3) => pulp::Simd::vectorize(v3, op),
        None => baseline(op),
    }
}

/// The baseline copy, out of the hot path (a CPU without AVX2+FMA): inlined, it would sit in every
/// caller next to the AVX2 call and cost the common path code size and registers.
#[cfg(target_arch = "x86_64")]
#[cold]
#[inline(never)]
fn baseline<O: pulp::WithSimd>(op: O) -> O::Output {
    op.with_simd(pulp::Scalar::new())
}
