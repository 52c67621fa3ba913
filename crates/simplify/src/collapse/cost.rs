//! What a collapse costs and what each vertex proposes: the kept vertex's placement and
//! its quadric error, the texture term, the lift and the drift that bound the cost from
//! below, the key that ranks it, and the error the collapse reports.

use meshwalk_geom::{closest_point_on_triangle, Vec2, Vec3};

use super::validity::live;
use super::{Engine, Proposal, NO_PROPOSAL};
use crate::classify::{BORDER, FEATURE, LOCKED};
use crate::quadric::LANES;
use crate::weld::{FanEntry, Topology, NONE};

/// Raw costs closer than this (squared fraction of the bbox diagonal: an error of 3e-8)
/// are a tie between placements — rounding, not geometry.
const PLACEMENT_TIE: f32 = 1e-15;

/// How much of a vertex's accumulated drift its next collapse is charged (see
/// [`Engine::with_drift`]). Measured with `compare`, our Hausdorff over meshoptimizer's
/// on eight shared models at 50, 25 and 10 % (geometric mean, and the cells no worse):
/// 0.644 and 20 of 24 without; 0.640 and 21 at 0.45 and 0.5 (bunny at 10 % passes,
/// 0.208 → 0.176 % against 0.200 %); 0.644 and 20 at 0.35, 0.660 and 20 at 0.6, 0.651
/// and 19 at 0.75. Only the late collapses of a run change: at 50 % no model's error does.
const DRIFT_WEIGHT: f32 = 0.5;

impl Engine {
    /// Where collapsing x onto y puts the kept vertex, and the raw cost: the error
    /// the collapse adds, Q_x(p) + Q_y(p) − Q_y(p_y), over x's weight. For a half-edge
    /// collapse (p = p_y) that is Q_x(p_y) / w_x: the weighted mean squared distance
    /// from y's position to the planes merged into x so far; the target's own error
    /// Q_y(p_y) was paid by earlier collapses. A full collapse (optimal placement, only
    /// between two plain vertices — a border, seam, crease or material vertex stays on
    /// its feature) tries the minimiser of Q_x + Q_y (eq. 5), the midpoint and p_y and
    /// keeps the cheapest, so it never costs more than the half-edge collapse. A
    /// minimiser farther than an edge length from the midpoint is refused: there the
    /// system is near-singular and its solution a numerical accident.
    #[inline]
    pub(super) fn placement(&self, x: u32, y: u32) -> (Vec3, f32) {
        let qx = &self.quadric[x as usize];
        let ox = self.origin[x as usize];
        let py = self.position[y as usize];
        let weight = qx.weight;
        let normalise = |sum: f32| {
            let raw = if weight > 0.0 { sum / weight } else { 0.0 };
            if raw.is_finite() {
                raw.max(0.0)
            } else {
                f32::INFINITY
            }
        };
        let endpoint = (py, normalise(qx.eval(py - ox) + self.uv_error(x, y, py)));
        let plain =
            (self.flags[x as usize] | self.flags[y as usize]) & (BORDER | FEATURE | LOCKED) == 0;
        if !self.optimal || !plain {
            return endpoint;
        }
        // Q_x + Q_y in y's frame.
        let oy = self.origin[y as usize];
        let qy = &self.quadric[y as usize];
        let mut q = qx.moved(oy - ox);
        q.add(qy);
        let own = qy.eval(py - oy);
        let px = self.position[x as usize];
        let mid = (px + py) * 0.5;
        let mut best = endpoint;
        // Only a clear gain moves the vertex: in a flat or evenly curved region every
        // placement costs the same up to rounding, and the endpoint (which keeps the
        // input position and its attributes exact) wins the tie.
        let mut consider = |p: Vec3| {
            let raw = normalise(q.eval(p - oy) - own + self.uv_error(x, y, p));
            if raw < best.1 * (1.0 - 1e-4) - PLACEMENT_TIE {
                best = (p, raw);
            }
        };
        consider(mid);
        if let Some(m) = q.minimiser() {
            let p = oy + m;
            if p.distance_squared(mid) <= px.distance_squared(py) {
                consider(p);
            }
        }
        best
    }

