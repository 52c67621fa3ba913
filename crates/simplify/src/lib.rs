//! meshwalk's mesh simplifier: quadric-error-metric half-edge collapse with feature-edge
//! weighting (the paper's §2; Garland & Heckbert 1997, Hoppe 1996 for the half-edge
//! variant, Dey et al. 1999 for the link condition).
//!
//! ```
//! use meshwalk_geom::Vec3;
//! use meshwalk_mesh::{IndexedMesh, MaterialRange};
//! use meshwalk_simplify::{simplify, SimplifyOptions, Target};
//!
//! // A flat 3 × 3 grid of quads: every inner vertex can go at no cost.
//! let mut mesh = IndexedMesh::default();
//! for y in 0..4 {
//!     for x in 0..4 {
//!         mesh.positions.push(Vec3::new(x as f32, y as f32, 0.0));
//!     }
//! }
//! for y in 0..3 {
//!     for x in 0..3 {
//!         let i = y * 4 + x;
//!         mesh.indices.extend([i, i + 1, i + 5, i, i + 5, i + 4]);
//!     }
//! }
//! mesh.material_ranges = vec![MaterialRange { material: 0, first_triangle: 0, triangle_count: 18 }];
//!
//! let options = SimplifyOptions { target: Target::Triangles(2), ..SimplifyOptions::default() };
//! let result = simplify(&mesh, &options).unwrap();
//! assert!(result.target_reached);
//! assert_eq!(result.triangles, 2);
//! assert!(result.error < 1e-6);
//! ```
//!
//! [`compare()`] measures the result: symmetric Hausdorff and mean surface distance
//! between two meshes (seeded Metro-style sampling, exact point-to-triangle distances).
//! [`lod_chain`] makes several levels in one run, each from the previous.
//! [`progressive`] records the collapses as a stream of vertex splits that refines the
//! coarsest level back to the input, exactly ([`Progressive`]).
//!
//! Modules, one algorithm each: `weld` (position-welded working topology, flat fans),
//! `quadric` (plane quadrics, eq. 1–5), `classify` (feature edges and vertex kinds),
//! `collapse` (passes of sorted proposals: their costs, the safety tests and the loop in
//! its `cost`, `validity` and `pass`), `reseat` (after a run, each region's kept vertex
//! re-chosen among the input vertices it merged), `orientation` (the strict test against
//! the input's nearest face), `bvh` (closest point on triangles) and `compare` (surface
//! distance).

mod bvh;
mod classify;
mod collapse;
mod compare;
mod orientation;
mod quadric;
mod reseat;
mod weld;

pub use compare::{compare, CompareOptions, Comparison, OneSided};

use meshwalk_mesh::{IndexedMesh, MaterialRange, MeshError};

/// Default crease angle. Fandisk, the CAD part made to test this, has its sharp edges
/// between ~40° and 90°; the smooth scans (bunny, rocker arm) have fewer than 0.2 % of
/// their edges above 40°, mostly scanner noise, which a crease would only freeze.
pub const DEFAULT_CREASE_ANGLE_DEG: f32 = 40.0;

/// Default W_a (the paper's contour weight), for collapses that move an outline vertex:
/// one on a boundary or a non-manifold edge. Such a vertex moves only once the smooth
/// regions around it cost six times as much. Measured by `compare` on eight shared
/// models at 50, 25 and 10 % (geometric mean of our Hausdorff over meshoptimizer's,
/// [`DEFAULT_INNER_FEATURE_WEIGHT`] 1): 0.665 at 2, 0.647 at 4 and 5, 0.644 at 6, 0.664
/// at 8; the benchmark's ten cells are the same from 4 to 8 (0.661) and worse at 2
/// (0.712).
pub const DEFAULT_FEATURE_WEIGHT: f32 = 6.0;

