//! Dense matrix–vector product `y ← α A x + β y` for the small matrices of the time-domain
//! step (38 × 38 for the default drive, called a few times per step at 10⁵ steps/s).
//!
//! nalgebra's `gemv` is compiled for the baseline x86-64 target (SSE2, two doubles per
//! instruction) and walks `A` column by column, loading and storing `y` for every column. The
//! kernels here keep a block of up to 64 rows of `A x` in registers while they walk the columns
//! (one load and one fused multiply–add per 4 or 8 entries of `A`, no stores until the block is
//! done), in functions compiled for AVX-512F or AVX2 + FMA and chosen at run time
//! ([`Kernel::detect`], `is_x86_feature_detected!`). Elsewhere (or on a CPU without them) the
//! product is nalgebra's `gemv`.
//!
//! The results agree with nalgebra's to round-off, not bitwise: the kernels sum `A x` in a
//! different order and with fused multiply–adds (one rounding instead of two), which is why the
//! tests compare to ~1e-14 of `|α| |A| |x| + |β| |y|`.

use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

/// A matrix–vector kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// nalgebra's `gemv` (any CPU).
    Generic,
    /// Row blocks of 4 doubles in AVX2 registers, fused multiply–add (x86-64 with AVX2 + FMA).
    Avx2Fma,
    /// Row blocks of 8 doubles in AVX-512 registers, masked tails (x86-64 with AVX-512F).
    Avx512,
}

impl Kernel {
    /// The fastest kernel this CPU runs (checked at run time; the check is a cached flag).
    #[must_use]
    pub fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Kernel::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Kernel::Avx2Fma;
            }
        }
        Kernel::Generic
    }

    /// Whether this CPU runs the kernel.
    #[must_use]
    pub fn is_available(self) -> bool {
        match self {
            Kernel::Generic => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Fma => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Every kernel this CPU runs, [`Kernel::Generic`] first.
    #[must_use]
    pub fn available() -> Vec<Kernel> {
        [Kernel::Generic, Kernel::Avx2Fma, Kernel::Avx512]
            .into_iter()
            .filter(|k| k.is_available())
            .collect()
    }
}

/// `y ← α A x + β y` with the fastest kernel of this CPU ([`Kernel::detect`]). As nalgebra's
/// `gemv`: `y` is not read when `β = 0` (a NaN in it does not propagate).
///
/// # Panics
/// If the dimensions do not match (`A` is `m × n`, `x` has `n` entries, `y` has `m`), as
/// nalgebra's `gemv` does.
pub fn gemv(y: &mut DVector<f64>, alpha: f64, a: &DMatrix<f64>, x: &DVector<f64>, beta: f64) {
    gemv_slices_with(
        Kernel::detect(),
        y.as_mut_slice(),
        alpha,
        a,
        x.as_slice(),
        beta,
    );
}

/// [`gemv`] on slices (e.g. a fixed-size nalgebra vector's `as_slice()`).
///
/// # Panics
/// If the dimensions do not match, as [`gemv`].
pub fn gemv_slices(y: &mut [f64], alpha: f64, a: &DMatrix<f64>, x: &[f64], beta: f64) {
    gemv_slices_with(Kernel::detect(), y, alpha, a, x, beta);
}

/// `xᵀ y` with eight independent partial sums, which the compiler vectorises (a plain
/// `map(·).sum()` is one serial chain of additions: four cycles per entry).
///
/// # Panics
/// If the lengths differ.
#[must_use]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "dot: lengths {} and {}", x.len(), y.len());
    let mut acc = [0.0; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for k in 0..8 {
            acc[k] += a[k] * b[k];
        }
    }
    (acc[0] + acc[4]) + (acc[1] + acc[5]) + (acc[2] + acc[6]) + (acc[3] + acc[7]) + tail
}

/// [`gemv`] with a given kernel; a kernel this CPU does not run ([`Kernel::is_available`])
/// falls back to [`Kernel::Generic`].
///
/// # Panics
/// If the dimensions do not match, as [`gemv`].
pub fn gemv_with(
    kernel: Kernel,
    y: &mut DVector<f64>,
    alpha: f64,
    a: &DMatrix<f64>,
    x: &DVector<f64>,
    beta: f64,
) {
    gemv_slices_with(kernel, y.as_mut_slice(), alpha, a, x.as_slice(), beta);
}

