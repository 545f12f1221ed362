//! The methods the runner knows: the one place a new matcher crate registers.

use anyhow::{Result, bail};
use mesh_core::Matcher;

/// Names of every registered method, in table order.
pub const NAMES: [&str; 6] = ["sm1", "sm2", "lb1", "lb2", "gmds", "fm"];

/// Diagnostic methods that fail on purpose (an error, a panic), to check that
/// a sweep records a failure and goes on; never part of `--all-methods`.
pub const DIAGNOSTIC: [&str; 2] = ["x-fail", "x-panic"];

/// A method that fails on every pair: with an error, or by panicking.
struct Failing {
    panic: bool,
}

impl Matcher for Failing {
    fn name(&self) -> &str {
        if self.panic { "x-panic" } else { "x-fail" }
    }

    fn density(&self) -> mesh_core::Density {
        mesh_core::Density::Dense
    }

    fn correspond(
        &self,
        _null: &mesh_core::Shape,
        _target: &mesh_core::Shape,
    ) -> std::result::Result<mesh_core::Correspondence, mesh_core::MatchError> {
        if self.panic {
            panic!("x-panic panics on purpose");
        }
        Err(mesh_core::MatchError::InvalidOutput {
            reason: "x-fail fails on purpose".into(),
        })
    }
}

/// The matcher called `name`, with its default parameters.
pub fn matcher(name: &str) -> Result<Box<dyn Matcher>> {
    use lb_matching::{LbMatcher, LbParams};
    use spectral_matching::{SmParams, SpectralMatcher};
    Ok(match name {
        "sm1" => Box::new(SpectralMatcher::sm1(SmParams::default())?),
        "sm2" => Box::new(SpectralMatcher::sm2(SmParams::default())?),
        "lb1" => Box::new(LbMatcher::lb1(LbParams::default())?),
        "lb2" => Box::new(LbMatcher::lb2(LbParams::default())?),
        "gmds" => Box::new(gmds::GmdsMatcher::new(gmds::GmdsParams::default())?),
        "fm" => Box::new(fmap_matching::FmMatcher::new(
            fmap_matching::FmParams::default(),
        )?),
        "x-fail" => Box::new(Failing { panic: false }),
        "x-panic" => Box::new(Failing { panic: true }),
        _ => bail!(
            "unknown method `{name}` (expected one of {}; diagnostic: {})",
            NAMES.join(", "),
            DIAGNOSTIC.join(", ")
        ),
    })
}

/// Arguments of `runner match`.
#[derive(clap::Args)]
pub struct MatchArgs {
    /// The null shape X.
    null: std::path::PathBuf,
    /// The transformed shape Y.
    target: std::path::PathBuf,
    /// The method.
    #[arg(long)]
    method: String,
    /// Write the correspondence here (dense: the labels format, one 1-based
    /// vertex of X per vertex of Y; sparse: lines `y x`); default: standard
    /// output.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

pub fn run(a: &MatchArgs) -> Result<Option<serde_json::Value>> {
    let m = matcher(&a.method)?;
    let x = mesh_core::io::read_mesh(&a.null)?;
    let y = mesh_core::io::read_mesh(&a.target)?;
    let sx = mesh_core::Shape::new(a.null.display().to_string(), x);
    let sy = mesh_core::Shape::new(a.target.display().to_string(), y);
    let start = std::time::Instant::now();
    m.prepare(&sx)?;
    let prepared = start.elapsed().as_secs_f64();
    let c = m.correspond(&sx, &sy)?;
    let total = start.elapsed().as_secs_f64();
    match &a.out {
        Some(path) => benchmark::mapfile::save_correspondence(&c, path)?,
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            benchmark::mapfile::write_correspondence(&c, &mut out)?;
            out.flush()?;
            // The map went to standard output; the timing goes to standard error.
            eprintln!(
                "{}: {:.2} s ({:.2} s preparing the null)",
                m.name(),
                total,
                prepared
            );
            return Ok(None);
        }
    }
    Ok(Some(serde_json::json!({
        "method": m.name(),
        "null": a.null.display().to_string(),
        "target": a.target.display().to_string(),
        "out": a.out.as_ref().map(|p| p.display().to_string()),
        "pairs": c.pairs.len(),
        "seconds": total,
        "prepare_seconds": prepared,
        "diagnostics": c.diagnostics,
    })))
}
