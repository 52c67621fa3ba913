//! Re-choosing the kept vertex of each merged region once a run of half-edge collapses
//! is over.
//!
//! Every vertex that stands at the end of a run stands for a *region*: itself and the
//! input vertices whose collapses, chained, went to it. Which member stands is decided
//! by the order of the collapses — the target of the last one — not by where it lies,
//! and any other member would keep what endpoint placement promises as well: the result
//! still indexes input vertices only, with their own positions and attributes. So after
//! the run, the regions farthest from their surface try every member in the kept
//! vertex's place and seat the one that brings the surface nearest the input.
//!
//! Measured with `compare` on the shared models (meshwalk's Hausdorff over
//! meshoptimizer's; the ten cells — five models at 25 and 10 % — and eight
//! models at 50, 25 and 10 %): 9 of 10 and 22 of 24 no worse before (geometric means
//! 0.627 and 0.630), 10 of 10 and 23 of 24 after (0.611 and 0.607). Beetle at 25 % goes
//! from 0.891 to 0.823 % of the diagonal (meshoptimizer 0.838), at 10 % from 3.16 to 2.90;
//! spot at 10 % from 1.04 to 0.94, teapot at 10 % from 0.82 to 0.64, suzanne at 10 % from
//! 4.79 to 4.45; bunny, fandisk and rocker-arm measure the same.
//!
//! A candidate member c of v's region is measured by the larger of two one-sided
//! distances, with v moved to c (squared, like every cost here):
//! - input → result: the members of v's region and of its neighbours' regions, and 12
//!   points on each input face of v's members, against the result; only v's star moves,
//!   so each point's distance to the rest is worked out once, and only as far as a
//!   candidate needs it; and an input face whose corners all lie near one face of the
//!   star has none of its points measured, since the distance to a triangle is convex
//!   (spot at 10 %: 44.2M → 40.2M instructions for the whole run, outputs the same);
//! - result → input: 12 points on each face of v's star against the input faces of those
//!   members.
//!
//! Without the points on the input faces beetle at 10 % ends at 4.04 % (the corners of
//! an input face can lie on the result while its middle does not); without the result
//! → input part suzanne at 25 % ends at 2.54 % against 2.15 (the star pulls away from
//! the input between the members). Without the neighbours' members the shared models
//! measure the same, but a move would go unmeasured where it uncovers them.
//!
//! A member may take v's place only where every face of v's star keeps what a collapse
//! must keep: its orientation (and with strict orientation, the input's nearest face's
//! way), some area, and its attribute charts — each attribute copy of v on the star gets
//! exactly one of c's, the one on the same side of every seam. Only positions move: the
//! topology is the run's, and so is the reported error. Runs that record their
//! collapses (a progressive mesh, an error profile) are left as they are, since their
//! stream must rebuild them exactly; full collapses (optimal placement) already place
//! their vertices by the quadric.

use meshwalk_geom::{Aabb, Triangle, Vec3};

use crate::classify::LOCKED;
use crate::collapse::{moved_face, turns_away};
use crate::orientation::InputFaces;
use crate::weld::{FanEntry, Fans, Topology, NONE};

/// The regions tried are those whose members lie at least this share of the worst
/// region's distance from their star (in distance, not squared). Beetle at 25 % needs
/// the regions within 0.7 of the worst (at 0.8 it ends at 0.841 % of the diagonal
/// against meshoptimizer's 0.838, at 0.85 at 0.891): the region that sets its error is
/// not the one ranked worst. Trying more buys little for much: at 0.5 the 24 cells'
/// geometric mean is 0.593 (0.607 at 0.7), and spot at 10 % tries 104 regions instead
/// of 18.
const TRIED_SHARE: f32 = 0.7;

/// A member replaces the kept vertex only if it lowers the region's distance by more
/// than this fraction: rounding is no reason to move.
const GAIN: f32 = 1e-3;

/// How much nearer (a fraction of the bbox diagonal) than the farthest distance so far
/// an input face's corners must lie to one star face for its samples to go unmeasured
/// (see [`Seats::near_one_face`]): 16 f32 ulps of the largest coordinate (±0.5 once
/// normalised), several times the rounding of a sample's position and of its distance
/// to a well-shaped face (not to a sliver: see [`Seats::convex_over`]).
const CORNER_MARGIN: f32 = 1e-6;

/// Input faces this much farther (a fraction of the bbox diagonal) from a face's centroid
/// than the nearest one are tied with it for nearest: rounding, not geometry.
const NEAREST_TIE: f32 = 1e-6;

