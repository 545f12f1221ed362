//! The error measure on cases with known answers, and the tables on records
//! aggregated by hand.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use benchmark::measure::CURVE_STEP;
use benchmark::tables::{Record, Status, Tables};
use benchmark::{EvalSamples, Evaluator, FieldCache, Score};
use dataset::{Class, PairKey};
use geodesics::Method;
use mesh_core::{Correspondence, SurfacePoint, TriMesh, VertexId, shapes};

const NX: usize = 8;
const NY: usize = 5;

/// A flat grid of unit squares (fast marching is exact on it), and its mirror
/// map about the vertical line through its middle.
fn grid() -> (TriMesh, Vec<u32>) {
    let m = shapes::grid(NX, NY, 1.0);
    let id = |i: usize, j: usize| (j * (NX + 1) + i) as u32;
    let mut sym = vec![0; m.n_vertices()];
    for j in 0..=NY {
        for i in 0..=NX {
            sym[id(i, j) as usize] = id(NX - i, j);
        }
    }
    (m, sym)
}

fn evaluator(x: &TriMesh, sym: &[u32]) -> Evaluator {
    let f = FieldCache::new(x, Method::Fmm, 1 << 24).unwrap();
    Evaluator::new(x.clone(), sym.to_vec(), f).unwrap()
}

fn score(e: &Evaluator, y: &TriMesh, labels: &[u32], map: &[u32]) -> Score {
    let sample = Evaluator::sample(y, EvalSamples::All).unwrap();
    e.score(y, labels, &Correspondence::dense(map), &sample)
        .unwrap()
}

#[test]
fn ground_truth_and_symmetric_ground_truth_score_zero() {
    let (x, sym) = grid();
    let e = evaluator(&x, &sym);
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let s = score(&e, &x, &labels, &labels);
    assert_eq!((s.d, s.symmetric, s.m), (0.0, false, x.n_vertices()));
    // The ground truth's curve is 1 at every radius, its areas 1.
    assert!(s.curve.iter().all(|&c| c == 1.0), "{:?}", s.curve);
    assert_eq!((s.auc_010, s.auc_025), (Some(1.0), Some(1.0)));
    let mirrored: Vec<u32> = labels.iter().map(|&g| sym[g as usize]).collect();
    let s = score(&e, &x, &labels, &mirrored);
    assert_eq!((s.d, s.symmetric), (0.0, true));
    assert!(s.direct_mean > 1.0);
}

#[test]
fn a_shift_by_one_square_scores_its_exact_mean() {
    let (x, sym) = grid();
    let e = evaluator(&x, &sym);
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    // (i, j) -> (min(i + 1, NX), j): distance 1 except on the last column.
    let map: Vec<u32> = labels
        .iter()
        .map(|&v| {
            let (i, j) = (v as usize % (NX + 1), v as usize / (NX + 1));
            (j * (NX + 1) + (i + 1).min(NX)) as u32
        })
        .collect();
    let s = score(&e, &x, &labels, &map);
    let want = NX as f64 / (NX + 1) as f64;
    assert!((s.d - want).abs() < 1e-6, "{} against {want}", s.d);
    assert!(!s.symmetric);
    // Every pair within 1 of its ground truth; 1 is 0.13 sqrt(area) here.
    let size = (NX as f64 * NY as f64).sqrt();
    assert!((s.d_normalized - want / size).abs() < 1e-6);
    let r = (1.0 / (CURVE_STEP * size)).ceil() as usize;
    assert_eq!(s.curve[r], 1.0);
    assert_eq!(s.curve[r - 1], 1.0 / (NX + 1) as f64);
    assert!((s.curve[0] - 1.0 / (NX + 1) as f64).abs() < 1e-12);
    assert_eq!(s.curve.len(), 51);
    // The curve is 1/9 below radius 1 (r = 32 steps here) and 1 from there:
    // its area up to 0.1 is 1/9, up to 0.25 (31 steps at 1/9, one
    // trapezoid, 18 steps at 1) / 50 = 0.44.
    assert_eq!(r, 32);
    assert!((s.auc_010.unwrap() - 1.0 / 9.0).abs() < 1e-12);
    assert!((s.auc_025.unwrap() - 0.44).abs() < 1e-12);
    // The diameter of the 8 x 5 rectangle is its diagonal.
    assert!(
        (e.diameter() - 89f64.sqrt()).abs() < 1e-6,
        "{}",
        e.diameter()
    );
    assert!((s.d_diameter.unwrap() - want / 89f64.sqrt()).abs() < 1e-6);
    assert_eq!(s.geodesics.as_deref(), Some("fmm"));
}

