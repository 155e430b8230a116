//! A polyhedron's corners: the meeting points of three planes that lie inside
//! all the others, within a tolerance.
//!
//! Solving every triple and testing each point against every plane takes O(n⁴)
//! time. Instead, each plane is first cut by all the others into the polygon
//! where it meets the polyhedron, grown by a margin; three planes can only meet
//! at a corner if each crosses the other two's polygons. Just those triples are
//! solved and tested, in the same order and with the same arithmetic as the
//! test of every triple, so the corners are the same, bit for bit. The margin
//! is a bound on the rounding error of the solve, so that no point the full
//! test would accept can lie outside the grown polygons.

use crate::math::{DMat3, DVec3};

/// Half the distance from 1 to the next double: the relative error of one rounding.
const ROUNDING: f64 = f64::EPSILON / 2.0;

/// Triples whose determinant is smaller than this are not solved.
const SINGULAR: f64 = 1e-12;

/// Triples at least this well conditioned are looked for in tightly grown
/// polygons; the rest, whose rounded corners may stray further, in loose ones.
const CONDITIONED: f64 = 1e-4;

/// Every rounded corner lies within this many scales of the origin: no
/// offset exceeds the scale, no cross product 1, and |det| is at least 1e-12.
const FAR: f64 = 3.1e12;

/// Below this many planes, testing every triple is as quick.
const FEW_PLANES: usize = 16;

/// Calls `found` with each corner of the polyhedron `normals[i]·p + offsets[i]
/// <= 0` (unit normals), in the order of their triples `i < j < k`: a corner
/// where more than three planes meet once for each triple.
pub(super) fn for_each_corner(normals: &[DVec3], offsets: &[f64], found: impl FnMut(DVec3)) {
    let planes = Planes::new(normals, offsets);
    let mut search = Search {
        planes: &planes,
        sure: None,
        found,
    };
    match planes.crossing_sets() {
        Some((tight, loose)) => search.near_triples(&tight, &loose),
        None => search.every_triple(),
    }
}

/// The corners in a list.
#[cfg(test)]
pub(super) fn corners(normals: &[DVec3], offsets: &[f64]) -> Vec<DVec3> {
    let mut corners = Vec::new();
    for_each_corner(normals, offsets, |p| corners.push(p));
    corners
}

/// The half-spaces, with the tolerance of the inside test.
struct Planes<'a> {
    normals: &'a [DVec3],
    offsets: &'a [f64],
    /// The normals' coordinates, each in a column, for heights in bulk.
    columns: [Vec<f64>; 3],
    /// The largest offset: the size of the numbers involved.
    scale: f64,
    tolerance: f64,
    /// A point amid the planes, which the polygons are measured around.
    centre: DVec3,
}

