//! What `fm` computes once per shape: the basis (of the despiked shape when
//! it has spikes), the farthest-point subsample with its cells, their
//! adjacency and the dense search's neighbourhoods.

use crate::spectral::Spectral;
use crate::{FmParams, dense, outliers};
use faer::Mat;
use mesh_core::sampling::{Euclidean, TIE_MARGIN, farthest_point_sampling_within};
use mesh_core::{CacheKey, KeyF64, MatchError, Shape};

/// A shape's spectral data and subsample, computed once.
#[derive(Debug)]
pub struct Prepared {
    /// Basis and mass.
    pub spectral: Spectral,
    /// Subsample vertices (Euclidean farthest points from vertex 0).
    pub sample: Vec<u32>,
    /// For every vertex, the index of its subsample cell.
    pub cell: Vec<u32>,
    /// Vertices of each cell.
    pub members: Vec<Vec<u32>>,
    /// Cells sharing an edge with each cell (itself included).
    pub adjacent: Vec<Vec<u32>>,
    /// Cells searched around each cell by the dense map: those within
    /// `search_radius` wavelengths of the `K`-th eigenfunction
    /// ([`dense::neighbourhoods`]).
    pub hoods: Vec<Vec<u32>>,
    /// The cells within `growth_search_radius` wavelengths, when that is
    /// smaller than `search_radius` (else the rounds use `hoods`).
    pub growth_hoods: Option<Vec<Vec<u32>>>,
    /// `S x K` basis rows at the subsample.
    pub phi_sample: Mat<f64>,
    /// Spikes moved back for the basis ([`outliers::despiked`]).
    pub spikes: usize,
}

/// The parameters [`Prepared`] depends on: its key in the shape's cache.
#[derive(Clone, Debug, Hash, PartialEq, Eq)]
pub struct PreparedKey {
    /// [`FmParams::k_init`].
    pub k_init: usize,
    /// [`FmParams::k_max`].
    pub k_max: usize,
    /// [`FmParams::k_base`].
    pub k_base: usize,
    /// [`FmParams::vertices_per_eigenfunction`].
    pub vertices_per_eigenfunction: usize,
    /// [`FmParams::subsample`].
    pub subsample: usize,
    /// [`FmParams::search_radius`].
    pub search_radius: KeyF64,
    /// [`FmParams::growth_search_radius`].
    pub growth_search_radius: KeyF64,
    /// [`FmParams::spike_ratio`].
    pub spike_ratio: KeyF64,
}

impl PreparedKey {
    /// The fields of `p` the prepared data depends on.
    pub fn of(p: &FmParams) -> Self {
        Self {
            k_init: p.k_init,
            k_max: p.k_max,
            k_base: p.k_base,
            vertices_per_eigenfunction: p.vertices_per_eigenfunction,
            subsample: p.subsample,
            search_radius: KeyF64(p.search_radius),
            growth_search_radius: KeyF64(p.growth_search_radius),
            spike_ratio: KeyF64(p.spike_ratio),
        }
    }

    /// [`FmParams::basis_size`].
    pub fn basis_size(&self, n: usize) -> usize {
        (n / self.vertices_per_eigenfunction.max(1))
            .clamp(self.k_base.min(self.k_max), self.k_max)
            .min(n.saturating_sub(1))
    }
}

impl CacheKey for PreparedKey {
    type Value = Prepared;
}