/// Default weight of the inner feature edges — creases, material borders, UV / normal
/// seams — where [`DEFAULT_FEATURE_WEIGHT`] weighs the outline. 1: their cost is not
/// multiplied. Such an edge is already held by planes: a crease by the faces on both
/// sides, a seam or material border by its constraint planes; multiplying its cost as
/// well spent the triangle budget there and left the smooth parts coarse. Measured as
/// above, at an outline weight of 6: 0.644 at 1, 0.651 at 1.1, 0.649 at 1.25; with all
/// features weighed 3 (the earlier default), 0.673. Fandisk, the CAD part with the
/// creases, does better unweighted too (10 %: 0.036 % against 0.049 %), and spot, a
/// textured model that is mostly seams, comes under meshoptimizer at 25 and 10 %.
pub const DEFAULT_INNER_FEATURE_WEIGHT: f32 = 1.0;

/// When to stop collapsing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// Keep this fraction (0..=1) of the input's triangles.
    Ratio(f32),
    /// Keep at most this many triangles.
    Triangles(usize),
    /// Collapse while the error stays within this fraction of the bbox diagonal
    /// (see [`Simplified::error`]).
    MaxError(f32),
}

/// Where the kept vertex of a collapse goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Placement {
    /// Half-edge collapse (the paper's choice): onto one of the two endpoints, so the
    /// result indexes a subset of the input vertices with their attributes unchanged.
    #[default]
    Endpoint,
    /// Full collapse: the kept vertex goes to the minimiser of the two endpoints'
    /// summed quadric (eq. 5), or to the midpoint or the target endpoint when the
    /// system is singular or those cost less. Only between two plain vertices: a
    /// vertex on a boundary, seam, crease or material border collapses as with
    /// `Endpoint`, so features and texture charts stay where they were. A moved vertex
    /// keeps its own normal and UV (those of the kept input vertex).
    Optimal,
}

/// How to simplify.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplifyOptions {
    /// When to stop.
    pub target: Target,
    /// Where the kept vertex goes.
    pub placement: Placement,
    /// W_a ≥ 1: the cost multiplier for a collapse that moves an outline vertex (one on
    /// a boundary or a non-manifold edge: the paper's contour edges).
    pub feature_weight: f32,
    /// ≥ 1: the cost multiplier for a collapse that moves a vertex on inner feature
    /// edges only (creases, material borders, UV / normal seams); see
    /// [`DEFAULT_INNER_FEATURE_WEIGHT`].
    pub inner_feature_weight: f32,
    /// Edges whose faces meet at a dihedral angle above this (degrees, 0..=180) are
    /// creases.
    pub crease_angle_deg: f32,
    /// Whether UV / normal seams must stay closed (the default): every attribute copy of
    /// a moved vertex must move with a matching copy of its target. `false` lets a copy
    /// take the attributes of the collapse's own chart — geometry stays closed but the
    /// texture layout may tear; for meshes that are nearly all seams (per-face UVs or
    /// normals), which otherwise cannot simplify at all.
    pub keep_seams: bool,
    /// Attribute-aware cost (the paper's future work, Garland & Heckbert 1998): how much
    /// a collapse's texture slide counts against its geometric error. 0 (the default)
    /// ranks collapses by geometry alone; with `w` > 0 a collapse that would move the UVs
    /// under a vertex by d (as a fraction of the texture) costs as much as moving the
    /// vertex by √w · d of the bbox diagonal, so textured models keep their layout where
    /// it is stretched or curved. Needs UVs; ignored without them.
    pub uv_weight: f32,
    /// The strictest orientation test: every face a collapse changes must face the way
    /// the input face nearest to its centroid does (dot product of their normals > 0),
    /// not only the way its own input face did. Catches faces that span a fold or a thin
    /// part (an ear, a leg, a teapot's knob) and would show their back. Costs a look at
    /// the input near every changed face, through a grid that decides most of them by
    /// the normals alone (1.4–3.0 times the plain run's time on the shared models: see
    /// BENCHMARKS.md), and on such models stops short of low targets rather than break
    /// the rule.
    pub strict_orientation: bool,
}

