//! Parameters of the functional-map matcher.

use mesh_core::MatchError;

/// Parameters, with the defaults used in the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FmParams {
    /// Most eigenfunctions of the cotangent Laplacian, the constant one
    /// included: the size ZoomOut ends at on a mesh large enough to carry
    /// them (default 200; see [`basis_size`](Self::basis_size)).
    pub k_max: usize,
    /// Eigenfunctions of a mesh too small to carry more (default 100: the
    /// default dataset's creatures, 3,500-4,600 vertices).
    pub k_base: usize,
    /// A mesh gets one eigenfunction per this many vertices, at least
    /// `k_base` and at most `k_max` (default 64: at 25,000 vertices the
    /// basis of 100 leaves its nearest neighbours 2 mean edges off even
    /// with the true map, that of 200 under 1, docs/results.md; the
    /// default creatures stay at `k_base`).
    pub vertices_per_eigenfunction: usize,
    /// Size of the map fitted from descriptors (default 20).
    pub k_init: usize,
    /// Growth of the map per ZoomOut step on the subsamples (default 2).
    pub step: usize,
    /// Wave kernel signature energies (default 100; every `descriptor_step`-th
    /// is used).
    pub energies: usize,
    /// Eigenpairs the descriptors are made of (default 100; 0: the whole
    /// basis).
    pub descriptor_k: usize,
    /// Descriptors kept: every this many energies (default 5, so 20).
    pub descriptor_step: usize,
    /// Weight of the Laplacian commutativity (default 1).
    pub w_lap: f64,
    /// Weight of the descriptor commutativity (default 0: see the crate docs).
    pub w_comm: f64,
    /// Weight of the orientation term (default 0: see the crate docs).
    pub w_orient: f64,
    /// Farthest-point subsample of each shape ZoomOut runs on (default 2000).
    pub subsample: usize,
    /// Weight of the sign-and-order prior on the first eigenfunctions
    /// (default 100: the prior decides the first block of `C`).
    pub w_prior: f64,
    /// Hypotheses kept per step of the sign search (default 6).
    pub beam: usize,
    /// Hypotheses refined by ZoomOut; the lowest spectral energy wins
    /// (default 4: the direct and the mirrored alignment, and the next two,
    /// which on an elongated shape are often head and tail exchanged).
    pub hypotheses: usize,
    /// Also start from the map the descriptors and the Laplacian give alone,
    /// without a sign prior, and let the energy at `select_size` choose
    /// (default on: it repairs the pairs where the prior's sign choice
    /// exchanges head and tail, see `docs/results.md`).
    pub free_start: bool,
    /// Weight of the orientation term (Ren et al. 2018) in the free start's
    /// fit alone (default 1). Without a prior, the descriptors of a
    /// mirror-symmetric null leave the left-right part of `C` to rounding
    /// (a 1e-9 jitter of the vertices sent the free start to another
    /// basin on 3 of 135 default pairs); a mirror reverses the
    /// orientation, so this term decides it.
    pub free_orient: f64,
    /// Place the parts the final map reads with their cross-section
    /// mirrored again by rigid motions of the map's handedness
    /// ([`crate::twists`]; default on).
    pub untwist: bool,
    /// Size to which every hypothesis is refined before the one of lowest
    /// energy goes on alone to `k_max` (default 40).
    pub select_size: usize,
    /// Sizes at which the starts are compared, spaced evenly from `k_init`
    /// to `select_size` (default 3: 20, 30 and 40; 1: `select_size`
    /// alone). Each start that
    /// has the lowest energy at one of these sizes is grown on from there
    /// to the end of ZoomOut and refined to a dense map; of those maps the
    /// one of least geodesic distortion ([`crate::distortion`]) is the
    /// result.
    pub select_paths: usize,
    /// Points of Y's subsample on which the dense maps' distortion is read,
    /// at most the subsample's (4 to 1024; default 128: with 32 or 64 the
    /// default biped's topology 5 keeps a map of D 59.79 over one of 8.96).
    pub distortion_points: usize,
    /// How far below the first path's distortion (the one chosen at
    /// `select_size`), as a share of it, another path's must be to be
    /// chosen instead (default 0.04: on the real isometry pairs the paths
    /// differ by under 2%, where the maps the distortion prefers are no
    /// better).
    pub select_margin: f64,
    /// Where the paths are compared after the first dense size (the basis
    /// grows past the subsample's), a path whose subsample map agrees with
    /// the first's mirror image (under the null's mirror map, read by
    /// X's subsample cells: [`crate::refine::mirrored_agreement`]) on at
    /// least this share of Y's subsample is dropped
    /// before its dense rounds (default 0.9): the mirror image of a map
    /// has its distortion and, by the benchmark's measure, its error, so
    /// comparing the two compares noise.
    pub mirrored_above: f64,
    /// A change of topology read off the map ([`crate::shortcuts`]): an
    /// edge of Y whose ends' images lie close in space but more than this
    /// many times its length apart along X's edges crosses a shortcut;
    /// where some do, Y without their faces is matched again and the less
    /// distorted of the two maps kept (0: off).
    pub shortcut_ratio: f64,
    /// Handles of Y that X does not have, found from Y's geometry alone
    /// (rings of a few faces that do not split Y:
    /// [`mesh_core::handles::extra_handles`]), cut before Y is matched (default
    /// on: a weld's tubes are shortcuts that bend Y's whole basis; on a
    /// shape of X's genus nothing is cut).
    pub cut_handles: bool,
    /// Most ZoomOut rounds on the whole meshes at the first and the last
    /// size after the subsample; the rounds stop when the map no longer
    /// changes (default 6: a permuted copy of the default biped settles in
    /// its sixth).
    pub dense_rounds: usize,
    /// Size the subsample's ZoomOut stops at (default 120; 0: the whole
    /// basis); from there the whole meshes' dense rounds grow the map to
    /// the basis size by `dense_step`.
    pub subsample_k_max: usize,
    /// Growth per size of the whole meshes' rounds (default 20).
    pub dense_step: usize,
    /// Rounds after the first at the sizes between the subsample's and
    /// `k_max` (default 3, at most `dense_rounds`).
    pub growth_rounds: usize,
    /// Most rounds at the basis size when the whole meshes' rounds grew the
    /// map to it from a smaller size (default 6, as `dense_rounds`; a map
    /// that starts at the basis size, as on the default creatures, runs
    /// `dense_rounds` there).
    pub last_rounds: usize,
    /// After the whole meshes' growth, keep the map of the first size if
    /// its spectral energy there is lower than the grown map's (default
    /// off).
    pub keep_better_size: bool,
    /// Radius of the dense map's search around the current image, in
    /// wavelengths `2 pi / sqrt(lambda_K)` of the last eigenfunction
    /// (default 0.5: wide enough to leave the side lobes, see
    /// [`crate::dense`]).
    pub search_radius: f64,
    /// The same radius at the sizes between the first and the last of the
    /// whole meshes' growth, where the map moves little from one size to
    /// the next (default 0.25: on the real isometry pairs the same errors
    /// as 0.5 at two thirds of the time, docs/results.md).
    pub growth_search_radius: f64,
    /// A vertex farther than this many ring edge lengths from its
    /// neighbours' centroid is a spike (shot noise) and is moved to that
    /// centroid for the basis ([`crate::outliers`]; default 3: the nulls
    /// of both datasets stay under 2 and every other class but the
    /// Gaussian noise, whose bases come from smoothed shapes, under 3 but
    /// for one vertex of the reconstruction's horse sampling 5; at 4 a
    /// spike beside another, or of a small amplitude, was missed: 4-13
    /// per pair of the biped's shot noise 3-5, docs/results.md). Infinity
    /// turns it off.
    pub spike_ratio: f64,
    /// When Y is this many times rougher than X at X's resolution
    /// ([`crate::denoise::roughness_ratio`]), the bases of both are those
    /// of the two shapes smoothed by [`denoise_steps`](Self::denoise_steps)
    /// of Taubin's filter ([`crate::denoise`]; default 1.4: Gaussian noise
    /// gives 1.56-3.54 on both datasets, every other class at most 1.15;
    /// `examples/roughness.rs`). Infinity turns it off.
    pub denoise_ratio: f64,
    /// Taubin steps of that smoothing (default 10).
    pub denoise_steps: usize,
    /// A dense map with more than this fraction of Y's faces turned
    /// against the majority ([`crate::mixed_orientation`]) has the parts
    /// read the other way sent to their mirror images on X, when X has a
    /// mirror plane ([`crate::unmix`]; default 0.15: the maps that keep one
    /// reading stay under 0.08 on the default dataset). 0.5 or more turns
    /// it off.
    pub unmix_above: f64,
    /// A dense map torn into pieces ([`crate::tears`]): an edge of Y whose
    /// images lie farther apart than this many times its own length (Y
    /// scaled to X's area) or X's mean edge, whichever is longer, is torn
    /// (default 3).
    pub tear: f64,
    /// A map whose largest untorn piece holds less than this share of Y's
    /// area is grown again from that piece, then the dense rounds again;
    /// kept if its largest piece grows and its embedding residual falls
    /// ([`crate::tears`]; default 0.99: the good maps of the default
    /// dataset stay above, docs/results.md). 0 turns it off.
    pub regrow_below: f64,
    /// Rings of the balls that read a map's orientation
    /// ([`crate::reflections`]): this many times the square root of Y's
    /// vertex count, at least 2 (default 0.05: 3 rings on the default
    /// creatures, 7-8 on the real dog and horse).
    pub reflection_scale: f64,
    /// A dense map that reflects on more than this share of Y's area has
    /// the reflected parts mended ([`crate::reflections`]; default 0.05:
    /// the default dataset's maps that keep one reading stay under 0.035;
    /// 0.5 or more turns it off).
    pub mend_reflected_above: f64,
    /// Vertex-to-point map at the end ([`crate::precise`]): each vertex of Y
    /// to the closest point of X's embedded triangles within this many
    /// vertex rings of its vertex image (default 0: off, vertex to vertex).
    pub precise_rings: usize,
    /// Projections of the vertex-to-point map, the functional map
    /// recomputed from the points between them
    /// ([`crate::precise::deblurred_map`]; default 1).
    pub precise_rounds: usize,
    /// Rounds of the coupled two-way refinement on the whole meshes
    /// ([`crate::coupled`]) instead of the dense ZoomOut rounds (default 0:
    /// the dense rounds).
    pub coupled_rounds: usize,
    /// Weight of the coupled refinement's bijectivity term (orthogonality
    /// weighs 1; default 1).
    pub w_bijectivity: f64,
    /// Weight of its properness term (default 1).
    pub w_properness: f64,
    /// Weight of its Laplacian commutativity term (default 1).
    pub w_commutativity: f64,
    /// The coupled refinement's functional maps as the pull-backs of its
    /// point maps rather than the energy's minimizers (default off).
    pub coupled_pull_back: bool,
}

