//! Step 1's embedding in any number of dimensions, taken from one scaled
//! copy of the eigenvectors.

use crate::Scaling;

/// A shape's eigenvectors after the null ones, each scaled to unit mean
/// square (and by `1 / sqrt(lambda)` for the commute-time embedding), as
/// `n` rows of `columns` values. The embedding in `d <= columns`
/// dimensions is its first `d` columns with the scalings that depend on
/// `d` (the whole embedding's mean squared norm, each row's norm), so a
/// refinement through many dimensions keeps one copy and builds each
/// stage's rows only where it needs them.
pub(crate) struct ScaledColumns {
    values: Vec<f64>,
    columns: usize,
    scaling: Scaling,
    hypersphere: bool,
}

impl ScaledColumns {
    /// The first `columns` eigenvectors after the `skip` null ones of
    /// `basis` (`values` its eigenvalues).
    pub(crate) fn new(
        basis: &mesh_core::Eigenbasis,
        skip: usize,
        columns: usize,
        scaling: Scaling,
        hypersphere: bool,
    ) -> Self {
        let n = basis.vectors.nrows();
        let mut values = vec![0.0; n * columns];
        for c in 0..columns {
            let col = basis.vectors.col(skip + c);
            let ms = (0..n).map(|i| col[i] * col[i]).sum::<f64>() / n as f64;
            let mut s = 1.0 / ms.sqrt().max(1e-300);
            if scaling == Scaling::CommuteTime {
                s /= basis.values[skip + c].max(1e-300).sqrt();
            }
            for i in 0..n {
                values[i * columns + c] = s * col[i];
            }
        }
        Self {
            values,
            columns,
            scaling,
            hypersphere,
        }
    }

    fn n(&self) -> usize {
        self.values.len() / self.columns.max(1)
    }

    fn row(&self, v: usize, dim: usize) -> &[f64] {
        &self.values[v * self.columns..v * self.columns + dim]
    }

    /// The embedding in `dim <= columns` dimensions, row-major:
    /// every row, or with `rows` only those.
    pub(crate) fn embedding(&self, dim: usize, rows: Option<&[u32]>) -> Vec<f64> {
        let n = self.n();
        // The commute-time embedding at unit mean squared norm, over every
        // row whichever rows are returned.
        let global = if self.scaling == Scaling::CommuteTime {
            let ms = (0..n)
                .flat_map(|v| self.row(v, dim).iter())
                .map(|v| v * v)
                .sum::<f64>()
                / n as f64;
            Some(1.0 / ms.sqrt().max(1e-300))
        } else {
            None
        };
        let count = rows.map_or(n, <[u32]>::len);
        let mut out = Vec::with_capacity(count * dim);
        for i in 0..count {
            let v = rows.map_or(i, |r| r[i] as usize);
            let start = out.len();
            out.extend_from_slice(self.row(v, dim));
            let row = &mut out[start..];
            if let Some(s) = global {
                row.iter_mut().for_each(|x| *x *= s);
            }
            if self.hypersphere {
                let norm = row.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
                row.iter_mut().for_each(|x| *x /= norm);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::{Scaling, SmParams, SpectralMatcher};
    use mesh_core::Shape;
    use mesh_core::shapes::torus;

    #[test]
    fn a_stage_from_the_shared_columns_is_the_embedding_in_its_dimension() {
        let shape = Shape::new("torus", torus(24, 12, 1.0, 0.4));
        for (scaling, hypersphere) in [
            (Scaling::CommuteTime, true),
            (Scaling::CommuteTime, false),
            (Scaling::Unit, true),
        ] {
            let params = SmParams {
                scaling,
                hypersphere,
                refine_k: 20,
                ..SmParams::default()
            };
            let sm = SpectralMatcher::sm1(params).unwrap();
            let columns = sm.scaled_columns(&shape, 20).unwrap();
            let rows: Vec<u32> = (0..288).step_by(5).collect();
            for dim in [5, 11, 20] {
                let whole = sm.embedding_with(&shape, dim).unwrap();
                assert_eq!(columns.embedding(dim, None), whole);
                let picked: Vec<f64> = rows
                    .iter()
                    .flat_map(|&v| whole[v as usize * dim..(v as usize + 1) * dim].to_vec())
                    .collect();
                assert_eq!(columns.embedding(dim, Some(&rows)), picked);
                let norms: Vec<f64> = whole
                    .chunks_exact(dim)
                    .map(|r| r.iter().map(|x| x * x).sum::<f64>())
                    .collect();
                let mean = norms.iter().sum::<f64>() / norms.len() as f64;
                if hypersphere {
                    assert!(norms.iter().all(|n| (n - 1.0).abs() < 1e-12));
                } else {
                    assert!((mean - 1.0).abs() < 1e-12, "{scaling:?} {dim}: {mean}");
                }
            }
        }
    }
}
