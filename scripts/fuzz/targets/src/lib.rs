//! What the AFL++ targets share: the meshes a map is checked against.

use mesh_core::TriMesh;

/// The shape `Y` of a fuzzed map: the icosahedron (12 vertices).
pub fn y_mesh() -> TriMesh {
    mesh_core::shapes::icosphere(0, 1.0)
}

/// The shape `X` of a fuzzed map: the tetrahedron (4 vertices).
pub fn x_mesh() -> TriMesh {
    mesh_core::shapes::tetrahedron()
}
