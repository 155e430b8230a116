//! Cutting planar polygons, convex or not, into triangles.

use crate::limits::MAX_CLIPPED;
use crate::math::DVec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
    let fan = || (1..n as u32 - 1).map(|i| [0, i, i + 1]).collect();
    if n > MAX_CLIPPED {
        return fan();
    }
    clip_ears(&projected(polygon)).unwrap_or_else(fan)
}

/// The polygon in the plane of its largest projection, turned to run
/// counter-clockwise there.
fn projected(polygon: &[DVec3]) -> Vec<(f64, f64)> {
    let n = polygon.len();
    // Newell's normal: robust for any polygon, its length twice the area.
    let normal = (0..n).fold(DVec3::ZERO, |acc, i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        acc + DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        )
    });
    let drop = normal.abs();
    let (u, v) = if drop.x >= drop.y && drop.x >= drop.z {
        (1, 2)
    } else if drop.y >= drop.z {
        (2, 0)
    } else {
        (0, 1)
    };
    let sign = if normal[3 - u - v] >= 0.0 { 1.0 } else { -1.0 };
    polygon.iter().map(|q| (q[u], sign * q[v])).collect()
}

type Point = (f64, f64);

/// Twice the signed area of the triangle `o`, `a`, `b`: positive if it turns
/// counter-clockwise.
fn cross(o: Point, a: Point, b: Point) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Whether `pt` lies in the counter-clockwise triangle `a`, `b`, `c` or on
/// its edges: a corner on an ear's edge blocks it too, as the diagonal
/// would pass through it.
fn inside(pt: Point, a: Point, b: Point, c: Point) -> bool {
    cross(a, b, pt) >= 0.0 && cross(b, c, pt) >= 0.0 && cross(c, a, pt) >= 0.0
}

/// The triangles of ear clipping that cuts, at each step, the ear of the
/// lowest index: a convex corner whose triangle with its two neighbours holds
/// no other corner left. `None` if at some step there is no ear.
///
/// A corner found to be no ear is looked at again only once that may have
/// changed: when a neighbour is cut off, or the corner found in its triangle
/// is; and corners are looked at in order only until the lowest ear. A grid
/// of the corners finds those in a triangle.
fn clip_ears(points: &[Point]) -> Option<Vec<[u32; 3]>> {
    let mut ears = Ears::new(points);
    let mut out = Vec::with_capacity(points.len() - 2);
    for _ in 3..points.len() {
        let v = ears.lowest()?;
        out.push([ears.prev[v], v as u32, ears.next[v]]);
        ears.cut(v);
    }
    let first = ears
        .left
        .iter()
        .position(|&l| l)
        .expect("three corners are left");
    let mut last = [first as u32, ears.next[first], ears.prev[first]];
    last.sort_unstable();
    out.push(last);
    Some(out)
}

/// No corner.
const NONE: u32 = u32::MAX;

/// What is known of a corner.
#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    /// Not looked at since it may have changed.
    Unknown,
    Ear,
    /// Reflex, or with a corner in its triangle.
    NoEar,
}

/// The corners left, in a ring, with what is known of them.
struct Ears<'a> {
    points: &'a [Point],
    prev: Vec<u32>,
    next: Vec<u32>,
    left: Vec<bool>,
    state: Vec<State>,
    /// The last corner found in each corner's triangle, if any.
    blocker: Vec<u32>,
    /// The corners that each corner was last found to block.
    blocks: Vec<Vec<u32>>,
    /// The corners that may be ears, lowest first (some cut off already).
    maybe: BinaryHeap<Reverse<u32>>,
    grid: Option<Grid>,
}

impl<'a> Ears<'a> {
    fn new(points: &'a [Point]) -> Self {
        let n = points.len() as u32;
        Ears {
            points,
            prev: (0..n).map(|i| (i + n - 1) % n).collect(),
            next: (0..n).map(|i| (i + 1) % n).collect(),
            left: vec![true; points.len()],
            state: vec![State::Unknown; points.len()],
            blocker: vec![NONE; points.len()],
            blocks: vec![Vec::new(); points.len()],
            maybe: (0..n).map(Reverse).collect(),
            grid: Grid::new(points),
        }
    }

    /// The ear of the lowest index.
    fn lowest(&mut self) -> Option<usize> {
        while let Some(&Reverse(v)) = self.maybe.peek() {
            let v = v as usize;
            if self.left[v] {
                if self.state[v] == State::Unknown {
                    self.state[v] = self.look_at(v);
                }
                if self.state[v] == State::Ear {
                    return Some(v);
                }
            }
            self.maybe.pop();
        }
        None
    }

