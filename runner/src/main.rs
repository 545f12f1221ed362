//! `runner`: the command-line front end of the SHREC'10 toolkit.
//!
//! Subcommands so far: `mesh-info` (counts, topology and geometry of a mesh file,
//! as JSON), `spectrum` (the smallest Laplacian eigenvalues of a mesh),
//! `geodesic` (distance fields from source vertices), `generate` (a SHREC'10
//! style dataset from a null shape, a creature or the default set),
//! `dataset-info` (what a dataset directory holds), `default-dataset`,
//! `render`, `render-map` (the pictures of one map), `report` (the HTML
//! report of a sweep), `evaluate` (the error measure of one correspondence file) and
//! `match` (one method on one pair), `score` (a directory of maps computed
//! elsewhere, as a sweep's records), `tables` (Tables 1-6 from stored records);
//! without a subcommand, the sweep ([`sweep`]). Errors print one line to
//! stderr and exit with code 2.

mod console;
mod evaluate;
mod generate;
mod methods;
mod methods_file;
mod report;
mod score;
mod sweep;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mesh_core::spectral::laplacian::{LaplacianKind, laplacian};
use mesh_core::spectral::spectrum::{SpectrumParams, eigenbasis};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "runner",
    version,
    about = "SHREC'10 robust correspondence benchmark toolkit"
)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Without a subcommand: the sweep of every selected pair and method,
    /// ending with Tables 1-6.
    #[command(flatten)]
    sweep: sweep::SweepArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Print counts, topology and geometry of a mesh (OFF, OBJ or PLY) as JSON.
    MeshInfo {
        /// The mesh file.
        file: PathBuf,
    },
    /// Print the k smallest eigenvalues of a Laplacian of a mesh.
    Spectrum {
        /// The mesh file.
        file: PathBuf,
        /// Number of eigenpairs.
        #[arg(long, default_value_t = 20)]
        k: usize,
        /// cotan, graph, graph-normalized or combinatorial.
        #[arg(long, default_value = "cotan")]
        laplacian: LaplacianKind,
    },
    /// Geodesic distances from source vertices: one line per vertex, one column
    /// per source.
    Geodesic {
        /// The mesh file.
        file: PathBuf,
        /// Source vertices (0-based), comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        source: Vec<u32>,
        /// fmm, heat or dijkstra.
        #[arg(long, default_value = "fmm")]
        method: geodesics::Method,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Generate the 45 transformed shapes of a null shape, with their labels and
    /// the null's symmetry map, in the SHREC'10 layout.
    Generate(generate::GenerateArgs),
    /// Copy a dataset with every vertex moved by a seeded random amount of
    /// `--scale` mean edge lengths (labels and symmetry maps as they are):
    /// the stability check of `scripts/stability.sh`.
    Jitter {
        /// The dataset directory (without it, the embedded default dataset).
        #[arg(long)]
        data: Option<PathBuf>,
        /// Where the copy goes.
        #[arg(long)]
        out: PathBuf,
        /// Each coordinate moves by a uniform amount up to this many mean
        /// edge lengths of its mesh.
        #[arg(long, default_value_t = 1e-9)]
        scale: f64,
        /// Seed of the displacements (each file's own stream follows from it
        /// and the file's name).
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// List the pairs of a dataset directory and every file that cannot be used,
    /// as JSON.
    DatasetInfo {
        /// The directory.
        dir: PathBuf,
    },
    /// Make sure the embedded default dataset (three procedural creatures x 45
    /// transformations) is in the cache, generating it on first use; print
    /// where it is.
    DefaultDataset {
        /// Cache directory (default: $SHREC10_CACHE, $XDG_CACHE_HOME/shrec10-rs
        /// or ~/.cache/shrec10-rs).
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Version of the creatures (1: the first biped, nearly symmetric
        /// front to back; 2: the biped with a front).
        #[arg(long, default_value_t = creatures::Version::default())]
        dataset_version: creatures::Version,
    },
    /// Draw meshes (or a creature and its poses) side by side into a PNG.
    Render(generate::RenderArgs),
    /// Draw one map: the null coloured by position, the target coloured
    /// through the map and (with `--labels`) by each point's error, into a PNG.
    RenderMap(report::RenderMapArgs),
    /// The report of a sweep: Tables 1-6, error curves and a picture of
    /// every map, in one offline HTML page.
    Report(report::ReportArgs),
    /// Score a correspondence file against a pair's ground truth (the paper's
    /// error measure); print the JSON record.
    Evaluate(evaluate::EvaluateArgs),
    /// Match a transformed shape to its null with one method; write the
    /// correspondence (the format `runner evaluate` reads).
    Match(methods::MatchArgs),
    /// Score a directory of maps computed elsewhere (`PAIR.map`) against a
    /// dataset: the same records and Tables 1-6 as a sweep.
    Score(score::ScoreArgs),
    /// Rebuild Tables 1-6 from the records of a sweep (and write them, in
    /// D); print them in the reading `--measure`.
    Tables {
        /// The sweep's output directory; several (shards of one sweep, or
        /// parts run apart) are merged into `--out`.
        #[arg(long, default_value = "results", num_args = 1..)]
        results: Vec<PathBuf>,
        /// Where the merged records, maps and tables go (needed with more
        /// than one `--results`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The reading printed: d (the paper's, the default), d_sqrt_area,
        /// d_diameter or auc (area under the cumulative curve up to 0.25).
        #[arg(long, default_value = "d")]
        measure: benchmark::tables::Measure,
    },
}

fn geodesic(
    file: &PathBuf,
    sources: &[u32],
    method: geodesics::Method,
    out: Option<&PathBuf>,
) -> Result<()> {
    use std::io::Write;
    let out =
        mesh_core::io::Output::resolve(out.map_or(std::path::Path::new("-"), |p| p.as_path()))?;
    let mesh = mesh_core::io::read_mesh(file)?;
    let n = mesh.n_vertices();
    if let Some(&bad) = sources.iter().find(|&&s| s as usize >= n) {
        anyhow::bail!(
            "{}: source vertex {bad} out of range ({n} vertices)",
            file.display()
        );
    }
    let topo = mesh.topology();
    let engine =
        geodesics::Engine::new(method, &mesh, &topo).with_context(|| file.display().to_string())?;
    let columns = std::sync::Mutex::new(vec![Vec::new(); sources.len()]);
    engine
        .rows(sources, |i, row| {
            if let Ok(mut c) = columns.lock() {
                c[i] = row.to_vec();
            }
        })
        .with_context(|| file.display().to_string())?;
    let columns = columns
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
    let write = |w: &mut dyn Write| -> std::io::Result<()> {
        let mut line = Vec::with_capacity(16 * columns.len() + 1);
        for v in 0..n {
            line.clear();
            for (j, c) in columns.iter().enumerate() {
                if j > 0 {
                    line.push(b' ');
                }
                push_six_decimals(&mut line, c[v]);
            }
            line.push(b'\n');
            w.write_all(&line)?;
        }
        w.flush()
    };
    out.write(|w| write(w))?;
    Ok(())
}

/// `value` with six decimals, as `{:.6}` writes it: the fraction from the
/// value scaled by 1e6 and rounded, so the last digit may differ from
/// `{:.6}`'s exact decimal rounding where the two readings tie. Integer
/// formatting is several times faster than the float formatter, and a
/// geodesic file holds a million numbers.
fn push_six_decimals(out: &mut Vec<u8>, value: f64) {
    use std::io::Write;
    if !value.is_finite() || value.abs() >= 1e12 {
        let _ = write!(out, "{value:.6}");
        return;
    }
    let scaled = (value.abs() * 1e6).round() as u64;
    if value.is_sign_negative() {
        out.push(b'-');
    }
    let _ = write!(out, "{}.{:06}", scaled / 1_000_000, scaled % 1_000_000);
}

fn mesh_info(file: &PathBuf) -> Result<serde_json::Value> {
    let mesh = mesh_core::io::read_mesh(file)?;
    let topo = mesh.topology();
    let man = topo.manifold();
    Ok(serde_json::json!({
        "file": file.display().to_string(),
        "vertices": mesh.n_vertices(),
        "faces": mesh.n_faces(),
        "edges": topo.n_edges(),
        "components": topo.n_components(),
        "isolated_vertices": topo.n_isolated_vertices(),
        "boundary_loops": topo.boundary_loops().len(),
        "euler_characteristic": topo.euler_characteristic(),
        "genus": topo.genus(),
        "manifold": man.is_manifold(),
        "oriented": man.is_oriented_manifold(),
        "non_manifold_edges": man.non_manifold_edges.len(),
        "non_manifold_vertices": man.non_manifold_vertices.len(),
        "area": mesh.area(),
        "mean_edge_length": mesh.mean_edge_length(),
        "degenerate_faces": mesh.degenerate_faces().len(),
        "triangle_quality": triangle_quality(&mesh),
    }))
}

/// The distribution of the faces' smallest angles.
fn triangle_quality(mesh: &mesh_core::TriMesh) -> serde_json::Value {
    let mut a = mesh.min_angles();
    a.sort_by(f64::total_cmp);
    let n = a.len().max(1) as f64;
    let above = |d: f64| a.iter().filter(|&&x| x > d).count() as f64 / n;
    let at = |q: f64| {
        a.get(((q * n) as usize).min(a.len().saturating_sub(1)))
            .copied()
    };
    serde_json::json!({
        "min_angle_degrees": a.first(),
        "min_angle_p1": at(0.01),
        "min_angle_median": at(0.5),
        "fraction_above_20_degrees": above(20.0),
        "fraction_above_30_degrees": above(30.0),
        "faces_below_5_degrees": a.iter().filter(|&&x| x < 5.0).count(),
    })
}

fn spectrum(file: &PathBuf, k: usize, kind: LaplacianKind) -> Result<serde_json::Value> {
    let mesh = mesh_core::io::read_mesh(file)?;
    let start = Instant::now();
    let topo = mesh.topology();
    let op = laplacian(&mesh, &topo, kind).with_context(|| file.display().to_string())?;
    let basis =
        eigenbasis(&op, &SpectrumParams::new(k)).with_context(|| file.display().to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(serde_json::json!({
        "file": file.display().to_string(),
        "laplacian": kind.name(),
        "k": k,
        "eigenvalues": basis.values,
        "max_residual": basis.max_residual,
        "orthogonality_error": basis.orthogonality_error,
        "solver": format!("{:?}", basis.solver),
        "seconds": seconds,
    }))
}

/// An error and its causes on one line, each cause only once: a message that
/// already quotes its source (as I/O errors naming their file do) is not
/// followed by it again.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// The exit code of a failed command, its message printed (a closed
/// standard output is not a failure worth a message).
fn failure(e: &anyhow::Error) -> ExitCode {
    if console::is_closed_stdout(e) {
        return ExitCode::from(console::CLOSED_STDOUT_EXIT);
    }
    console::note!("error: {}", one_line(e));
    ExitCode::from(2)
}

/// The command line, or the exit code of a run that ends here: help and
/// version printed (their write errors handled as every output's), a usage
/// error printed as clap formats it.
fn parse_command_line() -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
        Ok(cli) => Ok(cli),
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            let text = e.render().to_string();
            let printed = console::print_line(text.trim_end()).map_err(anyhow::Error::from);
            Err(printed.map_or_else(|e| failure(&e), |()| ExitCode::SUCCESS))
        }
        Err(e) => {
            let _ = e.print();
            Err(ExitCode::from(2))
        }
    }
}