impl SimplifyOptions {
    /// Whether every option is in its range (what [`simplify`] checks first): the
    /// offending one named if not.
    pub fn check(&self) -> Result<(), SimplifyError> {
        let weight = |w: f32| w >= 1.0 && w.is_finite();
        check(
            "feature weight",
            self.feature_weight,
            weight(self.feature_weight),
            "a finite number ≥ 1",
        )?;
        check(
            "inner feature weight",
            self.inner_feature_weight,
            weight(self.inner_feature_weight),
            "a finite number ≥ 1",
        )?;
        check(
            "UV weight",
            self.uv_weight,
            self.uv_weight >= 0.0 && self.uv_weight.is_finite(),
            "a finite number ≥ 0",
        )?;
        check(
            "crease angle",
            self.crease_angle_deg,
            (0.0..=180.0).contains(&self.crease_angle_deg),
            "degrees in 0..=180",
        )?;
        match self.target {
            Target::Ratio(r) => check("ratio", r, (0.0..=1.0).contains(&r), "0..=1"),
            Target::Triangles(_) => Ok(()),
            Target::MaxError(e) => check(
                "max error",
                e,
                e >= 0.0 && e.is_finite(),
                "a finite number ≥ 0",
            ),
        }
    }
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            target: Target::Ratio(0.5),
            placement: Placement::Endpoint,
            feature_weight: DEFAULT_FEATURE_WEIGHT,
            inner_feature_weight: DEFAULT_INNER_FEATURE_WEIGHT,
            crease_angle_deg: DEFAULT_CREASE_ANGLE_DEG,
            keep_seams: true,
            uv_weight: 0.0,
            strict_orientation: false,
        }
    }
}

/// Why the simplifier stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The triangle target was met.
    TargetReached,
    /// The next collapse would have exceeded [`Target::MaxError`].
    ErrorBound,
    /// Every remaining collapse would flip or degenerate a face, tear a seam or break
    /// manifoldness: this is as close to the target as the rules allow
    /// ([`Simplified::refused`] counts which).
    NoValidCollapse,
}

/// What refused the collapses that were left when a run stopped with
/// [`Stop::NoValidCollapse`] — or, with [`Stop::ErrorBound`], the collapses under the
/// bound — counted over its last pass: the one that tried every remaining proposal,
/// and the alternatives of each, and applied none. All 0 for [`Stop::TargetReached`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Refusals {
    /// The link condition: the collapse would pinch the surface into a non-manifold
    /// vertex (two borders joined across it, two sheets of a non-manifold edge merged)
    /// or take the last triangles of a piece.
    pub topology: usize,
    /// A UV or normal seam would tear (see [`SimplifyOptions::keep_seams`]).
    pub seams: usize,
    /// A face would flip, fold onto another, lose its area or face away from the input.
    pub faces: usize,
}

/// The simplified mesh and what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Simplified {
    /// The result: the surviving triangles in input order (so material ranges keep their
    /// order), over the input vertices they use (in input order). Endpoint placement
    /// leaves every attribute of those vertices as it was; optimal placement moves some
    /// positions and leaves the rest.
    pub mesh: IndexedMesh,
    /// For each vertex of `mesh`, the input vertex it is (with optimal placement: whose
    /// attributes it carries; its position may have moved).
    pub vertex_origin: Vec<u32>,
    /// For each triangle of `mesh`, the input triangle it is (increasing): its corners
    /// may have moved to other vertices, its winding and material are the input's.
    pub source_triangle: Vec<u32>,
    /// Triangles in `mesh`.
    pub triangles: usize,
    /// The error reached, as a fraction of the input's bbox diagonal: the square root of
    /// the largest cost among the collapses done, where a cost is the weighted mean
    /// squared distance from the kept position to the planes of the faces merged into
    /// the vertex that moved, or the squared distance from that vertex to the planes of
    /// the faces the collapse makes if that is more (feature weight not applied; a
    /// vertex on a feature counts its distance from the nearest of those triangles, and a
    /// full collapse each endpoint's mean squared distance from its own merged planes at
    /// the new position), and at least half the moved vertex's accumulated drift (the
    /// costs of the collapses merged into it, summed in squares) plus half its own.
    /// `compare`'s Hausdorff distance on the shared models is at most 25 % above it with
    /// either placement (rocker-arm at 25 %; before the drift counted, twice it with
    /// [`Placement::Optimal`], teapot at 10 %), but for beetle at 10 % with optimal
    /// placement, 54 %: a face bridging a concave cut-out, the surface's distance from
    /// the input, which no measure at a vertex sees. 0 when nothing collapsed or
    /// everything collapsed within planes.
    pub error: f32,
    /// Whether the target was met: the triangle count for [`Target::Ratio`] and
    /// [`Target::Triangles`]; always true for [`Target::MaxError`], whose bound holds.
    pub target_reached: bool,
    /// Why it stopped.
    pub stop: Stop,
    /// What held it back, when it stopped with [`Stop::NoValidCollapse`] or, under the
    /// error bound, [`Stop::ErrorBound`].
    pub refused: Refusals,
}

