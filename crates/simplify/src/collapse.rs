//! Greedy half-edge collapse ordered by quadric error (the paper's §2, eq. 4 and 6).
//!
//! Every live welded vertex x keeps its cheapest outgoing collapse x → y over its
//! neighbours y, costed at y (half-edge collapse: no new vertex). The candidates of all
//! vertices sit in a binary min-heap with *lazy invalidation*: an entry carries the
//! version of its vertex, and any change to the vertex's best candidate bumps the version
//! and pushes a fresh entry, so stale ones are dropped when popped. Both directions of
//! an edge are candidates because each endpoint proposes its own.
//!
//! Invariants kept between collapses:
//! - `best_target[x]` / `best_cost[x]` is x's cheapest candidate by cost alone (validity
//!   is checked when popped), or `NONE` / ∞ when x was found to have no valid collapse;
//!   the heap holds an entry with x's current version iff `best_target[x] != NONE`.
//! - Collapsing w → u changes only u's quadric, so only candidates *into or out of* u
//!   change cost: u is re-evaluated in full, and each neighbour x of u compares its
//!   current best against x → u (or is re-evaluated in full when its best went to w or u).
//! - No allocation per collapse: scratch vectors live on the engine.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use meshwalk_geom::DVec3;

use crate::classify::{classify, face_normal, BORDER, FEATURE};
use crate::quadric::Quadric;
use crate::weld::{Topology, NONE};
use crate::Stop;

/// meshoptimizer's flip threshold: a face may turn by at most ~75° (cos = 0.25) in one
/// collapse. The pure test (cos > 0) lets a chain of near-90° turns fold a face over.
const FLIP_COS: f64 = 0.25;

/// Twice-area² below which a face counts as degenerate: an area of 1e-14 of the squared
/// bbox diagonal, far below anything a viewer resolves and above f64 rounding of it.
const DEGENERATE_AREA2: f64 = 1e-28;

/// Boundary constraint planes weigh this much more than seam and material ones (per
/// squared edge length): an open border is the outline itself, a seam only a line on a
/// surface that the face planes already hold.
const BORDER_PLANE_WEIGHT: f64 = 10.0;

/// Most attribute copies of one welded vertex that a collapse carries along; a vertex
/// where more charts meet stays where it is.
const MAX_COPIES: usize = 16;

/// When a vertex's cheapest collapse is refused, this many of its next cheapest are
/// tried before it waits for its neighbourhood to change. Refusals come in runs (a fan
/// whose every collapse would flip), so trying all of a high-valence vertex's
/// neighbours costs much and rarely finds one.
const MAX_TRIES: usize = 8;

#[derive(Clone, Copy)]
struct Entry {
    key: f64,
    vertex: u32,
    version: u32,
}