impl<'a> Planes<'a> {
    fn new(normals: &'a [DVec3], offsets: &'a [f64]) -> Self {
        assert!(normals.len() <= PlaneSet::CAPACITY && normals.len() == offsets.len());
        let scale = offsets
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()))
            .max(f64::MIN_POSITIVE);
        Planes {
            normals,
            offsets,
            columns: [0, 1, 2].map(|c| normals.iter().map(|n| n[c]).collect()),
            scale,
            tolerance: 1e-9 * scale,
            centre: amid(normals, offsets),
        }
    }

    /// The point of plane `i`, moved out to `normal·p + offset = level`,
    /// nearest the centre.
    fn foot(&self, i: usize, level: f64) -> DVec3 {
        let n = self.normals[i];
        self.centre - (n.dot(self.centre) + self.offsets[i] - level) * n
    }

    fn len(&self) -> usize {
        self.normals.len()
    }

    /// The greatest height of `p` above the planes, if none exceeds the
    /// tolerance. The planes of `first` are the likeliest to reject `p`;
    /// testing them again among all of them changes nothing.
    fn highest(&self, p: DVec3, first: PlaneSet) -> Option<f64> {
        let (n, d) = (self.normals, self.offsets);
        let height = |m: usize| n[m].dot(p) + d[m];
        if !first.iter().all(|m| height(m) <= self.tolerance) {
            return None;
        }
        let mut top = f64::NEG_INFINITY;
        for m in 0..self.len() {
            let h = height(m);
            if h <= self.tolerance {
                top = top.max(h);
            } else {
                return None;
            }
        }
        Some(top)
    }

    /// A ball around `p`, whose greatest height is `top`, in which every
    /// point passes the inside test too: a height moves by at most the step,
    /// and each rounding of one by at most 4.51 u (|p| + scale) and a few of
    /// the smallest doubles.
    fn sure_around(&self, p: DVec3, top: f64) -> Option<Sure> {
        let rounding = 9.03 * ROUNDING * (p.length() + self.scale) + 16.0 * f64::from_bits(1);
        let radius = (self.tolerance - top - rounding) / 1.0002 * (1.0 - 1e-9);
        (radius > 0.0).then_some(Sure {
            centre: p,
            reach: radius / 3f64.sqrt(),
        })
    }

    /// For each plane, the planes that cross its polygon in the polyhedron
    /// grown for the well conditioned triples and in the one grown for all;
    /// `None` where there are too few planes to gain from them, or the numbers
    /// are too large or small for the error bounds.
    fn crossing_sets(&self) -> Option<(Vec<PlaneSet>, Vec<PlaneSet>)> {
        if self.len() < FEW_PLANES || !(1e-100..=1e100).contains(&self.scale) {
            return None;
        }
        let orders: Vec<Order> = (0..self.len()).map(|i| self.order(i)).collect();
        let reach = self.reach(&orders)?;
        Some(self.crossings(reach, &orders))
    }

    /// How far a rounded corner that passes the inside test may lie outside
    /// the half-spaces once moved to where its planes meet exactly, for triples
    /// whose determinant is at least `det`: the tolerance plus twice a bound on
    /// the rounding of the solve and of the test, for corners within `furthest`
    /// of the origin.
    fn slack(&self, furthest: f64, det: f64) -> f64 {
        let (u, s) = (ROUNDING, self.scale);
        let test = 4.51 * u * (furthest + s);
        let solve = 1.003 * (18.0 * u * s + 6.0 * u * furthest) / det + 1.003 * u * furthest;
        self.tolerance + 2.0 * (test + solve)
    }

    /// A bound on the distance from the centre of any point that passes the
    /// inside test: the reach of the faces of the polyhedron grown so much that
    /// no point outside can pass. `None` where a face reaches too far to clip.
    fn reach(&self, orders: &[Order]) -> Option<f64> {
        // Within FAR scales of the origin, the test rounds by under 1.6e-3 scales.
        let level = self.tolerance + 3e-3 * self.scale;
        let face = |i: usize, half: f64| self.whole_section(i, level, half, &orders[i]);
        let deepest = self
            .heights(self.centre)
            .fold(0.0, |a: f64, h| a.max(h.abs()));
        let mut halves = vec![4.0 * deepest + self.scale; self.len()];
        let mut faces: Vec<Section> = (0..self.len())
            .map(|i| face(i, halves[i]))
            .collect::<Option<_>>()?;
        let furthest = FAR * self.scale + self.centre.length();
        loop {
            let reach = faces
                .iter()
                .map(|f| f.reach(self.centre))
                .fold(0.0, f64::max);
            // An empty face may be one that lies outside its square: the faces
            // that were found reach as far as the polyhedron does, and if none
            // was, the polyhedron may lie further out than any square yet.
            let needed = if reach > 0.0 {
                2.0 * reach
            } else {
                16.0 * halves.iter().fold(0.0, |a: f64, &b| a.max(b))
            };
            let missed: Vec<usize> = (0..self.len())
                .filter(|&i| faces[i].corners.is_empty() && halves[i] < needed)
                .collect();
            if missed.is_empty() || (reach == 0.0 && needed > 16.0 * furthest) {
                return Some(reach);
            }
            for i in missed {
                halves[i] = needed;
                faces[i] = face(i, needed)?;
            }
        }
    }

    /// For each plane, the planes that cross its polygon in the polyhedron
    /// grown for the well conditioned triples, and in the one grown for all.
    fn crossings(&self, reach: f64, orders: &[Order]) -> (Vec<PlaneSet>, Vec<PlaneSet>) {
        let furthest = self.centre.length() + reach;
        let tight_slack = self.slack(furthest, CONDITIONED);
        let loose_slack = self.slack(furthest, SINGULAR);
        // The exact meeting point of an accepted triple lies within `reach`
        // of the centre, plus less than the loose slack.
        let half = 2.0 * (reach + loose_slack);
        let mut tight = Vec::with_capacity(self.len());
        let mut loose = Vec::with_capacity(self.len());
        for (i, order) in orders.iter().enumerate() {
            let wide = self.section(i, 0.0, loose_slack, half, order);
            let narrow = self.narrowed(i, &wide, tight_slack, order);
            let all = PlaneSet::all(self.len());
            let wide_crossing = self.crossing(i, &wide, all);
            tight.push(self.crossing(i, &narrow, wide_crossing));
            loose.push(wide_crossing);
        }
        (tight, loose)
    }

    /// The planes of `among` other than `i` with points of `section` on both sides.
    fn crossing(&self, i: usize, section: &Section, among: PlaneSet) -> PlaneSet {
        let mut set = PlaneSet::EMPTY;
        if section.corners.is_empty() {
            return set;
        }
        let bound = Bound::of(&section.corners);
        let margin = section.margin;
        let spread = bound.radius + margin + 1e-12 * (bound.centre.length() + self.scale);
        for (k, height) in self.heights(bound.centre).enumerate() {
            if height.abs() <= spread && k != i && among.contains(k) {
                let (n, d) = (self.normals[k], self.offsets[k]);
                let heights = section.corners.iter().map(|c| n.dot(*c) + d);
                let (low, high) = heights
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
                        (lo.min(h), hi.max(h))
                    });
                if low <= margin && high >= -margin {
                    set.insert(k);
                }
            }
        }
        set
    }

    /// Like `section`, from squares growing until one holds it all; `None` if
    /// none does up to a size where clipping would lose all precision.
    fn whole_section(&self, i: usize, level: f64, mut half: f64, order: &Order) -> Option<Section> {
        let foot = self.foot(i, level);
        while half <= 16.0 * FAR * self.scale {
            let section = self.section(i, level, level, half, order);
            if section
                .corners
                .iter()
                .all(|c| section.holds(*c - foot, half))
            {
                return Some(section);
            }
            half *= 16.0;
        }
        None
    }

    /// The polygon where plane `i`, moved out to `normal·p + offset = level`,
    /// meets every other half-space moved out by `slack`, within the square of
    /// half-width `half` around the plane's foot, grown a little more to cover
    /// the rounding of the clipping.
    fn section(&self, i: usize, level: f64, slack: f64, half: f64, order: &Order) -> Section {
        let foot = self.foot(i, level);
        let (u, v) = self.normals[i].any_orthonormal_pair();
        let margin = 1e-11 * (foot.length() + 2.0 * half + self.scale + slack);
        let mut clipper = Clipper::new(vec![
            foot - half * u - half * v,
            foot + half * u - half * v,
            foot + half * u + half * v,
            foot - half * u + half * v,
        ]);
        self.clip(i, &mut clipper, slack + margin, order);
        Section {
            corners: clipper.polygon,
            margin,
            axes: (u, v),
        }
    }

    /// The part of `section` where the half-spaces moved out by `slack` (less
    /// than the section's own) meet, grown as much as the section was.
    fn narrowed(&self, i: usize, section: &Section, slack: f64, order: &Order) -> Section {
        let mut clipper = Clipper::new(section.corners.clone());
        self.clip(i, &mut clipper, slack + section.margin, order);
        Section {
            corners: clipper.polygon,
            ..*section
        }
    }

    /// Cuts `clipper`'s polygon by every half-space but `i`'s, moved out by
    /// `slack`, or by up to a quarter more where that saves a cut: a polygon
    /// too large is only slower to use, and one cut by many planes near a
    /// point gains as many tiny edges.
    fn clip(&self, i: usize, clipper: &mut Clipper, slack: f64, order: &Order) {
        let give = 0.25 * slack;
        for &m in &order.first {
            if !clipper.clip(self.normals[m], self.offsets[m] - slack, give) {
                return;
            }
        }
        // Most planes leave the polygon whole: find those at once.
        let radius = clipper.bound.radius;
        for (m, height) in self.heights(clipper.bound.centre).enumerate() {
            if height - slack + radius >= 0.0
                && m != i
                && !order.set.contains(m)
                && !clipper.clip(self.normals[m], self.offsets[m] - slack, give)
            {
                return;
            }
        }
    }

    /// The planes `k` of `among` with `|ij·normal_k| < CONDITIONED`.
    fn poorly_conditioned(&self, ij: DVec3, among: PlaneSet) -> PlaneSet {
        let [x, y, z] = &self.columns;
        let mut set = among;
        for (w, word) in set.0.iter_mut().enumerate().filter(|(_, w)| **w != 0) {
            let planes = w * 64..(w * 64 + 64).min(self.len());
            let small = planes.clone().fold(0u64, |bits, k| {
                let det = ij.x * x[k] + ij.y * y[k] + ij.z * z[k];
                bits | u64::from(det.abs() < CONDITIONED) << (k - planes.start)
            });
            *word &= small;
        }
        set
    }

    /// `normal·p + offset` for every plane in turn.
    fn heights(&self, p: DVec3) -> impl Iterator<Item = f64> {
        let [x, y, z] = &self.columns;
        let heights: Vec<f64> = x
            .iter()
            .zip(y)
            .zip(z)
            .zip(self.offsets)
            .map(|(((x, y), z), d)| x * p.x + y * p.y + z * p.z + d)
            .collect();
        heights.into_iter()
    }

    /// The planes that pass nearest the foot of plane `i`: clipping by them
    /// first leaves little for the others to cut.
    fn order(&self, i: usize) -> Order {
        const COUNT: usize = 16;
        // The nearest so far, by depth below the planes: (depth, plane).
        let mut first: Vec<(f64, usize)> = Vec::with_capacity(COUNT + 1);
        for (m, height) in self.heights(self.foot(i, 0.0)).enumerate() {
            let depth = -height;
            if m == i || (first.len() == COUNT && depth >= first[COUNT - 1].0) {
                continue;
            }
            let at = first.partition_point(|&(k, _)| k <= depth);
            first.insert(at, (depth, m));
            first.truncate(COUNT);
        }
        let mut set = PlaneSet::EMPTY;
        first.iter().for_each(|&(_, m)| set.insert(m));
        Order {
            first: first.into_iter().map(|(_, m)| m).collect(),
            set,
        }
    }
}