    /// The texture part of collapsing x onto y with the kept vertex at `p`: for each copy
    /// of x on the edge's triangles, its [`crate::quadric::UvQuadric`] at `p` with the UV of y's copy in
    /// the same triangle — the UV x's corners take — and, if `p` is not y's position (a
    /// full collapse), what y's copies add by moving there. 0 unless attribute-aware.
    fn uv_error(&self, x: u32, y: u32, p: Vec3) -> f32 {
        if self.uv_quadric.is_empty() {
            return 0.0;
        }
        let ca = &self.topo.corner_attribute;
        let (ox, oy, py) = (
            self.origin[x as usize],
            self.origin[y as usize],
            self.position[y as usize],
        );
        let mut seen = [NONE; 4];
        let mut error = 0.0;
        for &e in self.fans.of(x) {
            let Some((a, b)) = live(&self.vertex_remap, e) else {
                continue;
            };
            if a != y && b != y {
                continue;
            }
            let (c1, c2) = Topology::others(e.corner);
            let (xc, yc) = (ca[e.corner as usize], ca[if a == y { c1 } else { c2 }]);
            // A copy of x meets the edge in one or two triangles; count it once.
            match seen.iter().position(|&s| s == xc || s == NONE) {
                Some(k) if seen[k] == xc => continue,
                Some(k) => seen[k] = xc,
                None => {}
            }
            let (xc, yc) = (xc as usize, yc as usize);
            error += self.uv_quadric[xc].eval(p - ox, self.uv[yc] - self.uv[xc]);
            if p != py {
                let qy = &self.uv_quadric[yc];
                error += qy.eval(p - oy, Vec2::ZERO) - qy.eval(py - oy, Vec2::ZERO);
            }
        }
        error
    }

    /// [`Engine::uv_error`]'s term for the triangle of fan entry `e` of x, whose next
    /// corner is y, with x (origin `ox`) moved onto y at `py`.
    #[inline]
    fn uv_error_in(&self, e: FanEntry, ox: Vec3, py: Vec3) -> f32 {
        let ca = &self.topo.corner_attribute;
        let (xc, yc) = (
            ca[e.corner as usize] as usize,
            ca[Topology::others(e.corner).0] as usize,
        );
        self.uv_quadric[xc].eval(py - ox, self.uv[yc] - self.uv[xc])
    }

    /// Cost of collapsing x onto y by its quadrics alone: (key, raw cost); the lift is
    /// counted where the collapse is proposed or checked. The key ranks the collapse: the
    /// raw cost (a weighted *mean* squared distance) times w_x^(1 − α) — the added
    /// error over w_x^α rather than w_x — and times the feature weight when x is a
    /// border (outline) vertex, or the inner feature weight when x is on other feature
    /// edges only.
    ///
    /// α, the power of the moved vertex's accumulated weight w_x that a collapse's added
    /// error is divided by to rank it: 3/4 (computed as w_x^(1 − α) times the mean, with
    /// two square roots). α = 1 ranks by the weighted mean squared distance
    /// (meshoptimizer), which lets a vertex that has already absorbed much surface keep
    /// moving cheaply — its own planes dilute each new one — and concentrates error where
    /// collapses pile up; α = 0 ranks by the summed error and over-protects large merged
    /// regions. In between spreads collapses more evenly over the surface, which is what
    /// bounds the Hausdorff error. Measured with `compare` on the five benchmark models
    /// at 25 % and 10 % (geometric mean of our Hausdorff over meshoptimizer's): endpoint
    /// 0.91 at α = 1, 0.79 at 3/4, 0.88 at 1/2. Full collapses
    /// did best at 1/2 (0.65) before collapses paid their lift and the inner features
    /// went unweighed; since, 3/4 does better for them too: 0.601 against 0.644 at 1/2
    /// and 0.610 at 1 (and at or under Open3D on all ten cells, where 1/2 missed beetle
    /// at 10 %). `Simplified::error` and `Target::MaxError` use the mean (α = 1)
    /// regardless.
    #[inline]
    pub(super) fn cost(&self, x: u32, y: u32) -> (f32, f32) {
        let raw = self.with_drift(x, self.placement(x, y).1);
        (self.key(x, raw), raw)
    }

    /// The lift of collapsing x onto y with the kept vertex at `p`: the squared distance
    /// from x to the farthest plane of the faces the collapse makes of x's faces off the
    /// edge. The quadric measures the other way round — how far `p` lies from x's planes
    /// — and at a tip or a thin ridge that is small while the tip itself is cut off: the
    /// faces of a sharp cone nearly contain a point down its side. The lift is the height
    /// of what the collapse cuts off, and a collapse costs at least that much. Measured
    /// with `compare` on nine shared models at 50, 25 and 10 % (geometric mean of our
    /// Hausdorff over meshoptimizer's): 0.754 without, 0.673 with it (0.858 → 0.736 on
    /// the benchmark's ten cells). The nearest plane instead of the farthest, or the
    /// distance to the nearest new triangle, did worse on seven and nine of the ten.
    ///
    /// Only at a pass start, where every fan entry is live and unremapped.
    pub(super) fn lift_of(&self, x: u32, y: u32, p: Vec3) -> f32 {
        let position = &self.position[..];
        let px = position[x as usize];
        let mut lift = 0.0f32;
        debug_assert!(self.collapsed.is_empty());
        for &e in self.fans.of(x) {
            if e.next != y && e.prev != y {
                let (pa, pb) = (position[e.next as usize], position[e.prev as usize]);
                lift = larger(lift, height2((pa - p).cross(pb - p), px - p));
            }
        }
        lift
    }