impl Default for FmParams {
    fn default() -> Self {
        Self {
            k_max: 200,
            k_base: 100,
            vertices_per_eigenfunction: 64,
            k_init: 20,
            step: 2,
            energies: 100,
            descriptor_k: 100,
            descriptor_step: 5,
            w_lap: 1.0,
            w_comm: 0.0,
            w_orient: 0.0,
            subsample: 2000,
            w_prior: 100.0,
            beam: 6,
            hypotheses: 4,
            free_start: true,
            free_orient: 1.0,
            untwist: true,
            select_size: 40,
            select_paths: 3,
            distortion_points: 128,
            select_margin: 0.04,
            mirrored_above: 0.9,
            shortcut_ratio: 0.0,
            cut_handles: true,
            dense_rounds: 6,
            subsample_k_max: 120,
            dense_step: 20,
            growth_rounds: 3,
            last_rounds: 6,
            keep_better_size: false,
            search_radius: 0.5,
            growth_search_radius: 0.25,
            spike_ratio: 3.0,
            denoise_ratio: 1.4,
            denoise_steps: 10,
            unmix_above: 0.15,
            tear: 3.0,
            regrow_below: 0.99,
            reflection_scale: 0.05,
            mend_reflected_above: 0.05,
            precise_rings: 0,
            precise_rounds: 1,
            coupled_rounds: 0,
            w_bijectivity: 1.0,
            w_properness: 1.0,
            w_commutativity: 1.0,
            coupled_pull_back: false,
        }
    }
}