#[test]
fn a_map_to_one_point_scores_the_mean_distance_to_it() {
    let (x, sym) = grid();
    let e = evaluator(&x, &sym);
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let p = (2 * (NX + 1) + 1) as u32; // (1, 2)
    let s = score(&e, &x, &labels, &vec![p; x.n_vertices()]);
    let pos = |v: u32| x.positions()[v as usize];
    let mean = |f: &dyn Fn(u32) -> u32| {
        labels
            .iter()
            .map(|&g| mesh_core::geometry::dist(pos(p), pos(f(g))))
            .sum::<f64>()
            / labels.len() as f64
    };
    let direct = mean(&|g| g);
    let mirrored = mean(&|g| sym[g as usize]);
    assert!(
        (s.direct_mean - direct).abs() < 1e-5,
        "{} {direct}",
        s.direct_mean
    );
    assert!((s.symmetric_mean - mirrored).abs() < 1e-5);
    assert!((s.d - direct.min(mirrored)).abs() < 1e-5);
}

#[test]
fn face_points_and_sparse_maps_interpolate() {
    let (x, sym) = grid();
    let e = evaluator(&x, &sym);
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    // Vertex 0 of Y matched to the middle of the first edge, (0.5, 0): the
    // face (0, 1, 10) with barycentric (0.5, 0.5, 0).
    let c = Correspondence::sparse(vec![(
        SurfacePoint::Vertex(VertexId(0)),
        SurfacePoint::Face {
            face: mesh_core::FaceId(0),
            bary: [0.5, 0.5, 0.0],
        },
    )]);
    let s = e.score(&x, &labels, &c, &[]).unwrap();
    assert_eq!(s.m, 1);
    assert!((s.d - 0.5).abs() < 1e-6, "{}", s.d);
    // A correspondence that does not fit is refused, not scored.
    let bad = Correspondence::dense(&[0, 1]);
    assert!(e.score(&x, &labels, &bad, &[0]).is_err());
}

#[test]
fn fields_are_shared_between_methods() {
    let (x, sym) = grid();
    let e = evaluator(&x, &sym);
    let labels: Vec<u32> = (0..x.n_vertices() as u32).collect();
    let sample = Evaluator::sample(&x, EvalSamples::Count(10)).unwrap();
    assert_eq!(sample.len(), 10);
    let exact = Correspondence::dense(&labels);
    let reversed: Vec<u32> = labels.iter().rev().copied().collect();
    let other = Correspondence::dense(&reversed);
    // Two methods together: one field per sample.
    let both = e
        .score_all(&x, &labels, &[&exact, &other], &sample)
        .unwrap();
    assert_eq!(e.fields().computed(), 10);
    // One by one: a method needing more than a truncated field reaches gets
    // that field whole, once; so at most two fields per sample, however many
    // methods, and a method evaluated again computes nothing.
    let mut third = None;
    for shift in [3, 5, 7, 11] {
        let m: Vec<u32> = labels
            .iter()
            .map(|&v| (v + shift) % labels.len() as u32)
            .collect();
        let s = e
            .score(&x, &labels, &Correspondence::dense(&m), &sample)
            .unwrap();
        third.get_or_insert(s);
    }
    assert!(e.fields().computed() <= 20, "{}", e.fields().computed());
    let before = e.fields().computed();
    let again = e.score(&x, &labels, &other, &sample).unwrap();
    assert_eq!(e.fields().computed(), before, "served from the cache");
    let third = third.unwrap();
    // Truncated or whole, the fields give the same scores.
    assert_eq!(both[1].as_ref().unwrap().d, again.d);
    assert!(third.d > 0.0);
}

fn rec(method: &str, pair: &str, d: Option<f64>) -> Record {
    Record {
        method: method.into(),
        pair: pair.into(),
        status: if d.is_some() {
            Status::Ok
        } else {
            Status::Failed
        },
        message: d.is_none().then(|| "boom".to_string()),
        score: d.map(|d| Score {
            d,
            d_normalized: d / 100.0,
            direct_mean: d,
            symmetric_mean: d + 1.0,
            symmetric: false,
            m: 10,
            curve: vec![],
            evaluation: None,
            d_diameter: None,
            auc_010: None,
            auc_025: None,
            geodesics: None,
        }),
        seconds: 0.1,
        diagnostics: vec![],
        provenance: None,
    }
}

fn keys(shapes: &[u16], classes: &[Class]) -> Vec<PairKey> {
    let mut out = Vec::new();
    for &shape in shapes {
        for &class in classes {
            for strength in 1..=5 {
                out.push(PairKey {
                    shape,
                    class,
                    strength,
                });
            }
        }
    }
    out
}

