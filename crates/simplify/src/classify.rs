//! Feature edges (the paper's §2.3 contour edges, W_a) and the vertex kinds they imply.
//!
//! An edge of the welded topology is a *feature edge* when it shapes what a viewer sees
//! of the outline or the surface's look:
//!
//! | edge          | test                                                  | constraint plane |
//! |---------------|-------------------------------------------------------|------------------|
//! | boundary      | one triangle                                          | yes              |
//! | non-manifold  | three or more triangles, or two of opposite winding   | no               |
//! | crease        | dihedral angle above the crease angle                 | no (faces do it) |
//! | material      | its two triangles use different materials             | yes              |
//! | seam          | its two triangles use different attribute copies      | yes              |
//!
//! A vertex on any feature edge is a *feature vertex*: it stays on its feature (full
//! collapses leave it alone; its seams close). A vertex on a boundary or non-manifold edge
//! is also a *border vertex*: it lies on the outline, the paper's contour, so a collapse
//! that moves it costs × the feature weight W_a, and the link condition needs it (two
//! border vertices joined by an interior edge would pinch the surface). The inner
//! features have a weight of their own, 1 by default: their planes hold them already.
//!
//! Constraint planes (Garland–Heckbert 1997 §6) are the planes through a feature edge
//! perpendicular to its face: without them a vertex may slide *across* a boundary at no
//! cost when the surface is flat. Creases need none: the planes of the faces on either
//! side already pin the crease line.

use meshwalk_geom::{DVec3, Vec3};

use crate::weld::{FanEntry, Fans, Topology, NONE};

/// The vertex lies on a boundary or non-manifold edge.
pub(crate) const BORDER: u8 = 1;
/// The vertex lies on a feature edge of any kind.
pub(crate) const FEATURE: u8 = 2;
/// The vertex may not move (meshoptimizer's `Kind_Locked`): it lies on a number of
/// boundary edges other than 0 or 2 — a place where boundary curves meet or end, which
/// has no single curve to slide along. It may still receive collapses. (Vertices on
/// non-manifold edges stay movable, along those edges: locking them cost beetle, whose
/// 47 non-manifold edges run through its body, most of its freedom.)
pub(crate) const LOCKED: u8 = 4;

/// Vertex kinds, and the half-edges (as the corner they start at) that need a
/// perpendicular constraint plane.
pub(crate) struct Classified {
    /// [`BORDER`] | [`FEATURE`] bits per welded vertex.
    pub(crate) flags: Vec<u8>,
    /// Corner `c` names the half-edge from `c` to the next corner of its triangle; the
    /// flag says whether it is a boundary edge (else a seam or material edge).
    pub(crate) constrained: Vec<(u32, bool)>,
}

#[inline]
pub(crate) fn face_normal(topology: &Topology, t: usize) -> DVec3 {
    let p = |k: usize| topology.position[topology.corner_vertex[3 * t + k] as usize];
    (p(1) - p(0)).cross(p(2) - p(0))
}

