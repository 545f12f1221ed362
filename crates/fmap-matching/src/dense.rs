//! The dense map: every vertex of Y to the vertex of X whose carried
//! embedding (`Phi_X C^T`) is nearest its own, searched in a neighbourhood of
//! its current image rather than over all of X.
//!
//! Why a window of half a wavelength: near the true image `x*`, the distance
//! `|Phi_Y(y) - Phi_X(x) C^T|^2` behaves like `2 - 2 k(x, x*)` for the
//! band-limited kernel `k` of the first `K` eigenfunctions, which has side
//! lobes on the scale of the wavelength `2 pi / sqrt(lambda_K)`. A window
//! much smaller than that (the one-ring of the subsample cells, on a
//! 3,500-vertex creature two or three edges) lets a vertex settle in a side
//! lobe next to its truth and stay there however often the map and `C` are
//! recomputed. Measured on the biped matched to a renumbered copy of itself
//! (`tests/recovery.rs`): windows of 0.1, 0.2 and 0.3 wavelengths leave 2,694,
//! 3,506 and 3,553 of its 3,554 vertices exact, 0.4 and more every vertex;
//! the default is 0.5, and 1.0 gives the same errors on the real SHREC'10
//! isometry pairs at four times the candidates.
//!
//! The window is a union of subsample cells: those within the radius of the
//! image's cell along the cell graph (adjacent cells joined by the distance
//! of their samples). The vertices of Y with the same image cell share the
//! window, so their distances to it are one matrix product.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use mesh_core::geometry::{Vec3, dist};
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// For each cell, the cells within `radius` of it along the cell graph
/// (Dijkstra over `adjacent`, each edge as long as the distance between the
/// cells' sample positions `centres`), itself included, sorted.
pub fn neighbourhoods(adjacent: &[Vec<u32>], centres: &[Vec3], radius: f64) -> Vec<Vec<u32>> {
    let n = adjacent.len();
    (0..n)
        .into_par_iter()
        .map_init(
            || vec![f64::INFINITY; n],
            |d, s| {
                // Non-negative f64 bits order as the values do.
                let mut heap = BinaryHeap::new();
                let mut reached = Vec::new();
                d[s] = 0.0;
                heap.push(Reverse((0u64, s as u32)));
                while let Some(Reverse((bits, c))) = heap.pop() {
                    let dc = f64::from_bits(bits);
                    if dc > d[c as usize] {
                        continue;
                    }
                    reached.push(c);
                    for &b in &adjacent[c as usize] {
                        let nd = dc + dist(centres[c as usize], centres[b as usize]);
                        if nd <= radius && nd < d[b as usize] {
                            d[b as usize] = nd;
                            heap.push(Reverse((nd.to_bits(), b)));
                        }
                    }
                }
                for &c in &reached {
                    d[c as usize] = f64::INFINITY;
                }
                reached.sort_unstable();
                reached.dedup();
                reached
            },
        )
        .collect()
}

/// What the search needs of X.
pub struct Windows<'a> {
    /// Cell of every vertex of X.
    pub cell: &'a [u32],
    /// Vertices of each cell.
    pub members: &'a [Vec<u32>],
    /// Cells searched around each cell ([`neighbourhoods`]).
    pub hoods: &'a [Vec<u32>],
}

/// A scalar the window search runs in: `f64`, or `f32` for the dense
/// rounds, where twice the lanes halve the time and the order of the
/// candidates' distances is what matters.
pub trait SearchScalar:
    faer::traits::ComplexField
    + Copy
    + PartialOrd
    + Send
    + Sync
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// Two.
    const TWO: Self;
    /// Positive infinity.
    const INFINITY: Self;
    /// The machine epsilon.
    const EPSILON: Self;
    /// From `f64`, rounded.
    fn of(a: f64) -> Self;
}

impl SearchScalar for f64 {
    const ZERO: Self = 0.0;
    const TWO: Self = 2.0;
    const INFINITY: Self = f64::INFINITY;
    const EPSILON: Self = f64::EPSILON;
    fn of(a: f64) -> Self {
        a
    }
}

