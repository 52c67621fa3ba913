//! Whether the collapse about to be applied may go ahead: the link condition (and its one
//! exception, a collapse that closes a triangular hole), the seams, and the faces it
//! moves — none may flip, become degenerate or turn against the input.

use meshwalk_geom::Vec3;

use super::cost::{height2, inradius2, larger};
use super::{Engine, Refusal, MAX_COPIES, MAX_FAN};
use crate::classify::BORDER;
use crate::weld::{FanEntry, Fans, Topology, NONE};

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
pub(super) const DEGENERATE_HEIGHT_ULPS: f32 = 4.0;

impl Engine {
    /// Whether x–y is a boundary edge, given x's fan: a border vertex slides only along
    /// its boundary (meshoptimizer's rule), never inwards nor across to another boundary.
    #[inline]
    pub(super) fn boundary_edge(&self, fan: &[FanEntry], y: u32) -> bool {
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
    pub(super) fn live_others(&self, e: FanEntry) -> Option<(u32, u32)> {
        let a = self.vertex_remap[e.next as usize];
        let b = self.vertex_remap[e.prev as usize];
        (a != b).then_some((a, b))
    }

    /// Whether collapsing w onto u (both unlocked) keeps the mesh manifold, unflipped,
    /// non-degenerate and seam-consistent. On success, returns the number of triangles
    /// the collapse removes, and `self.map` holds the attribute-copy mapping.
    pub(super) fn valid(&mut self, w: u32, u: u32) -> Option<usize> {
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
        if fans.of(w).len().max(fans.of(u).len()) > MAX_FAN {
            return Err(Refusal::Topology);
        }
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
pub(super) fn live(remap: &[u32], e: FanEntry) -> Option<(u32, u32)> {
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
pub(super) fn min_height2(topo: &Topology) -> f32 {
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