/// Where a face is sampled (barycentric weights): the grid of step 1/4 less the corners,
/// which lie on the input. The grid of step 1/3 (7 points) measured the same on the
/// shared models, but a star face sampled that coarsely can leave the input between its
/// points: with strict orientation checked only for the best candidates, suzanne at 10 %
/// ended at 5.42 % of the diagonal result → input with it and at 4.41 with this one.
const SAMPLES: [[f32; 3]; 12] = {
    let mut samples = [[0.0; 3]; 12];
    let mut n = 0;
    let mut i = 0;
    while i <= 4 {
        let mut j = 0;
        while i + j <= 4 {
            let k = 4 - i - j;
            if i != 4 && j != 4 && k != 4 {
                samples[n] = [i as f32 / 4.0, j as f32 / 4.0, k as f32 / 4.0];
                n += 1;
            }
            j += 1;
        }
        i += 1;
    }
    samples
};

/// What a run records of its collapses for re-choosing the kept vertices.
pub(crate) struct Regions {
    /// Welded vertex → the vertex it collapsed onto ([`NONE`] while it stands).
    merged_into: Vec<u32>,
    /// Attribute copy → the copy it was mapped onto when its vertex collapsed ([`NONE`]
    /// if it was not).
    copy_went_to: Vec<u32>,
}

/// The run's final state that re-seating reads and changes.
pub(crate) struct Surface<'a> {
    /// The live triangles (dead ones start with [`NONE`]); working triangle t came from
    /// input face t.
    pub(crate) topo: &'a mut Topology,
    /// The fans of the live triangles.
    pub(crate) fans: &'a Fans,
    /// The fans as the run started: each welded vertex's input faces, in order.
    pub(crate) input_fans: &'a Fans,
    /// Input position of each welded vertex.
    pub(crate) origin: &'a [Vec3],
    pub(crate) flags: &'a [u8],
    /// Unit normal of each working triangle's input face.
    pub(crate) source_normal: &'a [Vec3],
    pub(crate) min_height2: f32,
    pub(crate) input_faces: Option<&'a mut InputFaces>,
    /// The input mesh's indices: with [`Topology::source_triangle`], the corners the
    /// working triangles started with.
    pub(crate) input_indices: &'a [u32],
}

impl Surface<'_> {
    /// The input vertex at corner k of working triangle t as the run started.
    fn input_vertex(&self, t: usize, k: usize) -> usize {
        let source = self.topo.source_triangle[t] as usize;
        self.input_indices[3 * source + k] as usize
    }

    /// The welded vertex at corner k of working triangle t as the run started.
    fn input_corner(&self, t: usize, k: usize) -> u32 {
        self.topo.welded_of_input[self.input_vertex(t, k)]
    }

    /// The attribute copy at corner k of working triangle t as the run started.
    fn input_copy(&self, t: usize, k: usize) -> u32 {
        self.topo.copy_of_input[self.input_vertex(t, k)]
    }
}

impl Regions {
    pub(crate) fn new(topo: &Topology) -> Regions {
        let copies = (topo.corner_attribute.iter().max()).map_or(0, |&a| a as usize + 1);
        Regions {
            merged_into: vec![NONE; topo.position.len()],
            copy_went_to: vec![NONE; copies],
        }
    }

    /// Records the collapse of w onto u, whose attribute copies went as `copies` says
    /// ((w's copy, u's copy) pairs).
    pub(crate) fn merge(&mut self, w: u32, u: u32, copies: &[(u32, u32)]) {
        self.merged_into[w as usize] = u;
        for &(from, to) in copies {
            self.copy_went_to[from as usize] = to;
        }
    }

    /// Re-chooses the kept vertex of the regions farthest from their surface.
    pub(crate) fn reseat(mut self, mut surface: Surface<'_>) {
        let vertex_count = surface.origin.len();
        let members = Members::new(std::mem::take(&mut self.merged_into), surface.fans);
        let mut seats = Seats {
            regions: self,
            members,
            seat: (0..vertex_count as u32).collect(),
            triangle_mark: vec![0; surface.topo.source_triangle.len()],
            stamp: 0,
            witness: 0,
            reach: Aabb::EMPTY,
            sample_hint: Vec::new(),
            points: Vec::new(),
            sampled: Vec::new(),
            fixed_faces: Vec::new(),
            input_triangles: Vec::new(),
            input_bounds: Vec::new(),
            star: Vec::new(),
            moved: Vec::new(),
            copies: Vec::new(),
        };
        let ranked = seats.ranked(&surface);
        for v in ranked {
            seats.try_members(v, &mut surface);
        }
    }
}