#[test]
fn cumulative_columns_and_the_average_row() {
    let expected = keys(&[1, 2], &[Class::Isometry, Class::Noise]);
    let mut records = Vec::new();
    // Isometry: shape 1 scores k, shape 2 scores 2k at strength k.
    // Noise: 10 everywhere, but shape 2 strength 5 failed.
    for k in 1..=5u8 {
        records.push(rec("A", &format!("0001.isometry.{k}"), Some(f64::from(k))));
        records.push(rec(
            "A",
            &format!("0002.isometry.{k}"),
            Some(2.0 * f64::from(k)),
        ));
        records.push(rec("A", &format!("0001.noise.{k}"), Some(10.0)));
        let d = if k == 5 { None } else { Some(10.0) };
        records.push(rec("A", &format!("0002.noise.{k}"), d));
    }
    let t = Tables::new(&records, &["A".to_string()], &expected);
    let iso = t.methods[0].cells[0];
    // Column <=k: mean of {j, 2j : j <= k} = 1.5 (k + 1) / 2.
    for k in 1..=5 {
        let want = 1.5 * (k as f64 + 1.0) / 2.0;
        assert!(
            (iso[k - 1].mean.unwrap() - want).abs() < 1e-12,
            "column {k}"
        );
        assert_eq!((iso[k - 1].scored, iso[k - 1].expected), (2 * k, 2 * k));
    }
    let noise_row = Class::ALL.iter().position(|&c| c == Class::Noise).unwrap();
    let noise = t.methods[0].cells[noise_row];
    assert_eq!(noise[4].mean, Some(10.0));
    assert_eq!((noise[4].scored, noise[4].expected), (9, 10));
    // Classes without pairs show nothing; the Average is over the classes that
    // have a value: (iso + noise) / 2.
    let holes_row = Class::ALL.iter().position(|&c| c == Class::Holes).unwrap();
    assert_eq!(t.methods[0].cells[holes_row][0].mean, None);
    let avg = t.methods[0].cells[Class::ALL.len()];
    assert!((avg[0].mean.unwrap() - (1.5 + 10.0) / 2.0).abs() < 1e-12);
    assert!((avg[4].mean.unwrap() - (4.5 + 10.0) / 2.0).abs() < 1e-12);
    let md = t.to_markdown();
    assert!(
        md.contains("| Noise | 10.00 | 10.00 | 10.00 | 10.00 | 10.00* |"),
        "{md}"
    );
    assert!(md.contains("| Holes | - | - | - | - | - |"), "{md}");
    assert!(md.contains("A, Noise: 9 of 10 pairs scored"), "{md}");
    assert!(t.to_csv().contains("1,A,Isometry,<=5,4.500000,10,10"));
    assert!(
        t.to_latex()
            .contains("Isometry & 1.50 & 2.25 & 3.00 & 3.75 & 4.50 \\\\")
    );
}

#[test]
fn table_six_lists_ties_at_two_decimals() {
    let expected = keys(&[1], &[Class::Scale]);
    let mut records = Vec::new();
    for k in 1..=5u8 {
        let pair = format!("0001.scale.{k}");
        records.push(rec("SM2", &pair, Some(1.234)));
        records.push(rec("SM1", &pair, Some(1.2349)));
        records.push(rec("LB1", &pair, Some(if k <= 3 { 1.24 } else { 0.5 })));
    }
    let methods: Vec<String> = ["SM2", "SM1", "LB1"].map(String::from).to_vec();
    let t = Tables::new(&records, &methods, &expected);
    let row = Class::ALL.iter().position(|&c| c == Class::Scale).unwrap();
    assert_eq!(t.winners[row][0], "SM2,SM1");
    assert_eq!(t.winners[row][1], "SM2,SM1");
    // At <=5, LB1's mean is (3 * 1.24 + 2 * 0.5) / 5 = 0.944.
    assert_eq!(t.winners[row][2], "LB1");
    assert!(
        t.to_markdown()
            .contains("| Scale | SM2,SM1 | SM2,SM1 | LB1 |")
    );
    // A row with no values has no winner.
    assert_eq!(t.winners[0][0], "-");
}