/// Classifies every edge of `topology` (whose `fans` must be current); `unit_normals`
/// are the faces' unit normals (zero for a degenerate face) and `crease_cos` is the
/// cosine of the crease angle.
///
/// The half-edge a → b of triangle t is matched within the fan of a: another triangle
/// holds the edge iff a's next or previous corner in it is b. A consistently wound
/// manifold edge is decided once, from its half-edge with a < b.
pub(crate) fn classify(
    topology: &Topology,
    fans: &Fans,
    unit_normals: &[Vec3],
    crease_cos: f64,
) -> Classified {
    let mut flags = vec![0u8; topology.position.len()];
    // Boundary edges per vertex, saturating (only 0, 2 and "other" matter).
    let mut open = vec![0u8; topology.position.len()];
    let mut constrained = Vec::new();
    let ca = &topology.corner_attribute;
    for a in 0..topology.position.len() as u32 {
        let fan = fans.of(a);
        for (i, e) in fan.iter().enumerate() {
            let b = e.next;
            // An edge with a twin half-edge b → a is decided from b's side when b is
            // the smaller: a manifold edge there, and a non-manifold one gets the same
            // flags from either side.
            if a > b && fan.iter().any(|f| f.prev == b) {
                continue;
            }
            // Other triangles on a–b, in one sweep of the fan: those whose previous
            // corner is b run b → a, as consistent winding has it; those whose next
            // corner is b (other than this one) run a → b again. Where there is one
            // other triangle, it is the one the sweep last met.
            let (mut twins, mut repeats, mut last) = (0u32, 0u32, 0);
            for (j, f) in fan.iter().enumerate() {
                let twin = f.prev == b;
                let repeat = f.next == b && j != i;
                twins += u32::from(twin);
                repeats += u32::from(repeat);
                if twin || repeat {
                    last = j;
                }
            }
            let count = twins + repeats;
            let consistent = twins == 1 && repeats == 0;
            let c = e.corner;
            let t = (c / 3) as usize;
            let (c_b, _) = Topology::others(c);
            let other = if count == 1 { fan[last].corner } else { NONE };
            let (border, feature, constraint) = match count {
                0 => (true, true, true),
                1 => {
                    let s = (other / 3) as usize;
                    let (_, other_prev) = Topology::others(other);
                    let other_b = if consistent {
                        other_prev
                    } else {
                        Topology::others(other).0
                    };
                    let seam = ca[c as usize] != ca[other as usize] || ca[c_b] != ca[other_b];
                    let material = topology.material[t] != topology.material[s];
                    let (n_t, n_s) = (unit_normals[t], unit_normals[s]);
                    let crease = n_t != Vec3::ZERO
                        && n_s != Vec3::ZERO
                        && f64::from(n_t.dot(n_s)) < crease_cos;
                    if consistent && (seam || material) {
                        // The edge's other side, b → a in s, gets its own plane.
                        constrained.push((other_b as u32, false));
                    }
                    (
                        !consistent,
                        !consistent || seam || material || crease,
                        seam || material,
                    )
                }
                _ => (true, true, false),
            };
            if count == 0 {
                open[a as usize] = open[a as usize].saturating_add(1);
                open[b as usize] = open[b as usize].saturating_add(1);
            }
            let bits = (u8::from(border) * BORDER) | (u8::from(feature) * FEATURE);
            flags[a as usize] |= bits;
            flags[b as usize] |= bits;
            if constraint {
                constrained.push((c, count == 0));
            }
        }
    }
    for (f, &o) in flags.iter_mut().zip(&open) {
        if o != 0 && o != 2 {
            *f |= LOCKED;
        }
    }
    Classified { flags, constrained }
}

/// The [`BORDER`] and [`LOCKED`] bits of a vertex with live fan `fan`, as [`classify`]
/// sets them: border if one of its edges is not a consistently wound manifold edge (one
/// triangle running each way), locked if the number of its boundary edges (one
/// triangle) is other than 0 and 2.
pub(crate) fn border_flags(fan: &[FanEntry]) -> u8 {
    let (mut border, mut open) = (false, 0);
    for (i, e) in fan.iter().enumerate() {
        for (y, first) in [(e.next, true), (e.prev, false)] {
            // Each neighbour once: where it first appears.
            let seen_before =
                fan[..i].iter().any(|f| f.next == y || f.prev == y) || (!first && e.next == y);
            if seen_before {
                continue;
            }
            let forward = fan.iter().filter(|f| f.next == y).count();
            let backward = fan.iter().filter(|f| f.prev == y).count();
            border |= (forward, backward) != (1, 1);
            open += usize::from(forward + backward == 1);
        }
    }
    (u8::from(border) * BORDER) | (u8::from(open != 0 && open != 2) * LOCKED)
}
