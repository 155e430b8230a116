//! The walk along a ray through one CSG node: its operands' crossings
//! merged in order of distance, and the points where the result's inside
//! changes given one at a time, nearest first.
//!
//! Operands are met lazily. Each step asks the node's BVH for the operands
//! whose boxes the ray enters before the nearest crossing known so far
//! (a [`Frontier`], which goes on where the last step stopped), so a ray
//! meets only the operands near the part of it walked: a box minus ten
//! thousand small spheres costs a ray the spheres near its path up to where
//! it enters the result, not all those along the line. An operand not met
//! yet is outside wherever the walk has been (its box lies beyond), so the
//! result is exact up to the next crossing. An operand whose crossings are
//! all passed leaves the list the walk looks at; its state stays counted.
//!
//! Ties: crossings closer together than [`Walk::tolerance`] (a billionth of
//! the distance and of the ray origin's size) are taken together, all at
//! once, before the result is looked at. So operands that touch or share a
//! face (a box minus a box of the same height) give no slivers and no
//! speckles: where one solid's face ends as another's begins, the result
//! does not change and nothing is drawn.

use super::{Csg, CsgNode, Operand};
use crate::bvh::{Frontier, RayBoxTest};
use crate::geometry::{Crossing, Shape, ShapeHit};
use crate::math::Ray;
use crate::scene::CsgOp;
use std::cell::RefCell;

/// A crossing of a leaf's surface, in the CSG object's space; `entering`
/// says which way the ray passes (into the operand, or into the result for
/// what a walk gives).
#[derive(Clone, Copy, Debug)]
pub(super) struct Boundary {
    pub hit: ShapeHit,
    pub entering: bool,
    pub leaf: u32,
}

/// An operand the walk has met and not passed: whether the ray is inside it
/// at the walk's current distance, and its crossings not yet passed
/// (`pool[next..end]`).
#[derive(Clone, Copy, Debug)]
struct Track {
    operand: u32,
    inside: bool,
    next: u32,
    end: u32,
}

/// The lists a walk fills, lent by the thread's spares and given back when
/// the walk ends: after the first rays of a render have grown them, walks
/// allocate nothing.
#[derive(Default)]
struct Buffers {
    frontier: Frontier,
    tracks: Vec<Track>,
    pool: Vec<Boundary>,
    scratch: Vec<Crossing>,
    cluster: Vec<(usize, Boundary)>,
}

thread_local! {
    /// Buffers of walks that have ended on this thread (one per level of
    /// nested CSG nodes at most).
    static SPARE: RefCell<Vec<Buffers>> = const { RefCell::new(Vec::new()) };
}

/// The walk of a ray through a node.
pub(super) struct Walk<'c> {
    csg: &'c Csg,
    node: &'c CsgNode,
    ray: Ray,
    boxes: RayBoxTest,
    frontier: Frontier,
    t_max: f64,
    /// The part of the tie tolerance that comes from the origin's size.
    slack: f64,
    tracks: Vec<Track>,
    pool: Vec<Boundary>,
    scratch: Vec<Crossing>,
    cluster: Vec<(usize, Boundary)>,
    /// Operands met that the ray is inside, the minuend of a difference
    /// aside.
    inside_count: usize,
    minuend_inside: bool,
    started: bool,
    start_inside: bool,
}

impl<'c> Walk<'c> {
    pub(super) fn new(csg: &'c Csg, node: &'c CsgNode, ray: &Ray, t_max: f64) -> Self {
        let scale = ray.direction.abs().max_element();
        let mut lent = SPARE
            .with(|spare| spare.borrow_mut().pop())
            .unwrap_or_default();
        lent.frontier.restart(&node.bvh);
        Walk {
            csg,
            node,
            ray: *ray,
            boxes: RayBoxTest::new(ray),
            frontier: lent.frontier,
            t_max,
            slack: 1e-9 * ray.origin.abs().max_element() / scale,
            tracks: lent.tracks,
            pool: lent.pool,
            scratch: lent.scratch,
            cluster: lent.cluster,
            inside_count: 0,
            minuend_inside: false,
            started: false,
            start_inside: false,
        }
    }

    /// Crossings nearer to one at `t` than this are taken together.
    #[inline]
    fn tolerance(&self, t: f64) -> f64 {
        1e-9 * t.abs() + self.slack
    }

    /// Whether the ray is inside the result where the walk stands.
    fn inside(&self) -> bool {
        match self.node.op {
            CsgOp::Union => self.inside_count > 0,
            CsgOp::Intersection => self.inside_count == self.node.operands.len(),
            CsgOp::Difference => self.minuend_inside && self.inside_count == 0,
        }
    }

    /// Moves the operand of `track` in or out.
    fn set_inside(&mut self, track: &mut Track, inside: bool) {
        if track.inside == inside {
            return;
        }
        track.inside = inside;
        if self.node.op == CsgOp::Difference && track.operand as usize == self.node.minuend {
            self.minuend_inside = inside;
        } else if inside {
            self.inside_count += 1;
        } else {
            self.inside_count -= 1;
        }
    }

