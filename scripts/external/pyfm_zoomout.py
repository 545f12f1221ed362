#!/usr/bin/env python3
"""pyFM (the `pyfmaps` package) as an external method of the benchmark.

    pyfm_zoomout.py NULL TARGET OUT

NULL is the null shape X, TARGET the transformed shape Y (any format pyFM
reads; the runner gives OFF). OUT receives a dense map: a header line, then
for each vertex of Y, in order, the 0-based vertex of X it is matched to.

The pipeline is pyFM's standard one, without landmarks: 128 eigenpairs of
each shape's Laplacian, 100 wave kernel signatures of which every fifth is
kept, a 20 x 20 functional map fitted from descriptor preservation,
descriptor commutativity and Laplacian commutativity, ZoomOut from 20 to 100
(20 steps of 4), and the point map read from the final map by nearest
neighbours. Make its environment with scripts/external/setup.sh.
"""

import sys


def main(argv):
    if len(argv) != 4:
        print("usage: pyfm_zoomout.py NULL TARGET OUT", file=sys.stderr)
        return 2
    null_path, target_path, out_path = argv[1:]
    try:
        from pyFM.functional import FunctionalMapping
        from pyFM.mesh import TriMesh
    except ImportError as e:
        print(f"pyFM is not installed ({e}): run scripts/external/setup.sh", file=sys.stderr)
        return 3
    x = TriMesh.load(null_path)
    y = TriMesh.load(target_path)
    # pyFM's mesh1 is the source of FM_12 and get_p2p returns, for each
    # vertex of mesh2, a vertex of mesh1: mesh1 = X, mesh2 = Y.
    model = FunctionalMapping(x, y)
    model.preprocess(n_descr=100, descr_type="WKS", subsample_step=5, k_process=128)
    model.fit(K=(20, 20), w_descr=1.0, w_lap=1e-2, w_dcomm=1e-1, w_orient=0.0)
    refined = model.zoomout_refine(nit=20, step=4)
    y_to_x = model.get_p2p(FM=refined)
    with open(out_path, "w") as f:
        f.write("# map_format: dense0\n")
        f.write("\n".join(str(int(v)) for v in y_to_x))
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