/// [`gemv_slices`] with a given kernel (see [`gemv_with`]).
///
/// # Panics
/// If the dimensions do not match, as [`gemv`].
pub fn gemv_slices_with(
    kernel: Kernel,
    y: &mut [f64],
    alpha: f64,
    a: &DMatrix<f64>,
    x: &[f64],
    beta: f64,
) {
    let (m, n) = a.shape();
    assert!(
        x.len() == n && y.len() == m,
        "gemv: A is {m} × {n}, x has {} entries and y {}: expected x {n} and y {m}",
        x.len(),
        y.len()
    );
    match kernel {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx512 if kernel.is_available() => {
            // SAFETY: the CPU has AVX-512F (checked just above); the slices have the
            // dimensions the kernel reads (asserted above: A is m × n column-major, x n, y m)
            unsafe { x86::gemv_avx512(m, n, a.as_slice(), x, y, alpha, beta) }
        }
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2Fma if kernel.is_available() => {
            // SAFETY: the CPU has AVX2 and FMA (checked just above); dimensions as above
            unsafe { x86::gemv_avx2(m, n, a.as_slice(), x, y, alpha, beta) }
        }
        _ => DVectorViewMut::from_slice(y, m).gemv(alpha, a, &DVectorView::from_slice(x, n), beta),
    }
}

