//! The sparse matrix type of the workspace's operators, and the assembly of a
//! Laplacian from weighted vertex pairs.

use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// A symmetric sparse matrix, as used throughout the workspace.
pub type SparseMatrix = SparseColMat<usize, f64>;

/// Assemble `L` from weighted vertex pairs `(i, j, w)`: `L_ij -= w`,
/// `L_ji -= w`, `L_ii += w`, `L_jj += w`, duplicates summed, loops (`i = j`)
/// ignored; every diagonal entry is stored.
pub fn assemble_pairs(n: usize, pairs: &[(u32, u32, f64)]) -> SparseMatrix {
    let mut cols: Vec<Vec<(usize, f64)>> = (0..n).map(|j| vec![(j, 0.0)]).collect();
    for &(i, j, w) in pairs {
        let (i, j) = (i as usize, j as usize);
        if i == j {
            continue;
        }
        cols[j].push((i, -w));
        cols[i].push((j, -w));
        cols[i][0].1 += w;
        cols[j][0].1 += w;
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut val = Vec::new();
    col_ptr.push(0usize);
    for mut c in cols {
        c.sort_by_key(|e| e.0);
        for (r, v) in c {
            if row_idx.len() > *col_ptr.last().unwrap_or(&0) && row_idx.last() == Some(&r) {
                if let Some(x) = val.last_mut() {
                    *x += v;
                }
            } else {
                row_idx.push(r);
                val.push(v);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
}