/// Each standing vertex's region, as one flat array (CSR), members in vertex order.
struct Members {
    offset: Vec<u32>,
    member: Vec<u32>,
    /// Each welded vertex's standing vertex.
    region: Vec<u32>,
}

impl Members {
    /// The regions of the vertices standing in `fans`, from `merged_into` (each welded
    /// vertex's collapse target, or [`NONE`]): each vertex belongs to the end of its
    /// chain. Members of a vertex with no live triangle (one that stood alone from the
    /// start) are left out.
    fn new(mut merged_into: Vec<u32>, fans: &Fans) -> Members {
        let n = merged_into.len();
        let root = &mut merged_into;
        for v in 0..n {
            let mut r = v as u32;
            while root[r as usize] != NONE {
                r = root[r as usize];
            }
            // Path compression: every vertex on the way ends at r.
            let mut x = v as u32;
            while root[x as usize] != NONE {
                let next = root[x as usize];
                root[x as usize] = r;
                x = next;
            }
        }
        for (v, r) in root.iter_mut().enumerate() {
            if *r == NONE {
                *r = v as u32;
            }
        }
        let region = merged_into;
        let kept = |r: u32| !fans.of(r).is_empty();
        // As `Fans::rebuild`: offset[r + 1] counts r's members, then becomes the start
        // of r's, then (as the fill advances it) their end.
        let mut offset = vec![0u32; n + 1];
        for &r in region.iter().filter(|&&r| kept(r)) {
            offset[r as usize + 1] += 1;
        }
        let mut start = 0;
        for slot in &mut offset[1..] {
            (*slot, start) = (start, start + *slot);
        }
        let mut member = vec![0u32; start as usize];
        for (v, &r) in region.iter().enumerate() {
            if kept(r) {
                let slot = &mut offset[r as usize + 1];
                member[*slot as usize] = v as u32;
                *slot += 1;
            }
        }
        Members {
            offset,
            member,
            region,
        }
    }

    fn of(&self, v: u32) -> &[u32] {
        &self.member[self.offset[v as usize] as usize..self.offset[v as usize + 1] as usize]
    }
}

/// A face of the star of the vertex tried: its corner there, its other two corners'
/// positions in winding order and its input face.
struct StarFace {
    corner: u32,
    a: Vec3,
    b: Vec3,
    source: Triangle,
    /// The ranges of `input_triangles` that the input faces of its corners' regions take
    /// (where a sample of it is nearest, most likely).
    near: [(u32, u32); 3],
}

/// A point of the input measured against the result: its position, the regions it lies
/// among, and what is known of its squared distance to the faces that no move of the
/// region tried changes — worked out only as far as a candidate needs it.
#[derive(Clone, Copy)]
struct Point {
    at: Vec3,
    near: [u32; 3],
    /// An upper bound of that distance; exact if `exact`.
    fixed: f32,
    exact: bool,
    /// The star face last found nearest to it.
    hint: u32,
}

/// The points sampled on one input face of the region tried: `points[start..end]`
/// (those [`Seats::add_point`] kept).
#[derive(Clone, Copy)]
struct SampledFace {
    face: Triangle,
    start: u32,
    end: u32,
    /// The star face last found to hold the whole face near (see
    /// [`Seats::near_one_face`]).
    hint: u32,
}

/// The search for each tried region's best member, with its scratch.
struct Seats {
    regions: Regions,
    members: Members,
    /// Standing vertex → the member that stands for it now.
    seat: Vec<u32>,
    /// Per working triangle: marked with the stamp of the region tried if it is a face
    /// of v's star, with the stamp + 1 if it is another face of the 2-ring.
    triangle_mark: Vec<u32>,
    stamp: u32,
    /// For each sample of each star face, the input face last found nearest to it.
    sample_hint: Vec<u32>,
    /// The box that the stars of the candidates tried lie in.
    reach: Aabb,
    /// The point that refused the last candidate (see [`Seats::distance`]).
    witness: usize,
    /// The input points measured (see [`Point`]): the regions' members, then the
    /// samples of the input faces of v's members, face by face (`sampled`).
    points: Vec<Point>,
    sampled: Vec<SampledFace>,
    /// The faces of the 2-ring other than v's star, and the input faces of the members
    /// gathered (grouped by region, see [`StarFace::near`]).
    fixed_faces: Vec<(Triangle, Aabb)>,
    input_triangles: Vec<Triangle>,
    /// The box and the (scaled) normal of each of `input_triangles`.
    input_bounds: Vec<(Aabb, Vec3)>,
    /// v's star, and its faces with v moved to the candidate (in the ranking, each
    /// region's star).
    star: Vec<StarFace>,
    moved: Vec<Triangle>,
    /// (copy of v, copy of the candidate) for each of v's copies on the star.
    copies: Vec<(u32, u32)>,
}

