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
//!
//! [`cost`] prices collapses and makes the proposals (step 2), [`validity`] tests the
//! one about to be applied, and [`pass`] runs the passes (steps 3 to 5); this file holds
//! the engine's state and applies a collapse.

mod cost;
mod pass;
mod validity;

pub(crate) use validity::{moved_face, turns_away};

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use meshwalk_geom::{DVec3, Vec2, Vec3};

use crate::classify::{border_flags, classify, face_normal, BORDER, LOCKED};
use crate::orientation::InputFaces;
use crate::quadric::{uv_gradients, Quadric, UvQuadric};
use crate::reseat::{Regions, Surface};
use crate::weld::{Fans, Topology, NONE};
use crate::{Refusals, Stop};
use cost::larger;
use validity::min_height2;

/// Constraint-plane weight per unit edge length: boundaries 10, seams and material
/// edges 0.5 on each of their two sides (meshoptimizer's factors). An open border is the
/// outline itself; a seam only a line on a surface that the face planes already hold.
const BORDER_PLANE_WEIGHT: f64 = 10.0;
const SEAM_PLANE_WEIGHT: f64 = 0.5;

/// Most attribute copies of one welded vertex that a collapse carries along; a vertex
/// where more charts meet stays where it is.
const MAX_COPIES: usize = 16;

/// Longest fan (triangles at a vertex) whose vertex may move or receive a collapse.
/// Checking a collapse reads both endpoints' fans, and a collapse locks its target for
/// the pass: on a "book" of thousands of triangles sharing one spine edge, every page
/// collapsed onto the spine's ends one pass at a time, each pass as long as the mesh
/// (16,000 pages: 2.9 s; two million did not end). Such a vertex stands until
/// collapses around it shorten its fan; no shared model has one.
const MAX_FAN: usize = 1024;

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
    /// as a run to it would make (see [`pass::STEADY_PASS_RANK`]), not only its result. A pass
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
    /// Squared height below which a face is degenerate (see [`validity::DEGENERATE_HEIGHT_ULPS`]).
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