/// The x86-64 kernels. Each walks row blocks of `NB` vectors (`NB` ≤ 8 registers of 8 or 4
/// doubles, the last one masked), keeps the block's `A x` in registers over all columns, then
/// writes `α (A x) + β y` once.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// AVX-512F kernel: blocks of up to 64 rows.
    ///
    /// # Safety
    /// The CPU must have AVX-512F; `a.len() == m n` (column-major), `x.len() == n`,
    /// `y.len() == m`.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn gemv_avx512(
        m: usize,
        n: usize,
        a: &[f64],
        x: &[f64],
        y: &mut [f64],
        alpha: f64,
        beta: f64,
    ) {
        debug_assert!(a.len() == m * n && x.len() == n && y.len() == m);
        let mut r0 = 0;
        while r0 < m {
            let rows = (m - r0).min(64);
            // SAFETY: rows r0..r0 + rows are inside A and y (the loop bound)
            unsafe {
                match rows.div_ceil(8) {
                    1 => block512::<1>(r0, rows, m, n, a, x, y, alpha, beta),
                    2 => block512::<2>(r0, rows, m, n, a, x, y, alpha, beta),
                    3 => block512::<3>(r0, rows, m, n, a, x, y, alpha, beta),
                    4 => block512::<4>(r0, rows, m, n, a, x, y, alpha, beta),
                    5 => block512::<5>(r0, rows, m, n, a, x, y, alpha, beta),
                    6 => block512::<6>(r0, rows, m, n, a, x, y, alpha, beta),
                    7 => block512::<7>(r0, rows, m, n, a, x, y, alpha, beta),
                    _ => block512::<8>(r0, rows, m, n, a, x, y, alpha, beta),
                }
            }
            r0 += rows;
        }
    }

    /// Masks of the `NB` vectors covering `rows` rows (all ones but the last).
    fn masks8<const NB: usize>(rows: usize) -> [__mmask8; NB] {
        let mut k = [0xffu8; NB];
        let rem = rows - 8 * (NB - 1);
        k[NB - 1] = if rem >= 8 { 0xff } else { (1u8 << rem) - 1 };
        k
    }

    /// Rows `r0..r0 + rows` (`8 (NB − 1) < rows ≤ 8 NB`).
    ///
    /// # Safety
    /// As [`gemv_avx512`], and `r0 + rows ≤ m`.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn block512<const NB: usize>(
        r0: usize,
        rows: usize,
        m: usize,
        n: usize,
        a: &[f64],
        x: &[f64],
        y: &mut [f64],
        alpha: f64,
        beta: f64,
    ) {
        debug_assert!(x.len() == n && a.len() == m * n && r0 + rows <= m);
        let k = masks8::<NB>(rows);
        let mut acc = [_mm512_setzero_pd(); NB];
        let base = a.as_ptr().add(r0);
        for (j, &xj) in x.iter().enumerate() {
            let xb = _mm512_set1_pd(xj);
            let col = base.add(j * m);
            for b in 0..NB {
                // SAFETY: the masked lanes are rows < r0 + rows ≤ m of column j
                let v = _mm512_maskz_loadu_pd(k[b], col.add(8 * b));
                acc[b] = _mm512_fmadd_pd(v, xb, acc[b]);
            }
        }
        let al = _mm512_set1_pd(alpha);
        let be = _mm512_set1_pd(beta);
        let yp = y.as_mut_ptr().add(r0);
        for b in 0..NB {
            let p = yp.add(8 * b);
            let out = if beta == 0.0 {
                _mm512_mul_pd(al, acc[b])
            } else {
                let yv = _mm512_maskz_loadu_pd(k[b], p);
                _mm512_fmadd_pd(al, acc[b], _mm512_mul_pd(be, yv))
            };
            _mm512_mask_storeu_pd(p, k[b], out);
        }
    }

    /// AVX2 + FMA kernel: blocks of up to 32 rows.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA; dimensions as [`gemv_avx512`].
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn gemv_avx2(
        m: usize,
        n: usize,
        a: &[f64],
        x: &[f64],
        y: &mut [f64],
        alpha: f64,
        beta: f64,
    ) {
        debug_assert!(a.len() == m * n && x.len() == n && y.len() == m);
        let mut r0 = 0;
        while r0 < m {
            let rows = (m - r0).min(32);
            // SAFETY: rows r0..r0 + rows are inside A and y (the loop bound)
            unsafe {
                match rows.div_ceil(4) {
                    1 => block256::<1>(r0, rows, m, n, a, x, y, alpha, beta),
                    2 => block256::<2>(r0, rows, m, n, a, x, y, alpha, beta),
                    3 => block256::<3>(r0, rows, m, n, a, x, y, alpha, beta),
                    4 => block256::<4>(r0, rows, m, n, a, x, y, alpha, beta),
                    5 => block256::<5>(r0, rows, m, n, a, x, y, alpha, beta),
                    6 => block256::<6>(r0, rows, m, n, a, x, y, alpha, beta),
                    7 => block256::<7>(r0, rows, m, n, a, x, y, alpha, beta),
                    _ => block256::<8>(r0, rows, m, n, a, x, y, alpha, beta),
                }
            }
            r0 += rows;
        }
    }

    /// Lane masks (sign bit set = load/store the lane) of the `NB` vectors covering `rows`.
    #[target_feature(enable = "avx2")]
    fn masks4<const NB: usize>(rows: usize) -> [__m256i; NB] {
        let mut k = [_mm256_set1_epi64x(-1); NB];
        let rem = (rows - 4 * (NB - 1)) as i64;
        let lane = |i: i64| if i < rem { -1 } else { 0 };
        k[NB - 1] = _mm256_setr_epi64x(lane(0), lane(1), lane(2), lane(3));
        k
    }

    /// Rows `r0..r0 + rows` (`4 (NB − 1) < rows ≤ 4 NB`).
    ///
    /// # Safety
    /// As [`gemv_avx2`], and `r0 + rows ≤ m`.
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn block256<const NB: usize>(
        r0: usize,
        rows: usize,
        m: usize,
        n: usize,
        a: &[f64],
        x: &[f64],
        y: &mut [f64],
        alpha: f64,
        beta: f64,
    ) {
        debug_assert!(x.len() == n && a.len() == m * n && r0 + rows <= m);
        let k = masks4::<NB>(rows);
        let mut acc = [_mm256_setzero_pd(); NB];
        let base = a.as_ptr().add(r0);
        for (j, &xj) in x.iter().enumerate() {
            let xb = _mm256_set1_pd(xj);
            let col = base.add(j * m);
            for b in 0..NB {
                // SAFETY: the masked lanes are rows < r0 + rows ≤ m of column j
                let v = _mm256_maskload_pd(col.add(4 * b), k[b]);
                acc[b] = _mm256_fmadd_pd(v, xb, acc[b]);
            }
        }
        let al = _mm256_set1_pd(alpha);
        let be = _mm256_set1_pd(beta);
        let yp = y.as_mut_ptr().add(r0);
        for b in 0..NB {
            let p = yp.add(4 * b);
            let out = if beta == 0.0 {
                _mm256_mul_pd(al, acc[b])
            } else {
                let yv = _mm256_maskload_pd(p, k[b]);
                _mm256_fmadd_pd(al, acc[b], _mm256_mul_pd(be, yv))
            };
            _mm256_maskstore_pd(p, k[b], out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The partial-sum dot product equals the plain one to round-off, for every length
    /// (chunks and tail).
    #[test]
    fn dot_matches_the_plain_sum() {
        for n in 0..40 {
            let a = random(n, 1, 7);
            let b = random(n, 1, 11);
            let plain: f64 = a.iter().zip(b.iter()).map(|(x, y)| x * y).sum();
            let scale: f64 = a.iter().zip(b.iter()).map(|(x, y)| (x * y).abs()).sum();
            let d = dot(a.as_slice(), b.as_slice());
            assert!(
                (d - plain).abs() <= 1e-14 * scale.max(1e-300),
                "{n}: {d} vs {plain}"
            );
        }
    }

    /// A reproducible pseudo-random matrix (SplitMix64), entries in (−1, 1) over six decades.
    fn random(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(m, n, |_, _| {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            (2.0 * u - 1.0) * 10f64.powi((z % 7) as i32 - 3)
        })
    }

    /// Every kernel against nalgebra's `gemv` (the reference nobody here wrote), on every size
    /// 1..=70 in both dimensions' neighbourhoods of the block edges: the difference is
    /// round-off, within 1e-14 of the entry's scale `|α| |A| |x| + |β| |y|` (n ≤ 70 terms, each
    /// rounding below 1.1e-16).
    #[test]
    fn kernels_match_nalgebra_gemv() {
        let mut seed = 1;
        for m in 1..=70 {
            for n in [1, 2, 3, 7, 8, 9, 16, 31, 38, 64, 65, 70] {
                seed += 1;
                let a = random(m, n, seed);
                let x = DVector::from_column_slice(random(n, 1, seed + 1000).as_slice());
                let y0 = DVector::from_column_slice(random(m, 1, seed + 2000).as_slice());
                for (alpha, beta) in [(1.0, 0.0), (-0.7, 1.0), (2.5e-5, -0.3)] {
                    let mut want = y0.clone();
                    want.gemv(alpha, &a, &x, beta);
                    let scale = a.abs() * x.abs() * alpha.abs() + y0.abs() * beta.abs();
                    for k in Kernel::available() {
                        let mut got = y0.clone();
                        gemv_with(k, &mut got, alpha, &a, &x, beta);
                        for i in 0..m {
                            let err = (got[i] - want[i]).abs();
                            assert!(
                                err <= 1e-14 * scale[i],
                                "{k:?} m={m} n={n} α={alpha} β={beta} row {i}: {} vs {}",
                                got[i],
                                want[i]
                            );
                        }
                    }
                }
            }
        }
    }

    /// `β = 0` does not read `y`: a NaN there does not propagate (nalgebra's contract).
    #[test]
    fn zero_beta_ignores_nan_in_y() {
        let a = random(38, 38, 7);
        let x = DVector::from_column_slice(random(38, 1, 8).as_slice());
        for k in Kernel::available() {
            let mut y = DVector::from_element(38, f64::NAN);
            gemv_with(k, &mut y, 1.0, &a, &x, 0.0);
            assert!(y.iter().all(|v| v.is_finite()), "{k:?}");
        }
    }

    /// A NaN in `A` or `x` reaches `y` (the drive's finite check relies on it).
    #[test]
    fn nan_in_a_or_x_propagates() {
        for k in Kernel::available() {
            let mut a = random(10, 10, 3);
            let x = DVector::from_column_slice(random(10, 1, 4).as_slice());
            a[(9, 4)] = f64::NAN;
            let mut y = DVector::zeros(10);
            gemv_with(k, &mut y, 1.0, &a, &x, 0.0);
            assert!(y[9].is_nan() && y[0].is_finite(), "{k:?}");
            let a = random(10, 10, 3);
            let mut x2 = x.clone();
            x2[2] = f64::INFINITY;
            gemv_with(k, &mut y, 1.0, &a, &x2, 0.0);
            assert!(y.iter().all(|v| !v.is_finite()), "{k:?}");
        }
    }

    /// The slice form into a fixed-size vector (the drive's six table coordinates) against
    /// nalgebra's gemv into the same.
    #[test]
    fn slices_into_a_fixed_size_vector() {
        let a = random(6, 38, 11);
        let x = DVector::from_column_slice(random(38, 1, 12).as_slice());
        let mut want = nalgebra::Vector6::zeros();
        want.gemv(1.0, &a, &x, 0.0);
        let scale = a.abs() * x.abs();
        let mut got = nalgebra::Vector6::zeros();
        gemv_slices(got.as_mut_slice(), 1.0, &a, x.as_slice(), 0.0);
        for i in 0..6 {
            assert!((got[i] - want[i]).abs() <= 1e-14 * scale[i]);
        }
    }

    #[test]
    #[should_panic(expected = "gemv: A is 3 × 4")]
    fn wrong_dimensions_panic_with_the_shapes() {
        let a = DMatrix::<f64>::zeros(3, 4);
        let mut y = DVector::zeros(3);
        gemv(&mut y, 1.0, &a, &DVector::zeros(3), 0.0);
    }

    #[test]
    fn empty_dimensions() {
        for k in Kernel::available() {
            let mut y = DVector::from_element(3, 2.0);
            gemv_with(
                k,
                &mut y,
                1.0,
                &DMatrix::zeros(3, 0),
                &DVector::zeros(0),
                0.5,
            );
            assert_eq!(y, DVector::from_element(3, 1.0), "{k:?}");
            let mut y0 = DVector::zeros(0);
            gemv_with(
                k,
                &mut y0,
                1.0,
                &DMatrix::zeros(0, 4),
                &DVector::zeros(4),
                1.0,
            );
        }
    }
}