impl Seats {
    fn position(&self, surface: &Surface<'_>, v: u32) -> Vec3 {
        surface.origin[self.seat[v as usize] as usize]
    }

    /// The regions to try, farthest first: those whose members lie at least
    /// [`TRIED_SHARE`] of the worst region's distance from their own star. Each member
    /// is measured against its own region's star only — an upper bound of its distance
    /// to the result that costs a few faces a member.
    fn ranked(&mut self, surface: &Surface<'_>) -> Vec<u32> {
        let mut ranked: Vec<(f32, u32)> = Vec::new();
        let share2 = TRIED_SHARE * TRIED_SHARE;
        let (mut worst, mut cut) = (0.0f32, 0.0f32);
        for v in 0..surface.origin.len() as u32 {
            let members = self.members.of(v);
            if members.len() < 2 || surface.flags[v as usize] & LOCKED != 0 {
                continue;
            }
            let pv = surface.origin[v as usize];
            let star = surface.fans.of(v);
            let mut farthest = 0.0f32;
            let faces = &mut self.moved;
            faces.clear();
            faces.extend(star.iter().map(|e| {
                let (a, b) = (
                    surface.origin[e.next as usize],
                    surface.origin[e.prev as usize],
                );
                Triangle::new(pv, a, b)
            }));
            // The face that was nearest to the last member first; a member nearer than
            // the farthest so far changes nothing, and one nearer than the share of the
            // worst region so far does not make its region one to try (its distance is
            // exact wherever it is tried).
            let mut hint = 0;
            for &m in members.iter().filter(|&&m| m != v) {
                let p = surface.origin[m as usize];
                // v itself lies on every face of its star.
                if p.distance_squared(pv) <= farthest.max(cut) {
                    continue;
                }
                let mut nearest = f32::INFINITY;
                for k in (hint..faces.len()).chain(0..hint) {
                    let d = distance2(&faces[k], p);
                    if d < nearest {
                        (nearest, hint) = (d, k);
                    }
                    if nearest <= farthest.max(cut) {
                        break;
                    }
                }
                farthest = farthest.max(nearest);
            }
            worst = worst.max(farthest);
            cut = worst * share2;
            ranked.push((farthest, v));
        }
        ranked.retain(|r| r.0 > 0.0 && r.0 >= cut);
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        ranked.into_iter().map(|r| r.1).collect()
    }

    fn next_stamp(&mut self) -> u32 {
        if self.stamp >= u32::MAX - 2 {
            self.triangle_mark.fill(0);
            self.stamp = 0;
        }
        self.stamp += 2;
        self.stamp
    }

    /// Tries every member of v's region in v's place and seats the best one, if it is
    /// not v.
    fn try_members(&mut self, v: u32, surface: &mut Surface<'_>) {
        let pv = self.position(surface, v);
        self.gather_star(v, surface);
        // The members that may stand for v at all, before anything is measured: where
        // none may, the region's distance is not worth knowing (spot at 10 %: 3 of the
        // 18 regions tried).
        let mut candidates = self.members.of(v).to_vec();
        candidates.retain(|&c| {
            c != v
                && self.keeps_materials(surface, c)
                && self.faces_allow(surface, pv, surface.origin[c as usize])
                && self.map_copies(surface, c)
        });
        if candidates.is_empty() {
            return;
        }
        self.gather(v, surface);
        self.witness = 0;
        let Some(baseline) = self.distance(surface, pv, f32::INFINITY) else {
            return;
        };
        // Each candidate that beats the best so far, with its copies: the last is the
        // best one.
        let mut best = baseline * (1.0 - GAIN);
        let mut winners: Vec<(u32, Vec<(u32, u32)>)> = Vec::new();
        for c in candidates {
            if let Some(d) = self.distance(surface, surface.origin[c as usize], best) {
                best = d;
                self.map_copies(surface, c);
                winners.push((c, self.copies.clone()));
            }
        }
        // Without strict orientation, the star is held to facing the input's nearest
        // face no less than it did, as far as the faces gathered show: the best winner
        // that does is seated (counted once the region's candidates are known, since
        // the count takes every gathered input face for every face of the star).
        if surface.input_faces.is_none() && !winners.is_empty() {
            let before = self.faces_away(pv);
            while let Some((c, _)) = winners.last() {
                if self.faces_away(surface.origin[*c as usize]) <= before {
                    break;
                }
                winners.pop();
            }
        }
        let Some((c, copies)) = winners.pop() else {
            return;
        };
        self.seat[v as usize] = c;
        let topo = &mut *surface.topo;
        for e in surface.fans.of(v) {
            let corner = e.corner as usize;
            topo.corner_vertex[corner] = c;
            let copy = &mut topo.corner_attribute[corner];
            if let Some(&(_, to)) = copies.iter().find(|&&(from, _)| from == *copy) {
                *copy = to;
            }
        }
    }

