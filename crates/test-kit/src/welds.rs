//! Weld fixtures: two square sheets facing each other, and the same sheets
//! with a pair of opposite faces replaced by a tube of six faces between
//! them (a handle, as the topology class welds two parts of a shape).
//!
//! Plain positions and faces, so that `mesh-core`'s own unit tests can
//! build them into their `TriMesh` (a type of this crate's `mesh-core`
//! would be another crate's there).

/// Cells along each side of a sheet.
pub const N: u32 = 8;

/// Vertices of one sheet: `(N + 1)^2`; the upper sheet's follow the
/// lower's.
pub const SHEET_VERTICES: u32 = (N + 1) * (N + 1);

/// A face of the lower sheet near its `x = 1` side, away from the sheet's
/// border: the one [`weld`] replaces in the examples.
pub const FAR_FACE: usize = (2 * (4 * N + 6)) as usize;

/// Whether an edge of these shapes joins the lower sheet to the upper.
pub fn joins_the_sheets([u, v]: [u32; 2]) -> bool {
    (u < SHEET_VERTICES) != (v < SHEET_VERTICES)
}

/// Two unit squares of an `N x N` grid, one above the other `gap` apart;
/// the lower's faces turn towards the upper, the upper's towards the lower
/// (as the two sides of a fold).
pub fn two_sheets(gap: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for sheet in 0..2u32 {
        let base = positions.len() as u32;
        for j in 0..=N {
            for i in 0..=N {
                let (x, y) = (f64::from(i) / f64::from(N), f64::from(j) / f64::from(N));
                positions.push([x, y, f64::from(sheet) * gap]);
            }
        }
        let at = |i: u32, j: u32| base + j * (N + 1) + i;
        for j in 0..N {
            for i in 0..N {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if sheet == 0 {
                    faces.push([a, b, c]);
                    faces.push([a, c, d]);
                } else {
                    faces.push([a, c, b]);
                    faces.push([a, d, c]);
                }
            }
        }
    }
    (positions, faces)
}

/// The sheets of [`two_sheets`] joined along `x = 0` by a band of faces:
/// a fold, one piece of genus 0, whose points near `x = 1` lie `gap`
/// apart in space and nearly two apart along the surface.
pub fn fold(gap: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let (positions, mut faces) = two_sheets(gap);
    for j in 0..N {
        let (a0, a1) = (j * (N + 1), (j + 1) * (N + 1));
        faces.push([a0, a1, a1 + SHEET_VERTICES]);
        faces.push([a0, a1 + SHEET_VERTICES, a0 + SHEET_VERTICES]);
    }
    (positions, faces)
}

/// `faces` (of [`two_sheets`] or [`fold`]) with the lower sheet's face `f`
/// and its twin above replaced by a tube of six faces between their
/// corners, appended last.
pub fn weld(faces: &[[u32; 3]], f: usize) -> Vec<[u32; 3]> {
    let twin = f + (2 * N * N) as usize;
    let a = faces[f];
    let b = a.map(|v| v + SHEET_VERTICES);
    let mut out: Vec<[u32; 3]> = faces
        .iter()
        .enumerate()
        .filter(|&(g, _)| g != f && g != twin)
        .map(|(_, &g)| g)
        .collect();
    for k in 0..3 {
        let l = (k + 1) % 3;
        out.push([a[k], a[l], b[l]]);
        out.push([a[k], b[l], b[k]]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_twin_of_a_lower_face_is_its_mirror_above() {
        let (_, faces) = two_sheets(0.25);
        let a = faces[FAR_FACE];
        let twin = faces[FAR_FACE + (2 * N * N) as usize];
        assert_eq!(twin, [a[0], a[2], a[1]].map(|v| v + SHEET_VERTICES));
        assert_eq!(weld(&faces, FAR_FACE).len(), faces.len() + 4);
    }
}
