//! PLY, ASCII and binary (both byte orders), through `ply-rs-bw`.
//!
//! Reads the `vertex` element's `x`, `y`, `z` (any numeric type) and the `face`
//! element's `vertex_indices` (or `vertex_index`) list; polygons are
//! fan-triangulated and other elements and properties ignored.

use super::excerpt;
use crate::error::{MeshError, Result};
use crate::geometry::Vec3;
use crate::mesh::TriMesh;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Ply, Property, PropertyDef, PropertyType,
    ScalarType,
};
use std::io::Write;
use std::path::Path;

/// Which PLY encoding [`write_ply`] produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Human-readable text.
    Ascii,
    /// Little-endian binary.
    BinaryLittleEndian,
    /// Big-endian binary.
    BinaryBigEndian,
}

/// A library's message folded onto one line, without the parser state it
/// may append (` Error: ParseError { ... }`).
/// The parser's error as one sentence: its own line number and the
/// grammar's debug dump left out, an early end of the data said as such.
fn one_line(e: impl std::fmt::Display) -> String {
    let text = e.to_string();
    if text.contains("Unexpected end of file") || text.contains("failed to fill whole buffer") {
        return "the file ends inside it: truncated file or wrong counts".into();
    }
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let text = text.split(" Error: ParseError").next().unwrap_or(&text);
    let text = match text.strip_prefix("Line ") {
        Some(rest) => rest.split_once(": ").map_or(rest, |(_, r)| r),
        None => text,
    };
    excerpt(text)
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v as f64,
        Property::UChar(v) => v as f64,
        Property::Short(v) => v as f64,
        Property::UShort(v) => v as f64,
        Property::Int(v) => v as f64,
        Property::UInt(v) => v as f64,
        Property::Float(v) => v as f64,
        Property::Double(v) => v,
        _ => return None,
    })
}

fn index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

/// The scalar type names a PLY header may use.
const PLY_TYPES: [&str; 16] = [
    "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8", "int16",
    "uint16", "int32", "uint32", "float32", "float64",
];