#[test]
fn the_papers_methods_come_first_with_their_own_winners() {
    let expected = keys(&[1], &[Class::Scale]);
    let mut records = Vec::new();
    for k in 1..=5u8 {
        let pair = format!("0001.scale.{k}");
        records.push(rec("fm", &pair, Some(0.5)));
        records.push(rec("sm1", &pair, Some(2.0)));
        records.push(rec("gmds", &pair, Some(1.0)));
    }
    let row = Class::ALL.iter().position(|&c| c == Class::Scale).unwrap();
    // Given fm first: the paper's methods are still Tables 1-2, their
    // winners Table 3 (gmds, not fm), fm Table 4, all the winners Table 5.
    let methods: Vec<String> = ["fm", "sm1", "gmds"].map(String::from).to_vec();
    let t = Tables::new(&records, &methods, &expected);
    let order: Vec<&str> = t.methods.iter().map(|m| m.method.as_str()).collect();
    assert_eq!(order, ["sm1", "gmds", "fm"]);
    assert_eq!(
        t.paper_winners[row],
        ["gmds", "gmds", "gmds"].map(String::from)
    );
    assert_eq!(t.winners[row], ["fm", "fm", "fm"].map(String::from));
    let md = t.to_markdown();
    let titles: Vec<&str> = md.lines().filter(|l| l.starts_with("Table ")).collect();
    assert_eq!(
        titles,
        [
            "Table 1. sm1: mean geodesic error D per class, strength 1 to <=5.",
            "Table 2. gmds: mean geodesic error D per class, strength 1 to <=5.",
            "Table 3. Winning methods per class among the paper's methods.",
            "Table 4. fm: mean geodesic error D per class, strength 1 to <=5.",
            "Table 5. Winning methods per class among all methods.",
        ]
    );
    let csv = t.to_csv();
    assert!(csv.contains("3,paper-winners,Scale,<=5,\"gmds\""), "{csv}");
    assert!(csv.contains("4,fm,Scale,<=5,0.500000"), "{csv}");
    assert!(csv.contains("5,winners,Scale,<=5,\"fm\""), "{csv}");
    // The paper's methods alone: one winners table, numbered after them.
    let paper: Vec<String> = ["sm1", "gmds"].map(String::from).to_vec();
    let t = Tables::new(&records, &paper, &expected);
    assert!(t.paper_winners.is_empty());
    let md = t.to_markdown();
    assert!(md.contains("Table 3. Winning methods per class.\n"), "{md}");
    assert!(!md.contains("Table 4"), "{md}");
}

#[test]
fn estimated_pairs_are_marked_and_counted() {
    let methods = vec!["a".to_string()];
    let expected = keys(&[1, 2], &[Class::Isometry]);
    let mut records: Vec<Record> = expected
        .iter()
        .map(|k| rec("a", &k.stem(), Some(1.0)))
        .collect();
    if let Some(s) = records[0].score.as_mut() {
        s.evaluation = Some(benchmark::Evaluation::Estimated {
            samples: 512,
            standard_error: 0.1,
            work: 1,
            seconds: 0.0,
        });
    }
    let t = Tables::new(&records, &methods, &expected);
    assert_eq!(t.estimated_pairs(), 1);
    let md = t.to_markdown();
    assert!(md.contains("| Isometry | 1.00~ |"), "{md}");
    assert!(md.contains("a, Isometry: 1 of 10 pairs estimated"), "{md}");
    assert!(
        t.to_csv()
            .contains("1,a,Isometry,1,1.000000,2,2,1,0.010000,,,\n"),
        "{}",
        t.to_csv()
    );
}

#[test]
fn the_footer_names_the_programs_of_the_tabulated_records() {
    let methods = vec!["a".to_string()];
    let expected = keys(&[1], &[Class::Isometry]);
    let made_by = |program: &str| benchmark::sweep::Provenance {
        data: "d".into(),
        measure: "m".into(),
        method: "a".into(),
        program: program.into(),
    };
    let mut records: Vec<Record> = expected
        .iter()
        .map(|k| rec("a", &k.stem(), Some(1.0)))
        .collect();
    records[0].provenance = Some(made_by("benchmark 0.1.0 (x86-64-v3 kernels)"));
    records[1].provenance = Some(made_by("benchmark 0.1.0 (x86-64-v4 kernels)"));
    // Neither a method nor a pair outside the tables counts.
    let mut other = rec("b", &expected[0].stem(), Some(1.0));
    other.provenance = Some(made_by("elsewhere"));
    records.push(other);
    let mut outside = rec("a", "0009.isometry.1", Some(1.0));
    outside.provenance = Some(made_by("outside"));
    records.push(outside);
    let t = Tables::new(&records, &methods, &expected);
    assert_eq!(
        t.programs,
        [
            "benchmark 0.1.0 (x86-64-v3 kernels)",
            "benchmark 0.1.0 (x86-64-v4 kernels)"
        ]
    );
    let md = t.to_markdown();
    assert!(
        md.ends_with(
            "\nRecords made by benchmark 0.1.0 (x86-64-v3 kernels); benchmark 0.1.0 (x86-64-v4 kernels).\n"
        ),
        "{md}"
    );
    assert!(
        t.to_latex()
            .ends_with("% Records made by benchmark 0.1.0 (x86-64-v4 kernels).\n")
    );
}
