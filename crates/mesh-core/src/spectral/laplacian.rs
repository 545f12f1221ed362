//! Discrete Laplacians of a triangle mesh, as symmetric sparse matrices.
//!
//! Every operator here is returned as an [`Operator`]: a symmetric positive
//! semidefinite stiffness matrix `L` (positive diagonal, `L * 1 = 0`) and a positive
//! diagonal mass `M`, for the generalized eigenproblem `L x = lambda M x`.
//!
//! - **Cotangent** (finite elements, Pinkall & Polthier 1993): for the edge `ij`
//!   with opposite angles `alpha`, `beta`, `L_ij = -(cot alpha + cot beta) / 2`;
//!   `M` is the lumped (barycentric) mass, a third of each incident face's area.
//!   Obtuse angles give negative cotangents: the matrix stays the exact P1 stiffness
//!   matrix (positive semidefinite) though it loses the M-matrix sign pattern. A
//!   zero-area face has unbounded cotangents; it contributes nothing to `L` or `M`.
//! - **Graph**, with Gaussian weights `w_ij = exp(-d_ij^2 / sigma^2)` on the edges,
//!   `d_ij` the edge length. The default `sigma = median(d) / sqrt(ln 2)` gives the
//!   median edge the weight exactly 0.5, and on a mesh whose edge lengths lie within
//!   a factor 1.5 of the median every weight within [0.21, 0.84] (SHREC'10's SM
//!   entries chose sigma so the weights sit in a small interval around 0.5).
//!   Unnormalized: `L = D - W`, `M = I`. Normalized: `L = I - D^-1/2 W D^-1/2`,
//!   `M = I`, whose null vectors are `D^1/2 1` rather than `1`.

use super::sparse::SparseMatrix;
use crate::error::{MeshError, Result};
use crate::geometry;
use crate::mesh::TriMesh;
use crate::topology::Topology;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// Which Laplacian.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaplacianKind {
    /// Cotangent stiffness with lumped mass.
    Cotan,
    /// Unnormalized graph Laplacian `D - W` with Gaussian edge weights.
    Graph,
    /// Symmetric normalized graph Laplacian `I - D^-1/2 W D^-1/2`.
    GraphNormalized,
    /// The combinatorial graph Laplacian `D - A`: every edge weighs 1, so it
    /// depends on the connectivity alone.
    Combinatorial,
}

impl LaplacianKind {
    /// The name used on command lines and in cache keys.
    pub fn name(self) -> &'static str {
        match self {
            LaplacianKind::Cotan => "cotan",
            LaplacianKind::Graph => "graph",
            LaplacianKind::GraphNormalized => "graph-normalized",
            LaplacianKind::Combinatorial => "combinatorial",
        }
    }
}

impl std::str::FromStr for LaplacianKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "cotan" => Ok(LaplacianKind::Cotan),
            "graph" => Ok(LaplacianKind::Graph),
            "graph-normalized" => Ok(LaplacianKind::GraphNormalized),
            "combinatorial" => Ok(LaplacianKind::Combinatorial),
            _ => Err(format!(
                "unknown Laplacian `{s}` (expected cotan, graph, graph-normalized or combinatorial)"
            )),
        }
    }
}

/// A Laplacian as the pencil `(L, M)`: symmetric stiffness and diagonal mass.
#[derive(Clone, Debug)]
pub struct Operator {
    /// Which Laplacian this is.
    pub kind: LaplacianKind,
    /// The symmetric positive semidefinite stiffness matrix `L` (full pattern, both
    /// triangles stored).
    pub stiffness: SparseMatrix,
    /// The diagonal of `M`.
    pub mass: Vec<f64>,
    /// An orthonormal basis (in the `M` inner product) of the null space of `L`,
    /// one vector per connected component.
    pub null_space: Vec<Vec<f64>>,
}

impl Operator {
    /// An operator whose null space is spanned by the constant vector of each
    /// connected component.
    fn with_constant_null_space(
        kind: LaplacianKind,
        topo: &Topology,
        stiffness: SparseMatrix,
        mass: Vec<f64>,
    ) -> Self {
        let null_space = null_space(topo, &mass, |_| 1.0);
        Self {
            kind,
            stiffness,
            mass,
            null_space,
        }
    }

    /// Number of rows.
    pub fn n(&self) -> usize {
        self.mass.len()
    }

