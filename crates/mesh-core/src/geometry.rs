//! Small 3-vector helpers used by the geometry kernels.

/// A point or vector in 3-D.
pub type Vec3 = [f64; 3];

/// `a - b`.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s * a`.
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Dot product.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// Euclidean distance.
#[inline]
pub fn dist(a: Vec3, b: Vec3) -> f64 {
    norm(sub(a, b))
}

/// Squared Euclidean distance.
#[inline]
pub fn dist2(a: Vec3, b: Vec3) -> f64 {
    let d = sub(a, b);
    dot(d, d)
}

/// Area of the triangle `(a, b, c)`.
#[inline]
pub fn triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

/// `p` rotated about the axis through `o` with unit direction `k`, by the angle
/// whose sine and cosine are `s` and `c` (Rodrigues' formula).
#[inline]
pub fn rotate_sc(p: Vec3, o: Vec3, k: Vec3, s: f64, c: f64) -> Vec3 {
    let d = sub(p, o);
    add(
        o,
        add(
            add(scale(d, c), scale(cross(k, d), s)),
            scale(k, dot(k, d) * (1.0 - c)),
        ),
    )
}

/// `p` rotated by `angle` (radians, right-hand rule) about the axis through `o`
/// with unit direction `k`.
#[inline]
pub fn rotate_about(p: Vec3, o: Vec3, k: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    rotate_sc(p, o, k, s, c)
}

/// Cotangent of the angle at `o` in the triangle `(o, a, b)`, or `None` when the
/// triangle is degenerate (zero area), where the cotangent is unbounded.
#[inline]
pub fn cotangent(o: Vec3, a: Vec3, b: Vec3) -> Option<f64> {
    let u = sub(a, o);
    let v = sub(b, o);
    let s = norm(cross(u, v));
    let c = dot(u, v);
    // Relative threshold: sin of the angle below ~1e-12 counts as degenerate.
    if s <= 1e-12 * norm(u) * norm(v) || !s.is_finite() {
        None
    } else {
        Some(c / s)
    }
}

/// Axis-aligned bounding box `(min, max)` of `points` (infinite bounds for
/// none).
pub fn bounding_box(points: &[Vec3]) -> (Vec3, Vec3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cotangent_of_right_and_sixty_degree_angles() {
        let o = [0.0, 0.0, 0.0];
        assert!(
            cotangent(o, [1.0, 0.0, 0.0], [0.0, 2.0, 0.0])
                .unwrap()
                .abs()
                < 1e-15
        );
        let c = cotangent(o, [1.0, 0.0, 0.0], [0.5, 3f64.sqrt() / 2.0, 0.0]).unwrap();
        assert!((c - 1.0 / 3f64.sqrt()).abs() < 1e-14);
        assert!(cotangent(o, [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]).is_none());
    }

    #[test]
    fn area_of_unit_right_triangle() {
        let a = triangle_area([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!((a - 0.5).abs() < 1e-15);
    }
}