/// The header's `property` lines checked before the library parses them,
/// so that a bad one is named in a sentence (the library's message is a
/// parser's internal state).
fn check_properties(bytes: &[u8]) -> std::result::Result<(), (usize, String)> {
    let known = |t: &str| PLY_TYPES.contains(&t);
    let expected = || PLY_TYPES.join(", ");
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate().take(10_000) {
        let line = String::from_utf8_lossy(raw);
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.as_slice() {
            ["end_header", ..] => return Ok(()),
            ["property", "list", count, item, _name, ..] => {
                for t in [count, item] {
                    if !known(t) {
                        return Err((
                            i + 1,
                            format!(
                                "unknown property type `{t}` (expected one of {})",
                                expected(),
                                t = excerpt(t)
                            ),
                        ));
                    }
                }
            }
            ["property", "list", ..] => {
                return Err((
                    i + 1,
                    "a list property needs `list COUNT_TYPE ITEM_TYPE NAME`".into(),
                ));
            }
            ["property", t, _name, ..] if !known(t) => {
                return Err((
                    i + 1,
                    format!(
                        "unknown property type `{t}` (expected one of {})",
                        expected(),
                        t = excerpt(t)
                    ),
                ));
            }
            ["property", ..] if tokens.len() < 3 => {
                return Err((i + 1, "a property needs a type and a name".into()));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Parse PLY bytes; `path` names the file in error messages.
pub fn parse_ply(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let err = |line: usize, reason: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    };
    // A text editor's byte order mark is not part of the magic number.
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    check_properties(bytes).map_err(|(line, reason)| err(line, format!("PLY header: {reason}")))?;
    let parser = Parser::<DefaultElement>::new();
    let mut reader = Reader::new(std::io::BufReader::new(bytes));
    let header = parser
        .read_header(&mut reader)
        .map_err(|e| err(reader.line(), format!("PLY header: {}", one_line(e))))?;
    // Refuse counts the file cannot hold before the parser allocates for them:
    // every element takes at least one byte.
    let declared: usize = header.elements.values().map(|e| e.count).sum();
    if declared > bytes.len() {
        return Err(err(
            reader.line(),
            format!(
                "the header declares {declared} elements, more than the {} bytes of the file can \
                 hold: truncated file or wrong counts",
                bytes.len()
            ),
        ));
    }
    let mut vertices: Vec<DefaultElement> = Vec::new();
    let mut faces: Vec<DefaultElement> = Vec::new();
    for (name, element) in &header.elements {
        let payload = parser
            .read_payload_for_element(&mut reader, element, &header)
            .map_err(|e| {
                err(
                    reader.line(),
                    format!("PLY element `{name}`: {}", one_line(e)),
                )
            })?;
        match name.as_str() {
            "vertex" => vertices = payload,
            "face" => faces = payload,
            _ => {}
        }
    }
    let mut positions: Vec<Vec3> = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let mut p = [0.0; 3];
        for (k, key) in ["x", "y", "z"].iter().enumerate() {
            p[k] = v
                .get(*key)
                .and_then(scalar)
                .ok_or_else(|| err(0, format!("vertex {i} has no numeric `{key}` property")))?;
        }
        positions.push(p);
    }
    let n = positions.len();
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(faces.len());
    for (i, f) in faces.iter().enumerate() {
        let list = f
            .get("vertex_indices")
            .or_else(|| f.get("vertex_index"))
            .and_then(index_list)
            .ok_or_else(|| err(0, format!("face {i} has no integer `vertex_indices` list")))?;
        if list.len() < 3 {
            return Err(err(
                0,
                format!("face {i} has {} vertices, at least 3 needed", list.len()),
            ));
        }
        if let Some(&bad) = list.iter().find(|&&x| x < 0 || x >= n as i64) {
            return Err(err(
                0,
                format!("face {i}: vertex index {bad} out of range ({n} vertices)"),
            ));
        }
        for k in 1..list.len() - 1 {
            tris.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
        }
    }
    TriMesh::new(positions, tris).map_err(|e| e.in_file(path))
}

/// Write a PLY file with `double` coordinates and `int` indices.
pub fn write_ply(
    mesh: &TriMesh,
    encoding: PlyEncoding,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let mut ply = Ply::<DefaultElement>::new();
    ply.header.encoding = match encoding {
        PlyEncoding::Ascii => Encoding::Ascii,
        PlyEncoding::BinaryLittleEndian => Encoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian => Encoding::BinaryBigEndian,
    };
    let mut ve = ElementDef::new("vertex".to_string());
    for key in ["x", "y", "z"] {
        ve.properties.add(PropertyDef::new(
            key.to_string(),
            PropertyType::Scalar(ScalarType::Double),
        ));
    }
    ply.header.elements.add(ve);
    let mut fe = ElementDef::new("face".to_string());
    fe.properties.add(PropertyDef::new(
        "vertex_indices".to_string(),
        PropertyType::List(ScalarType::UChar, ScalarType::Int),
    ));
    ply.header.elements.add(fe);
    let verts = mesh
        .positions()
        .iter()
        .map(|p| {
            let mut e = DefaultElement::new();
            e.insert("x".to_string(), Property::Double(p[0]));
            e.insert("y".to_string(), Property::Double(p[1]));
            e.insert("z".to_string(), Property::Double(p[2]));
            e
        })
        .collect();
    let faces = mesh
        .faces()
        .iter()
        .map(|t| {
            let mut e = DefaultElement::new();
            e.insert(
                "vertex_indices".to_string(),
                Property::ListInt(t.iter().map(|&v| v as i32).collect()),
            );
            e
        })
        .collect();
    ply.payload.insert("vertex".to_string(), verts);
    ply.payload.insert("face".to_string(), faces);
    ply_rs_bw::writer::Writer::new().write_ply(out, &mut ply)?;
    Ok(())
}
