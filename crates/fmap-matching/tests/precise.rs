//! Vertex-to-point maps: a permuted copy comes out exactly on the vertices
//! themselves, and a copy with every face split in four (its extra vertices
//! the midpoints of X's edges) lands near the true points between X's
//! vertices.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use creatures::{Creature, CreatureParams};
use fmap_matching::{FmMatcher, FmParams};
use mesh_core::geometry::{Vec3, dist};
use mesh_core::{Matcher, Shape, SurfacePoint, TriMesh};
use std::collections::HashMap;

/// `mesh` with each face split in four at its edges' midpoints, and for each
/// new vertex the two vertices of `mesh` it is the midpoint of (a vertex of
/// `mesh` is the midpoint of itself and itself).
fn split_in_four(mesh: &TriMesh) -> (TriMesh, Vec<[u32; 2]>) {
    let mut positions = mesh.positions().to_vec();
    let mut ends: Vec<[u32; 2]> = (0..positions.len() as u32).map(|v| [v, v]).collect();
    let mut midpoint = HashMap::new();
    let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>, ends: &mut Vec<[u32; 2]>| {
        *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            positions.push([0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i])));
            ends.push([a, b]);
            (positions.len() - 1) as u32
        })
    };
    let mut faces = Vec::new();
    for &[a, b, c] in mesh.faces() {
        let ab = mid(a, b, &mut positions, &mut ends);
        let bc = mid(b, c, &mut positions, &mut ends);
        let ca = mid(c, a, &mut positions, &mut ends);
        faces.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    (TriMesh::new(positions, faces).unwrap(), ends)
}

/// The position on `x` of a surface point.
fn position(x: &TriMesh, p: &SurfacePoint) -> Vec3 {
    match *p {
        SurfacePoint::Vertex(v) => x.positions()[v.idx()],
        SurfacePoint::Face { face, bary } => {
            let corners = x.faces()[face.0 as usize];
            let mut out = [0.0; 3];
            for (w, v) in bary.iter().zip(corners) {
                for (o, c) in out.iter_mut().zip(x.positions()[v as usize]) {
                    *o += w * c;
                }
            }
            out
        }
    }
}

fn precise(rounds: usize) -> FmParams {
    FmParams {
        precise_rings: 2,
        precise_rounds: rounds,
        ..FmParams::default()
    }
}

fn creature(_: Creature) -> CreatureParams {
    CreatureParams {
        vertices: 3000,
        seed: 5,
        ..CreatureParams::default()
    }
}

/// The distances of each point to its truth, in mean edge lengths of `x`,
/// read directly or through the mirror `sym` (the reading of the smaller
/// mean), sorted.
fn errors_to(
    x: &TriMesh,
    sym: &[u32],
    points: &[(usize, SurfacePoint)],
    truth: impl Fn(usize) -> [u32; 2],
) -> Vec<f64> {
    let h = mesh_core::mesh::mean_edge_length(x.positions(), &x.topology().edges);
    let midpoint = |[a, b]: [u32; 2]| {
        let (pa, pb) = (x.positions()[a as usize], x.positions()[b as usize]);
        [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]))
    };
    let mut readings = [Vec::new(), Vec::new()];
    for (y, p) in points {
        let [a, b] = truth(*y);
        let got = position(x, p);
        readings[0].push(dist(got, midpoint([a, b])) / h);
        readings[1].push(dist(got, midpoint([sym[a as usize], sym[b as usize]])) / h);
    }
    let [direct, mirrored] = readings;
    let mut e = if mean(&mirrored) < mean(&direct) {
        mirrored
    } else {
        direct
    };
    e.sort_by(f64::total_cmp);
    e
}

fn summary(e: &[f64]) -> String {
    let q = |f: f64| e[((e.len() - 1) as f64 * f) as usize];
    format!(
        "mean {:.3}, median {:.3}, 90% {:.3}, max {:.3} mean edges; {:.1}% within 0.1",
        mean(e),
        q(0.5),
        q(0.9),
        e[e.len() - 1],
        100.0 * e.iter().filter(|&&d| d <= 0.1).count() as f64 / e.len() as f64
    )
}

fn mean(e: &[f64]) -> f64 {
    e.iter().sum::<f64>() / e.len() as f64
}

/// Y's side of a dense correspondence as vertex indices.
fn by_vertex(corr: &mesh_core::Correspondence) -> Vec<(usize, SurfacePoint)> {
    corr.pairs
        .iter()
        .map(|(py, px)| {
            let SurfacePoint::Vertex(yv) = py else {
                panic!("Y's side is its vertices");
            };
            (yv.idx(), *px)
        })
        .collect()
}

