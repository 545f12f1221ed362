"""The peer of `runner geodesic MESH --source S1,...,Sn --method fmm --out FILE`:
potpourri3d's fast marching (geometry-central's) from each source in turn,
written as the runner writes it (a row per vertex, a column per source, six
decimals).

    python scripts/peers/fmm.py MESH.off S1,...,Sn OUT
"""

import sys

import numpy as np
import potpourri3d as pp3d


def main():
    path, sources, out = sys.argv[1], [int(s) for s in sys.argv[2].split(",")], sys.argv[3]
    v, f = pp3d.read_mesh(path)
    solver = pp3d.MeshFastMarchingDistanceSolver(v, f)
    columns = [solver.compute_distance([[(s, [])]]).ravel() for s in sources]
    np.savetxt(out, np.column_stack(columns), fmt="%.6f")


if __name__ == "__main__":
    main()