impl Ord for Entry {
    /// Reversed so that `BinaryHeap` pops the cheapest; ties go to the lower vertex, so
    /// the order never depends on anything but the input.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .total_cmp(&self.key)
            .then(other.vertex.cmp(&self.vertex))
            .then(other.version.cmp(&self.version))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

/// What a run asks for.
pub(crate) struct Settings {
    pub(crate) target_triangles: usize,
    /// Largest raw (unweighted) cost a collapse may have: squared relative error.
    pub(crate) max_cost: f64,
    pub(crate) feature_weight: f64,
    pub(crate) crease_cos: f64,
    pub(crate) keep_seams: bool,
}

/// What a run produced.
pub(crate) struct Outcome {
    pub(crate) topology: Topology,
    pub(crate) live_triangle: Vec<bool>,
    pub(crate) live_triangles: usize,
    /// Largest raw cost among the collapses done.
    pub(crate) max_cost: f64,
    pub(crate) stop: Stop,
}

pub(crate) struct Engine {
    topo: Topology,
    quadric: Vec<Quadric>,
    /// `quadric[v].eval(position[v])`: what v's own merged faces cost where it stands.
    own_cost: Vec<f64>,
    flags: Vec<u8>,
    live_vertex: Vec<bool>,
    live_triangle: Vec<bool>,
    live_triangles: usize,
    version: Vec<u32>,
    best_target: Vec<u32>,
    best_cost: Vec<f64>,
    heap: BinaryHeap<Entry>,
    mark: Vec<u32>,
    stamp: u32,
    /// Attribute copy of the removed vertex → copy of the kept one, for the collapse that
    /// the last successful [`Engine::valid`] checked.
    map: Vec<(u32, u32)>,
    candidates: Vec<(f64, f64, u32)>,
    touched: Vec<u32>,
    feature_weight: f64,
    max_cost_done: f64,
    keep_seams: bool,
    collapses_since_rescan: usize,
}

impl Engine {
    pub(crate) fn new(topo: Topology, settings: &Settings) -> Engine {
        let n = topo.position.len();
        let classified = classify(&topo, settings.crease_cos);
        let mut quadric = vec![Quadric::default(); n];
        for t in 0..topo.triangle_count() {
            let normal = face_normal(&topo, t);
            let length = normal.length();
            if length > 0.0 {
                let p0 = topo.position[topo.corner_vertex[3 * t] as usize];
                let q = Quadric::from_plane(normal / length, p0, 0.5 * length);
                for k in 0..3 {
                    quadric[topo.corner_vertex[3 * t + k] as usize].add(&q);
                }
            }
        }
        for &(c, border) in &classified.constrained {
            let t = (c / 3) as usize;
            let (c_b, _) = Topology::others(c);
            let (a, b) = (
                topo.corner_vertex[c as usize] as usize,
                topo.corner_vertex[c_b] as usize,
            );
            let edge = topo.position[b] - topo.position[a];
            let Some(normal) = face_normal(&topo, t).try_normalize() else {
                continue;
            };
            let Some(perpendicular) = edge.cross(normal).try_normalize() else {
                continue;
            };
            let weight = edge.length_squared() * if border { BORDER_PLANE_WEIGHT } else { 1.0 };
            let q = Quadric::from_plane(perpendicular, topo.position[a], weight);
            quadric[a].add(&q);
            quadric[b].add(&q);
        }
        let live_triangles = topo.triangle_count();
        let own_cost = quadric
            .iter()
            .zip(&topo.position)
            .map(|(q, &p)| q.eval(p))
            .collect();
        let mut engine = Engine {
            quadric,
            own_cost,
            flags: classified.flags,
            live_vertex: topo.head.iter().map(|&h| h != NONE).collect(),
            live_triangle: vec![true; live_triangles],
            live_triangles,
            version: vec![0; n],
            best_target: vec![NONE; n],
            best_cost: vec![f64::INFINITY; n],
            heap: BinaryHeap::with_capacity(4 * n),
            mark: vec![0; n],
            stamp: 0,
            map: Vec::with_capacity(MAX_COPIES),
            candidates: Vec::with_capacity(64),
            touched: Vec::with_capacity(16),
            feature_weight: settings.feature_weight,
            max_cost_done: 0.0,
            keep_seams: settings.keep_seams,
            collapses_since_rescan: 1,
            topo,
        };
        for x in 0..n as u32 {
            if engine.live_vertex[x as usize] {
                engine.evaluate(x);
            }
        }
        engine
    }

    /// Cost of collapsing x onto y: (heap key with the feature weight, raw cost).
    /// (Q_x + Q_y)(p_y) is evaluated as Q_x(p_y) + Q_y(p_y), the second term cached.
    #[inline]
    fn cost(&self, x: u32, y: u32) -> (f64, f64) {
        let (qx, qy) = (&self.quadric[x as usize], &self.quadric[y as usize]);
        let weight = qx.weight + qy.weight;
        let sum = qx.eval(self.topo.position[y as usize]) + self.own_cost[y as usize];
        let raw = if weight > 0.0 { sum / weight } else { 0.0 };
        let raw = if raw.is_finite() { raw } else { f64::INFINITY };
        let key = if self.flags[x as usize] & FEATURE != 0 {
            raw * self.feature_weight
        } else {
            raw
        };
        (key, raw)
    }

    fn push(&mut self, x: u32) {
        self.version[x as usize] = self.version[x as usize].wrapping_add(1);
        if self.best_target[x as usize] != NONE {
            self.heap.push(Entry {
                key: self.best_cost[x as usize],
                vertex: x,
                version: self.version[x as usize],
            });
        }
    }