    /// Meets operand `index` (of the node's list), once: finds where it is
    /// inside along the ray. Returns its first crossing's distance, if any.
    fn meet(&mut self, index: usize) -> Option<f64> {
        let first = self.pool.len() as u32;
        let inside = match self.node.operands[index] {
            Operand::Leaf(leaf) => {
                let l = &self.csg.leaves[leaf as usize];
                let local = l.local_ray(&self.ray);
                self.scratch.clear();
                let inside = l.shape.crossings(&local, self.t_max, &mut self.scratch);
                self.pool.extend(self.scratch.iter().map(|c| Boundary {
                    hit: c.hit,
                    entering: c.entering,
                    leaf,
                }));
                inside
            }
            Operand::Node(n) => {
                let nested = &self.csg.nodes[n as usize];
                Walk::new(self.csg, nested, &self.ray, self.t_max).all(&mut self.pool)
            }
        };
        let mut track = Track {
            operand: index as u32,
            inside: false,
            next: first,
            end: self.pool.len() as u32,
        };
        self.set_inside(&mut track, inside);
        let ahead = self.pending(&track);
        if ahead.is_some() {
            self.tracks.push(track);
        }
        ahead
    }

    /// The distance of a track's next crossing, if it has one left.
    #[inline]
    fn pending(&self, track: &Track) -> Option<f64> {
        (track.next < track.end).then(|| self.pool[track.next as usize].hit.t)
    }

    /// Meets every operand the ray may reach before the nearest crossing
    /// known (and the unbounded ones, on the first step).
    fn meet_ahead(&mut self) {
        if !self.started {
            for index in self.node.bounded..self.node.operands.len() {
                self.meet(index);
            }
        }
        let mut bound = self.t_max;
        for track in &self.tracks {
            if let Some(t) = self.pending(track) {
                bound = bound.min(t + self.tolerance(t));
            }
        }
        let node = self.node;
        let boxes = self.boxes;
        let mut frontier = std::mem::take(&mut self.frontier);
        frontier.advance(&node.bvh, &boxes, bound, |range, mut limit| {
            for index in range {
                if let Some(t) = self.meet(index) {
                    limit = limit.min(t + self.tolerance(t));
                }
            }
            limit
        });
        self.frontier = frontier;
        if !self.started {
            self.started = true;
            self.start_inside = self.inside();
        }
    }

    /// The next point along the ray where the result's inside changes,
    /// with `entering` saying which way.
    pub(super) fn next(&mut self) -> Option<Boundary> {
        loop {
            self.meet_ahead();
            let nearest = self
                .tracks
                .iter()
                .filter_map(|t| self.pending(t))
                .fold(f64::INFINITY, f64::min);
            if nearest >= self.t_max {
                return None;
            }
            let limit = nearest + self.tolerance(nearest);
            // The crossings within the tolerance, in order of distance.
            let mut cluster = std::mem::take(&mut self.cluster);
            cluster.clear();
            for (i, track) in self.tracks.iter_mut().enumerate() {
                while track.next < track.end && self.pool[track.next as usize].hit.t <= limit {
                    cluster.push((i, self.pool[track.next as usize]));
                    track.next += 1;
                }
            }
            cluster.sort_by(|a, b| a.1.hit.t.total_cmp(&b.1.hit.t));
            let before = self.inside();
            let mut cause = cluster[0].1;
            for &(i, b) in &cluster {
                let was = self.inside();
                let mut track = self.tracks[i];
                self.set_inside(&mut track, b.entering);
                self.tracks[i] = track;
                if self.inside() != was {
                    cause = b;
                }
            }
            self.cluster = cluster;
            // Operands passed for good leave the list; their state stays.
            self.tracks.retain(|t| t.next < t.end);
            let after = self.inside();
            if after != before {
                cause.entering = after;
                return Some(cause);
            }
        }
    }

    /// Every change of the result in `(0, t_max)`, pushed to `out`; returns
    /// whether the ray starts inside the result.
    pub(super) fn all(mut self, out: &mut Vec<Boundary>) -> bool {
        while let Some(b) = self.next() {
            out.push(b);
        }
        self.start_inside
    }
}

impl Drop for Walk<'_> {
    /// Gives the walk's lists back to the thread's spares, emptied.
    fn drop(&mut self) {
        let mut lent = Buffers {
            frontier: std::mem::take(&mut self.frontier),
            tracks: std::mem::take(&mut self.tracks),
            pool: std::mem::take(&mut self.pool),
            scratch: std::mem::take(&mut self.scratch),
            cluster: std::mem::take(&mut self.cluster),
        };
        lent.tracks.clear();
        lent.pool.clear();
        lent.scratch.clear();
        lent.cluster.clear();
        SPARE.with(|spare| spare.borrow_mut().push(lent));
    }
}