impl SearchScalar for f32 {
    const ZERO: Self = 0.0;
    const TWO: Self = 2.0;
    const INFINITY: Self = f32::INFINITY;
    const EPSILON: Self = f32::EPSILON;
    fn of(a: f64) -> Self {
        a as f32
    }
}

/// The squared norm of each row of `q` (`n x k`, row-major).
fn row_norms<T: SearchScalar>(q: &[T], k: usize) -> Vec<T> {
    q.par_chunks(k.max(1))
        .map(|row| row.iter().fold(T::ZERO, |s, &a| s + a * a))
        .collect()
}

/// One dense step: for every vertex `v` of Y (embedding `py`, `ny x k`
/// row-major), the vertex `u` of X minimizing `|py[v] - q[u]|` (`q`: the
/// carried embedding of X, `nx x k` row-major) among the window of the cell
/// of `map[v]`; and the mean number of candidates per vertex.
pub fn nearest_in_windows<T: SearchScalar>(
    py: &[T],
    q: &[T],
    k: usize,
    map: &[u32],
    w: &Windows,
) -> (Vec<u32>, f64) {
    let ny = map.len();
    let mut groups = vec![Vec::new(); w.members.len()];
    for (v, &u) in map.iter().enumerate() {
        groups[w.cell[u as usize] as usize].push(v as u32);
    }
    let searched: usize = groups
        .iter()
        .enumerate()
        .map(|(c, g)| {
            g.len()
                * w.hoods[c]
                    .iter()
                    .map(|&h| w.members[h as usize].len())
                    .sum::<usize>()
        })
        .sum();
    let norms = row_norms(q, k);
    let found: Vec<Vec<(u32, u32)>> = groups
        .par_iter()
        .enumerate()
        .filter(|(_, g)| !g.is_empty())
        .map_init(
            || (Vec::<T>::new(), Vec::<T>::new(), Vec::<T>::new()),
            |(xs, ysb, g), (c, ys)| {
                let cand: Vec<u32> = w.hoods[c]
                    .iter()
                    .flat_map(|&h| w.members[h as usize].iter().copied())
                    .collect();
                // The candidates' rows and the queries' rows, copied whole
                // (each a row of a row-major matrix).
                xs.clear();
                for &u in &cand {
                    xs.extend_from_slice(&q[u as usize * k..(u as usize + 1) * k]);
                }
                ysb.clear();
                for &v in ys {
                    ysb.extend_from_slice(&py[v as usize * k..(v as usize + 1) * k]);
                }
                g.clear();
                g.resize(cand.len() * ys.len(), T::ZERO);
                // g = X_c Y^T (candidates x queries, column-major: each
                // query's inner products contiguous).
                matmul(
                    MatMut::from_column_major_slice_mut(g, cand.len(), ys.len()),
                    Accum::Replace,
                    MatRef::from_row_major_slice(xs, cand.len(), k),
                    MatRef::from_column_major_slice(ysb, k, ys.len()),
                    T::of(1.0),
                    Par::Seq,
                );
                // |y - x|^2 = |y|^2 + |x|^2 - 2 y.x; |y|^2 is the same for
                // every candidate of y. That form cancels: the candidates
                // within its rounding error of the best (a permuted copy's
                // neighbours of a vertex on a part the basis hardly varies
                // over, in f32) are compared again by the direct sum.
                let rounding = T::of(8.0 * (k as f64).sqrt()) * T::EPSILON;
                ys.iter()
                    .enumerate()
                    .map(|(r, &v)| {
                        let y = &ysb[r * k..(r + 1) * k];
                        let col = &g[r * cand.len()..(r + 1) * cand.len()];
                        let mut best = (T::INFINITY, 0usize);
                        for (i, (&u, &dot)) in cand.iter().zip(col).enumerate() {
                            let d = norms[u as usize] - T::TWO * dot;
                            if d < best.0 {
                                best = (d, i);
                            }
                        }
                        let yy = y.iter().fold(T::ZERO, |s, &a| s + a * a);
                        let band = best.0 + rounding * (yy + norms[cand[best.1] as usize]);
                        let direct = |i: usize| {
                            let x = &xs[i * k..(i + 1) * k];
                            y.iter()
                                .zip(x)
                                .fold(T::ZERO, |s, (&a, &b)| s + (a - b) * (a - b))
                        };
                        let mut exact = (direct(best.1), best.1);
                        for (i, &dot) in col.iter().enumerate() {
                            if i != best.1 && norms[cand[i] as usize] - T::TWO * dot <= band {
                                let d = direct(i);
                                if d < exact.0 || (d == exact.0 && i < exact.1) {
                                    exact = (d, i);
                                }
                            }
                        }
                        (v, cand[exact.1])
                    })
                    .collect()
            },
        )
        .collect();
    let mut next = vec![0u32; ny];
    for (v, u) in found.into_iter().flatten() {
        next[v as usize] = u;
    }
    (next, searched as f64 / ny.max(1) as f64)
}