    /// Cuts off the ear `v`, and forgets what may have changed.
    fn cut(&mut self, v: usize) {
        let (a, c) = (self.prev[v], self.next[v]);
        self.left[v] = false;
        self.next[a as usize] = c;
        self.prev[c as usize] = a;
        self.forget(a);
        self.forget(c);
        for w in std::mem::take(&mut self.blocks[v]) {
            if self.blocker[w as usize] == v as u32 {
                self.forget(w);
            }
        }
    }

    fn forget(&mut self, v: u32) {
        if self.left[v as usize] && self.state[v as usize] != State::Unknown {
            self.state[v as usize] = State::Unknown;
            self.maybe.push(Reverse(v));
        }
    }

    /// Whether `v` is an ear, noting the corner found in its triangle if not.
    fn look_at(&mut self, v: usize) -> State {
        let p = self.points;
        let (a, c) = (self.prev[v] as usize, self.next[v] as usize);
        let convex = cross(p[a], p[v], p[c]) > 0.0;
        if !convex {
            return State::NoEar;
        }
        let Some(j) = self.inside_of(v) else {
            return State::Ear;
        };
        if self.blocker[v] != j {
            self.blocker[v] = j;
            self.blocks[j as usize].push(v as u32);
        }
        State::NoEar
    }

    /// A corner left, other than its own three, in the triangle of `v` and its
    /// neighbours: the one found last time if it still is.
    fn inside_of(&self, v: usize) -> Option<u32> {
        let p = self.points;
        let (ia, ic) = (self.prev[v], self.next[v]);
        let (a, b, c) = (p[ia as usize], p[v], p[ic as usize]);
        let blocks = |j: u32| {
            j != ia
                && j != ic
                && j != v as u32
                && self.left[j as usize]
                && inside(p[j as usize], a, b, c)
        };
        let last = self.blocker[v];
        if last != NONE && blocks(last) {
            return Some(last);
        }
        match self.grid.as_ref().and_then(|grid| grid.near([a, b, c])) {
            Some(near) => near.cells().find(|&j| blocks(j)),
            None => self.ring_from(v).find(|&j| blocks(j)),
        }
    }

    /// The corners left, from `v` round the ring.
    fn ring_from(&self, v: usize) -> impl Iterator<Item = u32> + '_ {
        let mut at = v as u32;
        std::iter::from_fn(move || {
            at = self.next[at as usize];
            (at != v as u32).then_some(at)
        })
    }
}

/// The corners sorted into a grid of cells, about one per cell.
struct Grid {
    low: Point,
    cell: Point,
    /// The size of the coordinates, for the rounding of cell bounds.
    size: f64,
    columns: usize,
    rows: usize,
    /// Where each cell's corners start in `corners`, row by row.
    starts: Vec<u32>,
    corners: Vec<u32>,
}

impl Grid {
    /// The grid, or `None` if a coordinate is too large or not finite for
    /// the bounds on rounding that `near` relies on.
    fn new(points: &[Point]) -> Option<Grid> {
        if points
            .iter()
            .any(|p| !(p.0.abs() <= 1e100 && p.1.abs() <= 1e100))
        {
            return None;
        }
        let fold = |f: fn(f64, f64) -> f64, start: f64| {
            points
                .iter()
                .fold((start, start), |m, p| (f(m.0, p.0), f(m.1, p.1)))
        };
        let (low, high) = (
            fold(f64::min, f64::INFINITY),
            fold(f64::max, f64::NEG_INFINITY),
        );
        let (width, height) = (high.0 - low.0, high.1 - low.1);
        let n = points.len() as f64;
        let columns = if width > 0.0 && height > 0.0 {
            (n * width / height).sqrt().ceil().clamp(1.0, n)
        } else if width > 0.0 {
            n
        } else {
            1.0
        };
        let rows = (n / columns).ceil();
        let mut grid = Grid {
            low,
            cell: (width / columns, height / rows),
            size: low
                .0
                .abs()
                .max(low.1.abs())
                .max(high.0.abs())
                .max(high.1.abs()),
            columns: columns as usize,
            rows: rows as usize,
            starts: Vec::new(),
            corners: Vec::new(),
        };
        grid.fill(points);
        Some(grid)
    }

    fn fill(&mut self, points: &[Point]) {
        let cells: Vec<usize> = points
            .iter()
            .map(|&(x, y)| self.row(y) * self.columns + self.column(x))
            .collect();
        let mut starts = vec![0u32; self.columns * self.rows + 1];
        for &c in &cells {
            starts[c + 1] += 1;
        }
        for c in 1..starts.len() {
            starts[c] += starts[c - 1];
        }
        let mut at = starts.clone();
        self.corners = vec![0; points.len()];
        for (j, &c) in cells.iter().enumerate() {
            self.corners[at[c] as usize] = j as u32;
            at[c] += 1;
        }
        self.starts = starts;
    }

