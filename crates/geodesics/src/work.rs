//! The reusable state of truncated fields, so that a field which stops
//! after a few hundred vertices costs what it reaches, not the mesh's size:
//! between fields every array is back to its rest state, and only the
//! vertices the last field touched are reset.

use crate::heap::IndexedHeap;

/// A row of distances and the front's bookkeeping, reused field after
/// field ([`crate::FastMarching::field_until`]).
#[derive(Debug)]
pub struct FieldWork {
    /// Infinite except at `written`.
    pub(crate) row: Vec<f64>,
    /// False except at `settled`.
    pub(crate) alive: Vec<bool>,
    /// Empty, every position unset.
    pub(crate) heap: IndexedHeap,
    /// All false (length 0 or the vertex count).
    pub(crate) is_target: Vec<bool>,
    /// The vertices whose value left infinity.
    pub(crate) written: Vec<u32>,
    /// The vertices accepted, in order.
    pub(crate) settled: Vec<u32>,
}

impl FieldWork {
    /// Work for fields on `n` vertices.
    pub fn new(n: usize) -> Self {
        Self {
            row: vec![f64::INFINITY; n],
            alive: vec![false; n],
            heap: IndexedHeap::new(n),
            is_target: Vec::new(),
            written: Vec::new(),
            settled: Vec::new(),
        }
    }

    /// The last field: final distances at [`FieldWork::settled`], infinity
    /// elsewhere.
    pub fn row(&self) -> &[f64] {
        &self.row
    }

    /// The vertices the last field accepted (its finite values), in the
    /// order it accepted them.
    pub fn settled(&self) -> &[u32] {
        &self.settled
    }

    /// Back to the rest state for a field on `n` vertices.
    pub(crate) fn reset(&mut self, n: usize) {
        if self.row.len() != n {
            *self = Self::new(n);
            return;
        }
        for &v in &self.written {
            self.row[v as usize] = f64::INFINITY;
        }
        for &v in &self.settled {
            self.alive[v as usize] = false;
        }
        self.heap.clear();
        self.written.clear();
        self.settled.clear();
    }
}

#[cfg(test)]
mod tests {
    use crate::{FastMarching, FieldWork, Source};
    use mesh_core::shapes;

    #[test]
    fn a_reused_work_gives_every_field_as_the_whole_field_does() {
        // Two spheres: a field from one never reaches the other's targets.
        let mesh = shapes::two_spheres(3);
        let topo = mesh.topology();
        let fmm = FastMarching::new(&mesh, &topo);
        let n = mesh.n_vertices();
        let other = n as u32 / 2;
        let whole = |s: u32| {
            let mut row = vec![0.0; n];
            fmm.distances_until(&[Source::Vertex(s)], &mut row, &[])
                .unwrap();
            row
        };
        let mut work = FieldWork::new(n);
        let requests: [(u32, Vec<u32>); 6] = [
            (0, vec![7, 40]),
            (5, vec![]),
            (1, vec![other + 3, 2]),
            (9, vec![9]),
            (other + 3, vec![other + 20]),
            (2, vec![300, 301]),
        ];
        for (s, targets) in requests {
            fmm.field_until(&[Source::Vertex(s)], &targets, &mut work)
                .unwrap();
            let (row, all) = (work.row(), whole(s));
            let finite: Vec<u32> = (0..n as u32)
                .filter(|&v| row[v as usize].is_finite())
                .collect();
            let mut settled = work.settled().to_vec();
            settled.sort_unstable();
            assert_eq!(settled, finite, "source {s}");
            for &v in &finite {
                assert_eq!(row[v as usize], all[v as usize], "source {s}, vertex {v}");
            }
            for &t in &targets {
                assert_eq!(
                    row[t as usize].is_finite(),
                    all[t as usize].is_finite(),
                    "target {t}"
                );
            }
            let stops_early = targets.iter().all(|&t| all[t as usize].is_finite());
            if targets.is_empty() || !stops_early {
                assert_eq!(row, &all[..], "source {s}: the whole field");
            } else {
                assert!(finite.len() < n / 2, "source {s}: {} settled", finite.len());
            }
        }
    }
}