/// A point amid the planes: where the squared heights above them add up to
/// the least, or the origin where that is ill-posed.
fn amid(normals: &[DVec3], offsets: &[f64]) -> DVec3 {
    let spread = normals.iter().fold(DMat3::ZERO, |m, &n| {
        m + DMat3::from_cols(n * n.x, n * n.y, n * n.z)
    });
    let pull = normals
        .iter()
        .zip(offsets)
        .fold(DVec3::ZERO, |b, (&n, &d)| b - d * n);
    let count = normals.len() as f64;
    let point = spread.inverse() * pull;
    if spread.determinant() > 1e-6 * count.powi(3) && point.is_finite() {
        point
    } else {
        DVec3::ZERO
    }
}

/// The search for corners, handing each to `found`.
struct Search<'p, F> {
    planes: &'p Planes<'p>,
    /// Around the last corner whose test found room to spare.
    sure: Option<Sure>,
    found: F,
}

impl<F: FnMut(DVec3)> Search<'_, F> {
    /// Every triple solved and tested: O(n⁴).
    fn every_triple(&mut self) {
        let normals = self.planes.normals;
        let n = normals.len();
        for i in 0..n {
            for j in i + 1..n {
                let ij = normals[i].cross(normals[j]);
                for k in j + 1..n {
                    self.corner((i, j, k), ij, PlaneSet::EMPTY);
                }
            }
        }
    }

    /// Only the triples whose planes cross each other's polygons, `tight` for
    /// the well conditioned triples and `loose` for the rest.
    fn near_triples(&mut self, tight: &[PlaneSet], loose: &[PlaneSet]) {
        for i in 0..self.planes.len() {
            for j in tight[i].or(loose[i]).above(i).iter() {
                self.corners_along(i, j, tight, loose);
            }
        }
    }

    /// The corners of the triples `(i, j, k)`, `k > j`, whose planes cross.
    fn corners_along(&mut self, i: usize, j: usize, tight: &[PlaneSet], loose: &[PlaneSet]) {
        let normals = self.planes.normals;
        let ij = normals[i].cross(normals[j]);
        let meeting = |sets: &[PlaneSet]| {
            if sets[i].contains(j) {
                sets[i].and(sets[j])
            } else {
                PlaneSet::EMPTY
            }
        };
        // Only a poorly conditioned triple may stray into the loose polygons.
        let ill = self.planes.poorly_conditioned(ij, meeting(loose).above(j));
        let first = tight[i].or(tight[j]);
        for k in meeting(tight).above(j).or(ill).iter() {
            self.corner((i, j, k), ij, first);
        }
    }

    /// Hands on the point where planes `i`, `j` and `k` meet, if they do at a
    /// single point and it lies inside (within the tolerance) all the
    /// half-spaces; `ij` is `normals[i] × normals[j]`.
    fn corner(&mut self, (i, j, k): (usize, usize, usize), ij: DVec3, first: PlaneSet) {
        let (n, d) = (self.planes.normals, self.planes.offsets);
        let det = ij.dot(n[k]);
        if det.abs() < SINGULAR {
            return;
        }
        let jk = n[j].cross(n[k]);
        let ki = n[k].cross(n[i]);
        let p = -(d[i] * jk + d[j] * ki + d[k] * ij) / det;
        if !self.sure.is_some_and(|sure| sure.holds(p)) {
            let Some(top) = self.planes.highest(p, first) else {
                return;
            };
            self.sure = self.planes.sure_around(p, top).or(self.sure);
        }
        (self.found)(p);
    }
}

