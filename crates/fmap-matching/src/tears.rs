//! A map torn into pieces, grown again from its largest piece.
//!
//! A good vertex map is continuous: the images of the two ends of an edge
//! of Y lie about an edge apart on X. Where the dense rounds send a part
//! of Y somewhere else (a band of a tail onto a leg, or the legs read
//! directly under a mirrored body), the map tears along the part's border:
//! images of neighbours lie across the shape. Cutting the edges of Y whose
//! images lie more than `tear` edges apart splits Y into pieces; the
//! largest piece (by area) is taken as right, and every vertex outside it
//! starts again from the image of the nearest vertex of the piece (in
//! rings of Y), from where the dense rounds search anew.
//!
//! The images are compared in space, not along X's surface, so the tubes
//! of a change of topology (which join parts that are close in space) do
//! not count as tears.

use mesh_core::geometry::{Vec3, dist};
use mesh_core::mesh::mean_edge_length;
use mesh_core::{Topology, TriMesh};
use std::collections::VecDeque;

/// The pieces of Y under a vertex map.
#[derive(Clone, Debug)]
pub struct Pieces {
    /// Each vertex of Y, its piece.
    pub of_vertex: Vec<u32>,
    /// Each piece, its share of Y's area.
    pub share: Vec<f64>,
    /// The piece with the largest share.
    pub largest: u32,
}

impl Pieces {
    /// The largest piece's share of Y's area.
    pub fn largest_share(&self) -> f64 {
        self.share[self.largest as usize]
    }
}

/// The edges of Y and what each may stretch to, computed once per pair
/// and read for every map of the pair.
pub struct Tears<'a> {
    /// X's vertex positions.
    x: &'a [Vec3],
    topo_y: &'a Topology,
    /// Each edge of Y (as `topo_y.edges`), the farthest apart its ends'
    /// images may lie before it tears.
    allowed: Vec<f64>,
    /// Each vertex of Y, its share of Y's area.
    area_share: Vec<f64>,
}

impl<'a> Tears<'a> {
    /// An edge of Y tears where its ends' images lie farther apart than
    /// `tear` times its own length (Y scaled to X's area) or X's mean edge,
    /// whichever is longer.
    pub fn new(
        x: &'a TriMesh,
        topo_x: &Topology,
        y: &TriMesh,
        topo_y: &'a Topology,
        tear: f64,
    ) -> Self {
        let scale = (x.area() / y.area().max(f64::MIN_POSITIVE)).sqrt();
        let edge_x = mean_edge_length(x.positions(), &topo_x.edges);
        let py = y.positions();
        let allowed = topo_y
            .edges
            .iter()
            .map(|&[u, v]| tear * (scale * dist(py[u as usize], py[v as usize])).max(edge_x))
            .collect();
        Self {
            x: x.positions(),
            topo_y,
            allowed,
            area_share: y.vertex_area_shares(),
        }
    }

    /// Y cut along the edges the map `t` (Y to X) tears.
    pub fn pieces(&self, t: &[u32]) -> Pieces {
        let n = self.area_share.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn root(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                let up = parent[parent[v as usize] as usize];
                parent[v as usize] = up;
                v = up;
            }
            v
        }
        for (&[u, v], &allowed) in self.topo_y.edges.iter().zip(&self.allowed) {
            let (iu, iv) = (t[u as usize] as usize, t[v as usize] as usize);
            if dist(self.x[iu], self.x[iv]) <= allowed {
                let (ru, rv) = (root(&mut parent, u), root(&mut parent, v));
                if ru != rv {
                    parent[ru.max(rv) as usize] = ru.min(rv);
                }
            }
        }
        let mut label = vec![u32::MAX; n];
        let mut of_vertex = vec![0u32; n];
        let mut share = Vec::new();
        for v in 0..n {
            let r = root(&mut parent, v as u32) as usize;
            if label[r] == u32::MAX {
                label[r] = share.len() as u32;
                share.push(0.0);
            }
            of_vertex[v] = label[r];
            share[label[r] as usize] += self.area_share[v];
        }
        let largest = (0..share.len())
            .max_by(|&a, &b| share[a].total_cmp(&share[b]))
            .unwrap_or(0) as u32;
        Pieces {
            of_vertex,
            share,
            largest,
        }
    }

    /// `t` with every vertex outside the largest of its `pieces` sent to
    /// the image of the nearest vertex of that piece, in rings of Y
    /// (vertices the piece cannot reach keep their images).
    pub fn regrown(&self, pieces: &Pieces, t: &[u32]) -> Vec<u32> {
        let mut out = t.to_vec();
        let mut reached: Vec<bool> = pieces
            .of_vertex
            .iter()
            .map(|&p| p == pieces.largest)
            .collect();
        let mut queue: VecDeque<u32> = (0..t.len() as u32)
            .filter(|&v| reached[v as usize])
            .collect();
        while let Some(v) = queue.pop_front() {
            for &u in self.topo_y.vertex_neighbors.row(v as usize) {
                if !reached[u as usize] {
                    reached[u as usize] = true;
                    out[u as usize] = out[v as usize];
                    queue.push_back(u);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes::icosphere;

    #[test]
    fn a_continuous_map_is_one_piece_and_a_torn_one_is_regrown() {
        let s = icosphere(4, 1.0);
        let topo = s.topology();
        let n = s.n_vertices() as u32;
        let identity: Vec<u32> = (0..n).collect();
        let tears = Tears::new(&s, &topo, &s, &topo, 3.0);
        let whole = tears.pieces(&identity);
        assert_eq!(whole.share.len(), 1);
        assert!((whole.largest_share() - 1.0).abs() < 1e-12);
        // A cap (z > 0.8) sent to the vertex farthest from it: torn away.
        let p = s.positions();
        let south = (0..n)
            .min_by(|&a, &b| p[a as usize][2].total_cmp(&p[b as usize][2]))
            .unwrap_or(0);
        let torn: Vec<u32> = (0..n)
            .map(|v| if p[v as usize][2] > 0.8 { south } else { v })
            .collect();
        let cut = tears.pieces(&torn);
        assert!(cut.largest_share() < 0.97, "{}", cut.largest_share());
        assert!(cut.largest_share() > 0.85, "{}", cut.largest_share());
        // Regrown, every cap vertex goes to a vertex next to the cap.
        let regrown = tears.regrown(&cut, &torn);
        for v in 0..n as usize {
            if p[v][2] > 0.8 {
                let z = p[regrown[v] as usize][2];
                assert!(z > 0.6 && z <= 0.8, "vertex {v} went to z = {z}");
            } else {
                assert_eq!(regrown[v], v as u32);
            }
        }
    }
}
