//! `runner generate`, `runner dataset-info`, `runner render` and the embedded
//! default dataset.

use anyhow::{Context, Result, bail};
use creatures::{Creature, CreatureParams, Version};
use dataset::{Dataset, NullShape, Transformed, generate, layout::symmetry_of, write_shape};
use mesh_core::{TriMesh, io};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `runner generate`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["null", "creature", "default", "zoo"])))]
pub struct GenerateArgs {
    /// The null shape (OFF, OBJ or PLY): a manifold of one component.
    #[arg(long)]
    null: Option<PathBuf>,
    /// A procedural creature as the null, with its five poses as the isometry
    /// class: biped, quadruped or longneck.
    #[arg(long)]
    creature: Option<Creature>,
    /// The embedded default dataset: the three creatures as shapes 0001-0003.
    #[arg(long)]
    default: bool,
    /// The validation zoo: creatures of seeded body plans (`--zoo-size` of
    /// them, shapes 0001, 0002, ...), each with five seeded poses as its
    /// isometry class; the methods are not tuned on it.
    #[arg(long)]
    zoo: bool,
    /// How many creatures the zoo holds.
    #[arg(long, default_value_t = creatures::zoo::ZOO_SIZE, requires = "zoo")]
    zoo_size: usize,
    /// Target vertex count of a creature (the nearest its subdivision
    /// reaches) [default: 3000, with --zoo 5000].
    #[arg(long)]
    vertices: Option<usize>,
    /// The shape id, `NNNN` in the file names (not with --default or --zoo).
    #[arg(long, required_unless_present_any = ["default", "zoo"])]
    id: Option<u16>,
    /// Five poses sharing the null's vertex order, for the isometry class
    /// (strengths 1..5); without them, synthetic bends of the null.
    #[arg(long, value_delimiter = ',')]
    poses: Vec<PathBuf>,
    /// The output directory.
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random choice.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Version of the creatures (1: the first biped, nearly symmetric front
    /// to back; 2: the biped with a front).
    #[arg(long, default_value_t = Version::default())]
    dataset_version: Version,
    /// Accept a null without mirror symmetry: its symmetry map is then the
    /// identity (the error measure then uses the ground truth alone).
    #[arg(long)]
    asymmetric: bool,
}

/// Target vertex count of the zoo's creatures (each gets the nearest its
/// subdivision reaches: 2,594 to 9,858 with the default seed).
pub const ZOO_VERTICES: usize = 5000;
/// `--vertices`, or its default: the zoo's or the creatures'.
fn target_vertices(vertices: Option<usize>, zoo: bool) -> usize {
    vertices.unwrap_or(if zoo { ZOO_VERTICES } else { DEFAULT_VERTICES })
}

/// Vertex count of the default dataset's creatures (the nearest the
/// subdivision reaches: biped 4,322 (3,554 in version 1), quadruped 3,842,
/// longneck 4,578).
pub const DEFAULT_VERTICES: usize = 3000;
/// Seed of the default dataset.
pub const DEFAULT_SEED: u64 = 2010;

/// One null with its poses, generated and written; a JSON report.
fn generate_shape(
    name: &str,
    mesh: TriMesh,
    poses: Option<Vec<TriMesh>>,
    id: u16,
    out: &Path,
    seed: u64,
    asymmetric: bool,
) -> Result<serde_json::Value> {
    let start = Instant::now();
    let sym = match symmetry_of(&mesh) {
        Ok(s) => s,
        Err(_) if asymmetric => (0..mesh.n_vertices() as u32).collect(),
        Err(reason) => bail!(
            "{name}: the null is not mirror-symmetric ({reason}); pass --asymmetric to use \
             the identity as its symmetry map"
        ),
    };
    let null_shape = NullShape::new(name, mesh)?;
    let shapes =
        generate(&null_shape, id, poses.as_deref(), seed).with_context(|| name.to_string())?;
    write_shape(out, id, &null_shape.mesh, &sym, &shapes)?;
    Ok(serde_json::json!({
        "null": name,
        "id": format!("{id:04}"),
        "out": out.display().to_string(),
        "null_vertices": null_shape.n_vertices(),
        "shapes": shapes.len(),
        "seed": seed,
        "symmetry": if sym.iter().enumerate().all(|(i, &s)| s == i as u32) { "identity" } else { "mirror" },
        "vertices": shapes.iter().map(|s| (s.key.stem(), s.mesh.n_vertices())).collect::<std::collections::BTreeMap<_, _>>(),
        "isometry": isometry_report(&null_shape, &shapes),
        "seconds": start.elapsed().as_secs_f64(),
    }))
}

/// How isometric the isometry class is, per strength: statistics of the
/// relative change of edge length.
fn isometry_report(null: &NullShape, shapes: &[Transformed]) -> Vec<serde_json::Value> {
    shapes
        .iter()
        .filter(|t| t.key.class == dataset::Class::Isometry)
        .map(|t| {
            let mut on_null = vec![[0.0; 3]; t.mesh.n_vertices()];
            for (y, &x) in t.labels.iter().enumerate() {
                on_null[x as usize] = t.mesh.positions()[y];
            }
            let c = dataset::deform::edge_length_change(null, &on_null);
            serde_json::json!({
                "strength": t.key.strength,
                "mean_edge_change": c.mean,
                "median_edge_change": c.median,
                "p90_edge_change": c.p90,
                "max_edge_change": c.max,
            })
        })
        .collect()
}

/// A creature, generated as shape `id` into `out`.
fn generate_creature(
    c: Creature,
    params: &CreatureParams,
    id: u16,
    out: &Path,
) -> Result<serde_json::Value> {
    let built = creatures::build(c, params)?;
    let seed = params.seed;
    let mut report = generate_shape(
        c.name(),
        built.null,
        Some(built.poses),
        id,
        out,
        seed,
        false,
    )?;
    report["poses"] = serde_json::json!(built.pose_names);
    report["creatures_version"] = serde_json::json!(params.version.number());
    Ok(report)
}

/// The zoo's first `size` members as shapes 1, 2, ... into `out`.
fn write_zoo(params: &CreatureParams, size: usize, out: &Path) -> Result<Vec<serde_json::Value>> {
    (0..size)
        .map(|i| {
            let built = creatures::zoo::build(i, params)?;
            let plan = creatures::zoo::Plan::new(params.seed, i);
            let id = u16::try_from(i + 1).context("--zoo-size: at most 9999 shapes")?;
            let mut report = generate_shape(
                &built.name,
                built.null,
                Some(built.poses),
                id,
                out,
                params.seed,
                false,
            )?;
            report["plan"] = serde_json::json!(format!("{plan:?}"));
            Ok(report)
        })
        .collect()
}

/// Write the default dataset (the three creatures as shapes 1, 2, 3) into `out`.
pub fn write_default(params: &CreatureParams, out: &Path) -> Result<Vec<serde_json::Value>> {
    Creature::ALL
        .iter()
        .enumerate()
        .map(|(i, &c)| generate_creature(c, params, i as u16 + 1, out))
        .collect()
}

pub fn run(a: &GenerateArgs) -> Result<serde_json::Value> {
    let params = CreatureParams {
        vertices: target_vertices(a.vertices, a.zoo),
        seed: a.seed,
        version: a.dataset_version,
    };
    if a.zoo {
        if !(1..=9999).contains(&a.zoo_size) {
            bail!("--zoo-size: {} creatures; give 1 to 9999", a.zoo_size);
        }
        let start = Instant::now();
        let shapes = write_zoo(&params, a.zoo_size, &a.out)?;
        return Ok(serde_json::json!({
            "out": a.out.display().to_string(),
            "zoo": shapes,
            "seconds": start.elapsed().as_secs_f64(),
        }));
    }
    if a.default {
        let start = Instant::now();
        let shapes = write_default(&params, &a.out)?;
        return Ok(serde_json::json!({
            "out": a.out.display().to_string(),
            "shapes": shapes,
            "seconds": start.elapsed().as_secs_f64(),
        }));
    }
    let Some(id) = a.id else {
        bail!("--id is needed");
    };
    if let Some(c) = a.creature {
        return generate_creature(c, &params, id, &a.out);
    }
    let Some(null) = &a.null else {
        bail!("one of --null, --creature or --default is needed");
    };
    let mesh = io::read_mesh(null)?;
    let poses = if a.poses.is_empty() {
        None
    } else {
        if a.poses.len() != 5 {
            bail!("--poses: {} files given, 5 are needed", a.poses.len());
        }
        let mut p = Vec::new();
        for f in &a.poses {
            let m = io::read_mesh(f)?;
            if m.n_vertices() != mesh.n_vertices() {
                bail!(
                    "{}: {} vertices, but the null has {}: poses must share the null's vertices",
                    f.display(),
                    m.n_vertices(),
                    mesh.n_vertices()
                );
            }
            p.push(m);
        }
        Some(p)
    };
    generate_shape(
        &null.display().to_string(),
        mesh,
        poses,
        id,
        &a.out,
        a.seed,
        a.asymmetric,
    )
}

/// The cache directory of the default dataset: `--cache`, else
/// `$SHREC10_CACHE`, else `$XDG_CACHE_HOME/shrec10-rs`, else
/// `$HOME/.cache/shrec10-rs`, else `.shrec10-cache` in the working directory.
pub fn cache_root(cache: Option<&Path>) -> PathBuf {
    if let Some(c) = cache {
        return c.to_path_buf();
    }
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    env("SHREC10_CACHE")
        .or_else(|| env("XDG_CACHE_HOME").map(|d| d.join("shrec10-rs")))
        .or_else(|| env("HOME").map(|d| d.join(".cache/shrec10-rs")))
        .unwrap_or_else(|| PathBuf::from(".shrec10-cache"))
}

/// Marker written last into a finished default dataset.
const COMPLETE: &str = "COMPLETE";

/// The default dataset in the cache, generated on first use (into a temporary
/// directory renamed into place when complete, so an interrupted generation
/// is never mistaken for a dataset). Returns its directory and whether it was
/// generated now.
pub fn ensure_default(cache: Option<&Path>, params: &CreatureParams) -> Result<(PathBuf, bool)> {
    let root = cache_root(cache);
    let dir = root.join(format!(
        "default-v{}-d{}-n{}-s{}",
        env!("CARGO_PKG_VERSION"),
        params.version.number(),
        params.vertices,
        params.seed
    ));
    if dir.join(COMPLETE).is_file() {
        return Ok((dir, false));
    }
    std::fs::create_dir_all(&root).with_context(|| root.display().to_string())?;
    let tmp = root.join(format!(
        ".tmp-{}-{}",
        std::process::id(),
        dir.file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default()
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    let reports = write_default(params, &tmp)?;
    io::write_output(&tmp.join(COMPLETE), |w| {
        use std::io::Write;
        writeln!(
            w,
            "{}",
            serde_json::to_string_pretty(&reports).unwrap_or_default()
        )
    })?;
    // Another process (a shard of the same sweep) may have finished first:
    // its complete copy is kept, being read perhaps, and this one dropped.
    let finished_elsewhere = |tmp: &Path| {
        let done = dir.join(COMPLETE).is_file();
        if done {
            let _ = std::fs::remove_dir_all(tmp);
        }
        done
    };
    if finished_elsewhere(&tmp) {
        return Ok((dir, false));
    }
    if dir.exists() && !dir.join(COMPLETE).is_file() {
        // A stale, incomplete copy.
        std::fs::remove_dir_all(&dir).with_context(|| dir.display().to_string())?;
    }
    if let Err(e) = std::fs::rename(&tmp, &dir) {
        if finished_elsewhere(&tmp) {
            return Ok((dir, false));
        }
        return Err(e).with_context(|| dir.display().to_string());
    }
    Ok((dir, true))
}

/// `runner jitter`: the dataset `data` (or the default one) copied into
/// `out` with every vertex moved by `scale` mean edge lengths at most.
pub fn jitter(data: Option<&Path>, out: &Path, scale: f64, seed: u64) -> Result<serde_json::Value> {
    let from = match data {
        Some(d) => d.to_path_buf(),
        None => {
            let params = CreatureParams {
                vertices: DEFAULT_VERTICES,
                seed: DEFAULT_SEED,
                version: Version::default(),
            };
            ensure_default(None, &params)?.0
        }
    };
    let started = Instant::now();
    let copied = dataset::jitter::copy_jittered(&from, out, scale, seed)?;
    Ok(serde_json::json!({
        "from": from.display().to_string(),
        "out": out.display().to_string(),
        "scale": scale,
        "seed": seed,
        "meshes": copied.meshes,
        "others": copied.others,
        "seconds": started.elapsed().as_secs_f64(),
    }))
}

pub fn dataset_info(dir: &PathBuf) -> Result<serde_json::Value> {
    let d = Dataset::open(dir)?;
    Ok(serde_json::json!({
        "dir": dir.display().to_string(),
        "nulls": d.nulls().iter().map(|(id, n)| serde_json::json!({
            "id": format!("{id:04}"),
            "vertices": n.n_vertices,
            "sym": n.sym.is_some(),
        })).collect::<Vec<_>>(),
        "pairs": d.pairs().iter().map(|p| p.key.stem()).collect::<Vec<_>>(),
        "problems": d.problems().iter().map(|p| format!("{}: {}", p.file.display(), p.reason)).collect::<Vec<_>>(),
    }))
}

/// Arguments of `runner render`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["files", "creature", "zoo"])))]
pub struct RenderArgs {
    /// Meshes to draw side by side.
    files: Vec<PathBuf>,
    /// Draw a creature and its five poses instead.
    #[arg(long)]
    creature: Option<Creature>,
    /// Draw member N of the validation zoo (1, 2, ...; `runner generate
    /// --zoo`'s shape N) and its five poses instead.
    #[arg(long, value_name = "N")]
    zoo: Option<usize>,
    /// Seed of the creature's or the zoo member's variations (as `runner
    /// generate --seed`).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// Target vertex count of the creature [default: 3000, with --zoo 5000].
    #[arg(long)]
    vertices: Option<usize>,
    /// Version of the creature.
    #[arg(long, default_value_t = Version::default())]
    dataset_version: Version,
    /// Image height in pixels.
    #[arg(long, default_value_t = 240)]
    height: usize,
    /// The PNG to write.
    #[arg(long)]
    out: PathBuf,
}

pub fn render(a: &RenderArgs) -> Result<serde_json::Value> {
    io::Output::resolve(&a.out)?;
    let params = CreatureParams {
        vertices: target_vertices(a.vertices, a.zoo.is_some()),
        seed: a.seed,
        version: a.dataset_version,
    };
    let built = match (a.creature, a.zoo) {
        (Some(c), _) => Some(creatures::build(c, &params)?),
        (None, Some(0)) => bail!("--zoo: members are numbered from 1"),
        (None, Some(n)) => Some(creatures::zoo::build(n - 1, &params)?),
        (None, None) => None,
    };
    let meshes: Vec<TriMesh> = match built {
        Some(b) => std::iter::once(b.null).chain(b.poses).collect(),
        None => a
            .files
            .iter()
            .map(io::read_mesh)
            .collect::<mesh_core::Result<_>>()?,
    };
    let Some(first) = meshes.first() else {
        anyhow::bail!("nothing to draw: give mesh files or --creature");
    };
    let view = report::render::View::of_null(first, None);
    let tan = [0.8, 0.68, 0.56];
    let panels: Vec<report::render::Panel<'_>> = meshes
        .iter()
        .map(|m| report::render::Panel {
            mesh: m,
            colours: vec![tan; m.n_vertices()],
            balls: vec![],
            ball_radius: 0.0,
        })
        .collect();
    report::render::render_row(&panels, &view, a.height.clamp(32, 4096)).save(&a.out)?;
    Ok(serde_json::json!({"out": a.out.display().to_string(), "meshes": meshes.len()}))
}
