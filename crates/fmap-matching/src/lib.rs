//! # fmap-matching
//!
//! `fm`: a dense matcher beyond SHREC'10, the functional map of Ovsjanikov et
//! al. (2012) fitted from descriptors and refined by ZoomOut (Melzi et al.
//! 2019).
//!
//! 0. Handles ([`mesh_core::handles`]): where Y has more handles than X (its
//!    Euler characteristic says how many), rings of at most 12 faces around
//!    an edge that joins two sides of a narrow gap, or six faces between
//!    two triangles of edges that bound no face, are cut, the smallest
//!    first, where their removal does not split Y: a weld's tubes, whose
//!    shortcuts would bend Y's whole basis. Y's vertices stay as they are.
//! 1. Basis ([`spectral`]): the first `K` eigenfunctions of the cotangent
//!    Laplacian of each shape, one per 64 vertices but at least 100 and at
//!    most 200 (the default creatures get 100, the real SHREC'10 shapes
//!    about 200: a basis of fixed size leaves a map of a finer mesh more
//!    edges off), the pair working at the smaller shape's `K`;
//!    mass-orthonormal for the mass divided by the area (so that a global
//!    scaling changes nothing); the
//!    basis is the shape's shared cotangent eigenbasis (LB2 uses its first
//!    columns). Spikes (shot noise: a vertex more than 3 ring edge lengths
//!    from its neighbours' centroid) would each add a low mode concentrated
//!    on them; the basis of a shape with spikes is that of the same mesh
//!    with them moved back to their centroids ([`outliers`]). When Y is
//!    much rougher than X (Gaussian noise), both bases are those of the two
//!    shapes smoothed alike by Taubin's filter ([`denoise`]).
//! 2. Descriptors: wave kernel signatures (Aubry et al. 2011) of the first
//!    100 eigenpairs at 100 log-spaced energies of X's spectrum (the same
//!    energies on Y), every 5th kept, each scaled to unit norm.
//! 3. The left-right ambiguity, by hypotheses: the signs and order of the
//!    first 10 non-constant eigenfunctions are searched as LB does
//!    ([`match_kit::alignment::hypotheses`], global point signatures on 1000
//!    subsample points, Chamfer-scored beam of 6); the direct and the mirrored
//!    alignment both come out, and each of the best 4 is a separate start.
//!    A fifth start has no prior at all (`free_start`): where the signature
//!    search exchanges head and tail, the descriptors alone still orient the
//!    map; its fit also commutes with the descriptors' orientation
//!    operators (`free_orient`, below), which tell left from right where
//!    the descriptors of a mirror-symmetric null cannot. Every
//!    start is refined alone, so a map cannot mix the two orientations.
//!    Each is grown to sizes 40, 30 and 20 (`select_paths`); the start of
//!    lowest spectral energy at each size goes on from there (a start
//!    chosen at two sizes of the grid `20, 22, ...` once), through the
//!    steps below, to a dense map. Of those maps the one of least
//!    geodesic distortion on 128 spread points of Y ([`distortion`]) is
//!    the result, the one from size 40 unless another is 4% less
//!    distorted (`select_margin`). Where the dense rounds grow the basis
//!    (step 6), the maps are compared after their first size's rounds
//!    and only the chosen one grows on ([`refine`]); a path whose
//!    subsample map is the first's mirror image is dropped before those
//!    rounds (`mirrored_above`).
//! 4. The map ([`fit`]): `C` (`k0 x k0`, 20) minimizing descriptor
//!    preservation `|C A - B|^2`, Laplacian commutativity and the hypothesis
//!    as a prior on its first `11 x 11` block (weight 100, so the hypothesis
//!    decides it and the descriptors the rest). Commutativity with the
//!    descriptors' multiplication operators and with their orientation
//!    operators `h -> <n, grad f x grad h>` (Ren et al. 2018) are implemented
//!    (`w_comm`, `w_orient`) but off by default (`docs/results.md` says why).
//! 5. ZoomOut ([`zoomout`]) on 2000-point farthest-point subsamples: each
//!    point of Y to the point of X whose embedding carried by `C^T` is nearest
//!    its own (searched in f32, the nearest few checked in f64), `C`
//!    again by least squares at a size grown by 2, up to `K`
//!    or 120, whichever is smaller (`subsample_k_max`).
//! 6. Dense map ([`dense`], [`rounds`]): every vertex of Y to its nearest neighbour in
//!    the carried embedding at size `K`, searched within half a wavelength
//!    `2 pi / sqrt(lambda_K)` of its current image (a union of subsample
//!    cells, so never an `N x N` search, and wide enough to pass the side
//!    lobes of the band-limited embedding); then up to 3 rounds of `C` from
//!    the whole map by the pull-back `C = Phi_Y^T M_Y Phi_X[T]` and the dense
//!    map again, until it settles. A permuted copy comes out exact. Where
//!    `K` is above 120 these rounds grow the map on the whole meshes from
//!    there to `K` by `dense_step` (20; a larger basis than the subsample
//!    holds well), 3 rounds at each size between. The
//!    rounds compute in f32 (the window search and `C`'s products): what
//!    they need is the order of the candidates' distances.
//! 7. Mixed orientations ([`unmix`]): a map with more than 15% of Y's
//!    faces turned against the majority has the parts read the other way
//!    sent to their mirror images on X (the null's mirror map), then the
//!    dense rounds again; kept if under 5% of its faces then turn.
//! 8. Torn maps ([`tears`]): Y cut along the edges whose images lie more
//!    than 3 edge lengths apart; when the largest piece holds under 99% of
//!    Y's area, every vertex outside it starts again from the image of the
//!    nearest vertex of the piece, then the dense rounds again; kept if
//!    the largest piece grows and the embedding residual
//!    `sum_v m_v |phi_Y(v) - C phi_X(t(v))|^2` falls.
//! 9. Reflected parts ([`reflections`]): around each vertex of Y, a ball of
//!    rings (`0.05 sqrt(N)`) and its images compared with their normals by
//!    orthogonal Procrustes, a reflection where `det(P^T Q) < 0`; when more
//!    than 5% of Y's area reflects against the majority, that minority is
//!    sent to its mirror images and the dense rounds run again, kept if
//!    `C` then commutes better with the Laplacians (before and after the
//!    rounds) and the reflected share halves.
//!
//! 10. Twisted parts ([`twists`]), on the chosen map: a thin part read
//!     with its cross-section mirrored turns its faces against the
//!     majority. For each connected part of such faces, the rigid motion of
//!     the majority's handedness that carries the 2 rings around it onto
//!     their images (orthogonal Procrustes, scaled by the ratio of the
//!     areas); where it fits the rings within 2 mean edges and the part 1.5
//!     times worse, the part's vertices go to the vertices of X nearest
//!     their moved positions. 3 passes, each kept if fewer faces turn
//!     (`untwist`).
//!
//! The diagnostic `mixed_orientation_final` is the share of Y's faces
//! the final map turns against the majority ([`mixed_orientation`]).
//!
//! Options, off by default and measured in `docs/results.md`: shortcuts
//! read off the map instead of Y's handles (`shortcut_ratio`), the coupled
//! two-way refinement of Ren et al. 2021 instead of the dense rounds
//! ([`coupled`], `coupled_rounds`), a vertex-to-point recovery after them
//! ([`precise`], `precise_rings`, alternated with the functional map
//! `precise_rounds` times), and the choice between the grown map and
//! the map it grew from by how mixed their orientations are
//! ([`mixed_orientation`], `keep_better_size`).
//!
//! What the method reaches, against pyFM's reference and the oracle of the
//! ground truth's own `C` (`examples/oracle.rs`), is in `docs/results.md`.
//!
//! Cost per pair: the target's eigenbasis, `O(N K E)` for its descriptors,
//! the ZoomOut and dense steps once per path, `O(P N log N)` for the
//! distortion's fast marching from `P` points on each shape,
//! `O(k0^6)` for the fit (and per operator, when on), `O(F k0^2)` per
//! descriptor for the free start's orientation operators on `F` faces,
//! `O(S^2 K)` per ZoomOut step on `S`
//! subsample points, `O(N c K)` per dense round with `c` candidates per
//! vertex (the vertices within the window; the `candidates_per_vertex`
//! diagnostic). Memory `O(N K + S^2)`.

