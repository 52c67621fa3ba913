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
    classify_sweeping(topology, fans, unit_normals, crease_cos, SWEEP_MAX)
}

/// [`classify`], sweeping fans up to `sweep_max` entries long.
fn classify_sweeping(
    topology: &Topology,
    fans: &Fans,
    unit_normals: &[Vec3],
    crease_cos: f64,
    sweep_max: usize,
) -> Classified {
    // A seam needs a welded vertex with several attribute copies, and a material border
    // two materials: where the input has neither (a scan with positions only), the edge
    // tests need not read corner attributes or materials (0.75 % of bunny's run).
    let copies = (topology.copy_of_input.iter().enumerate())
        .filter(|&(v, &copy)| copy as usize == v)
        .count();
    let mut edges = EdgeClassifier {
        topology,
        unit_normals,
        crease_cos,
        seams: copies != topology.position.len(),
        materials: topology.material.iter().any(|&m| m != topology.material[0]),
        flags: vec![0u8; topology.position.len()],
        open: vec![0u8; topology.position.len()],
        constrained: Vec::new(),
    };
    let mut long_fan = LongFan::default();
    for a in 0..topology.position.len() as u32 {
        let fan = fans.of(a);
        if let Some(twins) = disk_twins(fan) {
            // A disk: every edge is a consistently wound manifold edge, decided from
            // the side of its smaller vertex.
            for (e, &twin) in fan.iter().zip(&twins) {
                if a < e.next {
                    edges.decide(a, *e, 1, true, fan[usize::from(twin)].corner);
                }
            }
            continue;
        }
        if fan.len() > sweep_max {
            long_fan.classify(a, fan, &mut edges);
            continue;
        }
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
            let other = if count == 1 { fan[last].corner } else { NONE };
            edges.decide(a, *e, count, twins == 1 && repeats == 0, other);
        }
    }
    let EdgeClassifier {
        mut flags,
        open,
        constrained,
        ..
    } = edges;
    for (f, &o) in flags.iter_mut().zip(&open) {
        if o != 0 && o != 2 {
            *f |= LOCKED;
        }
    }
    Classified { flags, constrained }
}

/// Longest fan that [`disk_twins`] matches (a bit per entry).
const DISK_MAX: usize = 32;

/// Longest other fan that [`classify`] sweeps once per entry; a longer one is looked up
/// in sorted lists ([`LongFan`]). The sweep is quadratic in the fan's length: a
/// non-manifold edge shared by 4,000 triangles (a hostile file, or a "book" of pages on
/// one spine) cost half a billion instructions.
const SWEEP_MAX: usize = 64;

/// [`classify`] of one long fan: its entries' next and previous vertices sorted (with
/// the entry's index), so that the other triangles on each edge are a range of each.
/// Reused from fan to fan.
#[derive(Default)]
struct LongFan {
    by_next: Vec<(u32, u32)>,
    by_prev: Vec<(u32, u32)>,
}

impl LongFan {
    /// Decides the edges of vertex `a`'s `fan` as the sweep in [`classify`] does.
    fn classify(&mut self, a: u32, fan: &[FanEntry], edges: &mut EdgeClassifier<'_>) {
        let index = |i: usize| i as u32;
        self.by_next.clear();
        self.by_next
            .extend(fan.iter().enumerate().map(|(i, e)| (e.next, index(i))));
        self.by_next.sort_unstable();
        self.by_prev.clear();
        self.by_prev
            .extend(fan.iter().enumerate().map(|(i, e)| (e.prev, index(i))));
        self.by_prev.sort_unstable();
        for (i, e) in fan.iter().enumerate() {
            let b = e.next;
            let twins = with_vertex(&self.by_prev, b);
            if a > b && !twins.is_empty() {
                continue;
            }
            // The entries whose next is b: this one and the repeats.
            let repeats = with_vertex(&self.by_next, b);
            let count = (twins.len() + repeats.len() - 1) as u32;
            let other = match (twins, repeats) {
                ([(_, j)], [_]) => fan[*j as usize].corner,
                ([], [(_, j), (_, k)]) => {
                    fan[if *j as usize == i { *k } else { *j } as usize].corner
                }
                _ => NONE,
            };
            edges.decide(a, *e, count, twins.len() == 1 && repeats.len() == 1, other);
        }
    }
}