/// Bad input to [`simplify`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimplifyError {
    /// The mesh breaks an [`IndexedMesh`] invariant.
    #[error("invalid mesh: {0}")]
    InvalidMesh(#[from] MeshError),
    /// An option is out of its range.
    #[error("{name} is {value}, expected {expected}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f32,
        /// Its valid range.
        expected: &'static str,
    },
}

fn check(
    name: &'static str,
    value: f32,
    ok: bool,
    expected: &'static str,
) -> Result<(), SimplifyError> {
    if ok {
        Ok(())
    } else {
        Err(SimplifyError::InvalidOption {
            name,
            value,
            expected,
        })
    }
}

/// Simplifies `mesh` by greedy half-edge collapses in order of quadric error.
///
/// The result never contains a NaN, a flipped or new degenerate face, a new boundary or
/// a new non-manifold edge; a watertight input stays watertight; the output depends on
/// nothing but the input.
pub fn simplify(
    mesh: &IndexedMesh,
    options: &SimplifyOptions,
) -> Result<Simplified, SimplifyError> {
    simplify_with_progress(mesh, options, &mut |_| {})
}

/// [`simplify`], telling `progress` after every pass how far it has come: the fraction
/// (0..=1) of the triangles to remove that are gone (for [`Target::MaxError`], of all
/// the triangles). For a progress bar over a large mesh; the result is the same.
pub fn simplify_with_progress(
    mesh: &IndexedMesh,
    options: &SimplifyOptions,
    progress: &mut dyn FnMut(f32),
) -> Result<Simplified, SimplifyError> {
    run(mesh, options, Run::Result, progress).map(|(simplified, _, _)| simplified)
}

/// The live triangles of a run: (input triangle, its three input vertices).
type Triangles = Vec<(u32, [u32; 3])>;

/// What a run is for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Run {
    /// Its result.
    Result,
    /// Its result and every collapse, each state on the way about as good as a run to it
    /// would make (a progressive mesh, an error profile;
    /// `collapse::Settings::steady_passes`).
    Steps,
}

fn run(
    mesh: &IndexedMesh,
    options: &SimplifyOptions,
    kind: Run,
    progress: &mut dyn FnMut(f32),
) -> Result<(Simplified, Vec<collapse::Undo>, Triangles), SimplifyError> {
    mesh.validate()?;
    options.check()?;
    let input_triangles = mesh.triangle_count();
    let (target_triangles, max_error) = match options.target {
        Target::Ratio(r) => (
            (f64::from(r) * input_triangles as f64).round() as usize,
            f64::INFINITY,
        ),
        Target::Triangles(n) => (n, f64::INFINITY),
        Target::MaxError(e) => (0, f64::from(e)),
    };

    let topology = weld::Topology::new(mesh);
    let settings = collapse::Settings {
        optimal: options.placement == Placement::Optimal,
        target_triangles,
        max_cost: (max_error * max_error) as f32,
        feature_weight: options.feature_weight,
        inner_feature_weight: options.inner_feature_weight,
        crease_cos: f64::from(options.crease_angle_deg).to_radians().cos(),
        keep_seams: options.keep_seams,
        uv_weight: options.uv_weight,
        strict_orientation: options.strict_orientation,
        record: kind == Run::Steps,
        reseat: kind == Run::Result && options.placement == Placement::Endpoint,
        steady_passes: kind == Run::Steps,
    };
    let mut outcome = collapse::Engine::new(topology, mesh.uvs.as_deref(), &settings).run(
        &settings,
        &mesh.indices,
        progress,
    );

    let topo = &outcome.topology;
    let (mut simplified, used) = assemble(
        mesh,
        topo.source_triangle
            .iter()
            .zip(topo.corner_attribute.chunks_exact(3)),
    );
    if !outcome.moved.is_empty() {
        let positions = &mut simplified.positions;
        let mut welded_of = vec![u32::MAX; mesh.vertex_count()];
        for (&a, &v) in topo.corner_attribute.iter().zip(&topo.corner_vertex) {
            welded_of[a as usize] = v;
        }
        for (position, &v) in positions.iter_mut().zip(&used) {
            if let Some(p) = outcome.moved[welded_of[v as usize] as usize] {
                let moved = (topo.centre + p.as_dvec3() * topo.diagonal).as_vec3();
                if moved.is_finite() {
                    *position = moved;
                }
            }
        }
    }
    let base: Triangles = if kind == Run::Steps {
        topo.source_triangle
            .iter()
            .zip(topo.corner_attribute.chunks_exact(3))
            .map(|(&t, c)| (t, [c[0], c[1], c[2]]))
            .collect()
    } else {
        Vec::new()
    };
    let triangles = simplified.triangle_count();
    let error = outcome.max_cost.sqrt();
    let result = Simplified {
        mesh: simplified,
        vertex_origin: used,
        source_triangle: topo.source_triangle.clone(),
        triangles,
        error: if error.is_finite() { error } else { f32::MAX },
        target_reached: match options.target {
            Target::MaxError(_) => true,
            _ => triangles <= target_triangles,
        },
        stop: outcome.stop,
        refused: outcome.refused,
    };
    Ok((result, std::mem::take(&mut outcome.log), base))
}

