//! Half-edge collapse ordered by quadric error, in passes (the paper's §2, eq. 4 and 6;
//! the pass structure is meshoptimizer's, `simplifier.cpp`).
//!
//! A pass:
//! 1. rebuilds the vertex fans (flat arrays, [`Fans`]) from the live triangles;
//! 2. lets every vertex x whose neighbourhood changed propose its cheapest collapse
//!    x → y over its neighbours (the others keep their proposal), costed as the error
//!    of moving x to y: Q_x(p_y) / w_x, x's accumulated quadric at y's position over
//!    its weight (one quadric evaluation per directed edge). The target's own error
//!    Q_y(p_y) is not a cost of this collapse — it was paid when y's earlier collapses
//!    were ranked — and counting it again made every collapse onto a vertex that had
//!    already absorbed others look dear (meshoptimizer ranks the same way). The winner
//!    costs at least its *lift*, the squared distance from x to the planes of the faces
//!    it makes (see [`Engine::lift_of`]): the quadric alone lets a tip be cut off; and
//!    at least half the drift that x has accumulated plus half its own (see
//!    [`Engine::with_drift`]): the quadric alone lets small moves add up along a chain. A
//!    border vertex may only slide along its boundary; a vertex where boundaries meet or
//!    end does not move at all (see `classify`);
//! 3. sorts the proposals by cost (radix sort on the f32 bits: exact order up to f32,
//!    ties in vertex order — deterministic);
//! 4. applies them cheapest first. A collapse *locks* both its endpoints for the rest of
//!    the pass, so each vertex moves or receives at most once, and the cost of every
//!    proposal whose endpoints are both unlocked is still exact — but for its lift,
//!    which a neighbour's collapse can raise: validity (link condition, which lets a
//!    triangular hole close, flips, orientation against the input, seams) is tested
//!    only for the proposal about to be applied, measuring the lift again, and one
//!    that grew is put back at its new cost. A collapse rewrites w's corners to u's at
//!    once and marks the triangles on the edge dead;
//! 5. stops at the triangle target, the error bound, or when proposals get dearer than
//!    the cost at which the pass would have met its goal (so that a pass does not run
//!    far ahead of the greedy order).
//!
//! Within a pass the fans are those of the pass start; the current mesh is those fans
//! read through `vertex_remap` (w → u for each collapse done), skipping triangles that
//! became degenerate. That is exact for the two unlocked endpoints of a proposal: no
//! vertex has been merged into either of them, so their pass-start fans, remapped, are
//! their current fans.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use meshwalk_geom::{closest_point_on_triangle, DVec3, Vec2, Vec3};

use crate::classify::{border_flags, classify, face_normal, BORDER, FEATURE, LOCKED};
use crate::orientation::InputFaces;
use crate::quadric::{uv_gradients, Quadric, UvQuadric, LANES};
use crate::reseat::{Regions, Surface};
use crate::weld::{FanEntry, Fans, Topology, NONE};
use crate::{Refusals, Stop};

/// meshoptimizer's flip threshold: a face may turn by at most ~75° (cos = 0.25) in one
/// collapse. The pure test (cos > 0) lets a chain of near-90° turns fold a face over.
const FLIP_COS: f32 = 0.25;

/// Twice-area² below which a face counts as degenerate: an area of 1e-14 of the squared
/// bbox diagonal, far below anything a viewer resolves and above f32 rounding of it.
const DEGENERATE_AREA2: f32 = 1e-28;

/// A face no higher over its longest edge than this many f32 ulps of the input's largest
/// coordinate counts as degenerate too: the output keeps the input's f32 coordinates,
/// whose rounding can flatten such a face to zero area (a CAD model far from its origin
/// had one).
const DEGENERATE_HEIGHT_ULPS: f32 = 4.0;

/// Constraint-plane weight per unit edge length: boundaries 10, seams and material
/// edges 0.5 on each of their two sides (meshoptimizer's factors). An open border is the
/// outline itself; a seam only a line on a surface that the face planes already hold.
const BORDER_PLANE_WEIGHT: f64 = 10.0;
const SEAM_PLANE_WEIGHT: f64 = 0.5;

/// Most attribute copies of one welded vertex that a collapse carries along; a vertex
/// where more charts meet stays where it is.
const MAX_COPIES: usize = 16;

/// When a vertex's cheapest collapse is refused, this many of its next cheapest are
/// tried. Refusals come in runs (a fan whose every collapse would flip), so trying all
/// of a high-valence vertex's neighbours costs much and rarely finds one.
const MAX_TRIES: usize = 8;

/// A pass stops once proposals cost more than this times the cost of the proposal at
/// which the pass's goal would be met if none were locked (meshoptimizer's factor): with
/// about a third of proposals locked by earlier ones, the goal's cost is reached early.
const PASS_ERROR_FACTOR: f32 = 1.0;

/// How much of a vertex's accumulated drift its next collapse is charged (see
/// [`Engine::with_drift`]). Measured with `compare`, our Hausdorff over meshoptimizer's
/// on eight shared models at 50, 25 and 10 % (geometric mean, and the cells no worse):
/// 0.644 and 20 of 24 without; 0.640 and 21 at 0.45 and 0.5 (bunny at 10 % passes,
/// 0.208 → 0.176 % against 0.200 %); 0.644 and 20 at 0.35, 0.660 and 20 at 0.6, 0.651
/// and 19 at 0.75. Only the late collapses of a run change: at 50 % no model's error does.
const DRIFT_WEIGHT: f32 = 0.5;

/// With [`Settings::steady_passes`], the farthest a pass's goal ranks among the
/// proposals, as a fraction of the live triangles (so that a pass aims at removing about a
/// fifth of them). Along a run to nothing, the error at each triangle count is then
/// about what a run to that count reaches: bunny at 50 % and 10 %, `compare` 0.048 and
/// 0.204 % of the diagonal against 0.050 and 0.176 % (without: 0.31 and 0.63 %); 0.05
/// and 0.2 planned fzk_haus's and koupelna's levels the same.
const STEADY_PASS_RANK: f64 = 0.1;

/// Fewest proposals that [`Engine::sort_proposals`] radix-sorts.
const RADIX_SORT_MIN: usize = 4096;

/// Raw costs closer than this (squared fraction of the bbox diagonal: an error of 3e-8)
/// are a tie between placements — rounding, not geometry.
const PLACEMENT_TIE: f32 = 1e-15;

