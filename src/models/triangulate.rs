//! Cutting planar polygons, convex or not, into triangles.

use crate::math::DVec3;

/// The most corners of a polygon cut by ear clipping; larger ones are cut as
/// a fan, as if convex.
pub const MAX_CLIPPED: usize = 256;

/// Triangles (as indices into `polygon`) covering a simple planar polygon, by
/// ear clipping in the plane that the polygon's largest projection spans. The
/// triangles keep the polygon's winding. A polygon that cannot be clipped
/// (self-intersecting, or with no area) or has more than `MAX_CLIPPED` (256)
/// corners falls back to a fan.
#[must_use]
pub fn triangulate(polygon: &[DVec3]) -> Vec<[u32; 3]> {
    let n = polygon.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    // Newell's normal: robust for any polygon, its length twice the area.
    let normal = (0..n).fold(DVec3::ZERO, |acc, i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        acc + DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        )
    });
    let fan = || (1..n as u32 - 1).map(|i| [0, i, i + 1]).collect();
    // Clipping takes time quadratic in the corners (cubic at worst): a
    // polygon of a million corners would never finish.
    if n > MAX_CLIPPED {
        return fan();
    }
    let drop = normal.abs();
    let (u, v) = if drop.x >= drop.y && drop.x >= drop.z {
        (1, 2)
    } else if drop.y >= drop.z {
        (2, 0)
    } else {
        (0, 1)
    };
    // Projected so that the polygon runs counter-clockwise in (u, v).
    let sign = if normal[3 - u - v] >= 0.0 { 1.0 } else { -1.0 };
    let p: Vec<(f64, f64)> = polygon.iter().map(|q| (q[u], sign * q[v])).collect();
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // A vertex on an ear's edge blocks it too: the diagonal would pass through it.
    let inside = |pt: (f64, f64), a, b, c| {
        cross(a, b, pt) >= 0.0 && cross(b, c, pt) >= 0.0 && cross(c, a, pt) >= 0.0
    };
    let mut remaining: Vec<u32> = (0..n as u32).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while remaining.len() > 3 {
        let m = remaining.len();
        let ear = (0..m).find(|&i| {
            let (ia, ib, ic) = (
                remaining[(i + m - 1) % m],
                remaining[i],
                remaining[(i + 1) % m],
            );
            let (a, b, c) = (p[ia as usize], p[ib as usize], p[ic as usize]);
            cross(a, b, c) > 0.0
                && remaining
                    .iter()
                    .all(|&j| j == ia || j == ib || j == ic || !inside(p[j as usize], a, b, c))
        });
        let Some(i) = ear else {
            return fan();
        };
        out.push([
            remaining[(i + m - 1) % m],
            remaining[i],
            remaining[(i + 1) % m],
        ]);
        remaining.remove(i);
        guard += 1;
        if guard > n {
            return fan();
        }
    }
    out.push([remaining[0], remaining[1], remaining[2]]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(polygon: &[DVec3], tris: &[[u32; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| polygon[i as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    #[test]
    fn a_concave_polygon_is_covered_exactly() {
        // An L shape of area 3 in the x-z plane.
        let l: Vec<DVec3> = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .iter()
        .map(|(x, z)| DVec3::new(*x, 5.0, *z))
        .collect();
        let tris = triangulate(&l);
        assert_eq!(tris.len(), 4);
        assert!((area(&l, &tris) - 3.0).abs() < 1e-12);
        // The winding of every triangle follows the polygon's.
        let normal = (l[1] - l[0]).cross(l[2] - l[0]);
        for t in &tris {
            let [a, b, c] = t.map(|i| l[i as usize]);
            assert!((b - a).cross(c - a).dot(normal) > 0.0);
        }
    }

    #[test]
    fn triangles_and_squares() {
        let tri = [DVec3::ZERO, DVec3::X, DVec3::Y];
        assert_eq!(triangulate(&tri), vec![[0, 1, 2]]);
        let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        assert!((area(&square, &triangulate(&square)) - 1.0).abs() < 1e-12);
        assert!(triangulate(&tri[..2]).is_empty());
    }
}