    fn column(&self, x: f64) -> usize {
        Self::index((x - self.low.0) / self.cell.0, self.columns)
    }

    fn row(&self, y: f64) -> usize {
        Self::index((y - self.low.1) / self.cell.1, self.rows)
    }

    /// The cell of a coordinate measured in cells, clamped to the grid.
    fn index(at: f64, count: usize) -> usize {
        // NaN (from a zero cell size) lands in the first cell.
        (at.floor().max(0.0) as usize).min(count - 1)
    }

    /// The cells that may hold a corner which the rounded test `inside` puts
    /// in the triangle; `None` where the triangle is so thin or small that
    /// rounding could put a corner anywhere.
    fn near(&self, triangle: [Point; 3]) -> Option<Near<'_>> {
        let [a, b, c] = triangle;
        let length = |p: Point, q: Point| (p.0 - q.0).hypot(p.1 - q.1);
        let longest = length(a, b).max(length(b, c)).max(length(c, a));
        // The sine of the smallest angle is at least `thin`. Each of the
        // test's cross products rounds by under 4.01 u times the product of
        // its two lengths, so the test admits no point further from the
        // triangle than 16.04 u / thin longest edges.
        let thin = cross(a, b, c) / (longest * longest);
        if !(longest >= 1e-100 && thin >= 1e-12) {
            return None;
        }
        // And the bounds of the cells round with the coordinates.
        Some(Near {
            grid: self,
            triangle,
            margin: 1e-13 * (longest / thin + self.size),
        })
    }
}

/// The cells around a triangle, within `margin` of it.
struct Near<'g> {
    grid: &'g Grid,
    triangle: [Point; 3],
    margin: f64,
}

impl Near<'_> {
    /// The corners in those cells, row by row.
    fn cells(self) -> impl Iterator<Item = u32> {
        let (grid, m) = (self.grid, self.margin);
        let ys = self.triangle.map(|p| p.1);
        let low = ys.iter().copied().fold(f64::INFINITY, f64::min) - m;
        let high = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) + m;
        (grid.row(low)..=grid.row(high)).flat_map(move |row| {
            let bottom = grid.low.1 + row as f64 * grid.cell.1;
            let (from, to) = span(self.triangle, bottom - m, bottom + grid.cell.1 + m)
                .map_or((1, 0), |(l, h)| (grid.column(l - m), grid.column(h + m)));
            let first = row * grid.columns;
            let (start, end) = (grid.starts[first + from], grid.starts[first + to + 1]);
            grid.corners[start as usize..end.max(start) as usize]
                .iter()
                .copied()
        })
    }
}