/// What a run asks for.
pub(crate) struct Settings {
    /// Full collapses to the quadric's minimiser where both endpoints are plain
    /// (`Placement::Optimal`), else half-edge collapses.
    pub(crate) optimal: bool,
    pub(crate) target_triangles: usize,
    /// Largest raw (unweighted) cost a collapse may have: squared relative error.
    pub(crate) max_cost: f32,
    /// Cost multiplier for moving a vertex on an outline (border) edge.
    pub(crate) feature_weight: f32,
    /// Cost multiplier for moving a vertex on inner feature edges only.
    pub(crate) inner_feature_weight: f32,
    pub(crate) crease_cos: f64,
    pub(crate) keep_seams: bool,
    /// Weight of the texture-coordinate error against the geometric one (0: off).
    pub(crate) uv_weight: f32,
    /// Whether every changed face must also face the way the input's nearest face does.
    pub(crate) strict_orientation: bool,
    /// Whether to log every collapse (for a progressive mesh or an error profile).
    pub(crate) record: bool,
    /// Whether each region's kept vertex is re-chosen once the run is over
    /// (`crate::reseat`): half-edge collapses only, and not in a recorded run, whose
    /// stream must rebuild it exactly.
    pub(crate) reseat: bool,
    /// Whether every state the run passes through must be about as good a simplification
    /// as a run to it would make (see [`STEADY_PASS_RANK`]), not only its result. A pass
    /// aims at its share of the goal, and towards a far target the first passes' goal
    /// ranks beyond every proposal: they apply each one whose endpoints are free, however
    /// dear, and the run only evens out later (the tuned passes do best at the target
    /// itself, so only a progressive stream and an error profile ask for this).
    pub(crate) steady_passes: bool,
}

/// One collapse, as what undoing it takes (in input triangles and input vertices).
pub(crate) struct Undo {
    /// Triangles the collapse removed, with their corners just before it.
    pub(crate) restored: Vec<(u32, [u32; 3])>,
    /// Corners it moved onto the kept vertex: (triangle, corner 0..3, input vertex the
    /// corner had before).
    pub(crate) reassigned: Vec<(u32, u8, u32)>,
    /// The error the collapse reported (a squared relative distance; see
    /// [`Engine::reported_cost`]).
    pub(crate) error: f32,
}

/// What a run produced.
pub(crate) struct Outcome {
    /// The live triangles only, in input order.
    pub(crate) topology: Topology,
    /// Largest raw cost among the collapses done.
    pub(crate) max_cost: f32,
    pub(crate) stop: Stop,
    /// What refused the last pass's collapses, if the run stopped for want of a valid one.
    pub(crate) refused: Refusals,
    /// Final working position of each welded vertex that a full collapse moved (`None`
    /// for the rest, which stand where the input put them).
    pub(crate) moved: Vec<Option<Vec3>>,
    /// Every collapse in order, when [`Settings::record`] asked for it.
    pub(crate) log: Vec<Undo>,
}

/// The rule that refuses a collapse (counted in [`Refusals`]).
#[derive(Clone, Copy, Debug)]
enum Refusal {
    Topology,
    Seams,
    Faces,
}

/// A vertex's proposal: collapse `from` onto `to` at heap `key`, with raw cost `raw`
/// (see [`Engine::cost`]).
#[derive(Clone, Copy)]
struct Proposal {
    key: f32,
    raw: f32,
    from: u32,
    to: u32,
}

const NO_PROPOSAL: Proposal = Proposal {
    key: f32::INFINITY,
    raw: f32::INFINITY,
    from: NONE,
    to: NONE,
};

pub(crate) struct Engine {
    topo: Topology,
    fans: Fans,
    /// Each vertex's quadric, in the frame whose origin is `origin[v]`.
    quadric: Vec<Quadric>,
    /// Normalised input position of each vertex, in f32.
    origin: Vec<Vec3>,
    /// Current position of each vertex: its origin, except where a full collapse moved it.
    position: Vec<Vec3>,
    /// Unit normal of each working triangle's input triangle (zero if that was
    /// degenerate), kept in step with the working triangles.
    source_normal: Vec<Vec3>,
    flags: Vec<u8>,
    /// Welded vertex → the vertex it collapsed onto in this pass (itself if none).
    vertex_remap: Vec<u32>,
    /// Vertices collapsed in this pass.
    collapsed: Vec<u32>,
    locked: Vec<bool>,
    /// Vertices whose every collapse was refused; they propose nothing until a collapse
    /// changes their neighbourhood (or a relaxed pass looks at everything once more).
    refused: Vec<bool>,
    /// Each vertex's proposal as last computed ([`NO_PROPOSAL`] for none), and whether a
    /// collapse has since changed what it depends on: the vertex's quadric, its flags or
    /// its faces (a neighbour replaced or moved), and with them its lift. Only stale
    /// vertices propose anew at a pass start, so the passes after the first touch only
    /// the neighbourhoods the previous pass changed.
    cached: Vec<Proposal>,
    stale: Vec<bool>,
    live_triangles: usize,
    mark: Vec<u32>,
    stamp: u32,
    /// Attribute copy of the removed vertex → copy of the kept one, for the collapse that
    /// the last successful [`Engine::valid`] checked.
    map: Vec<(u32, u32)>,
    proposals: Vec<Proposal>,
    /// Scratch for [`Engine::sort_proposals`].
    sorted: Vec<Proposal>,
    /// Scratch for [`Engine::try_alternatives`]: (key, squared length, to, raw).
    alternatives: Vec<(f32, f32, u32, f32)>,
    /// Proposals put off within a pass: (key bits, from, to, raw bits).
    deferred: BinaryHeap<Reverse<(u32, u32, u32, u32)>>,
    feature_weight: f32,
    inner_feature_weight: f32,
    /// The largest error a collapse may report (see [`Engine::reported_cost`]).
    max_cost: f32,
    /// Whether a collapse of this pass was held back by `max_cost`.
    bound_hit: bool,
    max_cost_done: f32,
    max_key_done: f32,
    keep_seams: bool,
    optimal: bool,
    /// UV of each attribute copy (input vertex), and its texture-coordinate quadric
    /// ([`UvQuadric`], in the frame of its welded vertex's origin and its own UV); both
    /// empty unless the cost is attribute-aware.
    uv: Vec<Vec2>,
    uv_quadric: Vec<UvQuadric>,
    /// The input's faces, for [`Settings::strict_orientation`].
    input_faces: Option<InputFaces>,
    /// Where the collapse that the last successful [`Engine::valid`] checked puts u, and
    /// its raw cost by the quadrics alone (see [`Engine::placement`]).
    placed: Vec3,
    placed_cost: f32,
    /// The lift (see [`Engine::lift_of`]) of the collapse that the last successful
    /// [`Engine::valid`] checked, on the faces as they are now.
    lift: f32,
    /// Squared height below which a face is degenerate (see [`DEGENERATE_HEIGHT_ULPS`]).
    min_height2: f32,
    /// Scratch for [`Engine::valid`]: the triangles on the edge.
    edge_triangles: Vec<u32>,
    /// The third corner of the triangular hole that the collapse the last successful
    /// [`Engine::valid`] checked closes, or [`NONE`] (see [`Engine::keeps_link`]).
    closes_hole: u32,
    /// For that collapse, the triangles that come to share the new interior edge u–c
    /// (w's and u's), each as its corners after w or u in winding order.
    hole_sides: [(u32, u32); 2],
    /// What refused collapses in this pass (see [`Refusals`]).
    refusals: Refusals,
    /// Vertices whose last boundary edges a closed hole may have taken: their border
    /// flags are worked out again at the next pass start.
    unbordered: Vec<u32>,
    /// Scratch for [`Engine::valid`]: w's live triangles off the edge, as (corner, the
    /// other two current vertices).
    w_fan: Vec<(u32, u32, u32)>,
    record: bool,
    log: Vec<Undo>,
    /// Each vertex's accumulated drift: over the chains of collapses merged into it, the
    /// largest sum of their squared costs (see [`Engine::with_drift`]).
    drift2: Vec<f32>,
    /// The regions the collapses merged, for re-choosing their kept vertices at the end
    /// (`crate::reseat`): half-edge collapses whose run is not recorded.
    regions: Option<Regions>,
    /// With `regions`: the fans of the run's start, which list each vertex's input faces
    /// for re-seating; kept by the first rebuild.
    input_fans: Option<Fans>,
}