pub mod coupled;
pub mod denoise;
pub mod dense;
pub mod distortion;
pub mod estimate;
pub mod fit;
pub mod outliers;
pub mod params;
pub mod precise;
pub mod prepare;
pub mod refine;
pub mod reflections;
pub mod rounds;
pub mod shortcuts;
pub mod spectral;
pub mod tears;
pub mod twists;
pub mod unmix;
pub mod zoomout;

pub use denoise::Denoised;
pub use estimate::MapEstimate;
pub use params::FmParams;
pub use prepare::{Prepared, PreparedKey};
pub use unmix::mixed_orientation;

use mesh_core::{Correspondence, Density, MatchError, Matcher, Shape};
use std::sync::Arc;

/// The rows of `m`, one after the other.
pub fn rows_of(m: faer::MatRef<'_, f64>) -> Vec<f64> {
    let (n, k) = (m.nrows(), m.ncols());
    let mut out = vec![0.0; n * k];
    for j in 0..k {
        for i in 0..n {
            out[i * k + j] = m[(i, j)];
        }
    }
    out
}

/// The functional-map matcher.
#[derive(Clone, Debug)]
pub struct FmMatcher {
    params: FmParams,
}

impl FmMatcher {
    /// With validated parameters.
    pub fn new(params: FmParams) -> Result<Self, MatchError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &FmParams {
        &self.params
    }