    /// Gathers v's star: what tells which members may stand for v.
    fn gather_star(&mut self, v: u32, surface: &Surface<'_>) {
        self.star.clear();
        for e in surface.fans.of(v) {
            self.star.push(StarFace {
                corner: e.corner,
                a: self.position(surface, e.next),
                b: self.position(surface, e.prev),
                source: self.input_face(surface, (e.corner / 3) as usize),
                near: [(0, 0); 3],
            });
        }
    }

    /// Gathers the rest of what measuring v's candidates takes, after
    /// [`Seats::gather_star`]: the 2-ring's other faces, the points of the input to
    /// measure (see the module text) and the input faces of the members of v's region
    /// and its neighbours'.
    fn gather(&mut self, v: u32, surface: &Surface<'_>) {
        let fans = surface.fans;
        self.fixed_faces.clear();
        self.points.clear();
        self.sampled.clear();
        self.input_triangles.clear();
        self.input_bounds.clear();
        // Star faces are marked s, the 2-ring's others s + 1.
        let s = self.next_stamp();
        for e in fans.of(v) {
            self.triangle_mark[(e.corner / 3) as usize] = s;
        }
        let mut regions = vec![v];
        for e in fans.of(v) {
            for n in [e.next, e.prev] {
                if !regions.contains(&n) {
                    regions.push(n);
                }
            }
        }
        for &n in &regions[1..] {
            for e in fans.of(n) {
                let t = (e.corner / 3) as usize;
                if self.triangle_mark[t] < s {
                    self.triangle_mark[t] = s + 1;
                    let face = self.face(surface, n, e);
                    self.fixed_faces.push((face, face.aabb()));
                }
            }
        }
        // Every candidate's star lies in the box of the candidates and v's neighbours.
        self.reach = Aabb::from_points(
            (self
                .members
                .of(v)
                .iter()
                .map(|&m| surface.origin[m as usize]))
            .chain(self.star.iter().flat_map(|f| [f.a, f.b])),
        );
        // The members first, v's own at the head: they are the points a move uncovers.
        for &r in &regions {
            for k in 0..self.members.of(r).len() {
                let m = self.members.of(r)[k];
                self.add_point(surface, surface.origin[m as usize], [r, NONE, NONE]);
            }
        }
        let mut ranges = Vec::with_capacity(regions.len());
        let mut faces = Vec::new();
        for &r in &regions {
            // A face between two regions is listed with each: measuring it twice costs
            // less than marking every input face.
            faces.clear();
            for &m in self.members.of(r) {
                faces.extend(surface.input_fans.of(m).iter().map(|e| e.corner / 3));
            }
            faces.sort_unstable();
            faces.dedup();
            let start = self.input_triangles.len() as u32;
            for &t in &faces {
                let t = t as usize;
                let face = self.input_face(surface, t);
                self.input_triangles.push(face);
                self.input_bounds.push((face.aabb(), face.scaled_normal()));
                // Between the members of v's region the input's faces may lie off the
                // result where their corners do not; the faces elsewhere move little
                // with v.
                if r == v {
                    let near =
                        [0, 1, 2].map(|k| self.members.region[surface.input_corner(t, k) as usize]);
                    let start = self.points.len() as u32;
                    for [s0, s1, s2] in SAMPLES {
                        self.add_point(surface, face.a * s0 + face.b * s1 + face.c * s2, near);
                    }
                    let end = self.points.len() as u32;
                    if end > start {
                        (self.sampled).push(SampledFace {
                            face,
                            start,
                            end,
                            hint: 0,
                        });
                    }
                }
            }
            ranges.push((r, (start, self.input_triangles.len() as u32)));
        }
        self.sample_hint.clear();
        self.sample_hint
            .resize(self.star.len() * SAMPLES.len(), NONE);
        for (face, e) in self.star.iter_mut().zip(fans.of(v)) {
            face.near = [v, e.next, e.prev].map(|r| {
                (ranges.iter())
                    .find(|&&(x, _)| x == r)
                    .map_or((0, 0), |&(_, range)| range)
            });
        }
    }