    /// `y = L x`.
    pub fn apply_stiffness(&self, x: &[f64], y: &mut [f64]) {
        let l = self.stiffness.as_ref();
        let cp = l.symbolic().col_ptr();
        let ri = l.symbolic().row_idx();
        let v = l.val();
        // L is symmetric, so the column loop computes the row products too.
        for (j, yj) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for p in cp[j]..cp[j + 1] {
                s += v[p] * x[ri[p]];
            }
            *yj = s;
        }
    }
}

/// Gaussian weights of the graph Laplacians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussianWeights {
    /// The bandwidth `sigma` of `exp(-d^2 / sigma^2)`.
    pub sigma: f64,
    /// 5th percentile of the edge weights.
    pub w05: f64,
    /// Median edge weight (0.5 under the default rule).
    pub w50: f64,
    /// 95th percentile of the edge weights.
    pub w95: f64,
}

/// Edge lengths of every edge in `topo.edges` order.
fn edge_lengths(mesh: &TriMesh, topo: &Topology) -> Vec<f64> {
    let p = mesh.positions();
    topo.edges
        .iter()
        .map(|e| geometry::dist(p[e[0] as usize], p[e[1] as usize]))
        .collect()
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

/// The default bandwidth rule: `sigma = median edge length / sqrt(ln 2)`, so the
/// median edge has weight 0.5. Returns the weights per edge and their summary.
pub fn gaussian_edge_weights(
    mesh: &TriMesh,
    topo: &Topology,
    sigma: Option<f64>,
) -> Result<(Vec<f64>, GaussianWeights)> {
    let d = edge_lengths(mesh, topo);
    let mut sorted = d.clone();
    sorted.sort_by(f64::total_cmp);
    let median = quantile(&sorted, 0.5);
    let sigma = match sigma {
        Some(s) if s > 0.0 && s.is_finite() => s,
        Some(s) => {
            return Err(MeshError::InvalidParameter {
                name: "sigma",
                reason: format!("must be positive and finite, got {s}"),
            });
        }
        None if median > 0.0 => median / std::f64::consts::LN_2.sqrt(),
        None => {
            return Err(MeshError::ZeroMedianEdge);
        }
    };
    let w: Vec<f64> = d
        .iter()
        .map(|&x| (-(x * x) / (sigma * sigma)).exp())
        .collect();
    let mut ws = w.clone();
    ws.sort_by(f64::total_cmp);
    let summary = GaussianWeights {
        sigma,
        w05: quantile(&ws, 0.05),
        w50: quantile(&ws, 0.5),
        w95: quantile(&ws, 0.95),
    };
    Ok((w, summary))
}

/// Assemble `L = D - W` from one weight per edge, on the pattern
/// `{(i, i)} + {(i, j): ij an edge}`, columns sorted.
fn assemble(topo: &Topology, n: usize, edge_w: &[f64]) -> SparseMatrix {
    let nb = &topo.vertex_neighbors;
    let ne = &topo.vertex_edges;
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(n + nb.len());
    let mut val = Vec::with_capacity(n + nb.len());
    col_ptr.push(0usize);
    for j in 0..n {
        let row = nb.row(j);
        let edges = ne.row(j);
        let diag: f64 = edges.iter().map(|&e| edge_w[e as usize]).sum();
        let mut placed = false;
        for (&i, &e) in row.iter().zip(edges) {
            if !placed && i as usize > j {
                row_idx.push(j);
                val.push(diag);
                placed = true;
            }
            row_idx.push(i as usize);
            val.push(-edge_w[e as usize]);
        }
        if !placed {
            row_idx.push(j);
            val.push(diag);
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
}

/// Per-component null vectors `c * 1_component * scale_i`, orthonormal in the
/// `M` inner product.
fn null_space(topo: &Topology, mass: &[f64], scale: impl Fn(usize) -> f64) -> Vec<Vec<f64>> {
    let comp = topo.component_of();
    let mut out = vec![vec![0.0; mass.len()]; topo.n_components()];
    for (v, &c) in comp.iter().enumerate() {
        out[c as usize][v] = scale(v);
    }
    for z in out.iter_mut() {
        let nrm: f64 = z
            .iter()
            .zip(mass)
            .map(|(a, m)| a * a * m)
            .sum::<f64>()
            .sqrt();
        if nrm > 0.0 {
            z.iter_mut().for_each(|a| *a /= nrm);
        }
    }
    out
}

/// Edge weights `(cot alpha + cot beta) / 2` of the cotangent Laplacian.
pub fn cotan_edge_weights(mesh: &TriMesh, topo: &Topology) -> Vec<f64> {
    let mut w = vec![0.0; topo.n_edges()];
    for (f, fe) in topo.face_edges.iter().enumerate() {
        let c = mesh.face_corners(f);
        for k in 0..3 {
            // Edge k joins corners k and k+1; the opposite corner is k+2.
            let o = c[(k + 2) % 3];
            if let Some(cot) = geometry::cotangent(o, c[k], c[(k + 1) % 3]) {
                w[fe[k] as usize] += 0.5 * cot;
            }
        }
    }
    w
}

/// Build a Laplacian of `mesh`. Every vertex must belong to a face of positive
/// area (a vertex of zero mass makes `M` singular).
pub fn laplacian(mesh: &TriMesh, topo: &Topology, kind: LaplacianKind) -> Result<Operator> {
    if let Some(v) = (0..mesh.n_vertices()).find(|&v| topo.vertex_faces.row(v).is_empty()) {
        return Err(MeshError::IsolatedVertex { vertex: v });
    }
    let n = mesh.n_vertices();
    match kind {
        LaplacianKind::Cotan => {
            let mass = mesh.vertex_mass();
            if let Some(v) = mass.iter().position(|&m| m <= 0.0) {
                // All faces around v are degenerate.
                let face = topo.vertex_faces.row(v)[0] as usize;
                return Err(MeshError::DegenerateMesh { face });
            }
            let w = cotan_edge_weights(mesh, topo);
            let stiffness = assemble(topo, n, &w);
            Ok(Operator::with_constant_null_space(
                kind, topo, stiffness, mass,
            ))
        }
        LaplacianKind::Graph | LaplacianKind::GraphNormalized => {
            let (w, _) = gaussian_edge_weights(mesh, topo, None)?;
            graph_operator(topo, n, &w, kind)
        }
        LaplacianKind::Combinatorial => graph_operator(topo, n, &vec![1.0; topo.edges.len()], kind),
    }
}

/// A graph Laplacian from given edge weights (`kind` must be a graph kind).
pub fn graph_operator(
    topo: &Topology,
    n: usize,
    edge_w: &[f64],
    kind: LaplacianKind,
) -> Result<Operator> {
    let mass = vec![1.0; n];
    let mut stiffness = assemble(topo, n, edge_w);
    match kind {
        LaplacianKind::Graph | LaplacianKind::Combinatorial => Ok(
            Operator::with_constant_null_space(kind, topo, stiffness, mass),
        ),
        LaplacianKind::GraphNormalized => {
            let mut degree = vec![0.0; n];
            for (e, ab) in topo.edges.iter().enumerate() {
                degree[ab[0] as usize] += edge_w[e];
                degree[ab[1] as usize] += edge_w[e];
            }
            if let Some(v) = degree.iter().position(|&d| d <= 0.0) {
                return Err(MeshError::IsolatedVertex { vertex: v });
            }
            let s: Vec<f64> = degree.iter().map(|d| 1.0 / d.sqrt()).collect();
            // L_sym = D^-1/2 (D - W) D^-1/2.
            let (symbolic, val) = stiffness.parts_mut();
            let cp = symbolic.col_ptr();
            let ri = symbolic.row_idx();
            for j in 0..n {
                for p in cp[j]..cp[j + 1] {
                    val[p] *= s[ri[p]] * s[j];
                }
            }
            let null_space = null_space(topo, &mass, |v| degree[v].sqrt());
            Ok(Operator {
                kind,
                stiffness,
                mass,
                null_space,
            })
        }
        LaplacianKind::Cotan => Err(MeshError::InvalidParameter {
            name: "kind",
            reason: "graph_operator builds graph Laplacians only".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    fn dense(l: &SparseMatrix) -> Vec<Vec<f64>> {
        let n = l.nrows();
        let mut d = vec![vec![0.0; n]; n];
        let cp = l.symbolic().col_ptr();
        let ri = l.symbolic().row_idx();
        for j in 0..n {
            for p in cp[j]..cp[j + 1] {
                d[ri[p]][j] += l.val()[p];
            }
        }
        d
    }

    #[test]
    fn cotan_is_symmetric_with_zero_row_sums_and_exact_on_linear_functions() {
        // A perturbed flat grid: interior vertices must see L * (a x + b y) = 0.
        let g = shapes::grid(8, 6, 1.0);
        let mut p = g.positions().to_vec();
        for (i, q) in p.iter_mut().enumerate() {
            let t = i as f64;
            q[0] += 0.2 * (1.3 * t).sin();
            q[1] += 0.2 * (0.7 * t).cos();
        }
        let m = g.with_positions(p).unwrap();
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        let d = dense(&op.stiffness);
        let n = m.n_vertices();
        for i in 0..n {
            assert!(d[i].iter().sum::<f64>().abs() < 1e-12);
            for j in 0..n {
                assert!((d[i][j] - d[j][i]).abs() < 1e-14);
            }
        }
        let f: Vec<f64> = m
            .positions()
            .iter()
            .map(|q| 2.0 * q[0] - 3.0 * q[1] + 1.0)
            .collect();
        let mut lf = vec![0.0; n];
        op.apply_stiffness(&f, &mut lf);
        let boundary: std::collections::HashSet<u32> =
            t.boundary_loops().iter().flatten().copied().collect();
        for v in 0..n {
            if !boundary.contains(&(v as u32)) {
                assert!(lf[v].abs() < 1e-12, "vertex {v}: {}", lf[v]);
            }
        }
        assert!((op.mass.iter().sum::<f64>() - m.area()).abs() < 1e-12);
    }

    #[test]
    fn cotan_energy_of_linear_function_is_its_dirichlet_energy() {
        // x^T L x = integral |grad f|^2 = area for f = x on a flat patch.
        let m = shapes::grid(5, 5, 0.5);
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        let f: Vec<f64> = m.positions().iter().map(|q| q[0]).collect();
        let mut lf = vec![0.0; f.len()];
        op.apply_stiffness(&f, &mut lf);
        let e: f64 = f.iter().zip(&lf).map(|(a, b)| a * b).sum();
        assert!((e - m.area()).abs() < 1e-12, "{e}");
    }

    #[test]
    fn graph_weights_median_is_one_half() {
        let m = shapes::icosphere(2, 1.0);
        let t = m.topology();
        let (w, s) = gaussian_edge_weights(&m, &t, None).unwrap();
        // The median edge has weight exactly 0.5.
        let closest = w
            .iter()
            .map(|x| (x - 0.5).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(closest < 1e-12, "{closest}");
        assert!((s.w50 - 0.5).abs() < 0.1, "{s:?}");
        assert!(s.w05 > 0.3 && s.w95 < 0.7, "{s:?}");
        let op = laplacian(&m, &t, LaplacianKind::GraphNormalized).unwrap();
        let d = dense(&op.stiffness);
        for (i, row) in d.iter().enumerate() {
            assert!((row[i] - 1.0).abs() < 1e-14);
        }
        // The null vector D^1/2 1 is annihilated.
        let z = &op.null_space[0];
        let mut lz = vec![0.0; z.len()];
        op.apply_stiffness(z, &mut lz);
        assert!(lz.iter().all(|x| x.abs() < 1e-14));
    }

    #[test]
    fn combinatorial_is_degree_minus_adjacency_whatever_the_geometry() {
        let m = shapes::torus(12, 8, 2.0, 0.5);
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Combinatorial).unwrap();
        let d = dense(&op.stiffness);
        for (i, row) in d.iter().enumerate() {
            assert_eq!(row[i], t.vertex_neighbors.row(i).len() as f64);
            for &j in t.vertex_neighbors.row(i) {
                assert_eq!(row[j as usize], -1.0);
            }
            assert_eq!(row.iter().sum::<f64>(), 0.0);
        }
        assert!(op.mass.iter().all(|&w| w == 1.0));
        // Moving the vertices changes nothing.
        let moved = m
            .with_positions(
                m.positions()
                    .iter()
                    .map(|p| [3.0 * p[0], p[1] * p[1], p[2]])
                    .collect(),
            )
            .unwrap();
        let op2 = laplacian(&moved, &t, LaplacianKind::Combinatorial).unwrap();
        assert_eq!(dense(&op2.stiffness), d);
    }

    #[test]
    fn degenerate_face_contributes_nothing() {
        let m = TriMesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            vec![[0, 1, 3], [1, 2, 3], [0, 2, 1]],
        )
        .unwrap();
        let t = m.topology();
        let op = laplacian(&m, &t, LaplacianKind::Cotan).unwrap();
        assert!(op.stiffness.val().iter().all(|v| v.is_finite()));
        assert!((op.mass.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