/// The mesh of `triangles` — (input triangle, its input vertices), in increasing input
/// triangle order — over the input vertices they use, renumbered in input order, with
/// `mesh`'s attributes and material ranges; and those vertices.
fn assemble<'a>(
    mesh: &IndexedMesh,
    triangles: impl Iterator<Item = (&'a u32, &'a [u32])> + Clone,
) -> (IndexedMesh, Vec<u32>) {
    let mut new_index = vec![u32::MAX; mesh.vertex_count()];
    let mut used: Vec<u32> = Vec::new();
    for (_, corners) in triangles.clone() {
        for &v in corners {
            new_index[v as usize] = 0;
        }
    }
    for (v, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = used.len() as u32;
            used.push(v as u32);
        }
    }
    let mut indices = Vec::new();
    let mut kept_per_source = vec![false; mesh.triangle_count()];
    for (&t, corners) in triangles {
        indices.extend(corners.iter().map(|&v| new_index[v as usize]));
        kept_per_source[t as usize] = true;
    }
    let mut material_ranges = Vec::new();
    let mut first_triangle = 0;
    for range in &mesh.material_ranges {
        let first = range.first_triangle as usize;
        let count = kept_per_source[first..first + range.triangle_count as usize]
            .iter()
            .filter(|&&k| k)
            .count() as u32;
        if count > 0 {
            material_ranges.push(MaterialRange {
                material: range.material,
                first_triangle,
                triangle_count: count,
            });
            first_triangle += count;
        }
    }
    let simplified = IndexedMesh {
        positions: pick(&mesh.positions, &used),
        normals: mesh.normals.as_deref().map(|n| pick(n, &used)),
        uvs: mesh.uvs.as_deref().map(|uv| pick(uv, &used)),
        indices,
        material_ranges,
    };
    (simplified, used)
}

fn pick<T: Copy>(values: &[T], used: &[u32]) -> Vec<T> {
    used.iter().map(|&v| values[v as usize]).collect()
}

/// One vertex split of a [`Progressive`] mesh: the inverse of one half-edge collapse,
/// in input triangles and input vertices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VertexSplit {
    /// Triangles the split brings back, with their three input vertices.
    pub restored: Vec<(u32, [u32; 3])>,
    /// Corners the split hands back to the split-off vertex: (input triangle, corner
    /// 0..3 in it, the input vertex that corner gets).
    pub reassigned: Vec<(u32, u8, u32)>,
}

