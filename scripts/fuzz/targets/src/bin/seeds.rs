//! Write the seed corpus of every target into the directory given.

use mesh_core::io::{PlyEncoding, write_obj, write_off, write_ply};
use std::path::Path;

fn main() -> std::io::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "seeds".into());
    let out = Path::new(&out);
    let mesh = mesh_core::shapes::icosphere(1, 1.0);
    let dir = |name: &str| -> std::io::Result<std::path::PathBuf> {
        let d = out.join(name);
        std::fs::create_dir_all(&d)?;
        Ok(d)
    };
    let meshes = dir("mesh")?;
    for (name, pick, body) in [
        ("off", 0u8, {
            let mut b = Vec::new();
            write_off(&mesh, &mut b)?;
            b
        }),
        ("obj", 1, {
            let mut b = Vec::new();
            write_obj(&mesh, &mut b)?;
            b
        }),
        ("ply-ascii", 2, {
            let mut b = Vec::new();
            write_ply(&mesh, PlyEncoding::Ascii, &mut b)?;
            b
        }),
        ("ply-binary", 2, {
            let mut b = Vec::new();
            write_ply(&mesh, PlyEncoding::BinaryLittleEndian, &mut b)?;
            b
        }),
    ] {
        let mut file = vec![pick];
        file.extend(body);
        std::fs::write(meshes.join(name), file)?;
    }
    let labels = dir("labels")?;
    std::fs::write(labels.join("labels"), "1\n2\n3.000000\n50\n")?;
    let maps = dir("map")?;
    let dense: String = (1..=12).map(|v| format!("{}\n", 1 + v % 4)).collect();
    std::fs::write(maps.join("dense"), &dense)?;
    std::fs::write(
        maps.join("dense0"),
        "# map_format: dense0\n0\n1\n2\n3\n0\n1\n2\n3\n0\n1\n2\n3\n",
    )?;
    std::fs::write(maps.join("sparse"), "1 2\n5 f1 0.2 0.3 0.5\n")?;
    std::fs::write(
        maps.join("surface"),
        "# map_format: surface\n1 1 0.2 0.3 0.5\n2 4 1 0 0\n",
    )?;
    let records = dir("record")?;
    std::fs::write(
        records.join("ok"),
        r#"{"method":"sm1","pair":"0001.noise.1","status":"ok","score":{"d":0.5,"d_normalized":0.01,"direct_mean":0.5,"symmetric_mean":0.7,"symmetric":false,"m":10,"curve":[]},"seconds":1.0,"diagnostics":[["k",3.0]]}"#,
    )?;
    std::fs::write(
        records.join("failed"),
        r#"{"method":"fm","pair":"0002.holes.5","status":"failed","message":"boom","seconds":0.0}"#,
    )?;
    Ok(())
}