    /// A shape's prepared data (cached).
    pub fn prepared(&self, shape: &Shape) -> Result<Arc<Prepared>, MatchError> {
        self.prepared_until(shape, &mesh_core::Cancel::never())
    }

    /// [`FmMatcher::prepared`], stopped once `cancel` says so (nothing is
    /// cached then).
    pub fn prepared_until(
        &self,
        shape: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Arc<Prepared>, MatchError> {
        shape.cached(PreparedKey::of(&self.params), |key| {
            Prepared::new(shape, key, cancel)
        })
    }

    /// The pair as fm computes its bases ([`denoise::pair`]).
    pub fn denoised(&self, null: &Shape, target: &Shape) -> Result<Denoised, MatchError> {
        denoise::pair(
            null,
            target,
            self.params.denoise_ratio,
            self.params.denoise_steps,
        )
    }
}

impl Matcher for FmMatcher {
    fn name(&self) -> &str {
        "fm"
    }

    fn density(&self) -> Density {
        Density::Dense
    }

    fn prepare(&self, shape: &Shape) -> Result<(), MatchError> {
        self.prepared(shape).map(|_| ())
    }

    fn correspond(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<Correspondence, MatchError> {
        // Y's preparation (its eigenbasis: most of a run's first seconds)
        // stops with the run; later requests find it cached.
        self.prepared_until(target, cancel)?;
        if self.params.cut_handles
            && let Some(out) = self.without_handles(null, target, cancel)?
        {
            return Ok(out);
        }
        let (out, map) = self.correspond_once(null, target, cancel)?;
        if self.params.shortcut_ratio == 0.0 {
            return Ok(out);
        }
        self.without_shortcuts(null, target, out, map, cancel)
    }
}

impl FmMatcher {
    /// fm's map of one pair, as a correspondence and as a vertex map (the
    /// vertices nearest its points).
    pub(crate) fn correspond_once(
        &self,
        null: &Shape,
        target: &Shape,
        cancel: &mesh_core::Cancel,
    ) -> Result<(Correspondence, Vec<u32>), MatchError> {
        let Denoised {
            smoothed,
            roughness_ratio,
        } = self.denoised(null, target)?;
        let (null, target) = match &smoothed {
            Some([x, y]) => (&**x, &**y),
            None => (null, target),
        };
        cancel.check()?;
        let mut estimates = self.functional_maps(null, target, cancel)?;
        let p = &self.params;
        let x = self.prepared(null)?;
        let y = self.prepared(target)?;
        let refinement = refine::Refinement::new(null, target, &x, &y, p, cancel)?;
        // Before the costly comparison, the paths that are the first's
        // mirror image dropped.
        let mut mirrored_paths = 0;
        if estimates.len() > 1
            && refinement.grows(&estimates[0])
            && let Some(mirror) = &*unmix::mirror(null)?
        {
            let first = estimates[0].map.clone();
            let before = estimates.len();
            estimates.retain(|e| {
                e.map == first
                    || refine::mirrored_agreement(&x, mirror, &first, &e.map) < p.mirrored_above
            });
            mirrored_paths = before - estimates.len();
        }
        // Several paths: each refined in full, but where the dense rounds
        // grow past the subsample's size (the costly part) the paths are
        // compared after their first size's rounds and only the chosen
        // one grows on.
        let mut previews = estimates
            .iter()
            .map(|estimate| {
                cancel.check()?;
                refinement.preview(estimate)
            })
            .collect::<Result<Vec<_>, MatchError>>()?;
        let compare_previews = previews.len() > 1 && refinement.grows(&estimates[0]);
        let mut refined: Vec<refine::Refined> = Vec::new();
        if !compare_previews {
            refined = previews
                .drain(..)
                .map(|pv| refinement.complete(pv))
                .collect::<Result<_, _>>()?;
        }
        let maps: Vec<&[u32]> = if compare_previews {
            previews.iter().map(|pv| pv.map()).collect()
        } else {
            refined.iter().map(|r| r.map.as_slice()).collect()
        };
        let mut diagnostics = vec![
            ("paths", maps.len() as f64),
            ("mirrored_paths", mirrored_paths as f64),
        ];
        let mut per_path = Vec::new();
        // Of several dense maps, the least distorted on Y's first
        // subsample points, unless it is not `select_margin` below the
        // first's.
        let chosen = if maps.len() > 1 {
            let probe = &y.sample[..p.distortion_points.min(y.sample.len())];
            let images: Vec<Vec<u32>> = maps
                .iter()
                .map(|m| probe.iter().map(|&v| m[v as usize]).collect())
                .collect();
            let distortions = distortion::of_maps(null, target, probe, &images)?;
            for (i, (d, e)) in distortions.iter().zip(&estimates).enumerate() {
                let same = e.map.iter().zip(&estimates[0].map);
                let agreement = same.filter(|(a, b)| a == b).count() as f64 / e.map.len() as f64;
                per_path.push((format!("distortion_{i}"), *d));
                per_path.push((format!("agreement_{i}"), agreement));
            }
            let least = (1..distortions.len()).fold(0, |best, i| {
                if distortions[i] < distortions[best] {
                    i
                } else {
                    best
                }
            });
            let chosen = if distortions[least] < (1.0 - p.select_margin) * distortions[0] {
                least
            } else {
                0
            };
            diagnostics.push(("selection_path", chosen as f64));
            chosen
        } else {
            0
        };
        let refine::Refined {
            map,
            c,
            diagnostics: refined_diagnostics,
        } = refinement.finished(if compare_previews {
            refinement.complete(previews.swap_remove(chosen))?
        } else {
            refined.swap_remove(chosen)
        })?;
        diagnostics.extend(refined_diagnostics);
        let px = &x.spectral.phi;
        let mut out = if p.precise_rings > 0 {
            let topo = null.topology()?;
            let pair = precise::Pair {
                null: null.mesh(),
                topo: &topo,
                phi_x: px.as_ref(),
                phi_y: y.spectral.phi.as_ref(),
                mass_y: &y.spectral.mass,
            };
            cancel.check()?;
            let c = precise::pull_back(&pair, &map, c.nrows());
            let (points, _) =
                precise::deblurred_map(&pair, c, map.clone(), p.precise_rings, p.precise_rounds);
            precise::dense_correspondence(points)
        } else {
            Correspondence::dense(&map)
        };
        for (name, value) in diagnostics {
            out = out.with_diagnostic(name, value);
        }
        for (name, value) in per_path {
            out = out.with_diagnostic(&name, value);
        }
        let out = out
            .with_diagnostic("spikes_x", x.spikes as f64)
            .with_diagnostic("spikes_y", y.spikes as f64)
            .with_diagnostic("roughness_ratio", roughness_ratio)
            .with_diagnostic("denoised_y", f64::from(u8::from(smoothed.is_some())));
        Ok((out, map))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_core::shapes;

    #[test]
    fn a_mirrored_map_is_consistent_and_a_half_mirrored_one_is_mixed() {
        // The icosphere is symmetric under x -> -x, vertex for vertex.
        let mesh = shapes::icosphere(3, 1.0);
        let p = mesh.positions();
        let mirror =
            mesh_core::symmetry::mirror_map(&mesh, Some(mesh_core::symmetry::Axis::X), 1.0)
                .unwrap_or_else(|e| panic!("{e}"))
                .map;
        let normals = mesh.vertex_normals();
        let identity: Vec<u32> = (0..p.len() as u32).collect();
        assert_eq!(mixed_orientation(&mesh, &normals, &mesh, &identity), 0.0);
        assert_eq!(mixed_orientation(&mesh, &normals, &mesh, &mirror), 0.0);
        // Mirrored where z > 0 only: about half the faces turn each way.
        let half: Vec<u32> = (0..p.len())
            .map(|v| if p[v][2] > 0.0 { mirror[v] } else { v as u32 })
            .collect();
        let mixed = mixed_orientation(&mesh, &normals, &mesh, &half);
        assert!(mixed > 0.4, "{mixed}");
    }

    #[test]
    fn a_shape_smaller_than_the_basis_is_matched_at_its_own_size() {
        // 162 vertices against a basis of 200: both shapes work with 161.
        let mesh = shapes::icosphere(2, 1.0);
        let m = FmMatcher::new(FmParams {
            k_max: 200,
            k_base: 200,
            subsample: 100,
            ..FmParams::default()
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let x = Shape::new("x", mesh.clone());
        let y = Shape::new("y", mesh.clone());
        assert_eq!(
            m.prepared(&x).map(|p| p.spectral.phi.ncols()).ok(),
            Some(161)
        );
        let c = m
            .correspond(&x, &y, &mesh_core::Cancel::never())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.pairs.len(), 162);
        assert_eq!(c.density, Density::Dense);
    }
}
