//! SHREC'10 `.labels` files: one 1-based vertex index per line, written as an
//! integer (`16993`) or as a float with a zero fraction (`30639.000000`).

use super::excerpt;
use crate::error::{MeshError, Result};
use std::io::Write;
use std::path::Path;

/// Parse labels text into 0-based indices. With `targets = Some(n)`, every index
/// must be below `n` (the vertex count of the shape the labels point into).
pub fn parse_labels(path: &Path, text: &str, targets: Option<usize>) -> Result<Vec<u32>> {
    let err = |line: usize, reason: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let mut out = Vec::new();
    let mut blank_at: Option<usize> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let t = raw.trim();
        if t.is_empty() {
            blank_at.get_or_insert(line);
            continue;
        }
        if let Some(b) = blank_at {
            return Err(err(b, "blank line inside the label list".into()));
        }
        let v: f64 = t.parse().map_err(|_| {
            err(
                line,
                format!("expected a vertex index, found `{t}`", t = excerpt(t)),
            )
        })?;
        if !v.is_finite() || v.fract() != 0.0 {
            return Err(err(
                line,
                format!("`{t}` is not a whole number", t = excerpt(t)),
            ));
        }
        if v < 1.0 {
            return Err(err(
                line,
                format!("index {t} is below 1 (labels are 1-based)", t = excerpt(t)),
            ));
        }
        if v > u32::MAX as f64 {
            return Err(err(line, format!("index {t} is too large", t = excerpt(t))));
        }
        let z = v as u64 - 1;
        if let Some(n) = targets
            && z >= n as u64
        {
            return Err(err(
                line,
                format!(
                    "index {t} out of range: the target shape has {n} vertices",
                    t = excerpt(t)
                ),
            ));
        }
        out.push(z as u32);
    }
    if out.is_empty() {
        return Err(err(0, "no labels in the file".into()));
    }
    Ok(out)
}

/// Write 0-based indices as 1-based integer labels, one per line.
pub fn write_labels(labels: &[u32], out: &mut impl Write) -> std::io::Result<()> {
    for &l in labels {
        writeln!(out, "{}", l as u64 + 1)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_and_floats() {
        let l = parse_labels(Path::new("a"), "3\n30639.000000\n1\n", Some(40000)).unwrap();
        assert_eq!(l, vec![2, 30638, 0]);
    }

    #[test]
    fn rejects_bad_values_with_line_numbers() {
        for (text, line) in [
            ("1\n0\n", 2),
            ("1\n2.5\n", 2),
            ("x\n", 1),
            ("1\n\n2\n", 2),
            ("1\n9\n", 2),
        ] {
            match parse_labels(Path::new("a"), text, Some(5)) {
                Err(MeshError::Parse { line: l, .. }) => assert_eq!(l, line, "{text:?}"),
                other => panic!("{text:?}: {other:?}"),
            }
        }
        assert!(parse_labels(Path::new("a"), "", None).is_err());
    }

    #[test]
    fn round_trip() {
        let l = vec![0u32, 17, 4];
        let mut buf = Vec::new();
        write_labels(&l, &mut buf).unwrap();
        let back =
            parse_labels(Path::new("a"), std::str::from_utf8(&buf).unwrap(), Some(18)).unwrap();
        assert_eq!(back, l);
    }
}