    /// Recomputes x's cheapest candidate over all its neighbours.
    fn evaluate(&mut self, x: u32) {
        let (mut best, mut best_key, mut best_length) = (NONE, f64::INFINITY, f64::INFINITY);
        let px = self.topo.position[x as usize];
        let mut c = self.topo.head[x as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            for y in [self.topo.corner_vertex[c1], self.topo.corner_vertex[c2]] {
                let (key, _) = self.cost(x, y);
                // Exact ties (flat regions cost 0 everywhere) go to the shortest edge:
                // by vertex order, one vertex would swallow its whole flat
                // neighbourhood into a fan that then refuses every further collapse.
                let length = px.distance_squared(self.topo.position[y as usize]);
                if key < best_key || (key == best_key && length < best_length) {
                    (best, best_key, best_length) = (y, key, length);
                }
            }
            c = self.topo.next[c as usize];
        }
        self.best_target[x as usize] = best;
        self.best_cost[x as usize] = best_key;
        self.push(x);
    }

    fn next_stamp(&mut self) -> u32 {
        if self.stamp >= u32::MAX - 4 {
            self.mark.fill(0);
            self.stamp = 0;
        }
        self.stamp += 2;
        self.stamp
    }

    fn copy_target(&self, from: u32) -> Option<u32> {
        self.map
            .iter()
            .find(|&&(f, _)| f == from)
            .map(|&(_, to)| to)
    }

    /// Whether collapsing w onto u keeps the mesh manifold, unflipped, non-degenerate
    /// and seam-consistent; on success `self.map` holds the attribute-copy mapping.
    fn valid(&mut self, w: u32, u: u32) -> bool {
        let s = self.next_stamp();
        self.map.clear();
        let cv = &self.topo.corner_vertex;
        let ca = &self.topo.corner_attribute;
        let next = &self.topo.next;

        // The triangles on the edge w–u; each pairs one copy of w with one of u.
        let (mut shared, mut w_corners) = (0, 0);
        let mut c = self.topo.head[w as usize];
        while c != NONE {
            w_corners += 1;
            let (c1, c2) = Topology::others(c);
            let (a, b) = (cv[c1], cv[c2]);
            self.mark[a as usize] = s;
            self.mark[b as usize] = s;
            if a == u || b == u {
                shared += 1;
                let to = ca[if a == u { c1 } else { c2 }];
                let from = ca[c as usize];
                match self.map.iter().find(|&&(f, _)| f == from) {
                    Some(&(_, existing)) if existing != to => return false,
                    Some(_) => {}
                    None if self.map.len() == MAX_COPIES => return false,
                    None => self.map.push((from, to)),
                }
            }
            c = next[c as usize];
        }
        // Link condition (Dey et al. 1999; Hoppe 1993): the common neighbours of w and u
        // are exactly the opposite vertices of the triangles on w–u. Border vertices are
        // joined to an imaginary vertex, so two of them may only merge along a border
        // edge — else the surface would pinch into a non-manifold vertex. Non-manifold
        // edges (3+ triangles) count as border edges: merging along one only shortens
        // the curve where the sheets meet.
        let border = self.flags[w as usize] & self.flags[u as usize] & BORDER != 0;
        if border && shared == 2 {
            return false;
        }
        let mut common = 0;
        let mut c = self.topo.head[u as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            for y in [cv[c1], cv[c2]] {
                if self.mark[y as usize] == s {
                    self.mark[y as usize] = s + 1;
                    common += 1;
                }
            }
            c = next[c as usize];
        }
        if common != shared {
            return false;
        }
        // The last triangles of a piece (when neither w nor u keeps one) stay: a
        // simplifier reduces a surface, it does not delete it.
        let mut u_keeps = shared < w_corners;
        let mut c = self.topo.head[u as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            if cv[c1] != w && cv[c2] != w {
                u_keeps = true;
                break;
            }
            c = next[c as usize];
        }
        if !u_keeps {
            return false;
        }

        let pw = self.topo.position[w as usize];
        let pu = self.topo.position[u as usize];
        let mut c = self.topo.head[w as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            let (a, b) = (cv[c1], cv[c2]);
            if a != u && b != u {
                // Every copy of w must move with a copy of u, or its chart would tear —
                // unless tearing was allowed, and the copy takes the first shared one's.
                if self.copy_target(ca[c as usize]).is_none() {
                    if self.keep_seams || self.map.len() == MAX_COPIES {
                        return false;
                    }
                    self.map.push((ca[c as usize], self.map[0].1));
                }
                // w a b becomes u a b: refuse if that triangle exists (a tetrahedron
                // folding flat), which the vertex link alone does not see.
                if self.mark[a as usize] == s + 1
                    && self.mark[b as usize] == s + 1
                    && self.has_triangle(u, a, b)
                {
                    return false;
                }
                let (pa, pb) = (
                    self.topo.position[a as usize],
                    self.topo.position[b as usize],
                );
                if flips(pw, pu, pa, pb) {
                    return false;
                }
            }
            c = next[c as usize];
        }
        true
    }