fn main() -> ExitCode {
    let cli = match parse_command_line() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let Some(command) = &cli.command else {
        return match sweep::run(&cli.sweep) {
            Ok(code) => ExitCode::from(code),
            Err(e) => failure(&e),
        };
    };
    let out = match command {
        Command::MeshInfo { file } => mesh_info(file).map(Some),
        Command::Spectrum { file, k, laplacian } => spectrum(file, *k, *laplacian).map(Some),
        Command::Geodesic {
            file,
            source,
            method,
            out,
        } => geodesic(file, source, *method, out.as_ref()).map(|()| None),
        Command::Generate(args) => generate::run(args).map(Some),
        Command::Jitter {
            data,
            out,
            scale,
            seed,
        } => generate::jitter(data.as_deref(), out, *scale, *seed).map(Some),
        Command::DatasetInfo { dir } => generate::dataset_info(dir).map(Some),
        Command::DefaultDataset {
            cache,
            dataset_version,
        } => generate::ensure_default(
            cache.as_deref(),
            &creatures::CreatureParams {
                vertices: generate::DEFAULT_VERTICES,
                seed: generate::DEFAULT_SEED,
                version: *dataset_version,
            },
        )
        .map(|(dir, made)| {
            Some(serde_json::json!({"dir": dir.display().to_string(), "generated": made}))
        }),
        Command::Render(args) => generate::render(args).map(Some),
        Command::RenderMap(args) => report::render_map(args).map(Some),
        Command::Report(args) => report::report(args).map(Some),
        Command::Evaluate(args) => evaluate::run(args).map(Some),
        Command::Match(args) => methods::run(args),
        Command::Score(args) => score::score(args).map(|()| None),
        Command::Tables {
            results,
            out,
            measure,
        } => sweep::tables(results, out.as_deref(), *measure).map(|()| None),
    };
    let printed = out.and_then(|v| match v {
        Some(v) => Ok(console::print_line(
            &serde_json::to_string_pretty(&v).unwrap_or_default(),
        )?),
        None => Ok(()),
    });
    match printed {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => failure(&e),
    }
}

#[cfg(test)]
mod tests {
    use super::push_six_decimals;

    #[test]
    fn six_decimals_are_written_as_the_float_formatter_writes_them() {
        let mut values = vec![0.0, -0.0, 1.0, 0.5, 2.000_000_5, 123.456_789_4, -7.25];
        values.extend([f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 3e15]);
        // Geodesic distances of every size (a fixed generator: reproducible).
        let mut z: u64 = 2010;
        for _ in 0..100_000 {
            z = z.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            values.push(u * 10f64.powi((z % 7) as i32 - 2));
        }
        let mut differ = 0;
        for v in values {
            let mut ours = Vec::new();
            push_six_decimals(&mut ours, v);
            let ours = String::from_utf8(ours).unwrap();
            let theirs = format!("{v:.6}");
            if ours != theirs {
                // Only a tie of the two roundings may differ, by one in
                // the last digit.
                let (a, b): (f64, f64) = (ours.parse().unwrap(), theirs.parse().unwrap());
                assert!((a - b).abs() <= 1.5e-6, "{v}: {ours} against {theirs}");
                differ += 1;
            }
        }
        assert!(differ <= 10, "{differ} values written differently");
    }
}