#[test]
fn a_permuted_copy_maps_onto_its_vertices_exactly() {
    for c in [Creature::Biped, Creature::Quadruped] {
        let copy = creatures::permuted_copy(c, &creature(c), 23).unwrap();
        let (sx, sy) = (Shape::new("x", copy.x.clone()), Shape::new("y", copy.y));
        let corr = FmMatcher::new(precise(1))
            .unwrap()
            .correspond(&sx, &sy, &mesh_core::Cancel::never())
            .unwrap();
        corr.validate(sy.mesh(), &copy.x).unwrap();
        let points = by_vertex(&corr);
        // Barycentric (1, 0, 0) on the true vertex, to the last bit.
        let on_their_vertex = points
            .iter()
            .filter(|(y, p)| match *p {
                SurfacePoint::Vertex(v) => v.0 == copy.order[*y],
                SurfacePoint::Face { face, bary } => {
                    let corners = copy.x.faces()[face.0 as usize];
                    (0..3).any(|i| corners[i] == copy.order[*y] && bary[i] == 1.0)
                }
            })
            .count();
        eprintln!(
            "{}, permuted copy: {on_their_vertex} of {} points on their vertex",
            c.name(),
            points.len()
        );
        assert_eq!(on_their_vertex, points.len(), "{}", c.name());
    }
}

#[test]
fn a_copy_split_in_four_lands_nearer_its_true_points_with_each_round() {
    for c in [Creature::Biped, Creature::Quadruped] {
        let copy = creatures::permuted_copy(c, &creature(c), 23).unwrap();
        let x = copy.x;
        let (split, ends) = split_in_four(&x);
        let order = mesh_core::shapes::permutation(split.n_vertices(), 31);
        let y = split.permuted(&order).unwrap();
        let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y));
        let mut means = Vec::new();
        for (label, params) in [
            ("vertex to vertex", FmParams::default()),
            ("precise, 1 round", precise(1)),
            ("precise, 10 rounds", precise(10)),
        ] {
            let corr = FmMatcher::new(params)
                .unwrap()
                .correspond(&sx, &sy, &mesh_core::Cancel::never())
                .unwrap();
            corr.validate(sy.mesh(), &x).unwrap();
            let e = errors_to(&x, &copy.sym, &by_vertex(&corr), |v| {
                ends[order[v] as usize]
            });
            eprintln!("{}, split in four, {label}: {}", c.name(), summary(&e));
            means.push(mean(&e));
        }
        // A vertex map is at least half an edge off on the midpoints (three
        // quarters of Y); the points come nearer, and nearer with the rounds.
        assert!(means[1] < 0.9 * means[0], "{}: {means:?}", c.name());
        assert!(means[2] < 0.8 * means[1], "{}: {means:?}", c.name());
    }
}

#[test]
fn the_true_functional_map_projects_a_split_copy_near_its_true_points() {
    use faer::Mat;
    let copy = creatures::permuted_copy(Creature::Biped, &creature(Creature::Biped), 23).unwrap();
    let x = copy.x;
    let (y, ends) = split_in_four(&x);
    let (sx, sy) = (Shape::new("x", x.clone()), Shape::new("y", y.clone()));
    for (k, at_least) in [(100usize, 0.8), (200, 0.9)] {
        let fm = FmMatcher::new(FmParams {
            k_max: k,
            k_base: k,
            ..FmParams::default()
        })
        .unwrap();
        let (bx, by) = (fm.prepared(&sx).unwrap(), fm.prepared(&sy).unwrap());
        let (px, py) = (&bx.spectral.phi, &by.spectral.phi);
        // C = Phi_Y^T M_Y Phi_X[truth], X's basis at the midpoints.
        let ny = y.n_vertices();
        let topo = x.topology();
        let truth: Vec<SurfacePoint> = (0..ny)
            .map(|v| {
                let [a, b] = ends[v];
                let around = topo.vertex_faces.row(a as usize);
                let f = around
                    .iter()
                    .copied()
                    .find(|&f| x.faces()[f as usize].contains(&b))
                    .unwrap_or(around[0]);
                let corners = x.faces()[f as usize];
                let bary = corners.map(|u| {
                    if a == b {
                        f64::from(u8::from(u == a))
                    } else {
                        0.5 * f64::from(u8::from(u == a || u == b))
                    }
                });
                SurfacePoint::Face {
                    face: mesh_core::FaceId(f),
                    bary,
                }
            })
            .collect();
        let weighted = Mat::from_fn(ny, k, |v, i| py[(v, i)] * by.spectral.mass[v]);
        let c = weighted.transpose()
            * fmap_matching::precise::basis_at(px.subcols(0, k), x.faces(), &truth);
        let pair = fmap_matching::precise::Pair {
            null: &x,
            topo: &topo,
            phi_x: px.as_ref(),
            phi_y: py.as_ref(),
            mass_y: &by.spectral.mass,
        };
        let start: Vec<u32> = ends.iter().map(|e| e[0]).collect();
        let (points, _) = fmap_matching::precise::deblurred_map(&pair, c, start, 2, 1);
        let points: Vec<(usize, SurfacePoint)> = points.into_iter().enumerate().collect();
        let e = errors_to(
            &x,
            &(0..x.n_vertices() as u32).collect::<Vec<_>>(),
            &points,
            |v| ends[v],
        );
        eprintln!(
            "biped, split in four, the true C at K = {k}: {}",
            summary(&e)
        );
        let within = e.iter().filter(|&&d| d <= 0.1).count() as f64 / e.len() as f64;
        assert!(within >= at_least, "K = {k}: {within}");
    }
}