impl FmParams {
    /// Eigenfunctions of a mesh of `n` vertices: one per
    /// `vertices_per_eigenfunction`, at least `k_base` and at most `k_max`,
    /// and never more than the mesh has (`n - 1`).
    pub fn basis_size(&self, n: usize) -> usize {
        crate::PreparedKey::of(self).basis_size(n)
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), MatchError> {
        MatchError::check_range("k_init", self.k_init, 2..=40)?;
        if !(self.k_init..=300).contains(&self.k_max) {
            return MatchError::invalid_parameter(
                "k_max",
                format!("must lie in k_init..=300, got {}", self.k_max),
            );
        }
        if self.step == 0 || self.dense_step == 0 {
            return MatchError::invalid_parameter(
                if self.step == 0 { "step" } else { "dense_step" },
                "must be at least 1".into(),
            );
        }
        MatchError::check_range_of(
            "select_size",
            self.select_size,
            self.k_init..=self.k_max,
            "k_init..=k_max",
        )?;
        MatchError::check_range("select_paths", self.select_paths, 1..=8)?;
        MatchError::check_range("distortion_points", self.distortion_points, 4..=1024)?;
        if self.energies < 2 || self.descriptor_step == 0 || self.descriptor_step > self.energies {
            return MatchError::invalid_parameter(
                "energies",
                format!(
                    "need at least 2 energies and 1 <= descriptor_step <= energies, got {} and {}",
                    self.energies, self.descriptor_step
                ),
            );
        }
        // `k_base` above `k_max` is cut to it (a smaller `k_max` alone
        // gives a smaller basis everywhere).
        MatchError::check_range_of("k_base", self.k_base, self.k_init..=300, "k_init..=300")?;
        if self.vertices_per_eigenfunction == 0 {
            return MatchError::invalid_parameter(
                "vertices_per_eigenfunction",
                "must be at least 1".into(),
            );
        }
        // The sizes below are cut to the pair's basis when they pass it.
        if self.descriptor_k != 0 && self.descriptor_k < self.k_init {
            return MatchError::invalid_parameter(
                "descriptor_k",
                format!(
                    "must be 0 (the whole basis) or at least k_init ({}), got {}",
                    self.k_init, self.descriptor_k
                ),
            );
        }
        if self.subsample_k_max != 0 && self.subsample_k_max < self.select_size {
            return MatchError::invalid_parameter(
                "subsample_k_max",
                format!(
                    "must be 0 (the whole basis) or at least select_size ({}), got {}",
                    self.select_size, self.subsample_k_max
                ),
            );
        }
        if self.beam == 0 || self.hypotheses == 0 {
            return MatchError::invalid_parameter(
                if self.beam == 0 { "beam" } else { "hypotheses" },
                "must be at least 1".into(),
            );
        }
        for (name, w) in [
            ("w_prior", self.w_prior),
            ("w_lap", self.w_lap),
            ("w_comm", self.w_comm),
            ("w_orient", self.w_orient),
            ("free_orient", self.free_orient),
            ("w_bijectivity", self.w_bijectivity),
            ("w_properness", self.w_properness),
            ("w_commutativity", self.w_commutativity),
        ] {
            if !(w >= 0.0 && w.is_finite()) {
                return MatchError::invalid_parameter(
                    name,
                    format!("must be finite and >= 0, got {w}"),
                );
            }
        }
        for (name, r) in [
            ("search_radius", self.search_radius),
            ("growth_search_radius", self.growth_search_radius),
        ] {
            if !(r > 0.0 && r.is_finite()) {
                return MatchError::invalid_parameter(
                    name,
                    format!("must be finite and > 0, got {r}"),
                );
            }
        }
        if self.spike_ratio.is_nan() || self.spike_ratio <= 0.0 {
            return MatchError::invalid_parameter(
                "spike_ratio",
                format!("must be > 0 (infinity: off), got {}", self.spike_ratio),
            );
        }
        if self.denoise_ratio.is_nan() || self.denoise_ratio <= 1.0 {
            return MatchError::invalid_parameter(
                "denoise_ratio",
                format!("must be > 1 (infinity: off), got {}", self.denoise_ratio),
            );
        }
        MatchError::check_range("denoise_steps", self.denoise_steps, 1..=1000)?;
        if self.unmix_above.is_nan() || self.unmix_above < 0.0 {
            return MatchError::invalid_parameter(
                "unmix_above",
                format!("must be >= 0 (0.5 or more: off), got {}", self.unmix_above),
            );
        }
        if !(self.tear >= 1.0 && self.tear.is_finite()) {
            return MatchError::invalid_parameter(
                "tear",
                format!("must be finite and >= 1, got {}", self.tear),
            );
        }
        if !(0.0..1.0).contains(&self.select_margin) {
            return MatchError::invalid_parameter(
                "select_margin",
                format!("must lie in 0..1, got {}", self.select_margin),
            );
        }
        if !(self.mirrored_above > 0.0 && self.mirrored_above <= 1.0) {
            return MatchError::invalid_parameter(
                "mirrored_above",
                format!("must lie in (0, 1], got {}", self.mirrored_above),
            );
        }
        if !(self.shortcut_ratio == 0.0
            || self.shortcut_ratio >= 2.0 && self.shortcut_ratio.is_finite())
        {
            return MatchError::invalid_parameter(
                "shortcut_ratio",
                format!(
                    "must be 0 (off) or finite and >= 2, got {}",
                    self.shortcut_ratio
                ),
            );
        }
        if !(0.0..=1.0).contains(&self.regrow_below) {
            return MatchError::invalid_parameter(
                "regrow_below",
                format!("must lie in 0..=1 (0: off), got {}", self.regrow_below),
            );
        }
        if !(self.reflection_scale > 0.0 && self.reflection_scale.is_finite()) {
            return MatchError::invalid_parameter(
                "reflection_scale",
                format!("must be finite and > 0, got {}", self.reflection_scale),
            );
        }
        if self.mend_reflected_above.is_nan() || self.mend_reflected_above < 0.0 {
            return MatchError::invalid_parameter(
                "mend_reflected_above",
                format!(
                    "must be >= 0 (0.5 or more: off), got {}",
                    self.mend_reflected_above
                ),
            );
        }
        MatchError::check_range("precise_rings", self.precise_rings, 0..=4)?;
        if self.precise_rounds == 0 {
            return MatchError::invalid_parameter(
                "precise_rounds",
                "must be at least 1, got 0".to_string(),
            );
        }
        if self.subsample < 10 {
            return MatchError::invalid_parameter(
                "subsample",
                format!("must be at least 10, got {}", self.subsample),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The name of the field `params` is refused for, if it is.
    fn refused(params: FmParams) -> Option<&'static str> {
        match params.validate() {
            Err(MatchError::InvalidParameter { name, .. }) => Some(name),
            Err(other) => panic!("not a parameter error: {other}"),
            Ok(()) => None,
        }
    }

    #[test]
    fn the_basis_grows_with_the_mesh_between_its_bounds() {
        let d = FmParams::default();
        // The default creatures (3,500-4,600 vertices) keep 100, the real
        // dog (25,290) and david (52,565) get 200, between them one per 64
        // vertices; a mesh smaller than the basis gets what it has.
        let sizes = [3_554, 4_606, 6_400, 9_600, 12_800, 25_290, 52_565, 60];
        let expected = [100, 100, 100, 150, 200, 200, 200, 59];
        let got: Vec<usize> = sizes.iter().map(|&n| d.basis_size(n)).collect();
        assert_eq!(got, expected);
        // With k_base at k_max the size is fixed, as before this rule.
        let fixed = FmParams { k_base: 200, ..d };
        assert_eq!(fixed.basis_size(3_554), 200);
        let small = FmParams { k_max: 80, ..d };
        assert_eq!(small.basis_size(25_290), 80);
    }

    #[test]
    fn every_field_with_a_range_is_checked() {
        let d = FmParams::default();
        assert_eq!(refused(d), None);
        // Each case changes one field of the defaults.
        type Change = fn(&mut FmParams);
        let cases: [(Change, &str); 20] = [
            (|p| p.tear = 0.5, "tear"),
            (|p| p.free_orient = -1.0, "free_orient"),
            (|p| p.reflection_scale = 0.0, "reflection_scale"),
            (|p| p.mend_reflected_above = -0.1, "mend_reflected_above"),
            (|p| p.tear = f64::INFINITY, "tear"),
            (|p| p.regrow_below = 1.5, "regrow_below"),
            (|p| p.w_prior = f64::NAN, "w_prior"),
            (|p| p.w_prior = -1.0, "w_prior"),
            (|p| p.beam = 0, "beam"),
            (|p| p.hypotheses = 0, "hypotheses"),
            (|p| p.descriptor_k = 1, "descriptor_k"),
            (|p| p.k_base = 1, "k_base"),
            (
                |p| p.vertices_per_eigenfunction = 0,
                "vertices_per_eigenfunction",
            ),
            (|p| p.subsample_k_max = p.select_size - 1, "subsample_k_max"),
            (|p| p.select_paths = 0, "select_paths"),
            (|p| p.distortion_points = 1025, "distortion_points"),
            (|p| p.select_margin = 1.0, "select_margin"),
            (|p| p.select_margin = f64::NAN, "select_margin"),
            (|p| p.mirrored_above = 0.0, "mirrored_above"),
            (|p| p.shortcut_ratio = 1.5, "shortcut_ratio"),
        ];
        for (change, field) in cases {
            let mut params = d;
            change(&mut params);
            assert_eq!(refused(params), Some(field));
        }
        // The ends of the ranges are accepted.
        let ends = FmParams {
            k_base: d.k_init,
            descriptor_k: d.k_init,
            subsample_k_max: d.select_size,
            w_prior: 0.0,
            select_margin: 0.0,
            ..d
        };
        assert_eq!(refused(ends), None);
    }
}