    /// The raw cost `raw` of collapsing x onto y at `p` with the collapse's lift
    /// counted (see [`Engine::with_lift`]).
    fn lifted(&self, x: u32, y: u32, p: Vec3, raw: f32) -> f32 {
        let mut lift = self.lift_of(x, y, p);
        if p != self.position[y as usize] {
            // A full collapse moves y too, and lifts y off the faces it makes of its own.
            lift = lift.max(self.lift_of(y, x, p));
        }
        self.with_lift(x, y, p, raw, lift)
    }

    /// The raw cost `raw` of collapsing x onto y at `p` with its lift counted: the
    /// geometric part is at least `lift`, and the texture part adds to it.
    pub(super) fn with_lift(&self, x: u32, y: u32, p: Vec3, raw: f32, lift: f32) -> f32 {
        let weight = self.quadric[x as usize].weight;
        let uv = if self.uv_quadric.is_empty() || weight <= 0.0 {
            0.0
        } else {
            self.uv_error(x, y, p) / weight
        };
        if lift <= raw - uv {
            raw
        } else {
            lift + uv
        }
    }

    /// The raw cost `raw` of a collapse of x with x's accumulated drift counted: at least
    /// [`DRIFT_WEIGHT`] × (x's drift + `raw`). A vertex removed early is represented
    /// afterwards only by its planes in the quadric of the vertex it went to, diluted
    /// among all the others there; each later collapse of that vertex moves the surface
    /// by its own small cost, and along a chain the moves add up (bunny at 10 %: a vertex
    /// three collapses deep, of 0.04, 0.10 and 0.11 % of the diagonal each, ended 0.21 %
    /// from the result, above every collapse's reported error). Summing the squared
    /// steps assumes that they point in unrelated directions, and the weight that the
    /// quadric already sees part of them.
    #[inline]
    fn with_drift(&self, x: u32, raw: f32) -> f32 {
        raw.max(DRIFT_WEIGHT * (self.drift2[x as usize] + raw))
    }

    /// The key of a collapse of x with raw cost `raw` (see [`Engine::cost`]).
    #[inline]
    pub(super) fn key(&self, x: u32, raw: f32) -> f32 {
        let w = self.quadric[x as usize].weight;
        let mut key = raw * w.sqrt().sqrt();
        let flags = self.flags[x as usize];
        if flags & BORDER != 0 {
            key *= self.feature_weight;
        } else if flags & FEATURE != 0 {
            key *= self.inner_feature_weight;
        }
        if key.is_finite() {
            key
        } else {
            raw
        }
    }