/// A ball of points that all pass the inside test: a corner where many
/// planes meet is found once for each triple, each a rounding away.
#[derive(Clone, Copy, Debug)]
struct Sure {
    centre: DVec3,
    /// How far each coordinate may differ from the centre's.
    reach: f64,
}

impl Sure {
    fn holds(self, p: DVec3) -> bool {
        (p - self.centre).abs().max_element() <= self.reach
    }
}

/// The planes to clip a plane's polygon by first, then all the others.
struct Order {
    first: Vec<usize>,
    set: PlaneSet,
}

/// A convex polygon in a plane, and how far the set it spans may be off.
struct Section {
    corners: Vec<DVec3>,
    margin: f64,
    /// Two perpendicular unit vectors along the plane.
    axes: (DVec3, DVec3),
}

impl Section {
    /// How far from `centre` the polygon reaches (0 if empty).
    fn reach(&self, centre: DVec3) -> f64 {
        self.corners
            .iter()
            .map(|c| c.distance(centre) * (1.0 + 1e-9) + self.margin)
            .fold(0.0, f64::max)
    }

    /// Whether the offset `r` along the plane lies well inside the square of
    /// half-width `half`, away from the edges that the clipping started from.
    fn holds(&self, r: DVec3, half: f64) -> bool {
        let (u, v) = self.axes;
        r.dot(u).abs() <= 0.5 * half && r.dot(v).abs() <= 0.5 * half
    }
}