impl Engine {
    pub(crate) fn new(topo: Topology, uvs: Option<&[Vec2]>, settings: &Settings) -> Engine {
        let n = topo.position.len();
        let mut fans = Fans::default();
        fans.rebuild(&topo.corner_vertex, n);
        let triangles = topo.triangle_count();
        let mut unit_normals = Vec::with_capacity(triangles);
        let mut quadric = vec![Quadric::default(); n];
        for t in 0..triangles {
            let normal = face_normal(&topo, t);
            let length = normal.length();
            if length > 0.0 {
                let unit = normal / length;
                unit_normals.push(unit.as_vec3());
                // Each corner's quadric is in that corner's frame, where the face's
                // plane passes through the origin.
                let q = Quadric::from_plane(unit, 0.0, length.sqrt());
                for k in 0..3 {
                    quadric[topo.corner_vertex[3 * t + k] as usize].add(&q);
                }
            } else {
                unit_normals.push(Vec3::ZERO);
            }
        }
        let classified = classify(&topo, &fans, &unit_normals, settings.crease_cos);
        for &(c, border) in &classified.constrained {
            let t = (c / 3) as usize;
            let (c_b, _) = Topology::others(c);
            let (a, b) = (
                topo.corner_vertex[c as usize] as usize,
                topo.corner_vertex[c_b] as usize,
            );
            let edge = topo.position[b] - topo.position[a];
            let normal = unit_normals[t].as_dvec3();
            if normal == DVec3::ZERO {
                continue;
            }
            let Some(perpendicular) = edge.cross(normal).try_normalize() else {
                continue;
            };
            let factor = if border {
                BORDER_PLANE_WEIGHT
            } else {
                SEAM_PLANE_WEIGHT
            };
            let weight = edge.length() * factor;
            // Through a and b: offset 0 in both frames.
            let q = Quadric::from_plane(perpendicular, 0.0, weight);
            quadric[a].add(&q);
            quadric[b].add(&q);
        }
        let origin: Vec<Vec3> = topo.position.iter().map(|p| p.as_vec3()).collect();
        let regions = settings.reseat.then(|| Regions::new(&topo));
        Engine {
            fans,
            quadric,
            position: origin.clone(),
            origin,
            source_normal: unit_normals,
            flags: classified.flags,
            vertex_remap: (0..n as u32).collect(),
            collapsed: Vec::new(),
            locked: vec![false; n],
            refused: vec![false; n],
            cached: vec![NO_PROPOSAL; n],
            stale: vec![true; n],
            live_triangles: topo.triangle_count(),
            mark: vec![0; n],
            stamp: 0,
            map: Vec::with_capacity(MAX_COPIES),
            proposals: Vec::with_capacity(n),
            sorted: Vec::with_capacity(n),
            alternatives: Vec::with_capacity(32),
            deferred: BinaryHeap::new(),
            feature_weight: settings.feature_weight,
            inner_feature_weight: settings.inner_feature_weight,
            max_cost: settings.max_cost,
            bound_hit: false,
            max_cost_done: 0.0,
            max_key_done: 0.0,
            keep_seams: settings.keep_seams,
            uv_quadric: uv_quadrics(&topo, uvs, settings.uv_weight),
            input_faces: settings.strict_orientation.then(|| InputFaces::new(&topo)),
            uv: if settings.uv_weight > 0.0 {
                uvs.map_or_else(Vec::new, <[Vec2]>::to_vec)
            } else {
                Vec::new()
            },
            optimal: settings.optimal,
            placed: Vec3::ZERO,
            placed_cost: 0.0,
            lift: 0.0,
            w_fan: Vec::with_capacity(32),
            edge_triangles: Vec::with_capacity(4),
            closes_hole: NONE,
            hole_sides: [(NONE, NONE); 2],
            refusals: Refusals::default(),
            unbordered: Vec::new(),
            min_height2: min_height2(&topo),
            record: settings.record,
            log: Vec::new(),
            drift2: vec![0.0; n],
            regions,
            input_fans: None,
            topo,
        }
    }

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
    fn placement(&self, x: u32, y: u32) -> (Vec3, f32) {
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
    /// of x on the edge's triangles, its [`UvQuadric`] at `p` with the UV of y's copy in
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
    fn cost(&self, x: u32, y: u32) -> (f32, f32) {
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
    fn lift_of(&self, x: u32, y: u32, p: Vec3) -> f32 {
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
    fn with_lift(&self, x: u32, y: u32, p: Vec3, raw: f32, lift: f32) -> f32 {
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
    fn key(&self, x: u32, raw: f32) -> f32 {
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
    fn propose(&self, x: u32) -> Option<Proposal> {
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
    fn refresh(&mut self, x: u32) {
        if std::mem::take(&mut self.stale[x as usize]) {
            self.cached[x as usize] = self.propose(x).unwrap_or(NO_PROPOSAL);
        }
    }

    /// Whether x–y is a boundary edge, given x's fan: a border vertex slides only along
    /// its boundary (meshoptimizer's rule), never inwards nor across to another boundary.
    #[inline]
    fn boundary_edge(&self, fan: &[FanEntry], y: u32) -> bool {
        fan.iter()
            .filter(|f| {
                let (a, b) = (
                    self.vertex_remap[f.next as usize],
                    self.vertex_remap[f.prev as usize],
                );
                a != b && (a == y || b == y)
            })
            .take(3)
            .count()
            != 2
    }

    fn next_stamp(&mut self) -> u32 {
        if self.stamp >= u32::MAX - 4 {
            self.mark.fill(0);
            self.stamp = 0;
        }
        self.stamp += 2;
        self.stamp
    }

    /// The current other two vertices of a fan entry's triangle, or `None` when the
    /// triangle collapsed in this pass. Only for fans of unlocked vertices.
    #[inline]
    fn live_others(&self, e: FanEntry) -> Option<(u32, u32)> {
        let a = self.vertex_remap[e.next as usize];
        let b = self.vertex_remap[e.prev as usize];
        (a != b).then_some((a, b))
    }

    /// Whether collapsing w onto u (both unlocked) keeps the mesh manifold, unflipped,
    /// non-degenerate and seam-consistent. On success, returns the number of triangles
    /// the collapse removes, and `self.map` holds the attribute-copy mapping.
    fn valid(&mut self, w: u32, u: u32) -> Option<usize> {
        match self.check(w, u) {
            Ok(shared) => Some(shared),
            Err(refusal) => {
                let counter = match refusal {
                    Refusal::Topology => &mut self.refusals.topology,
                    Refusal::Seams => &mut self.refusals.seams,
                    Refusal::Faces => &mut self.refusals.faces,
                };
                *counter += 1;
                None
            }
        }
    }

    /// [`Engine::valid`], saying which rule refuses the collapse.
    fn check(&mut self, w: u32, u: u32) -> Result<usize, Refusal> {
        let s = self.next_stamp();
        let shared = self.keeps_link(w, u, s)?;
        let (p, cost) = self.placement(w, u);
        (self.placed, self.placed_cost) = (p, cost);
        self.keeps_faces(w, u, p, s)?;
        if self.closes_hole != NONE && !self.closes_well(w, u, p) {
            return Err(Refusal::Faces);
        }
        Ok(shared)
    }

    /// For a collapse of w onto u (kept at `p`) that [`Engine::valid`] found to close a
    /// triangular hole: whether the two faces on the new edge lie apart, and if so the
    /// hole's depth counted in the collapse's cost.
    #[cold]
    fn closes_well(&mut self, w: u32, u: u32, p: Vec3) -> bool {
        let corner = |v: u32| self.position[v as usize];
        // The two faces on the new edge must not fold onto each other (lie on the same
        // side of it, as when the "hole" is the outside of a disk whose rim is down to
        // three edges): they may meet at 90° at most.
        let [(wa, wb), (ua, ub)] = self.hole_sides;
        let w_side = (corner(wa) - p).cross(corner(wb) - p);
        let u_side = (corner(ua) - corner(u)).cross(corner(ub) - corner(u));
        if w_side.dot(u_side) < 0.0 {
            return false;
        }
        // Where the hole was the surface now runs across it: up to its inradius from the
        // rim, the nearest surface the input has there. The collapse costs at least
        // that, as a lift (so it is re-ranked if it was proposed cheaper), and that is
        // what it moves the surface by (see [`Engine::propose_closing`]).
        let depth2 = inradius2(corner(w), corner(u), corner(self.closes_hole));
        self.lift = larger(self.lift, depth2);
        self.placed_cost = self.lift;
        true
    }

    /// The topological half of [`Engine::valid`]: gathers w's triangles off the edge
    /// into `w_fan` and the attribute copies into `map`, marks w's neighbours with stamp
    /// `s` (and the common ones with `s + 1`), and checks the link condition and seams.
    /// Returns the number of triangles on the edge.
    ///
    /// Reads its arrays through local borrows: through `self` every access would reload
    /// each array's pointer and length after every write.
    fn keeps_link(&mut self, w: u32, u: u32, s: u32) -> Result<usize, Refusal> {
        let Engine {
            fans,
            vertex_remap: remap,
            mark,
            map,
            w_fan,
            edge_triangles,
            topo,
            flags,
            closes_hole,
            hole_sides,
            ..
        } = self;
        let ca = &topo.corner_attribute[..];
        map.clear();
        w_fan.clear();
        edge_triangles.clear();
        // The triangles on the edge w–u; each pairs one copy of w with one of u. The
        // others are kept (remapped) for the tests below.
        let (mut shared, mut w_live) = (0, 0);
        for &e in fans.of(w) {
            let Some((a, b)) = live(remap, e) else {
                continue;
            };
            let c = e.corner;
            w_live += 1;
            mark[a as usize] = s;
            mark[b as usize] = s;
            if a != u && b != u {
                w_fan.push((c, a, b));
            } else {
                shared += 1;
                edge_triangles.push(c / 3);
                let (c1, c2) = Topology::others(c);
                let to = ca[if a == u { c1 } else { c2 }];
                let from = ca[c as usize];
                match map.iter().find(|&&(f, _)| f == from) {
                    Some(&(_, existing)) if existing != to => return Err(Refusal::Seams),
                    Some(_) => {}
                    None if map.len() == MAX_COPIES => return Err(Refusal::Seams),
                    None => map.push((from, to)),
                }
            }
        }
        // Link condition (Dey et al. 1999; Hoppe 1993): the common neighbours of w and u
        // are exactly the opposite vertices of the triangles on w–u. Border vertices are
        // joined to an imaginary vertex, so two of them may only merge along a border
        // edge — else the surface would pinch into a non-manifold vertex. Non-manifold
        // edges (3+ triangles) count as border edges: merging along one only shortens
        // the curve where the sheets meet.
        let border = flags[w as usize] & flags[u as usize] & BORDER != 0;
        if shared == 0 || (border && shared == 2) {
            return Err(Refusal::Topology);
        }
        let mut common = 0;
        // The last triangles of a piece (when neither w nor u keeps one) stay: a
        // simplifier reduces a surface, it does not delete it.
        let mut u_keeps = shared < w_live;
        for &e in fans.of(u) {
            let Some((a, b)) = live(remap, e) else {
                continue;
            };
            if a != w && b != w {
                u_keeps = true;
            }
            for y in [a, b] {
                if mark[y as usize] == s {
                    mark[y as usize] = s + 1;
                    common += 1;
                }
            }
        }
        *closes_hole = NONE;
        let keeps_a_piece = |shared| u_keeps.then_some(shared).ok_or(Refusal::Topology);
        if common == shared {
            return keeps_a_piece(shared);
        }
        // One exception: w, u and c bound a triangular hole — w–u, u–c and c–w are
        // boundary edges and no triangle spans them. The collapse closes it: u–c gets
        // w–c's triangle as its second one, an interior edge, and the surface stays a
        // manifold with one boundary loop fewer. The link condition refuses it because
        // it changes the topology, and without it every hole of a model keeps at least
        // three edges and the triangles around them however far it is simplified
        // (beetle at 10 %: 13 such holes).
        if common != 2 || shared != 1 || !border {
            return Err(Refusal::Topology);
        }
        // The common neighbour other than the edge triangle's opposite corner.
        let t = 3 * edge_triangles[0] as usize;
        let opposite = (topo.corner_vertex[t..t + 3].iter())
            .map(|&v| remap[v as usize])
            .find(|&v| v != w && v != u);
        let c = (fans.of(u).iter())
            .filter_map(|&e| live(remap, e))
            .flat_map(|(a, b)| [a, b])
            .find(|&y| Some(y) != opposite && mark[y as usize] == s + 1)
            .ok_or(Refusal::Topology)?;
        *hole_sides = hole_closed_by(fans, remap, w, u, c).ok_or(Refusal::Topology)?;
        *closes_hole = c;
        keeps_a_piece(shared)
    }

    /// The geometric half of [`Engine::valid`], after [`Engine::keeps_link`] with the
    /// same stamp: whether the faces around w (and around u, if the collapse moves it
    /// to `p`) keep their orientation, their area and their charts.
    fn keeps_faces(&mut self, w: u32, u: u32, p: Vec3, s: u32) -> Result<(), Refusal> {
        let Engine {
            fans,
            vertex_remap: remap,
            mark,
            map,
            w_fan,
            topo,
            position,
            source_normal,
            keep_seams,
            input_faces,
            min_height2,
            ..
        } = self;
        let min_height2 = *min_height2;
        let ca = &topo.corner_attribute[..];
        let (pw, pu) = (position[w as usize], position[u as usize]);
        let mut lift = 0.0f32;
        let mut faces_input = |pa: Vec3, pb: Vec3, corner: u32| {
            input_faces
                .as_mut()
                .is_none_or(|input| input.agrees(p, pa, pb, corner / 3))
        };
        for &(c, a, b) in w_fan.iter() {
            // Every copy of w must move with a copy of u, or its chart would tear —
            // unless tearing was allowed, and the copy takes the first shared one's.
            let copy = ca[c as usize];
            if !map.iter().any(|&(f, _)| f == copy) {
                if *keep_seams || map.len() == MAX_COPIES {
                    return Err(Refusal::Seams);
                }
                map.push((copy, map[0].1));
            }
            // w a b becomes u a b: refuse if that triangle exists (a tetrahedron
            // folding flat), which the vertex link alone does not see.
            if mark[a as usize] == s + 1
                && mark[b as usize] == s + 1
                && fans.of(u).iter().any(|&e| {
                    matches!(live(remap, e), Some((x, y)) if (x == a && y == b) || (x == b && y == a))
                })
            {
                return Err(Refusal::Faces);
            }
            let (pa, pb) = (position[a as usize], position[b as usize]);
            let Some(normal) = moved_face(pw, p, pa, pb, min_height2) else {
                return Err(Refusal::Faces);
            };
            if turns_away(source_normal[(c / 3) as usize], normal) || !faces_input(pa, pb, c) {
                return Err(Refusal::Faces);
            }
            lift = larger(lift, height2(normal, pw - p));
        }
        // A full collapse moves u too: its triangles off the edge must not flip either.
        if p != pu {
            for &e in fans.of(u) {
                let Some((a, b)) = live(remap, e) else {
                    continue;
                };
                if a == w || b == w {
                    continue;
                }
                let (pa, pb) = (position[a as usize], position[b as usize]);
                let Some(normal) = moved_face(pu, p, pa, pb, min_height2) else {
                    return Err(Refusal::Faces);
                };
                if turns_away(source_normal[(e.corner / 3) as usize], normal)
                    || !faces_input(pa, pb, e.corner)
                {
                    return Err(Refusal::Faces);
                }
                lift = larger(lift, height2(normal, pu - p));
            }
        }
        self.lift = lift;
        Ok(())
    }

    /// Applies the collapse of x onto y that [`Engine::valid`] just accepted (`shared`
    /// triangles on the edge), unless its lift grew since it was ranked (then it is put
    /// back: [`Engine::defer_if_lifted`]) or the error it would report is over the bound.
    fn commit(&mut self, x: u32, y: u32, key: f32, raw: f32, shared: usize) {
        if self.defer_if_lifted(x, y, key, raw) {
            return;
        }
        let reported = self.reported_cost(x, y, raw);
        if reported > self.max_cost {
            self.bound_hit = true;
            return;
        }
        self.collapse(x, y, key, reported, shared);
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
    fn reported_cost(&self, w: u32, u: u32, raw: f32) -> f32 {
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

    /// Collapses w onto u; [`Engine::valid`]`(w, u)` must have just returned `shared`.
    /// `reported` is the collapse's error (see [`Engine::reported_cost`]).
    fn collapse(&mut self, w: u32, u: u32, key: f32, reported: f32, shared: usize) {
        if self.record {
            self.log_collapse(w, u, reported);
        }
        self.max_cost_done = self.max_cost_done.max(reported);
        self.max_key_done = self.max_key_done.max(key);
        // The collapse's own step, without w's drift: what moves the surface now.
        let step2 = larger(self.placed_cost, self.lift);
        let drift2 = self.drift2[w as usize] + step2;
        self.drift2[u as usize] = self.drift2[u as usize].max(drift2);
        let t = self.origin[u as usize] - self.origin[w as usize];
        let qw = self.quadric[w as usize].moved(t);
        self.quadric[u as usize].add(&qw);
        if !self.uv_quadric.is_empty() {
            for &(from, to) in &self.map {
                let (from, to) = (from as usize, to as usize);
                let moved = self.uv_quadric[from].moved(t, self.uv[to] - self.uv[from]);
                self.uv_quadric[to].add(&moved);
            }
        }
        self.flags[u as usize] |= self.flags[w as usize];
        let u_moved = self.position[u as usize] != self.placed;
        self.position[u as usize] = self.placed;
        if self.closes_hole != NONE {
            self.unbordered.extend([u, self.closes_hole]);
        }
        if let Some(regions) = &mut self.regions {
            regions.merge(w, u, &self.map);
        }
        self.collapsed.push(w);
        self.locked[w as usize] = true;
        self.locked[u as usize] = true;
        self.rewrite_corners(u);
        self.live_triangles -= shared;
        self.mark_changed(w, u, u_moved);
        self.vertex_remap[w as usize] = u;
    }

    /// Applies the collapse onto u (just checked by [`Engine::valid`]) to the triangles:
    /// the ones on the edge die (first corner [`NONE`]), w's corners in the others
    /// become u's, with the attribute copy `map` gives. Only w's corners hold w or its
    /// copies, so this is the whole change; the fans, copied at the pass start, keep
    /// reading the pass-start corners through `vertex_remap`.
    fn rewrite_corners(&mut self, u: u32) {
        let Engine {
            topo,
            map,
            w_fan,
            edge_triangles,
            ..
        } = self;
        for &t in edge_triangles.iter() {
            topo.corner_vertex[3 * t as usize] = NONE;
        }
        for &(c, _, _) in w_fan.iter() {
            let c = c as usize;
            topo.corner_vertex[c] = u;
            let copy = topo.corner_attribute[c];
            if let Some(&(_, to)) = map.iter().find(|&&(from, _)| from == copy) {
                topo.corner_attribute[c] = to;
            }
        }
    }

    /// Updates what the collapse of w onto u changed for other proposals: u's quadric,
    /// the faces of w's neighbours (w became u) and, if u moved, those of u's
    /// neighbours. A neighbour of u alone that stays keeps its proposal: its quadric, its
    /// candidates and its faces are as they were (half the re-proposals of marking every
    /// neighbour). Every neighbour may have become free to collapse, so none stays
    /// refused. Before `vertex_remap` maps w to u.
    fn mark_changed(&mut self, w: u32, u: u32, u_moved: bool) {
        let Engine {
            fans,
            vertex_remap: remap,
            w_fan,
            refused,
            stale,
            ..
        } = self;
        refused[u as usize] = false;
        stale[u as usize] = true;
        stale[w as usize] = true;
        for &(_, a, b) in w_fan.iter() {
            for y in [a, b] {
                refused[y as usize] = false;
                stale[y as usize] = true;
            }
        }
        for &e in fans.of(u) {
            let (a, b) = (remap[e.next as usize], remap[e.prev as usize]);
            let on_edge = a == w || b == w;
            for y in [a, b] {
                refused[y as usize] = false;
                if u_moved || on_edge {
                    stale[y as usize] = true;
                }
            }
        }
    }

    /// Logs what undoing the collapse of w onto u (about to happen) takes, from the
    /// corners as they are now, and the error it reports.
    fn log_collapse(&mut self, w: u32, u: u32, reported: f32) {
        let mut undo = Undo {
            restored: Vec::new(),
            reassigned: Vec::new(),
            error: reported,
        };
        for &e in self.fans.of(w) {
            let Some((a, b)) = self.live_others(e) else {
                continue;
            };
            let t = (e.corner / 3) as usize;
            let ca = &self.topo.corner_attribute;
            let corners = [ca[3 * t], ca[3 * t + 1], ca[3 * t + 2]];
            let source = self.topo.source_triangle[t];
            if a == u || b == u {
                undo.restored.push((source, corners));
            } else {
                let k = (e.corner % 3) as usize;
                undo.reassigned.push((source, k as u8, corners[k]));
            }
        }
        self.log.push(undo);
    }

    /// Tries x's other neighbours after its proposal to `refused` was refused: the
    /// cheapest valid one is applied now if it costs no more than `key`, else deferred.
    fn try_alternatives(
        &mut self,
        x: u32,
        refused: u32,
        key: f32,
        limit: f32,
        max_cost: f32,
        tries: usize,
    ) -> bool {
        self.alternatives.clear();
        let px = self.position[x as usize];
        let border = self.flags[x as usize] & BORDER != 0;
        for i in 0..self.fans.of(x).len() {
            let e = self.fans.of(x)[i];
            let Some((a, b)) = self.live_others(e) else {
                continue;
            };
            for y in [a, b] {
                if y == refused
                    || self.locked[y as usize]
                    || (border && !self.boundary_edge(self.fans.of(x), y))
                {
                    continue;
                }
                let (k, raw) = self.cost(x, y);
                if raw <= max_cost && k <= limit {
                    let length = px.distance_squared(self.position[y as usize]);
                    self.alternatives.push((k, length, y, raw));
                }
            }
        }
        self.alternatives.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        self.alternatives.dedup_by_key(|&mut (_, _, y, _)| y);
        for i in 0..self.alternatives.len().min(tries) {
            let (k, _, y, raw) = self.alternatives[i];
            if k <= key {
                if let Some(shared) = self.valid(x, y) {
                    self.commit(x, y, k, raw, shared);
                    return true;
                }
            } else {
                // Checked again when its turn comes; the neighbourhood may change.
                self.deferred
                    .push(Reverse((k.to_bits(), x, y, raw.to_bits())));
                return true;
            }
        }
        false
    }

    /// Puts off the collapse of x onto y that [`Engine::valid`] just accepted if its lift
    /// (measured there, on the faces as they are now) exceeds its raw cost: the
    /// neighbourhood changed since x proposed it, or it is an alternative, costed
    /// without the lift. It is re-ranked at the cost of its lift (and x's cached proposal
    /// with it), so a collapse never goes ahead of its turn — or, if that cost is over
    /// the error bound, not put back in this pass at all. (Put back, it came up over the
    /// bound, and x's alternatives, costed without their lift, offered the one refused
    /// before it: beetle under `--max-error 0.01` went round two such collapses forever.)
    fn defer_if_lifted(&mut self, x: u32, y: u32, key: f32, raw: f32) -> bool {
        let lifted = self.with_lift(x, y, self.placed, raw, self.lift);
        if lifted <= raw {
            return false;
        }
        let k = self.key(x, lifted);
        if k <= key {
            return false;
        }
        self.cached[x as usize] = Proposal {
            key: k,
            raw: lifted,
            from: x,
            to: y,
        };
        if lifted > self.max_cost {
            self.bound_hit = true;
        } else {
            self.deferred
                .push(Reverse((k.to_bits(), x, y, lifted.to_bits())));
        }
        true
    }

    /// Sorts `proposals` by key, ties in vertex order (the order they were gathered in):
    /// an LSD radix sort on the f32 bits of the keys, 11 bits a digit, moving the
    /// proposals themselves so that the pass then reads them in order. Below
    /// [`RADIX_SORT_MIN`] proposals the radix sort's fixed cost (three 2048-entry
    /// histograms a pass) outweighs a comparison sort's.
    fn sort_proposals(&mut self) {
        #[inline]
        fn bits(p: &Proposal) -> u32 {
            p.key.to_bits()
        }
        let count = self.proposals.len();
        if count < RADIX_SORT_MIN {
            // Non-negative f32 keys order as their bits.
            self.proposals.sort_unstable_by_key(|p| (bits(p), p.from));
            return;
        }
        let mut histogram = [[0u32; 2048]; 3];
        for p in &self.proposals {
            let k = bits(p);
            histogram[0][(k & 2047) as usize] += 1;
            histogram[1][((k >> 11) & 2047) as usize] += 1;
            histogram[2][(k >> 22) as usize] += 1;
        }
        self.sorted.clear();
        self.sorted.resize(count, NO_PROPOSAL);
        for (digit, counts) in histogram.iter_mut().enumerate() {
            let shift = 11 * digit;
            // A digit shared by every key sorts nothing.
            if counts.iter().any(|&n| n as usize == count) {
                continue;
            }
            let mut sum = 0;
            for n in counts.iter_mut() {
                let here = *n;
                *n = sum;
                sum += here;
            }
            for p in &self.proposals {
                let d = ((bits(p) >> shift) & 2047) as usize;
                self.sorted[counts[d] as usize] = *p;
                counts[d] += 1;
            }
            std::mem::swap(&mut self.proposals, &mut self.sorted);
        }
    }

    /// Works out the border flags of the vertices around the holes the last pass closed
    /// (see [`Engine::keeps_link`]) from their new fans: one whose every edge is now
    /// interior moves freely, and one left on a single boundary slides along it.
    fn reclassify_unbordered(&mut self) {
        for v in std::mem::take(&mut self.unbordered) {
            let flags = &mut self.flags[v as usize];
            *flags = (*flags & !(BORDER | LOCKED)) | border_flags(self.fans.of(v));
            self.stale[v as usize] = true;
        }
    }

    /// Ends a pass: the pass-start fans go, so the vertex remap and the locks do too.
    fn end_pass(&mut self) {
        for &w in &self.collapsed {
            self.vertex_remap[w as usize] = w;
        }
        self.collapsed.clear();
        self.locked.fill(false);
    }

    /// Re-chooses the kept vertex of the regions farthest from their surface (see
    /// `crate::reseat`), before [`Engine::compact`]: working triangle t is still input
    /// face t.
    fn reseat(&mut self, input_indices: &[u32]) {
        let Some(regions) = self.regions.take() else {
            return;
        };
        // A run of one pass has not rebuilt its fans: they are still the input's.
        let input_fans = (self.input_fans.take()).unwrap_or_else(|| std::mem::take(&mut self.fans));
        self.fans
            .rebuild(&self.topo.corner_vertex, self.topo.position.len());
        regions.reseat(Surface {
            topo: &mut self.topo,
            fans: &self.fans,
            input_fans: &input_fans,
            origin: &self.origin,
            flags: &self.flags,
            source_normal: &self.source_normal,
            min_height2: self.min_height2,
            input_faces: self.input_faces.as_mut(),
            input_indices,
        });
    }

    /// Rebuilds the fans from the live triangles. The first rebuild of a run that
    /// re-seats keeps the fans it replaces, the input's, rather than re-seating
    /// gathering every vertex's input faces anew (bunny at 25 %: 7M instructions).
    fn rebuild_fans(&mut self) {
        if self.regions.is_some() && self.input_fans.is_none() {
            self.input_fans = Some(std::mem::take(&mut self.fans));
        }
        self.fans
            .rebuild(&self.topo.corner_vertex, self.topo.position.len());
    }

    /// Drops the dead triangles, keeping the rest in order.
    fn compact(&mut self) {
        let Engine {
            topo,
            source_normal,
            ..
        } = self;
        let mut kept = 0;
        for t in 0..topo.source_triangle.len() {
            let (c, k) = (3 * t, 3 * kept);
            if topo.corner_vertex[c] == NONE {
                continue;
            }
            topo.corner_vertex.copy_within(c..c + 3, k);
            topo.corner_attribute.copy_within(c..c + 3, k);
            topo.source_triangle[kept] = topo.source_triangle[t];
            topo.material[kept] = topo.material[t];
            source_normal[kept] = source_normal[t];
            kept += 1;
        }
        topo.corner_vertex.truncate(3 * kept);
        topo.corner_attribute.truncate(3 * kept);
        topo.source_triangle.truncate(kept);
        topo.material.truncate(kept);
        source_normal.truncate(kept);
        debug_assert_eq!(kept, self.live_triangles);
    }

    /// Collapses until the target is met, the error bound is hit or nothing may collapse.
    /// `input_indices` are the indices of the mesh the topology was welded from.
    /// `progress` hears, after every pass, the fraction of the triangles to remove that
    /// are gone.
    pub(crate) fn run(
        mut self,
        settings: &Settings,
        input_indices: &[u32],
        progress: &mut dyn FnMut(f32),
    ) -> Outcome {
        let input_triangles = self.live_triangles;
        let to_remove = input_triangles
            .saturating_sub(settings.target_triangles)
            .max(1);
        let max_key = settings.max_cost * self.feature_weight.max(self.inner_feature_weight);
        let n = self.topo.position.len() as u32;
        let mut first_pass = true;
        // A pass that did nothing is run once more *relaxed*: refused proposals try
        // every alternative up to the error bound, not only the cheap ones.
        let mut relaxed = false;
        let stop = loop {
            if self.live_triangles <= settings.target_triangles {
                break Stop::TargetReached;
            }
            if !first_pass {
                self.rebuild_fans();
                self.reclassify_unbordered();
            }
            first_pass = false;
            self.proposals.clear();
            if relaxed {
                self.refused.fill(false);
            }
            for x in 0..n {
                if self.refused[x as usize] {
                    continue;
                }
                self.refresh(x);
                let p = self.cached[x as usize];
                if p.to != NONE {
                    self.proposals.push(p);
                }
            }
            self.sort_proposals();

            let goal = self.live_triangles - settings.target_triangles;
            // Each collapse removes about two triangles.
            let mut goal_rank = goal / 2;
            if settings.steady_passes {
                goal_rank = goal_rank.min((STEADY_PASS_RANK * self.live_triangles as f64) as usize);
            }
            let pass_limit = if !relaxed && goal_rank < self.proposals.len() {
                PASS_ERROR_FACTOR * self.proposals[goal_rank].key
            } else {
                f32::INFINITY
            };
            let start_triangles = self.live_triangles;
            self.bound_hit = false;
            self.refusals = Refusals::default();
            let mut next = 0;
            self.deferred.clear();
            loop {
                if self.live_triangles <= settings.target_triangles {
                    break;
                }
                let from_sorted = self.proposals.get(next).copied();
                let from_deferred =
                    self.deferred
                        .peek()
                        .map(|&Reverse((key, from, to, raw))| Proposal {
                            key: f32::from_bits(key),
                            raw: f32::from_bits(raw),
                            from,
                            to,
                        });
                let p = match (from_sorted, from_deferred) {
                    (Some(s), Some(d)) if d.key < s.key => {
                        self.deferred.pop();
                        d
                    }
                    (Some(s), _) => {
                        next += 1;
                        s
                    }
                    (None, Some(d)) => {
                        self.deferred.pop();
                        d
                    }
                    (None, None) => break,
                };
                if p.key > max_key {
                    self.bound_hit = true;
                    break;
                }
                // meshoptimizer's rule: free collapses (no dearer than one already done)
                // always go on; a pass that has done a sixth of its goal may stop.
                if p.key > pass_limit
                    && p.key > self.max_key_done
                    && (start_triangles - self.live_triangles) * 6 > goal
                {
                    break;
                }
                let (x, y) = (p.from, p.to);
                if self.locked[x as usize] {
                    continue;
                }
                if self.locked[y as usize] {
                    continue;
                }
                // Both endpoints are unlocked, so the proposal's cost is still exact.
                let (key, raw) = (p.key, p.raw);
                let mut invalid = false;
                if raw > settings.max_cost {
                    self.bound_hit = true;
                } else if let Some(shared) = self.valid(x, y) {
                    self.commit(x, y, key, raw, shared);
                    continue;
                } else {
                    invalid = true;
                }
                let found = self.try_alternatives(
                    x,
                    y,
                    key,
                    pass_limit.max(self.max_key_done).min(max_key),
                    settings.max_cost,
                    if relaxed { usize::MAX } else { MAX_TRIES },
                );
                if invalid && !found {
                    self.refused[x as usize] = true;
                }
            }
            progress(((input_triangles - self.live_triangles) as f32 / to_remove as f32).min(1.0));
            let done = start_triangles != self.live_triangles;
            self.end_pass();
            if !done && !relaxed {
                relaxed = true;
                continue;
            }
            relaxed = false;
            if !done {
                break if self.bound_hit {
                    Stop::ErrorBound
                } else {
                    Stop::NoValidCollapse
                };
            }
        };
        self.reseat(input_indices);
        self.compact();
        Outcome {
            refused: if stop == Stop::TargetReached {
                Refusals::default()
            } else {
                self.refusals
            },
            moved: if self.optimal {
                self.position
                    .iter()
                    .zip(&self.origin)
                    .map(|(&p, &o)| (p != o).then_some(p))
                    .collect()
            } else {
                Vec::new()
            },
            log: self.log,
            topology: self.topo,
            max_cost: self.max_cost_done,
            stop,
        }
    }
}

/// The texture-coordinate quadric of every attribute copy: each face's UV gradients,
/// weighted like its plane (√(2 · area)) times `uv_weight`, in each corner's frame. Empty
/// when the weight is 0 or the mesh has no UVs.
fn uv_quadrics(topo: &Topology, uvs: Option<&[Vec2]>, uv_weight: f32) -> Vec<UvQuadric> {
    let Some(uvs) = uvs.filter(|_| uv_weight > 0.0) else {
        return Vec::new();
    };
    let mut quadric = vec![UvQuadric::default(); uvs.len()];
    for t in 0..topo.triangle_count() {
        let corners = &topo.corner_attribute[3 * t..3 * t + 3];
        let p = [0, 1, 2].map(|k| topo.position[topo.corner_vertex[3 * t + k] as usize]);
        let uv = [0, 1, 2].map(|k| uvs[corners[k] as usize]);
        let Some(g) = uv_gradients(p, uv) else {
            continue;
        };
        let weight = face_normal(topo, t).length().sqrt() * f64::from(uv_weight);
        let q = UvQuadric::from_gradients(g, weight);
        for &a in corners {
            quadric[a as usize].add(&q);
        }
    }
    quadric
}

/// The larger of `a` and `b`, or `a` if `b` is NaN: `a.max(b)` for an `a` that is never
/// NaN, in one `maxss`, where `f32::max` spends five more instructions on NaN in the
/// loops over every fan triangle of every proposal and check.
#[inline(always)]
fn larger(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// Squared height over a plane with (scaled) normal `normal` of the point `offset` from
/// a point of the plane; 0 if the normal is zero.
#[inline]
fn height2(normal: Vec3, offset: Vec3) -> f32 {
    let l = normal.length_squared();
    if l > 0.0 {
        let d = normal.dot(offset);
        d * d / l
    } else {
        0.0
    }
}

/// Whether a face with (scaled) normal `normal` faces away from `source`, its input
/// triangle's normal. [`moved_face`] compares each collapse with the step before, so a
/// face could turn by nearly its limit at every step and end up facing backwards (the
/// shared models had such faces after five collapses).
#[inline]
pub(crate) fn turns_away(source: Vec3, normal: Vec3) -> bool {
    normal.dot(source) < 0.0
}

/// The current other two vertices of a fan entry's triangle, through `remap`, or `None`
/// when the triangle collapsed in this pass. Only for fans of unlocked vertices.
#[inline]
fn live(remap: &[u32], e: FanEntry) -> Option<(u32, u32)> {
    let a = remap[e.next as usize];
    let b = remap[e.prev as usize];
    (a != b).then_some((a, b))
}

/// Whether w, u and c (w–u a boundary edge, c a neighbour of both) bound a triangular
/// hole that collapsing w onto u closes into an interior edge u–c: w–c and u–c are
/// boundary edges too, each in one live triangle, and those two triangles run opposite
/// ways along them once w is u (w → c and c → u, or c → w and u → c), as the two
/// triangles of an interior edge of a consistently wound surface do. If so, returns
/// those two triangles' other corners after w and after u in winding order.
fn hole_closed_by(fans: &Fans, remap: &[u32], w: u32, u: u32, c: u32) -> Option<[(u32, u32); 2]> {
    // v's one live triangle on v–c, as its corners after v, if it has one.
    let triangle_to_c = |v: u32| {
        let mut found = None;
        for &e in fans.of(v) {
            if let Some((a, b)) = live(remap, e) {
                if a == c || b == c {
                    if found.is_some() {
                        return None;
                    }
                    found = Some((a, b));
                }
            }
        }
        found
    };
    let (on_w, on_u) = (triangle_to_c(w)?, triangle_to_c(u)?);
    ((on_w.0 == c) != (on_u.0 == c)).then_some([on_w, on_u])
}

/// The squared inradius of triangle (a, b, c): the distance from its farthest inner
/// point (the incentre) to its edges, twice its area over its perimeter.
fn inradius2(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let twice_area2 = (b - a).cross(c - a).length_squared();
    let perimeter = a.distance(b) + b.distance(c) + c.distance(a);
    if perimeter > 0.0 {
        twice_area2 / (perimeter * perimeter)
    } else {
        0.0
    }
}

/// The (scaled) normal of triangle (w, a, b) once corner w moves to `p`, or `None` if the
/// move turns it by more than acos([`FLIP_COS`]) or makes it degenerate: no area, or no
/// higher over its longest edge than √`min_height2`. A face that was already degenerate
/// has no orientation to keep; it only must not stay degenerate.
#[inline(always)]
pub(crate) fn moved_face(pw: Vec3, p: Vec3, pa: Vec3, pb: Vec3, min_height2: f32) -> Option<Vec3> {
    let (ea, eb) = (pa - p, pb - p);
    let after = ea.cross(eb);
    let l1 = after.length_squared();
    let longest = larger(
        larger(ea.length_squared(), eb.length_squared()),
        (pb - pa).length_squared(),
    );
    if l1 <= DEGENERATE_AREA2 || l1 <= min_height2 * longest {
        return None;
    }
    let before = (pa - pw).cross(pb - pw);
    let l0 = before.length_squared();
    let turns = l0 > DEGENERATE_AREA2 && before.dot(after) <= FLIP_COS * (l0 * l1).sqrt();
    (!turns).then_some(after)
}

/// The squared [`DEGENERATE_HEIGHT_ULPS`] height in the working frame (a fraction of the
/// bbox diagonal).
fn min_height2(topo: &Topology) -> f32 {
    let largest = topo
        .position
        .iter()
        .map(|&p| (topo.centre + p * topo.diagonal).abs().max_element())
        .fold(0.0, f64::max);
    let height = f64::from(DEGENERATE_HEIGHT_ULPS * f32::EPSILON) * largest / topo.diagonal;
    if height.is_finite() {
        height.powi(2) as f32
    } else {
        0.0
    }
}