/// The entries of `sorted` (vertex, index) whose vertex is `v`.
fn with_vertex(sorted: &[(u32, u32)], v: u32) -> &[(u32, u32)] {
    let start = sorted.partition_point(|&(w, _)| w < v);
    let end = start + sorted[start..].partition_point(|&(w, _)| w == v);
    &sorted[start..end]
}

/// For a fan that is a disk — each entry's next vertex is exactly one entry's previous
/// vertex, and no two entries share their next — the entry holding each entry's twin
/// half-edge (next → the fan's vertex); `None` for any other fan (or one longer than
/// [`DISK_MAX`]), which [`classify`] sweeps edge by edge. Nearly every vertex of a real
/// mesh is such a disk, and matching its entries once costs half a sweep per edge.
fn disk_twins(fan: &[FanEntry]) -> Option<[u8; DISK_MAX]> {
    if fan.len() > DISK_MAX {
        return None;
    }
    let mut twins = [0u8; DISK_MAX];
    let mut taken = 0u32;
    for (e, twin) in fan.iter().zip(&mut twins) {
        let j = fan.iter().position(|f| f.prev == e.next)?;
        *twin = j as u8;
        taken |= 1 << j;
    }
    // Each entry matched a different one: the nexts are distinct (two equal ones would
    // match the same first previous), and so, being as many, are the previous vertices.
    (taken.count_ones() as usize == fan.len()).then_some(twins)
}

/// The flags and planes that [`classify`] accumulates edge by edge.
struct EdgeClassifier<'a> {
    topology: &'a Topology,
    unit_normals: &'a [Vec3],
    crease_cos: f64,
    /// Whether some welded vertex has several attribute copies.
    seams: bool,
    /// Whether the triangles use more than one material.
    materials: bool,
    flags: Vec<u8>,
    /// Boundary edges per vertex, saturating (only 0, 2 and "other" matter).
    open: Vec<u8>,
    constrained: Vec<(u32, bool)>,
}