/// A ball around a polygon.
struct Bound {
    centre: DVec3,
    radius: f64,
}

impl Bound {
    fn of(polygon: &[DVec3]) -> Self {
        let centre = polygon.iter().sum::<DVec3>() / polygon.len().max(1) as f64;
        let radius = polygon
            .iter()
            .fold(0.0f64, |r, c| r.max(c.distance_squared(centre)))
            .sqrt();
        // Generous: a polygon it is taken to hold must fit well inside.
        Bound {
            centre,
            radius: radius * (1.0 + 1e-6) + 1e-9 * centre.length(),
        }
    }
}

/// A convex polygon being cut by half-spaces (Sutherland–Hodgman), with a
/// ball around it to skip the half-spaces that hold it all.
struct Clipper {
    polygon: Vec<DVec3>,
    spare: Vec<DVec3>,
    /// The corners' heights above the plane being clipped by.
    heights: Vec<f64>,
    bound: Bound,
}

impl Clipper {
    fn new(polygon: Vec<DVec3>) -> Self {
        Clipper {
            bound: Bound::of(&polygon),
            polygon,
            spare: Vec::with_capacity(16),
            heights: Vec::with_capacity(16),
        }
    }

    /// Keeps the part where `n·p + d <= 0`, or all of it where no corner lies
    /// higher than `give`; false once nothing is left.
    #[inline]
    fn clip(&mut self, n: DVec3, d: f64, give: f64) -> bool {
        if n.dot(self.bound.centre) + d + self.bound.radius < 0.0 {
            return true;
        }
        self.cut(n, d, give)
    }

    fn cut(&mut self, n: DVec3, d: f64, give: f64) -> bool {
        self.heights.clear();
        self.heights
            .extend(self.polygon.iter().map(|&p| n.dot(p) + d));
        if self.heights.iter().all(|&h| h <= give) {
            return true;
        }
        self.spare.clear();
        let last = self.polygon.len() - 1;
        let (mut a, mut ha) = (self.polygon[last], self.heights[last]);
        for (&b, &hb) in self.polygon.iter().zip(&self.heights) {
            if (ha <= 0.0) != (hb <= 0.0) {
                self.spare.push(a + (b - a) * (ha / (ha - hb)));
            }
            if hb <= 0.0 {
                self.spare.push(b);
            }
            (a, ha) = (b, hb);
        }
        std::mem::swap(&mut self.polygon, &mut self.spare);
        self.bound = Bound::of(&self.polygon);
        !self.polygon.is_empty()
    }
}