    fn has_triangle(&self, u: u32, a: u32, b: u32) -> bool {
        let cv = &self.topo.corner_vertex;
        let mut c = self.topo.head[u as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            if (cv[c1] == a && cv[c2] == b) || (cv[c1] == b && cv[c2] == a) {
                return true;
            }
            c = self.topo.next[c as usize];
        }
        false
    }

    fn append(&mut self, v: u32, c: u32) {
        let topo = &mut self.topo;
        topo.next[c as usize] = NONE;
        match topo.tail[v as usize] {
            NONE => topo.head[v as usize] = c,
            tail => topo.next[tail as usize] = c,
        }
        topo.tail[v as usize] = c;
    }

    /// Drops the corners of dead triangles from v's list.
    fn compact(&mut self, v: u32) {
        let topo = &mut self.topo;
        let mut c = topo.head[v as usize];
        let mut last = NONE;
        topo.head[v as usize] = NONE;
        while c != NONE {
            let following = topo.next[c as usize];
            if self.live_triangle[(c / 3) as usize] {
                match last {
                    NONE => topo.head[v as usize] = c,
                    _ => topo.next[last as usize] = c,
                }
                last = c;
            }
            c = following;
        }
        if last != NONE {
            topo.next[last as usize] = NONE;
        }
        topo.tail[v as usize] = last;
    }

    /// Collapses w onto u; [`Engine::valid`]`(w, u)` must have just returned true.
    fn collapse(&mut self, w: u32, u: u32, raw: f64) {
        self.collapses_since_rescan += 1;
        self.max_cost_done = self.max_cost_done.max(raw);
        let qw = self.quadric[w as usize];
        self.quadric[u as usize].add(&qw);
        self.own_cost[u as usize] = self.quadric[u as usize].eval(self.topo.position[u as usize]);
        self.flags[u as usize] |= self.flags[w as usize];
        self.live_vertex[w as usize] = false;
        self.touched.clear();
        let mut c = self.topo.head[w as usize];
        self.topo.head[w as usize] = NONE;
        self.topo.tail[w as usize] = NONE;
        while c != NONE {
            let following = self.topo.next[c as usize];
            let (c1, c2) = Topology::others(c);
            let (a, b) = (self.topo.corner_vertex[c1], self.topo.corner_vertex[c2]);
            if a == u || b == u {
                self.live_triangle[(c / 3) as usize] = false;
                self.live_triangles -= 1;
                self.touched.push(if a == u { b } else { a });
            } else {
                self.topo.corner_vertex[c as usize] = u;
                let copy = self.topo.corner_attribute[c as usize];
                self.topo.corner_attribute[c as usize] =
                    self.copy_target(copy).expect("valid() mapped every copy");
                self.append(u, c);
            }
            c = following;
        }
        self.compact(u);
        for i in 0..self.touched.len() {
            self.compact(self.touched[i]);
        }

        self.evaluate(u);
        let s = self.next_stamp();
        let mut c = self.topo.head[u as usize];
        while c != NONE {
            let (c1, c2) = Topology::others(c);
            for x in [self.topo.corner_vertex[c1], self.topo.corner_vertex[c2]] {
                if self.mark[x as usize] == s {
                    continue;
                }
                self.mark[x as usize] = s;
                let target = self.best_target[x as usize];
                if target == w || target == u {
                    self.evaluate(x);
                } else {
                    let (key, _) = self.cost(x, u);
                    if key < self.best_cost[x as usize] {
                        self.best_target[x as usize] = u;
                        self.best_cost[x as usize] = key;
                        self.push(x);
                    }
                }
            }
            c = self.topo.next[c as usize];
        }
    }

