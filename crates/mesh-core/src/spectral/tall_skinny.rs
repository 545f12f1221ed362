//! Products of a tall basis `V` (`n x m`, `m` up to a few hundred) with a
//! narrow block `W` (`n x b`, `b` a Lanczos block): `h = V^T W`, `W -= V h`
//! and `W = W m` for a small square `m`, the kernels of the block
//! Gram-Schmidt in [`crate::spectral::lanczos`].
//!
//! Each product is split over chunks of rows, one task each. For blocks of 4
//! and 8 columns the first two run as SIMD kernels (pulp, dispatched at run
//! time to the widest instruction set the machine has) that read `V` where it
//! lies: faer's general product first packs `V`, which for these shapes costs
//! about as much as the product. Other widths use faer. The partial sums of
//! `V^T W` are added in chunk order, so the result does not depend on the
//! number of threads.

use faer::linalg::matmul::matmul;
use faer::reborrow::Reborrow;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use pulp::{Arch, Simd, WithSimd};
use rayon::prelude::*;

/// Rows per task: a chunk of an 8-column block (32 KB) stays in the L1 cache
/// while the basis streams past it.
const CHUNK: usize = 512;

fn col<'a>(m: MatRef<'a, f64>, j: usize) -> &'a [f64] {
    m.col(j)
        .try_as_col_major()
        .expect("the blocks are column-major")
        .as_slice()
}

/// The columns of a column-major block as mutable slices.
fn cols_mut(m: MatMut<'_, f64>) -> Vec<&mut [f64]> {
    m.col_iter_mut()
        .map(|c| {
            c.try_as_col_major_mut()
                .expect("the blocks are column-major")
                .as_slice_mut()
        })
        .collect()
}

/// `w` cut into chunks of [`CHUNK`] rows, each with its first row.
fn row_chunks(w: MatMut<'_, f64>) -> Vec<(usize, MatMut<'_, f64>)> {
    let mut chunks = Vec::new();
    let mut rest = w;
    let mut r0 = 0;
    while rest.nrows() > 0 {
        let len = CHUNK.min(rest.nrows());
        let (head, tail) = rest.split_at_row_mut(len);
        chunks.push((r0, head));
        rest = tail;
        r0 += len;
    }
    chunks
}

fn is_column_major(m: MatRef<'_, f64>) -> bool {
    m.row_stride() == 1
}

/// `out[i * B + j] = v_i . w_j` over one chunk of rows.
struct DotsKernel<'a, const B: usize> {
    v: Vec<&'a [f64]>,
    w: [&'a [f64]; B],
    out: &'a mut [f64],
}

impl<const B: usize> WithSimd for DotsKernel<'_, B> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let w = self.w.map(S::as_simd_f64s);
        for (i, vi) in self.v.iter().enumerate() {
            let (head, tail) = S::as_simd_f64s(vi);
            let wh: [&[S::f64s]; B] = std::array::from_fn(|j| &w[j].0[..head.len()]);
            // B independent sums, so that the multiply-adds do not wait on
            // each other.
            let mut acc = [simd.splat_f64s(0.0); B];
            for (t, x) in head.iter().enumerate() {
                for j in 0..B {
                    acc[j] = simd.mul_add_f64s(*x, wh[j][t], acc[j]);
                }
            }
            for j in 0..B {
                let rest: f64 = tail.iter().zip(w[j].1).map(|(x, y)| x * y).sum();
                self.out[i * B + j] = simd.reduce_sum_f64s(acc[j]) + rest;
            }
        }
    }
}

/// `w_j -= sum_i v_i h[i, j]` over one chunk of rows.
struct SubtractKernel<'a, 'w, const B: usize> {
    v: Vec<&'a [f64]>,
    h: MatRef<'a, f64>,
    w: Vec<&'w mut [f64]>,
}

impl<const B: usize> WithSimd for SubtractKernel<'_, '_, B> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let SubtractKernel { v, h, mut w } = self;
        // Two basis columns at a time: each entry of w is loaded and stored
        // once per pair.
        let mut i = 0;
        while i < v.len() {
            let pair = i + 1 < v.len();
            let (h0, t0) = S::as_simd_f64s(v[i]);
            let (h1, t1) = if pair {
                S::as_simd_f64s(v[i + 1])
            } else {
                (h0, t0)
            };
            let h1 = &h1[..h0.len()];
            for (j, wj) in w.iter_mut().enumerate().take(B) {
                let c0 = h[(i, j)];
                let c1 = if pair { h[(i + 1, j)] } else { 0.0 };
                let (s0, s1) = (simd.splat_f64s(c0), simd.splat_f64s(c1));
                let (wh, wt) = S::as_mut_simd_f64s(wj);
                for ((y, x0), x1) in wh[..h0.len()].iter_mut().zip(h0).zip(h1) {
                    *y = simd.negate_mul_add_f64s(*x1, s1, simd.negate_mul_add_f64s(*x0, s0, *y));
                }
                for ((y, x0), x1) in wt.iter_mut().zip(t0).zip(t1) {
                    *y -= x0 * c0 + x1 * c1;
                }
            }
            i += 2;
        }
    }
}