impl EdgeClassifier<'_> {
    /// Decides the edge of half-edge `e` from vertex a, held by `count` other
    /// triangles (`consistent`: one, running the other way), `other`'s corner at a if
    /// it is one.
    #[inline(always)]
    fn decide(&mut self, a: u32, e: FanEntry, count: u32, consistent: bool, other: u32) {
        let topology = self.topology;
        let ca = &topology.corner_attribute;
        let b = e.next;
        let c = e.corner;
        let t = (c / 3) as usize;
        let (c_b, _) = Topology::others(c);
        let (border, feature, constraint) = match count {
            0 => (true, true, true),
            1 => {
                let s = (other / 3) as usize;
                let (other_next, other_prev) = Topology::others(other);
                let other_b = if consistent { other_prev } else { other_next };
                let seam =
                    self.seams && (ca[c as usize] != ca[other as usize] || ca[c_b] != ca[other_b]);
                let material = self.materials && topology.material[t] != topology.material[s];
                let (n_t, n_s) = (self.unit_normals[t], self.unit_normals[s]);
                let crease = n_t != Vec3::ZERO
                    && n_s != Vec3::ZERO
                    && f64::from(n_t.dot(n_s)) < self.crease_cos;
                if consistent && (seam || material) {
                    // The edge's other side, b → a in s, gets its own plane.
                    self.constrained.push((other_b as u32, false));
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
            self.open[a as usize] = self.open[a as usize].saturating_add(1);
            self.open[b as usize] = self.open[b as usize].saturating_add(1);
        }
        let bits = (u8::from(border) * BORDER) | (u8::from(feature) * FEATURE);
        self.flags[a as usize] |= bits;
        self.flags[b as usize] |= bits;
        if constraint {
            self.constrained.push((c, count == 0));
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The fan of a vertex whose triangles (corners 3t) run through `rim` in order.
    fn fan_through(rim: &[(u32, u32)]) -> Vec<FanEntry> {
        (rim.iter().enumerate())
            .map(|(t, &(next, prev))| FanEntry {
                corner: 3 * t as u32,
                next,
                prev,
            })
            .collect()
    }

    /// Long fans, looked up in sorted lists, are classified as sweeping them would: a
    /// cone's apex of 100 triangles (a disk too long for [`disk_twins`]), a book of 100
    /// pages on one spine (non-manifold), the same triangle ten times, and a pair of
    /// pages wound the other way.
    #[test]
    fn long_fans_are_classified_as_the_sweep_does() {
        let mut mesh = meshwalk_mesh::IndexedMesh::default();
        let apex = 0;
        mesh.positions.push(Vec3::new(0.0, 0.0, 1.0));
        for k in 0..100 {
            let angle = std::f32::consts::TAU * k as f32 / 100.0;
            mesh.positions
                .push(Vec3::new(angle.cos(), angle.sin(), 0.0));
            mesh.indices.extend([apex, 1 + k, 1 + (k + 1) % 100]);
        }
        let spine = mesh.positions.len() as u32;
        mesh.positions
            .extend([Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 0.0)]);
        for page in 0..100 {
            let angle = std::f32::consts::TAU * page as f32 / 100.0;
            let c = mesh.positions.len() as u32;
            mesh.positions
                .push(Vec3::new(5.5, angle.cos(), angle.sin()));
            if page % 50 == 7 {
                mesh.indices.extend([spine + 1, spine, c]);
            } else {
                mesh.indices.extend([spine, spine + 1, c]);
            }
        }
        let first = mesh.indices[..3].to_vec();
        for _ in 0..10 {
            mesh.indices.extend(&first);
        }
        let topology = Topology::new(&mesh);
        let mut fans = Fans::default();
        fans.rebuild(&topology.corner_vertex, topology.position.len());
        let longest = (0..topology.position.len() as u32)
            .map(|v| fans.of(v).len())
            .max();
        assert!(longest > Some(SWEEP_MAX), "{longest:?}");
        let normals: Vec<Vec3> = (0..topology.triangle_count())
            .map(|t| face_normal(&topology, t).normalize_or_zero().as_vec3())
            .collect();
        let crease_cos = 0.5;
        let looked_up = classify_sweeping(&topology, &fans, &normals, crease_cos, SWEEP_MAX);
        let swept = classify_sweeping(&topology, &fans, &normals, crease_cos, usize::MAX);
        assert_eq!(looked_up.flags, swept.flags);
        assert_eq!(looked_up.constrained, swept.constrained);
        assert!(looked_up.flags.iter().any(|&f| f & BORDER != 0));
    }

    #[test]
    fn a_closed_fan_is_a_disk_and_each_entry_finds_its_twin() {
        // Around vertex 0: triangles 0 1 2, 0 2 3, 0 3 1.
        let fan = fan_through(&[(1, 2), (2, 3), (3, 1)]);
        let twins = disk_twins(&fan).expect("a disk");
        // Edge 0 → 1 of the first triangle runs 1 → 0 in the third, whose prev is 1.
        assert_eq!(&twins[..3], &[2, 0, 1]);
    }

    #[test]
    fn open_and_non_manifold_fans_are_not_disks() {
        // A boundary: nothing runs 3 → 0.
        assert!(disk_twins(&fan_through(&[(1, 2), (2, 3)])).is_none());
        // Two triangles on 0 → 1, and two with prev 1.
        let doubled = fan_through(&[(1, 2), (2, 1), (1, 3), (3, 1)]);
        assert!(disk_twins(&doubled).is_none());
        // Longer than a mask holds.
        let long: Vec<(u32, u32)> = (0..40).map(|i| (i + 1, (i + 1) % 40 + 1)).collect();
        assert!(disk_twins(&fan_through(&long)).is_none());
    }
}