    /// Collapses until the target is met, the error bound is hit or nothing may collapse.
    pub(crate) fn run(mut self, settings: &Settings) -> Outcome {
        let max_key = settings.max_cost * self.feature_weight.max(1.0);
        let stop = loop {
            if self.live_triangles <= settings.target_triangles {
                break Stop::TargetReached;
            }
            let Some(entry) = self.heap.pop() else {
                // A refused vertex is re-examined when its own neighbours change, but
                // the link condition also depends on its neighbours' neighbours: before
                // giving up, look at every vertex once more.
                if self.collapses_since_rescan == 0 {
                    break Stop::NoValidCollapse;
                }
                self.collapses_since_rescan = 0;
                for x in 0..self.live_vertex.len() as u32 {
                    if self.live_vertex[x as usize] {
                        self.evaluate(x);
                    }
                }
                continue;
            };
            let x = entry.vertex;
            if !self.live_vertex[x as usize] || entry.version != self.version[x as usize] {
                continue;
            }
            if entry.key > max_key {
                break Stop::ErrorBound;
            }
            let y = self.best_target[x as usize];
            let (_, raw) = self.cost(x, y);
            if raw <= settings.max_cost && self.valid(x, y) {
                self.collapse(x, y, raw);
                continue;
            }
            self.candidates.clear();
            let mut c = self.topo.head[x as usize];
            while c != NONE {
                let (c1, c2) = Topology::others(c);
                for y in [self.topo.corner_vertex[c1], self.topo.corner_vertex[c2]] {
                    let (key, raw) = self.cost(x, y);
                    if raw <= settings.max_cost {
                        let length = self.topo.position[x as usize]
                            .distance_squared(self.topo.position[y as usize]);
                        self.candidates.push((key, length, y));
                    }
                }
                c = self.topo.next[c as usize];
            }
            self.candidates.sort_unstable_by(|a, b| {
                a.0.total_cmp(&b.0)
                    .then(a.1.total_cmp(&b.1))
                    .then(a.2.cmp(&b.2))
            });
            self.candidates.dedup_by_key(|&mut (_, _, y)| y);
            let mut found = None;
            for i in 0..self.candidates.len().min(MAX_TRIES) {
                let (key, _, y) = self.candidates[i];
                if self.valid(x, y) {
                    found = Some((key, y));
                    break;
                }
            }
            match found {
                Some((key, y)) if key <= entry.key => {
                    let (_, raw) = self.cost(x, y);
                    self.collapse(x, y, raw);
                }
                Some((key, y)) => {
                    self.best_target[x as usize] = y;
                    self.best_cost[x as usize] = key;
                    self.push(x);
                }
                None => {
                    self.best_target[x as usize] = NONE;
                    self.best_cost[x as usize] = f64::INFINITY;
                    self.push(x);
                }
            }
        };
        Outcome {
            topology: self.topo,
            live_triangle: self.live_triangle,
            live_triangles: self.live_triangles,
            max_cost: self.max_cost_done,
            stop,
        }
    }
}

/// Whether moving corner w of triangle (w, a, b) to u turns its normal by more than
/// acos([`FLIP_COS`]) or makes it degenerate. A face that was already degenerate has no
/// orientation to keep; it only must not stay degenerate.
#[inline]
fn flips(pw: DVec3, pu: DVec3, pa: DVec3, pb: DVec3) -> bool {
    let before = (pa - pw).cross(pb - pw);
    let after = (pa - pu).cross(pb - pu);
    let (l0, l1) = (before.length_squared(), after.length_squared());
    if l1 <= DEGENERATE_AREA2 {
        return true;
    }
    if l0 <= DEGENERATE_AREA2 {
        return false;
    }
    before.dot(after) <= FLIP_COS * (l0 * l1).sqrt()
}