    /// Adds the point `at` of the input, which lies among the regions `near`, unless no
    /// move of v changes its distance to the result: the result off v's star is no
    /// farther from it than the box that every candidate's star lies in.
    fn add_point(&mut self, surface: &Surface<'_>, at: Vec3, near: [u32; 3]) {
        let to_reach = box_distance2(&self.reach, at);
        self.points.push(Point {
            at,
            near,
            fixed: f32::INFINITY,
            exact: false,
            hint: 0,
        });
        let last = self.points.len() - 1;
        if to_reach > 0.0 && self.off_star_distance(surface, last, to_reach) <= to_reach {
            self.points.pop();
        }
    }

    /// The face of fan entry `e` of standing vertex `x`, where the regions' seats are.
    fn face(&self, surface: &Surface<'_>, x: u32, e: &FanEntry) -> Triangle {
        Triangle::new(
            self.position(surface, x),
            self.position(surface, e.next),
            self.position(surface, e.prev),
        )
    }

    /// Point i's squared distance to the result off v's star, as far as it is known —
    /// to the stars of the regions it lies among, then to the 2-ring's other faces — or
    /// an upper bound of it once that is no more than `enough`.
    fn off_star_distance(&mut self, surface: &Surface<'_>, i: usize, enough: f32) -> f32 {
        let point = self.points[i];
        if point.exact || point.fixed <= enough {
            return point.fixed;
        }
        let s = self.stamp;
        let mut nearest = f32::INFINITY;
        let near_faces = (point.near.iter())
            .filter(|&&r| r != NONE)
            .flat_map(|&r| surface.fans.of(r).iter().map(move |e| (r, e)))
            .filter(|(_, e)| self.triangle_mark[(e.corner / 3) as usize] < s)
            .map(|(r, e)| self.face(surface, r, e));
        for face in near_faces {
            nearest = nearest.min(distance2(&face, point.at));
            if nearest <= enough {
                self.points[i].fixed = nearest;
                return nearest;
            }
        }
        for (face, bounds) in &self.fixed_faces {
            if box_distance2(bounds, point.at) >= nearest {
                continue;
            }
            nearest = nearest.min(distance2(face, point.at));
            if nearest <= enough {
                self.points[i].fixed = nearest;
                return nearest;
            }
        }
        self.points[i] = Point {
            fixed: nearest,
            exact: true,
            ..point
        };
        nearest
    }

    fn input_face(&self, surface: &Surface<'_>, t: usize) -> Triangle {
        let corner = |k: usize| surface.origin[surface.input_corner(t, k) as usize];
        Triangle::new(corner(0), corner(1), corner(2))
    }

    /// Whether member c may stand for v as far as materials go: where v's star holds
    /// faces of several materials, c met several in the input too — so the line between
    /// them stays on input vertices of that line. (Creases and boundaries need no such
    /// rule: moving off them is a distance, which the objective measures; seams are
    /// kept by the attribute copies, see [`Seats::map_copies`].)
    fn keeps_materials(&self, surface: &Surface<'_>, c: u32) -> bool {
        let material = &surface.topo.material;
        let mut star = self.star.iter().map(|f| material[(f.corner / 3) as usize]);
        let first = star.next();
        if star.all(|m| Some(m) == first) {
            return true;
        }
        let mut input =
            (surface.input_fans.of(c).iter()).map(|e| material[(e.corner / 3) as usize]);
        let first = input.next();
        !input.all(|m| Some(m) == first)
    }

    /// Whether every face of the star keeps its orientation and some area with v moved
    /// from `pv` to `pc` (see [`moved_face`], [`turns_away`]), and with strict
    /// orientation faces the way the input's nearest face does.
    fn faces_allow(&self, surface: &mut Surface<'_>, pv: Vec3, pc: Vec3) -> bool {
        self.star.iter().all(|f| {
            let (pa, pb, t) = (f.a, f.b, f.corner / 3);
            moved_face(pv, pc, pa, pb, surface.min_height2).is_some_and(|normal| {
                !turns_away(surface.source_normal[t as usize], normal)
                    && (surface.input_faces.as_mut())
                        .is_none_or(|input| input.agrees(pc, pa, pb, t))
            })
        })
    }

