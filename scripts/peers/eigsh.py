"""The peer of `runner spectrum MESH --k K`: the K smallest eigenpairs of the
cotangent Laplacian with the lumped mass matrix, by scipy's eigsh in
shift-invert mode (the call pyFM makes: sigma=-0.01). Prints the seconds of
each step and the first eigenvalues.

    python scripts/peers/eigsh.py MESH.off K
"""

import sys
import time

import numpy as np
import potpourri3d as pp3d
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh


def cotangent_laplacian(v, f):
    """Stiffness (positive semi-definite) and lumped (barycentric) mass."""
    n = len(v)
    rows, cols, vals = [], [], []
    area = np.zeros(n)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        a, b, c = v[f[:, i]], v[f[:, j]], v[f[:, k]]
        u, w = b - a, c - a
        cross = np.linalg.norm(np.cross(u, w), axis=1)
        cot = np.einsum("ij,ij->i", u, w) / np.maximum(cross, 1e-300)
        # The corner at i faces the edge (j, k).
        rows += [f[:, j], f[:, k]]
        cols += [f[:, k], f[:, j]]
        vals += [-0.5 * cot, -0.5 * cot]
        np.add.at(area, f[:, i], cross / 6.0)
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    off = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    stiffness = off - sp.diags(np.asarray(off.sum(axis=1)).ravel())
    return stiffness.tocsc(), sp.diags(area).tocsc()


def main():
    path, k = sys.argv[1], int(sys.argv[2])
    t0 = time.perf_counter()
    v, f = pp3d.read_mesh(path)
    t1 = time.perf_counter()
    stiffness, mass = cotangent_laplacian(v, f)
    t2 = time.perf_counter()
    values, vectors = eigsh(stiffness, k=k, M=mass, sigma=-0.01)
    t3 = time.perf_counter()
    print(
        f"read {t1 - t0:.3f} s, operators {t2 - t1:.3f} s, eigsh {t3 - t2:.3f} s; "
        f"eigenvalues {np.round(values[:4], 6).tolist()} ... {values[-1]:.6f}"
    )


if __name__ == "__main__":
    main()
