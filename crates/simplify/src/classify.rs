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
//! A vertex on any feature edge is a *feature vertex*: moving it off its place moves the
//! outline, so a collapse that moves it costs × the feature weight. A vertex on a boundary
//! or non-manifold edge is also a *border vertex*, which the link condition needs (two
//! border vertices joined by an interior edge would pinch the surface).
//!
//! Constraint planes (Garland–Heckbert 1997 §6) are the planes through a feature edge
//! perpendicular to its face: without them a vertex may slide *across* a boundary at no
//! cost when the surface is flat. Creases need none: the planes of the faces on either
//! side already pin the crease line.

use meshwalk_geom::DVec3;

use crate::weld::{Topology, NONE};

/// The vertex lies on a boundary or non-manifold edge.
pub(crate) const BORDER: u8 = 1;
/// The vertex lies on a feature edge of any kind.
pub(crate) const FEATURE: u8 = 2;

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

/// Classifies every edge of `topology`; `crease_cos` is the cosine of the crease angle.
pub(crate) fn classify(topology: &Topology, crease_cos: f64) -> Classified {
    let mut flags = vec![0u8; topology.position.len()];
    let mut constrained = Vec::new();
    let cv = &topology.corner_vertex;
    let ca = &topology.corner_attribute;
    let normals: Vec<DVec3> = (0..topology.triangle_count())
        .map(|t| face_normal(topology, t))
        .collect();
    for c in 0..cv.len() as u32 {
        let t = (c / 3) as usize;
        let (c_b, _) = Topology::others(c);
        let (a, b) = (cv[c as usize], cv[c_b]);
        // Triangles other than t on the edge a–b, found through a's corner list.
        let mut count = 0;
        let mut other = NONE;
        let mut other_b = 0;
        let mut d = topology.head[a as usize];
        while d != NONE {
            if d / 3 != c / 3 {
                let (d1, d2) = Topology::others(d);
                if cv[d1] == b || cv[d2] == b {
                    count += 1;
                    other = d;
                    other_b = if cv[d1] == b { d1 } else { d2 };
                }
            }
            d = topology.next[d as usize];
        }
        let (border, feature, constraint) = match count {
            0 => (true, true, true),
            1 => {
                let s = (other / 3) as usize;
                // Consistent winding walks the shared edge b → a in s.
                let consistent = Topology::others(other).1 == other_b;
                let seam = ca[c as usize] != ca[other as usize] || ca[c_b] != ca[other_b];
                let material = topology.material[t] != topology.material[s];
                let (n_t, n_s) = (normals[t], normals[s]);
                let lengths = n_t.length() * n_s.length();
                let crease = lengths > 0.0 && n_t.dot(n_s) < crease_cos * lengths;
                (
                    !consistent,
                    !consistent || seam || material || crease,
                    seam || material,
                )
            }
            _ => (true, true, false),
        };
        let bits = (u8::from(border) * BORDER) | (u8::from(feature) * FEATURE);
        flags[a as usize] |= bits;
        flags[b as usize] |= bits;
        if constraint {
            constrained.push((c, count == 0));
        }
    }
    Classified { flags, constrained }
}