/// A set of plane indices below `CAPACITY`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct PlaneSet([u64; 4]);

impl PlaneSet {
    const CAPACITY: usize = 256;
    const EMPTY: PlaneSet = PlaneSet([0; 4]);

    /// The planes below `n`.
    fn all(n: usize) -> PlaneSet {
        let mut set = PlaneSet::EMPTY;
        (0..n).for_each(|k| set.insert(k));
        set
    }

    fn insert(&mut self, k: usize) {
        self.0[k / 64] |= 1 << (k % 64);
    }

    fn contains(self, k: usize) -> bool {
        self.0[k / 64] & (1 << (k % 64)) != 0
    }

    fn and(self, other: PlaneSet) -> PlaneSet {
        PlaneSet(std::array::from_fn(|w| self.0[w] & other.0[w]))
    }

    fn or(self, other: PlaneSet) -> PlaneSet {
        PlaneSet(std::array::from_fn(|w| self.0[w] | other.0[w]))
    }

    /// The members in increasing order.
    fn iter(self) -> impl Iterator<Item = usize> {
        (0..4).flat_map(move |w| {
            let mut bits = self.0[w];
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    w * 64 + b
                })
            })
        })
    }

    /// The members above `k`.
    fn above(self, k: usize) -> PlaneSet {
        let mut set = self;
        for (w, word) in set.0.iter_mut().enumerate() {
            // The bits of the planes up to k in this word.
            let low = (k + 1).saturating_sub(w * 64).min(64);
            *word &= u64::MAX.checked_shl(low as u32).unwrap_or(0);
        }
        set
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::mix;

    /// The corners as found before this module: every triple against every plane.
    fn every_triple_as_before(normals: &[DVec3], offsets: &[f64]) -> Vec<DVec3> {
        let scale = offsets
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()))
            .max(f64::MIN_POSITIVE);
        let tolerance = 1e-9 * scale;
        let n = normals.len();
        let mut found = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let ij = normals[i].cross(normals[j]);
                for k in j + 1..n {
                    let det = ij.dot(normals[k]);
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let jk = normals[j].cross(normals[k]);
                    let ki = normals[k].cross(normals[i]);
                    let p = -(offsets[i] * jk + offsets[j] * ki + offsets[k] * ij) / det;
                    let inside = normals
                        .iter()
                        .zip(offsets)
                        .all(|(m, d)| m.dot(p) + d <= tolerance);
                    if inside {
                        found.push(p);
                    }
                }
            }
        }
        found
    }

    /// A stream of numbers in [0, 1).
    struct Random(u64);

    impl Random {
        fn next(&mut self) -> f64 {
            self.0 += 1;
            (mix(self.0) >> 11) as f64 / (1u64 << 53) as f64
        }

        fn signed(&mut self) -> f64 {
            2.0 * self.next() - 1.0
        }

        fn direction(&mut self) -> DVec3 {
            loop {
                let v = DVec3::new(self.signed(), self.signed(), self.signed());
                if (1e-3..=1.0).contains(&v.length_squared()) {
                    return v.normalize();
                }
            }
        }
    }

    /// Unit normals and offsets as `Polyhedron::from_planes` makes them.
    fn normalized(planes: &[(DVec3, f64)]) -> (Vec<DVec3>, Vec<f64>) {
        planes
            .iter()
            .map(|&(n, d)| {
                let len = n.length();
                (n / len, d / len)
            })
            .unzip()
    }

    fn bits(points: &[DVec3]) -> Vec<[u64; 3]> {
        points
            .iter()
            .map(|p| p.to_array().map(f64::to_bits))
            .collect()
    }

    /// The corners from testing every triple, or only near ones (`None` if
    /// those are not looked for).
    fn search(normals: &[DVec3], offsets: &[f64], near: bool) -> Option<Vec<DVec3>> {
        let planes = Planes::new(normals, offsets);
        let mut corners = Vec::new();
        let mut search = Search {
            planes: &planes,
            sure: None,
            found: |p| corners.push(p),
        };
        if near {
            let (tight, loose) = planes.crossing_sets()?;
            search.near_triples(&tight, &loose);
        } else {
            search.every_triple();
        }
        Some(corners)
    }

    fn assert_same_corners(planes: &[(DVec3, f64)], what: &str) {
        let (normals, offsets) = normalized(planes);
        let expected = bits(&every_triple_as_before(&normals, &offsets));
        assert_eq!(bits(&corners(&normals, &offsets)), expected, "{what}");
        let every = search(&normals, &offsets, false).unwrap();
        assert_eq!(bits(&every), expected, "{what}: every triple");
        if planes.len() >= FEW_PLANES {
            let near = search(&normals, &offsets, true).expect("near triples looked for");
            assert_eq!(bits(&near), expected, "{what}: near triples");
        }
    }

    /// Planes touching the sphere of radius `r` around `centre`.
    fn tangent(random: &mut Random, count: usize, centre: DVec3, r: f64) -> Vec<(DVec3, f64)> {
        (0..count)
            .map(|_| {
                let n = random.direction();
                (n, -r - n.dot(centre))
            })
            .collect()
    }

    /// The planes of a cube of half-size 1, with the planes through its edges
    /// and corners that cut off nothing, and copies.
    fn degenerate_cube() -> Vec<(DVec3, f64)> {
        let mut planes = Vec::new();
        for x in -1i32..=1 {
            for y in -1i32..=1 {
                for z in -1i32..=1 {
                    let n = DVec3::new(f64::from(x), f64::from(y), f64::from(z));
                    if n != DVec3::ZERO {
                        planes.push((n, -(x.abs() + y.abs() + z.abs()) as f64));
                    }
                }
            }
        }
        planes.extend(planes.clone().iter().take(8));
        planes
    }

    #[test]
    fn near_triples_find_the_corners_of_random_polyhedra() {
        let mut random = Random(1);
        for round in 0..42 {
            let count = [16, 17, 24, 40, 64, 100, 256][round % 7];
            let centre = match round % 4 {
                0 => DVec3::ZERO,
                1 => 0.5 * random.direction(),
                2 => 1e3 * random.direction(),
                _ => 1e6 * random.direction(),
            };
            let r = [1.0, 1e-4, 1e5][round % 3];
            let planes = tangent(&mut random, count, centre * r, r);
            assert_same_corners(&planes, &format!("round {round}"));
        }
    }

    #[test]
    fn near_triples_find_the_corners_of_random_boxes_cut_at_random() {
        let mut random = Random(2);
        for round in 0..24 {
            let mut planes: Vec<(DVec3, f64)> = [DVec3::X, DVec3::Y, DVec3::Z]
                .iter()
                .flat_map(|&a| [(a, -2.0), (-a, -2.0)])
                .collect();
            let count = [20, 50, 120, 256][round % 4];
            while planes.len() < count {
                let n = random.direction();
                planes.push((n, -0.2 - 2.0 * random.next()));
            }
            assert_same_corners(&planes, &format!("round {round}"));
        }
    }

    #[test]
    fn near_triples_find_the_corners_where_many_planes_meet() {
        assert_same_corners(&degenerate_cube(), "cube");
        let mut random = Random(3);
        for round in 0..25 {
            let mut planes = degenerate_cube();
            // Planes through a corner or an edge of the cube, some of them a
            // rounding away from it, and near copies of faces.
            let wobble = [0.0, 1e-15, 1e-12, 1e-9, 1e-6][round % 5];
            for _ in 0..(5 + round * 3) {
                let corner = DVec3::new(1.0, -1.0, 1.0);
                let tilt = random.direction();
                let n = (corner + 0.3 * tilt).normalize();
                planes.push((n, -n.dot(corner) + wobble * random.signed()));
                let face = (DVec3::X + wobble * random.direction()).normalize();
                planes.push((face, -1.0 + wobble * random.signed()));
            }
            planes.truncate(256);
            assert_same_corners(&planes, &format!("round {round}"));
        }
    }

    #[test]
    fn near_triples_find_the_corners_of_flat_and_empty_polyhedra() {
        let mut random = Random(4);
        for round in 0..30 {
            let gap = [1e-3, 1e-9, 1e-12, 0.0, -1e-12, -1e-9][round % 6];
            let mut planes = tangent(&mut random, 40 + 5 * round, DVec3::ZERO, 1.0);
            // A slab of width 2·gap (negative: none) through the ball.
            let n = random.direction();
            planes.push((n, -gap));
            planes.push((-n, -gap));
            assert_same_corners(&planes, &format!("round {round}"));
        }
    }

    #[test]
    fn near_triples_find_the_corners_of_pyramids_and_wedges() {
        let mut random = Random(5);
        for round in 0..20 {
            // Many faces through one apex, over a base.
            let apex = DVec3::new(0.0, 0.0, 1.0);
            let mut planes = vec![(-DVec3::Z, 0.0)];
            for s in 0..(10 + 4 * round) {
                let a = std::f64::consts::TAU * s as f64 / (10 + 4 * round) as f64;
                let n = DVec3::new(a.cos(), a.sin(), 0.5 + random.next()).normalize();
                planes.push((n, -n.dot(apex)));
            }
            assert_same_corners(&planes, &format!("pyramid {round}"));
            // A long thin wedge.
            let mut planes = vec![(DVec3::X, -1e6), (-DVec3::X, -1.0)];
            for _ in 0..(10 + 4 * round) {
                let n = DVec3::new(1e-4 * random.signed(), random.signed(), random.signed());
                planes.push((n, -1.0));
            }
            assert_same_corners(&planes, &format!("wedge {round}"));
        }
    }

    /// A cube and planes through a point just outside it, all nearly along
    /// one line, so that their triples are poorly conditioned: some of their
    /// rounded meeting points land inside although the exact ones do not.
    fn straying_triples(random: &mut Random, gap: f64, tilt: f64) -> Vec<(DVec3, f64)> {
        // Planes that cut nothing, so that the others' numbers pass 64.
        let mut planes: Vec<(DVec3, f64)> = (0..60).map(|_| (random.direction(), -2.0)).collect();
        planes.extend(
            [DVec3::X, DVec3::Y, DVec3::Z]
                .iter()
                .flat_map(|&a| [(a, -1.0), (-a, -1.0)]),
        );
        let p = DVec3::new(1.0 + gap, 0.0, 0.5 * random.signed());
        for _ in 0..14 {
            let a = random.signed();
            let n = DVec3::new(a.cos(), a.sin(), tilt * random.signed());
            planes.push((n, -n.dot(p)));
        }
        // Turned, so that the rounding errors of the solve point every way.
        let turn = crate::math::DMat3::from_axis_angle(random.direction(), 3.0 * random.next());
        planes.iter().map(|&(n, d)| (turn * n, d)).collect()
    }

    /// How many corners come from triples with a determinant below `CONDITIONED`.
    fn poorly_conditioned_corners(planes: &[(DVec3, f64)]) -> usize {
        let (normals, offsets) = normalized(planes);
        let planes = Planes::new(&normals, &offsets);
        let mut count = 0;
        let mut search = Search {
            planes: &planes,
            sure: None,
            found: |_| count += 1,
        };
        let n = normals.len();
        for i in 0..n {
            for j in i + 1..n {
                let ij = normals[i].cross(normals[j]);
                for (k, nk) in normals.iter().enumerate().skip(j + 1) {
                    if ij.dot(*nk).abs() < CONDITIONED {
                        search.corner((i, j, k), ij, PlaneSet::EMPTY);
                    }
                }
            }
        }
        count
    }

    #[test]
    fn near_triples_find_the_corners_that_rounding_moves_inside() {
        let mut random = Random(6);
        let mut strays = 0;
        for round in 0..360 {
            let gap = [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4][round % 6];
            let tilt = [3e-12, 1e-11, 1e-10, 1e-9, 1e-8][round / 6 % 5];
            let scale = [1.0, 1e-3, 1e4][round / 30 % 3];
            let shift = [DVec3::ZERO, DVec3::new(3.0, -2.0, 5.0)][round / 90 % 2];
            let planes: Vec<(DVec3, f64)> = straying_triples(&mut random, gap, tilt)
                .into_iter()
                .map(|(n, d)| (n, scale * (d - n.dot(shift))))
                .collect();
            assert_same_corners(&planes, &format!("round {round}"));
            strays += poorly_conditioned_corners(&planes);
        }
        assert!(strays > 1000, "only {strays} poorly conditioned corners");
    }

    #[test]
    fn plane_sets_list_their_members_in_order() {
        let mut set = PlaneSet::EMPTY;
        for k in [255, 0, 64, 63, 130] {
            set.insert(k);
        }
        assert_eq!(set.iter().collect::<Vec<_>>(), [0, 63, 64, 130, 255]);
        assert_eq!(set.above(63).iter().collect::<Vec<_>>(), [64, 130, 255]);
        assert!(set.contains(130) && !set.contains(131));
    }
}