/// A progressive mesh (Hoppe 1996; the paper's reason for half-edge collapse): the
/// coarsest level plus the vertex splits that refine it, finest last. Applying the
/// first k splits to the base gives exactly the mesh the simplifier had k collapses
/// before it stopped; applying all of them gives back the input — bit for bit when the
/// input has no degenerate triangles and no duplicate vertices (both of which the
/// simplifier drops before it starts; see [`simplify`]).
///
/// Splits name input vertices and triangles: a viewer streams, with each split, the
/// attributes of the vertices it brings in (as `vertex_origin` does for the base).
#[derive(Clone, Debug, PartialEq)]
pub struct Progressive {
    /// The coarsest level, at the target (see [`progressive`] for how it compares with
    /// [`simplify`]'s).
    pub base: Simplified,
    /// The splits, in the order to apply them (the reverse of the collapses).
    pub splits: Vec<VertexSplit>,
    /// The base's triangles in input numbering.
    base_triangles: Vec<(u32, [u32; 3])>,
    /// The input, for the attributes and material ranges of the refined levels.
    input: IndexedMesh,
}

/// How the error grows as `mesh` is simplified with `options`: after each collapse of
/// one run down to the target, in order, the triangles left and the error reached so far
/// (as [`Simplified::error`] counts it, a fraction of the input's bbox diagonal), and
/// where the run stopped short, what held it back. What a caller needs to share a
/// triangle budget among objects by the error each reduction costs, and to say why a
/// budget below what the objects can reach was not met. The run takes smaller passes
/// than [`simplify`]'s, so that each entry is about the error a run to that many
/// triangles reaches (bunny, rocker-arm and spot profiled to nothing, at 50, 25 and 10 %
/// of their triangles: within 15 % of what `simplify` reports there; in `simplify`'s own
/// passes, bunny's at 50 % was 17 times it); its last entry may differ a little from
/// `simplify`'s result for the same target.
pub fn error_profile(
    mesh: &IndexedMesh,
    options: &SimplifyOptions,
) -> Result<ErrorProfile, SimplifyError> {
    let (result, log, _) = run(mesh, options, Run::Steps, &mut |_| {})?;
    // The log holds what each collapse removed; count back from the result.
    let mut after = vec![0; log.len()];
    let mut triangles = result.triangles;
    for (slot, undo) in after.iter_mut().zip(&log).rev() {
        *slot = triangles;
        triangles += undo.restored.len();
    }
    let mut worst = 0.0f32;
    let steps = (after.into_iter().zip(&log))
        .map(|(triangles, undo)| {
            worst = worst.max(undo.error.sqrt());
            (triangles, worst)
        })
        .collect();
    Ok(ErrorProfile {
        steps,
        triangles: result.triangles,
        target_reached: result.target_reached,
        refused: result.refused,
    })
}

/// What [`error_profile`] tells of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorProfile {
    /// After each collapse, in order: the triangles left and the error reached so far.
    pub steps: Vec<(usize, f32)>,
    /// Triangles where the run ended.
    pub triangles: usize,
    /// Whether the run met its target (see [`Simplified::target_reached`]).
    pub target_reached: bool,
    /// What held the run back, when nothing more could collapse (see
    /// [`Simplified::refused`]).
    pub refused: Refusals,
}

/// Simplifies `mesh` to `options`' target (endpoint placement: `options.placement` is not
/// used, since a vertex split restores vertices where they were) and records the
/// collapses as a stream of vertex splits.
///
/// A phone shows every level of the stream on its way, not only the last, so the run
/// takes [`error_profile`]'s steady passes: each level is about as good as a run of
/// [`simplify`] to it. Streamed to 10 %, bunny, rocker-arm, spot and fandisk are within
/// 0.91–1.11 of `simplify`'s Hausdorff error at 50 and 25 % (fandisk at 50 %, 1.48 of
/// 0.0004 % of the diagonal), where `simplify`'s own passes gave 1.34–2.25 (fandisk at
/// 50 %, 46): those aim at the target and only even out near it. The base pays for
/// that: 1.01–1.16 times `simplify`'s error at 10 %.
pub fn progressive(
    mesh: &IndexedMesh,
    options: &SimplifyOptions,
) -> Result<Progressive, SimplifyError> {
    let options = SimplifyOptions {
        placement: Placement::Endpoint,
        ..*options
    };
    let (base, mut log, base_triangles) = run(mesh, &options, Run::Steps, &mut |_| {})?;
    log.reverse();
    Ok(Progressive {
        base,
        splits: log
            .into_iter()
            .map(|undo| VertexSplit {
                restored: undo.restored,
                reassigned: undo.reassigned,
            })
            .collect(),
        base_triangles,
        input: mesh.clone(),
    })
}