/// X's embedding carried by `C^T` at `size` (`Phi_X C^T`, its rows one
/// after the other), in f32 for the dense search: computed as `C Phi_X^T`,
/// whose columns are those rows.
pub fn carried_rows(px: faer::MatRef<'_, f32>, c: &faer::Mat<f64>, size: usize) -> Vec<f32> {
    let c32 = faer::Mat::from_fn(size, size, |i, j| c[(i, j)] as f32);
    let mut out = vec![0.0f32; px.nrows() * size];
    faer::linalg::matmul::matmul(
        faer::MatMut::from_column_major_slice_mut(&mut out, size, px.nrows()),
        faer::Accum::Replace,
        &c32,
        px.subcols(0, size).transpose(),
        1.0,
        faer::Par::rayon(0),
    );
    out
}

/// How far the map `t` leaves Y's embedding from X's carried one:
/// `sum_v m_v |phi_Y(v) - C phi_X(t(v))|^2`, with `py` Y's rows and
/// `carried` X's rows carried by `C` ([`carried_rows`]), both `size` wide,
/// and `mass` Y's vertex masses.
pub fn embedding_residual(
    py: &[f32],
    carried: &[f32],
    size: usize,
    t: &[u32],
    mass: &[f64],
) -> f64 {
    t.iter()
        .zip(mass)
        .enumerate()
        .map(|(v, (&u, &m))| {
            let (a, b) = (
                &py[v * size..(v + 1) * size],
                &carried[u as usize * size..(u as usize + 1) * size],
            );
            let squared: f32 = a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum();
            m * f64::from(squared)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbourhoods_of_a_path_are_the_cells_within_the_radius() {
        // Five cells on a line, one unit apart.
        let centres: Vec<Vec3> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        let adjacent: Vec<Vec<u32>> = (0..5u32)
            .map(|i| {
                let mut a = vec![i];
                if i > 0 {
                    a.push(i - 1);
                }
                if i < 4 {
                    a.push(i + 1);
                }
                a
            })
            .collect();
        let h = neighbourhoods(&adjacent, &centres, 1.5);
        assert_eq!(h[0], vec![0, 1]);
        assert_eq!(h[2], vec![1, 2, 3]);
        let h = neighbourhoods(&adjacent, &centres, 2.0);
        assert_eq!(h[2], vec![0, 1, 2, 3, 4]);
        assert_eq!(h[4], vec![2, 3, 4]);
    }

    #[test]
    fn the_window_search_finds_the_nearest_candidate() {
        // X: six points in 2-d, two cells; Y: three queries.
        let k = 2;
        let q = vec![
            0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 10.0, 0.0, 11.0, 0.0, 12.0, 0.0,
        ];
        let cell = vec![0, 0, 0, 1, 1, 1];
        let members = vec![vec![0, 1, 2], vec![3, 4, 5]];
        let py = vec![1.9, 0.1, 10.8, 0.0, 9.0, 0.0];
        let own = vec![vec![0], vec![1]];
        let both = vec![vec![0, 1], vec![0, 1]];
        let map = vec![0, 3, 0];
        let w = Windows {
            cell: &cell,
            members: &members,
            hoods: &own,
        };
        // Each query sees its image's cell only: the third stays in cell 0.
        assert_eq!(
            nearest_in_windows(&py, &q, k, &map, &w),
            (vec![2, 4, 2], 3.0)
        );
        let w = Windows { hoods: &both, ..w };
        assert_eq!(
            nearest_in_windows(&py, &q, k, &map, &w),
            (vec![2, 4, 3], 6.0)
        );
    }
}