impl Prepared {
    /// The prepared data of `shape` under `key`.
    pub fn new(
        shape: &Shape,
        key: &PreparedKey,
        cancel: &mesh_core::Cancel,
    ) -> Result<Self, MatchError> {
        let n = shape.mesh().n_vertices();
        // The basis grows with the mesh ([`FmParams::basis_size`]); the
        // pair works at the smaller shape's size.
        if n < key.k_init + 1 {
            return Err(MatchError::TooSmall {
                what: "vertices (one more than the initial eigenfunctions)",
                have: n,
                need: key.k_init + 1,
            });
        }
        let k_shape = key.basis_size(n);
        // Spikes moved back for the basis and the subsample (a shape of
        // its own, so the shared basis of the mesh stays as it is).
        let topo = shape.topology()?;
        let (despiked, spikes) = match outliers::despiked(shape.mesh(), &topo, key.spike_ratio.0) {
            Some((positions, moved)) => (
                Some(Shape::new(
                    format!("{} (despiked)", shape.name()),
                    shape.mesh().with_positions(positions)?,
                )),
                moved,
            ),
            None => (None, 0),
        };
        let basis_shape = despiked.as_ref().unwrap_or(shape);
        let mesh = basis_shape.mesh();
        let spectral = Spectral::new(basis_shape, k_shape, cancel)?;
        cancel.check()?;
        let count = key.subsample.min(n);
        let s = farthest_point_sampling_within(
            &Euclidean::new(mesh.positions()),
            count,
            0,
            TIE_MARGIN,
        )?;
        let mut members = vec![Vec::new(); count];
        for (v, &c) in s.nearest.iter().enumerate() {
            members[c as usize].push(v as u32);
        }
        let mut adjacent: Vec<Vec<u32>> = (0..count as u32).map(|c| vec![c]).collect();
        for e in &topo.edges {
            let (a, b) = (s.nearest[e[0] as usize], s.nearest[e[1] as usize]);
            if a != b {
                adjacent[a as usize].push(b);
                adjacent[b as usize].push(a);
            }
        }
        for a in &mut adjacent {
            a.sort_unstable();
            a.dedup();
        }
        // The wavelength 2 pi / sqrt(lambda_K), lambda_K unscaled.
        let lambda = spectral.values[k_shape - 1] / spectral.area;
        let wavelength = 2.0 * std::f64::consts::PI / lambda.max(1e-300).sqrt();
        let centres: Vec<_> = s
            .samples
            .iter()
            .map(|&v| mesh.positions()[v as usize])
            .collect();
        let hoods = dense::neighbourhoods(&adjacent, &centres, key.search_radius.0 * wavelength);
        let growth_hoods = (key.growth_search_radius.0 < key.search_radius.0).then(|| {
            dense::neighbourhoods(&adjacent, &centres, key.growth_search_radius.0 * wavelength)
        });
        let phi_sample = Mat::from_fn(count, k_shape, |r, j| {
            spectral.phi[(s.samples[r] as usize, j)]
        });
        Ok(Prepared {
            spectral,
            sample: s.samples,
            cell: s.nearest,
            members,
            adjacent,
            hoods,
            growth_hoods,
            phi_sample,
            spikes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn the_growth_windows_lie_inside_the_search_windows() {
        let shape = Shape::new("sphere", shapes::icosphere(4, 1.0));
        let p = FmParams {
            subsample: 500,
            ..FmParams::default()
        };
        let prepared = Prepared::new(&shape, &PreparedKey::of(&p), &mesh_core::Cancel::never())
            .unwrap_or_else(|e| panic!("{e}"));
        let growth = prepared
            .growth_hoods
            .as_ref()
            .unwrap_or_else(|| panic!("no growth windows"));
        let (mut narrow, mut wide) = (0, 0);
        for (g, h) in growth.iter().zip(&prepared.hoods) {
            assert!(
                g.iter().all(|c| h.binary_search(c).is_ok()),
                "{g:?} not in {h:?}"
            );
            narrow += g.len();
            wide += h.len();
        }
        // Half the radius on a surface: about a quarter of the cells.
        assert!(4 * narrow < 2 * wide, "{narrow} of {wide}");
        // At the search radius itself the rounds keep the one set.
        let same = FmParams {
            growth_search_radius: p.search_radius,
            ..p
        };
        let prepared = Prepared::new(&shape, &PreparedKey::of(&same), &mesh_core::Cancel::never())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(prepared.growth_hoods.is_none());
    }
}