    /// How many faces of the star, with v at `p`, face away from the nearest of the
    /// input faces gathered to their centroid (faces tied for nearest within
    /// [`NEAREST_TIE`] count if any of them agrees).
    fn faces_away(&self, p: Vec3) -> usize {
        let mut away = 0;
        for f in &self.star {
            let normal = (f.a - p).cross(f.b - p);
            let centre = (p + f.a + f.b) / 3.0;
            // The nearest input face, and the nearest of those that agree; a face whose
            // box lies beyond the tie with the nearest so far can be neither tied nor
            // nearer.
            let mut nearest = distance2(&f.source, centre);
            let mut agreeing = if f.source.scaled_normal().dot(normal) > 0.0 {
                nearest
            } else {
                f32::INFINITY
            };
            for (face, (bounds, face_normal)) in self.input_triangles.iter().zip(&self.input_bounds)
            {
                let reach = (nearest.sqrt() + NEAREST_TIE).powi(2);
                if box_distance2(bounds, centre) > reach {
                    continue;
                }
                let d = distance2(face, centre);
                nearest = nearest.min(d);
                if d < agreeing && face_normal.dot(normal) > 0.0 {
                    agreeing = d;
                }
            }
            let agrees = agreeing.sqrt() <= nearest.sqrt() + NEAREST_TIE;
            away += usize::from(!agrees);
        }
        away
    }

    /// Maps each attribute copy of v on the star to the copy of c on the same side of
    /// every seam, into `copies`: c's input copy whose collapses, followed copy by copy,
    /// ended at it. False unless each of v's copies gets exactly one.
    fn map_copies(&mut self, surface: &Surface<'_>, c: u32) -> bool {
        self.copies.clear();
        let ca = &surface.topo.corner_attribute;
        for f in &self.star {
            let copy = ca[f.corner as usize];
            if !self.copies.iter().any(|&(from, _)| from == copy) {
                self.copies.push((copy, NONE));
            }
        }
        let regions = &self.regions;
        for e in surface.input_fans.of(c) {
            let own = surface.input_copy((e.corner / 3) as usize, (e.corner % 3) as usize);
            let mut end = own;
            while regions.copy_went_to[end as usize] != NONE {
                end = regions.copy_went_to[end as usize];
            }
            if let Some(pair) = self.copies.iter_mut().find(|(from, _)| *from == end) {
                if pair.1 == NONE {
                    pair.1 = own;
                } else if pair.1 != own {
                    return false;
                }
            }
        }
        self.copies.iter().all(|&(_, to)| to != NONE)
    }

    /// The region's distance with v at `p`: the larger of the two one-sided ones (see
    /// the module text), or `None` once it reaches `bound`.
    fn distance(&mut self, surface: &Surface<'_>, p: Vec3, bound: f32) -> Option<f32> {
        self.moved.clear();
        (self.moved).extend(self.star.iter().map(|f| Triangle::new(p, f.a, f.b)));
        let mut farthest = 0.0f32;
        // The point that refused the last candidate goes first: it is likely to refuse
        // this one too, before the others are measured.
        let witness = self.witness;
        let members = self
            .sampled
            .first()
            .map_or(self.points.len(), |f| f.start as usize);
        for i in std::iter::once(witness).chain((0..members).filter(|&i| i != witness)) {
            if i < self.points.len() {
                farthest = self.farther(surface, i, farthest);
                if farthest >= bound {
                    self.witness = i;
                    return None;
                }
            }
        }
        for f in 0..self.sampled.len() {
            if self.near_one_face(f, farthest) {
                debug_assert!(self.convex_over(f));
                continue;
            }
            let SampledFace { start, end, .. } = self.sampled[f];
            for i in (start as usize..end as usize).filter(|&i| i != witness) {
                farthest = self.farther(surface, i, farthest);
                if farthest >= bound {
                    self.witness = i;
                    return None;
                }
            }
        }
        for (f, (face, star)) in self.moved.iter().zip(&self.star).enumerate() {
            for (k, [s0, s1, s2]) in SAMPLES.into_iter().enumerate() {
                let q = face.a * s0 + face.b * s1 + face.c * s2;
                // The face's own input face first, then the one last found nearest, then
                // its corners' regions' ones: the nearest is most likely among them.
                let mut nearest = distance2(&star.source, q);
                let hint = &mut self.sample_hint[f * SAMPLES.len() + k];
                if nearest > farthest {
                    if let Some(input) = self.input_triangles.get(*hint as usize) {
                        nearest = nearest.min(distance2(input, q));
                    }
                }
                let near = (star.near.iter())
                    .flat_map(|&(a, b)| a..b)
                    .chain(0..self.input_triangles.len() as u32);
                for t in near {
                    if nearest <= farthest {
                        break;
                    }
                    if box_distance2(&self.input_bounds[t as usize].0, q) >= nearest {
                        continue;
                    }
                    let d = distance2(&self.input_triangles[t as usize], q);
                    if d < nearest {
                        nearest = d;
                        *hint = t;
                    }
                }
                farthest = farthest.max(nearest);
                if farthest >= bound {
                    return None;
                }
            }
        }
        Some(farthest)
    }