/// The least and greatest x of the triangle's points with `low <= y <= high`.
fn span(triangle: [Point; 3], low: f64, high: f64) -> Option<(f64, f64)> {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut take = |x: f64| xs = (xs.0.min(x), xs.1.max(x));
    for (i, &p) in triangle.iter().enumerate() {
        if (low..=high).contains(&p.1) {
            take(p.0);
        }
        let q = triangle[(i + 1) % 3];
        for y in [low, high] {
            if (p.1 - y) * (q.1 - y) < 0.0 {
                take(p.0 + (q.0 - p.0) * ((y - p.1) / (q.1 - p.1)));
            }
        }
    }
    (xs.0 <= xs.1).then_some(xs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::mix;

    /// The triangulation as it was before corners' states were kept, clipping
    /// polygons of up to `max_clipped` corners.
    fn triangulate_as_before(polygon: &[DVec3], max_clipped: usize) -> Vec<[u32; 3]> {
        let n = polygon.len();
        if n < 3 {
            return Vec::new();
        }
        if n == 3 {
            return vec![[0, 1, 2]];
        }
        let normal = (0..n).fold(DVec3::ZERO, |acc, i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            acc + DVec3::new(
                (a.y - b.y) * (a.z + b.z),
                (a.z - b.z) * (a.x + b.x),
                (a.x - b.x) * (a.y + b.y),
            )
        });
        let fan = || (1..n as u32 - 1).map(|i| [0, i, i + 1]).collect();
        if n > max_clipped {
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
        let sign = if normal[3 - u - v] >= 0.0 { 1.0 } else { -1.0 };
        let p: Vec<(f64, f64)> = polygon.iter().map(|q| (q[u], sign * q[v])).collect();
        let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
            (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
        };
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

    /// A stream of numbers in [-1, 1).
    struct Random(u64);

    impl Random {
        fn signed(&mut self) -> f64 {
            self.0 += 1;
            (mix(self.0) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// A star of `n` corners at random radii, in the plane of `u` and `v`.
    fn star(random: &mut Random, n: usize, u: DVec3, v: DVec3) -> Vec<DVec3> {
        (0..n)
            .map(|i| {
                let angle = std::f64::consts::TAU * (i as f64 + 0.4 * random.signed()) / n as f64;
                let r = 1.0 + 0.9 * random.signed();
                r * angle.cos() * u + r * angle.sin() * v
            })
            .collect()
    }

    /// Random corners on a small integer lattice: repeated, collinear and
    /// crossing edges everywhere.
    fn lattice(random: &mut Random, n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|_| {
                let k = |r: &mut Random| (4.0 * r.signed()).round();
                DVec3::new(k(random), k(random), 0.0)
            })
            .collect()
    }

    /// A comb of `teeth` teeth, each a slit, whose ears come late in the order.
    fn comb(teeth: usize, depth: f64) -> Vec<DVec3> {
        let mut corners = vec![DVec3::new(0.0, -1.0, 0.0)];
        for t in 0..teeth {
            let x = t as f64;
            corners.push(DVec3::new(x, depth, 0.0));
            corners.push(DVec3::new(x + 0.5, 0.0, 0.0));
        }
        corners.push(DVec3::new(teeth as f64, depth, 0.0));
        corners.push(DVec3::new(teeth as f64, -1.0, 0.0));
        corners
    }

    fn assert_as_before(polygon: &[DVec3], what: &str) {
        let before = triangulate_as_before(polygon, MAX_CLIPPED);
        assert_eq!(triangulate(polygon), before, "{what}");
    }

    #[test]
    fn random_polygons_are_cut_as_before() {
        let mut random = Random(1);
        let planes = [
            (DVec3::X, DVec3::Y),
            (DVec3::Z, DVec3::X),
            (DVec3::new(0.6, 0.0, 0.8), DVec3::Y),
            (DVec3::Y, DVec3::X),
        ];
        for round in 0..400 {
            let n = [4, 5, 6, 8, 13, 40, 100, 256][round % 8];
            let (u, v) = planes[round % 4];
            assert_as_before(&star(&mut random, n, u, v), &format!("star {round}"));
            assert_as_before(
                &lattice(&mut random, n.min(60)),
                &format!("lattice {round}"),
            );
            let walk: Vec<DVec3> = (0..n.min(30))
                .map(|_| DVec3::new(random.signed(), random.signed(), 0.0))
                .collect();
            assert_as_before(&walk, &format!("walk {round}"));
        }
    }

    #[test]
    fn awkward_polygons_are_cut_as_before() {
        let mut random = Random(2);
        for teeth in [1, 2, 5, 30, 126] {
            for depth in [1.0, 1e-9, -0.5] {
                assert_as_before(&comb(teeth, depth), &format!("comb {teeth} {depth}"));
            }
        }
        // Slivers, far from the origin, tiny, huge and not finite.
        for (scale, shift) in [
            (1.0, 0.0),
            (1e-3, 1e6),
            (1e-200, 0.0),
            (1e200, 0.0),
            (1e-9, 1.0),
        ] {
            let mut polygon = star(&mut random, 50, DVec3::X, 1e-7 * DVec3::Y);
            polygon
                .iter_mut()
                .for_each(|p| *p = scale * *p + DVec3::splat(shift));
            assert_as_before(&polygon, &format!("sliver {scale} {shift}"));
        }
        let mut polygon = star(&mut random, 30, DVec3::X, DVec3::Y);
        polygon[7].x = f64::NAN;
        assert_as_before(&polygon, "NaN");
        polygon[7].x = f64::INFINITY;
        assert_as_before(&polygon, "infinite");
        // Every corner twice, and all in one point.
        let twice: Vec<DVec3> = star(&mut random, 40, DVec3::X, DVec3::Y)
            .iter()
            .flat_map(|&p| [p, p])
            .collect();
        assert_as_before(&twice, "twice");
        assert_as_before(&[DVec3::ONE; 9], "one point");
    }

    #[test]
    fn large_polygons_are_clipped_as_before_past_the_limit() {
        let mut random = Random(3);
        for n in [300, 1000] {
            let polygon = star(&mut random, n, DVec3::X, DVec3::Y);
            let before = triangulate_as_before(&polygon, usize::MAX);
            assert_eq!(clip_ears(&projected(&polygon)), Some(before), "{n}");
        }
    }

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