    /// x's cheapest collapse over its neighbours at the pass start. Exact ties (flat
    /// regions cost 0 everywhere) go to the shortest edge: by vertex order, one vertex
    /// would swallow its whole flat neighbourhood into a fan that then refuses every
    /// further collapse. An interior vertex meets each neighbour as the next corner of
    /// one of its triangles; a border vertex also needs the previous corners.
    pub(super) fn propose(&self, x: u32) -> Option<Proposal> {
        let flags = self.flags[x as usize];
        if flags & LOCKED != 0 {
            return None;
        }
        // Candidates are ranked by Q_x(p_y) alone: the normalisation and the feature
        // weight are the same for every y, so they are applied once, to the winner.
        let q = &self.quadric[x as usize];
        let (px, ox) = (self.position[x as usize], self.origin[x as usize]);
        let (mut best, mut best_sum, mut best_length) = (NONE, f32::INFINITY, f32::INFINITY);
        // Where the best collapse puts the kept vertex.
        let mut placed = Vec3::ZERO;
        // `uv`: the texture term when the caller has it at hand.
        let mut consider = |y: u32, uv: Option<f32>| {
            let py = self.position[y as usize];
            let (p, sum) = if self.optimal {
                self.placement(x, y)
            } else {
                (
                    py,
                    q.eval(py - ox) + uv.unwrap_or_else(|| self.uv_error(x, y, py)),
                )
            };
            if sum <= best_sum {
                let length = px.distance_squared(py);
                if sum < best_sum || length < best_length {
                    (best, best_sum, best_length, placed) = (y, sum, length, p);
                }
            }
        };
        let fan = self.fans.of(x);
        if flags & BORDER == 0 && !self.optimal && self.uv_quadric.is_empty() && fan.len() <= LANES
        {
            // Most fans: all candidates evaluated at once, then picked in fan order as
            // `consider` would.
            let (mut dx, mut dy, mut dz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
            for (k, e) in fan.iter().enumerate() {
                let d = self.position[e.next as usize] - ox;
                (dx[k], dy[k], dz[k]) = (d.x, d.y, d.z);
            }
            let sums = q.eval_lanes(&dx, &dy, &dz);
            for (e, &sum) in fan.iter().zip(&sums) {
                if sum <= best_sum {
                    let py = self.position[e.next as usize];
                    let length = px.distance_squared(py);
                    if sum < best_sum || length < best_length {
                        (best, best_sum, best_length, placed) = (e.next, sum, length, py);
                    }
                }
            }
        } else if flags & BORDER == 0 {
            // A vertex on no feature edge has one attribute copy, so the one triangle
            // where y follows x gives the texture term (as `uv_error` would find it).
            let single_copy = flags & FEATURE == 0 && !self.uv_quadric.is_empty();
            for e in fan {
                let uv =
                    single_copy.then(|| self.uv_error_in(*e, ox, self.position[e.next as usize]));
                consider(e.next, uv);
            }
        } else {
            // A border vertex slides only along its boundary (meshoptimizer's rule),
            // never inwards nor across to another boundary: onto a neighbour y whose
            // edge x–y is not shared by exactly two triangles. At the pass start every
            // fan entry is live and unremapped, so that is y appearing once, or three
            // times or more, among the fan's next and previous corners: counted in one
            // sort of those rather than a sweep of the fan per candidate.
            // Most fans fit in a stack buffer; a proposal allocates only for the rest.
            let (mut stack, mut heap) = ([NONE; 2 * LANES], Vec::new());
            let neighbours: &mut [u32] = if fan.len() <= LANES {
                &mut stack[..2 * fan.len()]
            } else {
                heap.resize(2 * fan.len(), NONE);
                &mut heap
            };
            for (pair, e) in neighbours.chunks_exact_mut(2).zip(fan) {
                pair.copy_from_slice(&[e.next, e.prev]);
            }
            neighbours.sort_unstable();
            let mut along = neighbours
                .chunk_by(|a, b| a == b)
                .filter(|run| run.len() != 2);
            if let (Some(&[y1]), Some(&[y2]), None) = (along.next(), along.next(), along.next()) {
                if self.bounds_triangular_hole(x, y1, y2) {
                    return self.propose_closing(x, [y1, y2]);
                }
            }
            for run in neighbours.chunk_by(|a, b| a == b) {
                if run.len() != 2 {
                    consider(run[0], None);
                }
            }
        }
        if best == NONE {
            return None;
        }
        let weight = q.weight;
        let raw = if self.optimal {
            best_sum
        } else if weight > 0.0 {
            // As `placement` normalises Q_x(p_y).
            let mean = best_sum / weight;
            if mean.is_finite() {
                mean
            } else {
                f32::INFINITY
            }
        } else {
            0.0
        };
        let raw = self.with_drift(x, self.lifted(x, best, placed, raw));
        let key = self.key(x, raw);
        key.is_finite().then_some(Proposal {
            key,
            raw,
            from: x,
            to: best,
        })
    }

    /// Whether border vertex x with boundary edges to y1 and y2 (and no others) is a
    /// corner of a triangular hole: y1–y2 is a boundary edge too, of a triangle other
    /// than one on x. Only at a pass start, where every fan entry is live.
    fn bounds_triangular_hole(&self, x: u32, y1: u32, y2: u32) -> bool {
        let mut thirds = self.fans.of(y1).iter().filter_map(|e| {
            (e.next == y2)
                .then_some(e.prev)
                .or((e.prev == y2).then_some(e.next))
        });
        matches!((thirds.next(), thirds.next()), (Some(third), None) if third != x)
    }

    /// The proposal of x, a corner of a triangular hole whose other corners are `ys`:
    /// every collapse along its boundary closes the hole (see [`Engine::keeps_link`]),
    /// and costs what closing it moves the surface by, not what its quadric says. Its
    /// boundary's constraint planes hold x to a rim that the collapse does away with,
    /// and they charge about the hole's height (three inradii) at ten times a face's
    /// weight, so that a pinhole on a smooth surface outlived everything around it.
    /// The cost is the larger of the hole's depth (see [`inradius2`]) and the lift.
    fn propose_closing(&self, x: u32, ys: [u32; 2]) -> Option<Proposal> {
        let position = |v: u32| self.position[v as usize];
        let (px, depth2) = (
            position(x),
            inradius2(position(x), position(ys[0]), position(ys[1])),
        );
        let cost = |y: u32| larger(depth2, self.lift_of(x, y, position(y)));
        let [a, b] = ys.map(|y| (cost(y), px.distance_squared(position(y)), y));
        let (raw, _, to) = if (b.0, b.1) < (a.0, a.1) { b } else { a };
        let raw = self.with_drift(x, raw);
        let key = self.key(x, raw);
        key.is_finite().then_some(Proposal {
            key,
            raw,
            from: x,
            to,
        })
    }

    /// Brings x's cached proposal up to date (see [`Engine::stale`]).
    pub(super) fn refresh(&mut self, x: u32) {
        if std::mem::take(&mut self.stale[x as usize]) {
            self.cached[x as usize] = self.propose(x).unwrap_or(NO_PROPOSAL);
        }
    }

    /// The error that the collapse of w onto u which [`Engine::valid`] just accepted, of
    /// raw cost `raw`, reports (see `Simplified::error`): that cost, or if larger, for w
    /// on a feature its squared distance from the nearest new triangle (a thin slab cut
    /// to a tetrahedron: 0.19 → 0.44 of the diagonal, what `compare` measures; cow at
    /// 25 %: measured over reported 1.27 → 1.00), and for a full collapse each endpoint's
    /// mean squared distance from its own merged planes at the new position. The raw cost
    /// ranks a full collapse by the error it *adds*, over the removed vertex's weight;
    /// once u has moved, the surface it stood for lies that far from it as well (measured
    /// over reported: spot at 25 % 1.33 → 1.15, bunny at 10 % 1.22 → 1.11).
    pub(super) fn reported_cost(&self, w: u32, u: u32, raw: f32) -> f32 {
        let p = self.placed;
        // Off a feature the new faces' planes cut through where w was, and w's distance
        // from them is what the cost measured; at a crease or a border the surface ends
        // or turns there, and w may lie far beyond the new triangles within their planes
        // (a thin slab's far corner). Counted off the features too, it changed no shared
        // model's reported error.
        let raw = if self.flags[w as usize] & (FEATURE | BORDER) != 0 {
            raw.max(self.distance2_to_new_faces(w, p))
        } else {
            raw
        };
        if p == self.position[u as usize] {
            return raw;
        }
        let mean = |v: u32| {
            let q = &self.quadric[v as usize];
            if q.weight > 0.0 {
                q.eval(p - self.origin[v as usize]) / q.weight
            } else {
                0.0
            }
        };
        raw.max(mean(w)).max(mean(u))
    }

    /// Squared distance from w to the nearest of the faces the collapse that
    /// [`Engine::valid`] just accepted makes of w's (w moved to `p`).
    fn distance2_to_new_faces(&self, w: u32, p: Vec3) -> f32 {
        let position = |v: u32| self.position[v as usize].as_dvec3();
        let (pw, p) = (position(w), p.as_dvec3());
        let nearest = (self.w_fan.iter())
            .map(|&(_, a, b)| {
                closest_point_on_triangle(p, position(a), position(b), pw).distance_squared(pw)
            })
            .fold(f64::INFINITY, f64::min);
        if nearest.is_finite() {
            nearest as f32
        } else {
            0.0
        }
    }
}

/// The larger of `a` and `b`, or `a` if `b` is NaN: `a.max(b)` for an `a` that is never
/// NaN, in one `maxss`, where `f32::max` spends five more instructions on NaN in the
/// loops over every fan triangle of every proposal and check.
#[inline(always)]
pub(super) fn larger(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// Squared height over a plane with (scaled) normal `normal` of the point `offset` from
/// a point of the plane; 0 if the normal is zero.
#[inline]
pub(super) fn height2(normal: Vec3, offset: Vec3) -> f32 {
    let l = normal.length_squared();
    if l > 0.0 {
        let d = normal.dot(offset);
        d * d / l
    } else {
        0.0
    }
}

/// The squared inradius of triangle (a, b, c): the distance from its farthest inner
/// point (the incentre) to its edges, twice its area over its perimeter.
pub(super) fn inradius2(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let twice_area2 = (b - a).cross(c - a).length_squared();
    let perimeter = a.distance(b) + b.distance(c) + c.distance(a);
    if perimeter > 0.0 {
        twice_area2 / (perimeter * perimeter)
    } else {
        0.0
    }
}