    /// The larger of `farthest` and point i's squared distance to the result with v's
    /// star moved (`moved`): exact where it is larger.
    fn farther(&mut self, surface: &Surface<'_>, i: usize, farthest: f32) -> f32 {
        let point = self.points[i];
        // What is known of the rest of the result bounds its distance already.
        if point.fixed <= farthest {
            return farthest;
        }
        let (at, hint) = (point.at, point.hint as usize);
        // The star face that was nearest for the last candidate first.
        let mut nearest = f32::INFINITY;
        let count = self.moved.len();
        for k in (hint..count).chain(0..hint.min(count)) {
            let d = distance2(&self.moved[k], at);
            if d < nearest {
                nearest = d;
                self.points[i].hint = k as u32;
            }
            // A point nearer than the farthest so far changes nothing.
            if nearest <= farthest {
                return farthest;
            }
        }
        nearest = nearest.min(self.off_star_distance(surface, i, farthest));
        farthest.max(nearest)
    }

    /// Whether one face of the moved star lies within `farthest` of every point of
    /// sampled input face f, so that none of its samples can be farther: the distance to
    /// a triangle is convex, so over the input face it is largest at a corner. (With a
    /// margin of [`CORNER_MARGIN`], for the rounding of the samples and of their
    /// distances.)
    fn near_one_face(&mut self, f: usize, farthest: f32) -> bool {
        let reach = farthest.sqrt() - CORNER_MARGIN;
        if reach <= 0.0 {
            return false;
        }
        let reach2 = reach * reach;
        let SampledFace { face, hint, .. } = self.sampled[f];
        let count = self.moved.len() as u32;
        let hint = hint.min(count);
        for k in (hint..count).chain(0..hint) {
            let star_face = &self.moved[k as usize];
            if [face.a, face.b, face.c]
                .into_iter()
                .all(|corner| distance2(star_face, corner) <= reach2)
            {
                self.sampled[f].hint = k;
                return true;
            }
        }
        false
    }

    /// Whether no sample of sampled input face f lies farther from the star face that
    /// [`Seats::near_one_face`] found for it than the face's farthest corner does,
    /// measured precisely ([`Triangle::closest_point_precise`]): what the skip rests on. (In f32 the distance to a sliver can be off by far
    /// more than the margin — 3e-4 of the diagonal for a point on a wall of the demo
    /// campus — so a skipped sample's f32 distance may exceed its corners'; skipping
    /// then drops that rounding. The shared models' and the demo campus's outputs are
    /// the same with and without the skip.)
    fn convex_over(&self, f: usize) -> bool {
        let SampledFace {
            face,
            start,
            end,
            hint,
        } = self.sampled[f];
        let star = &self.moved[hint as usize];
        let distance =
            |p: Vec3| (star.closest_point_precise(p).as_dvec3()).distance_squared(p.as_dvec3());
        let corners = [face.a, face.b, face.c].map(distance);
        // The samples' own f32 rounding puts them that far off the input face.
        let reach =
            (corners.into_iter().fold(0.0, f64::max).sqrt() + f64::from(CORNER_MARGIN)).powi(2);
        self.points[start as usize..end as usize]
            .iter()
            .all(|point| distance(point.at) <= reach)
    }
}

/// Squared distance from `p` to `bounds` (0 inside).
#[inline]
fn box_distance2(bounds: &Aabb, p: Vec3) -> f32 {
    (bounds.min - p)
        .max(p - bounds.max)
        .max(Vec3::ZERO)
        .length_squared()
}

/// Squared distance from `p` to `face`.
#[inline]
fn distance2(face: &Triangle, p: Vec3) -> f32 {
    face.closest_point(p).distance_squared(p)
}