/// `h = v^T w`.
pub fn at_b(v: MatRef<'_, f64>, w: MatRef<'_, f64>, mut h: MatMut<'_, f64>) {
    let n = v.nrows();
    let (m, b) = (v.ncols(), w.ncols());
    let kernel = is_column_major(v) && is_column_major(w) && matches!(b, 4 | 8);
    let parts: Vec<Vec<f64>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let (r0, r1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
            let mut part = vec![0.0; m * b];
            let vs: Vec<&[f64]> = (0..m).map(|i| &col(v, i)[r0..r1]).collect();
            let ws = |j: usize| &col(w, j)[r0..r1];
            let arch = Arch::new();
            if kernel && b == 8 {
                arch.dispatch(DotsKernel::<8> {
                    v: vs,
                    w: std::array::from_fn(ws),
                    out: &mut part,
                });
            } else if kernel {
                arch.dispatch(DotsKernel::<4> {
                    v: vs,
                    w: std::array::from_fn(ws),
                    out: &mut part,
                });
            } else {
                let mut p = Mat::<f64>::zeros(m, b);
                matmul(
                    p.as_mut(),
                    Accum::Replace,
                    v.get(r0..r1, ..).transpose(),
                    w.get(r0..r1, ..),
                    1.0,
                    Par::Seq,
                );
                for i in 0..m {
                    for j in 0..b {
                        part[i * b + j] = p[(i, j)];
                    }
                }
            }
            part
        })
        .collect();
    h.fill(0.0);
    for part in parts {
        for i in 0..m {
            for j in 0..b {
                h[(i, j)] += part[i * b + j];
            }
        }
    }
}

/// The Gram matrix `w^T w` of a block.
pub fn gram(w: MatRef<'_, f64>) -> Mat<f64> {
    let b = w.ncols();
    let mut g = Mat::<f64>::zeros(b, b);
    at_b(w, w, g.as_mut());
    g
}

/// The Euclidean norm of each column of a block, from the diagonal of its
/// Gram matrix `g` (the columns here are unit-scale Krylov vectors: no
/// scaling against overflow is needed, which faer's careful `norm_l2` pays
/// for at several times the cost).
pub fn norms_of_gram(g: MatRef<'_, f64>) -> Vec<f64> {
    (0..g.ncols()).map(|j| g[(j, j)].max(0.0).sqrt()).collect()
}

/// `w -= v h`.
pub fn sub_a_b(w: MatMut<'_, f64>, v: MatRef<'_, f64>, h: MatRef<'_, f64>) {
    let b = w.ncols();
    let kernel = is_column_major(v) && w.row_stride() == 1 && matches!(b, 4 | 8);
    row_chunks(w).into_par_iter().for_each(|(r0, part)| {
        let r1 = r0 + part.nrows();
        if kernel {
            let vs: Vec<&[f64]> = (0..v.ncols()).map(|i| &col(v, i)[r0..r1]).collect();
            let ws = cols_mut(part);
            let arch = Arch::new();
            if b == 8 {
                arch.dispatch(SubtractKernel::<8> { v: vs, h, w: ws });
            } else {
                arch.dispatch(SubtractKernel::<4> { v: vs, h, w: ws });
            }
        } else {
            matmul(part, Accum::Add, v.get(r0..r1, ..), h, -1.0, Par::Seq);
        }
    });
}

/// `w = w m` for a small square `m`.
pub fn mul_right_in_place(w: MatMut<'_, f64>, m: MatRef<'_, f64>) {
    row_chunks(w).into_par_iter().for_each(|(_, mut part)| {
        let mut product = Mat::<f64>::zeros(part.nrows(), m.ncols());
        matmul(
            product.as_mut(),
            Accum::Replace,
            part.rb(),
            m,
            1.0,
            Par::Seq,
        );
        part.copy_from(product.as_ref());
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filled(n: usize, m: usize, seed: u64) -> Mat<f64> {
        Mat::from_fn(n, m, |i, j| {
            let x = (i as u64 * 2654435761 + j as u64 * 40503 + seed * 97) % 1000;
            x as f64 / 500.0 - 1.0
        })
    }

    /// The kernels against faer's plain products, on sizes that leave a
    /// partial chunk and a SIMD tail, for every block width they serve and
    /// for one they hand to faer.
    #[test]
    fn kernels_agree_with_faer() {
        let n = 2 * CHUNK + 37;
        let v = filled(n, 13, 1);
        for b in [3, 4, 8] {
            let w = filled(n, b, 2);
            let mut h = Mat::<f64>::zeros(13, b);
            at_b(v.as_ref(), w.as_ref(), h.as_mut());
            let want = v.transpose() * &w;
            assert!((&h - &want).norm_max() < 1e-11 * want.norm_max(), "b = {b}");

            let mut w2 = w.clone();
            sub_a_b(w2.as_mut(), v.as_ref(), h.as_ref());
            let want = &w - &v * &h;
            assert!(
                (&w2 - &want).norm_max() < 1e-11 * want.norm_max(),
                "b = {b}"
            );

            let norms = norms_of_gram(gram(w.as_ref()).as_ref());
            for (j, got) in norms.iter().enumerate() {
                let want = w.col(j).norm_l2();
                assert!((got - want).abs() < 1e-12 * want, "b = {b}");
            }

            let s = filled(b, b, 3);
            let mut w3 = w.clone();
            mul_right_in_place(w3.as_mut(), s.as_ref());
            let want = &w * &s;
            assert!(
                (&w3 - &want).norm_max() < 1e-12 * want.norm_max(),
                "b = {b}"
            );
        }
    }
}