impl Progressive {
    /// The base refined by its first `splits` vertex splits (all of them if more), as a
    /// mesh over the input vertices it uses, renumbered in input order, and those
    /// vertices (the `vertex_origin` of the level).
    pub fn refine(&self, splits: usize) -> (IndexedMesh, Vec<u32>) {
        let mut state: Vec<Option<[u32; 3]>> = vec![None; self.input.triangle_count()];
        for &(t, corners) in &self.base_triangles {
            state[t as usize] = Some(corners);
        }
        for split in self.splits.iter().take(splits) {
            for &(t, corners) in &split.restored {
                state[t as usize] = Some(corners);
            }
            for &(t, k, v) in &split.reassigned {
                if let Some(corners) = &mut state[t as usize] {
                    corners[k as usize] = v;
                }
            }
        }
        let sources: Vec<u32> = (0..state.len() as u32)
            .filter(|&t| state[t as usize].is_some())
            .collect();
        let corners: Vec<[u32; 3]> = state.iter().flatten().copied().collect();
        assemble(
            &self.input,
            sources.iter().zip(corners.iter().map(|c| c.as_slice())),
        )
    }
}

/// Simplifies `mesh` to several levels in one run, each level from the previous one (so
/// a chain costs little more than its first level, and each level's vertices are a
/// subset of the previous level's — what a progressive stream needs).
///
/// `ratios` are fractions of `mesh`'s triangles, strictly decreasing, each in (0, 1];
/// level i aims at `round(ratios[i] × triangles)`. `options.target` is ignored; the
/// other options apply to every level.
///
/// In each [`Simplified`]: `mesh` is the level, `vertex_origin` and `source_triangle`
/// name vertices and triangles of the *original* `mesh`, `error` is the sum of the
/// chain's step errors up to this level, each rescaled to the original's bbox diagonal
/// (a bound-like figure, not a measurement: use [`compare()`] against the original for
/// that), and `target_reached` / `stop` are this level's own.
pub fn lod_chain(
    mesh: &IndexedMesh,
    ratios: &[f32],
    options: &SimplifyOptions,
) -> Result<Vec<Simplified>, SimplifyError> {
    let mut previous_ratio = f32::INFINITY;
    for &r in ratios {
        check(
            "LOD ratio",
            r,
            r > 0.0 && r <= 1.0 && r < previous_ratio,
            "strictly decreasing, each in (0, 1]",
        )?;
        previous_ratio = r;
    }
    let diagonal = |m: &IndexedMesh| {
        let aabb = m.aabb();
        if m.positions.is_empty() {
            0.0
        } else {
            (aabb.max.as_dvec3() - aabb.min.as_dvec3()).length()
        }
    };
    let original_diagonal = diagonal(mesh);
    let input_triangles = mesh.triangle_count();
    let mut levels: Vec<Simplified> = Vec::with_capacity(ratios.len());
    for &r in ratios {
        let target = (f64::from(r) * input_triangles as f64).round() as usize;
        let step_options = SimplifyOptions {
            target: Target::Triangles(target),
            ..*options
        };
        let source = levels.last().map_or(mesh, |l| &l.mesh);
        let mut level = simplify(source, &step_options)?;
        let step_scale = if original_diagonal > 0.0 {
            diagonal(source) / original_diagonal
        } else {
            1.0
        };
        if let Some(parent) = levels.last() {
            for v in &mut level.vertex_origin {
                *v = parent.vertex_origin[*v as usize];
            }
            for t in &mut level.source_triangle {
                *t = parent.source_triangle[*t as usize];
            }
            level.error = parent.error + (f64::from(level.error) * step_scale) as f32;
        }
        levels.push(level);
    }
    Ok(levels)
}
