//! meshwalk's spatial core as the web viewer sees it: a thin wasm-bindgen surface, no
//! algorithm of its own (culling, LOD, collision, walking and picking are
//! `meshwalk-spatial`'s).
//!
//! One [`Core`] holds the scene's octree, its walking collision index and its pick index
//! (loaded from the package's blobs `octree.bin`, `collision.bin` and `pick.bin`) and
//! the per-object data LOD needs. The walker ([`Core::step`], [`Core::is_blocked`],
//! [`Core::first_hit`]) uses the collision index only; picking ([`Core::pick`],
//! [`Core::pick_near`]) uses the pick index only, or the collision index when no pick
//! index was loaded (a package from before `pick.bin`). Per-frame results are written into buffers
//! that live in the module's linear memory and never reallocate after loading, so the
//! viewer reads them through typed-array views without a copy or a JS allocation:
//!
//! - [`Core::input_ptr`]: 16 `f32` the viewer writes the view-projection matrix into
//!   (column-major, three.js's `Matrix4.elements`) before [`Core::cull`];
//! - [`Core::visible_ptr`] / [`Core::visible_len`]: the ids of the visible objects;
//! - [`Core::levels_ptr`] / [`Core::levels_loose_ptr`]: per visible object, the level
//!   chosen at the screen-space tolerance and at the tolerance widened by the hysteresis
//!   band (the viewer keeps its current level when it lies between the two);
//! - [`Core::out_ptr`]: [`OUT_LEN`] `f32` holding the last step's or query's answer.
//!
//! A view over `memory.buffer` is invalidated when the memory grows; the viewer
//! re-creates its views when `memory.buffer` changes (only loading allocates).
//!
//! ```
//! use meshwalk_spatial::{LinearOctree, Octree, OctreeOptions};
//! use meshwalk_geom::{look_at_rh, perspective_rh_gl, Aabb, Vec3};
//! use meshwalk_wasm::Core;
//!
//! let boxes: Vec<Aabb> = (0..4)
//!     .map(|i| Aabb::new(Vec3::new(i as f32 * 10.0, 0.0, -1.0), Vec3::new(i as f32 * 10.0 + 1.0, 1.0, 0.0)))
//!     .collect();
//! let octree = LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default()).unwrap());
//! let mut core = Core::new();
//! core.try_load_octree(&octree.to_bytes()).unwrap();
//! // Looking down +x from x = -5: all four boxes are in front.
//! let vp = perspective_rh_gl(1.0, 1.0, 0.1, 100.0)
//!     * look_at_rh(Vec3::new(-5.0, 0.5, -0.5), Vec3::new(0.0, 0.5, -0.5), Vec3::Y);
//! core.input_mut().copy_from_slice(&vp.to_cols_array());
//! assert_eq!(core.cull(true, false), 4);
//! ```

mod replay;

use meshwalk_geom::{Aabb, DepthRange, Frustum, Mat4, Ray, Segment, Vec3};
use meshwalk_spatial::lod::{select_level, LodCamera};
use meshwalk_spatial::{CollisionIndex, Hit, LinearOctree, Walker, WalkerOptions};
use wasm_bindgen::prelude::*;

/// Length of the output scratch buffer, in `f32`.
///
/// After [`Core::step`]: `[x, y, z]` of the new eye. After a query that hits
/// ([`Core::pick`], [`Core::pick_near`], [`Core::first_hit`]): `[x, y, z, distance, nx,
/// ny, nz, object, triangle]` (object and triangle as exact small integers in `f32`
/// only up to 2^24; the query's return value carries the object exactly).
pub const OUT_LEN: usize = 12;

/// Length of the input scratch buffer, in `f32` (one 4×4 matrix).
pub const INPUT_LEN: usize = 16;

/// Blob kinds of [`Core::stage`] and [`Core::load_staged`]: 0 the octree, 1 the
/// collision index, 2 the pick index.
pub const BLOB_KINDS: usize = 3;

/// The LOD camera of the next [`Core::cull`]: eye, viewport and tolerance.
#[derive(Clone, Copy, Debug)]
struct LodSettings {
    camera: LodCamera,
    /// The widened tolerance is `max_error_px · (1 + hysteresis)`.
    hysteresis: f32,
}

/// The viewer's handle on the spatial core. See the crate documentation.
#[wasm_bindgen]
pub struct Core {
    octree: Option<LinearOctree>,
    collision: Option<CollisionIndex>,
    /// The index picking uses (coarsest levels of every object).
    pick: Option<CollisionIndex>,
    walker: Walker,
    object_count: usize,
    /// Per object id, its world box (from the manifest).
    boxes: Vec<Aabb>,
    /// Object `i`'s level errors (finest first) are
    /// `level_errors[level_starts[i] .. level_starts[i + 1]]`.
    level_starts: Vec<u32>,
    level_errors: Vec<f32>,
    lod: LodSettings,
    input: Vec<f32>,
    out: Vec<f32>,
    visible: Vec<u32>,
    levels: Vec<u8>,
    levels_loose: Vec<u8>,
    /// Per blob kind, a blob being downloaded straight into linear memory (see
    /// [`Core::stage`]); one per kind, so that the blobs download side by side.
    staging: [Vec<u8>; BLOB_KINDS],
}

impl Default for Core {
    fn default() -> Self {
        Core::new()
    }
}

/// Native-callable surface (tests, docs) with typed errors; the `#[wasm_bindgen]`
/// methods below wrap it and turn errors into `JsError`.
impl Core {
    /// Loads the octree blob (`LinearOctree::to_bytes`). Sizes every per-frame buffer
    /// for all objects at once, so culling never reallocates.
    pub fn try_load_octree(&mut self, bytes: &[u8]) -> Result<(), String> {
        let octree = LinearOctree::from_bytes(bytes).map_err(|e| e.to_string())?;
        let max_id = octree
            .item_ids()
            .iter()
            .copied()
            .max()
            .map_or(0, |m| m as usize + 1);
        self.object_count = self.object_count.max(max_id);
        self.octree = Some(octree);
        self.reserve();
        Ok(())
    }

    /// Loads the collision index blob (`CollisionIndex::to_bytes`): what the walker
    /// moves through.
    pub fn try_load_collision(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.collision = Some(CollisionIndex::from_bytes(bytes).map_err(|e| e.to_string())?);
        Ok(())
    }

    /// Loads the pick index blob (`CollisionIndex::to_bytes` of the coarsest levels):
    /// what picking looks in.
    pub fn try_load_pick(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.pick = Some(CollisionIndex::from_bytes(bytes).map_err(|e| e.to_string())?);
        Ok(())
    }

    /// The index picking uses: the pick index, else the collision index.
    fn pick_index(&self) -> Option<&CollisionIndex> {
        self.pick.as_ref().or(self.collision.as_ref())
    }

    /// Per object id `i`: its box `boxes[6i .. 6i + 6]` (min xyz, max xyz) and its level
    /// errors in metres, finest first, `level_counts[i]` of them in turn in
    /// `level_errors`.
    pub fn try_set_objects(
        &mut self,
        boxes: &[f32],
        level_counts: &[u32],
        level_errors: &[f32],
    ) -> Result<(), String> {
        if boxes.len() % 6 != 0 || boxes.len() / 6 != level_counts.len() {
            return Err(format!(
                "{} box floats for {} objects (6 per object expected)",
                boxes.len(),
                level_counts.len()
            ));
        }
        let total: u64 = level_counts.iter().map(|&c| u64::from(c)).sum();
        if total != level_errors.len() as u64 {
            return Err(format!(
                "level counts add up to {total}, {} level errors given",
                level_errors.len()
            ));
        }
        if level_errors.iter().any(|e| !e.is_finite()) {
            return Err("a level error is not finite".into());
        }
        self.boxes = boxes
            .chunks_exact(6)
            .map(|b| Aabb::new(Vec3::new(b[0], b[1], b[2]), Vec3::new(b[3], b[4], b[5])))
            .collect();
        self.level_starts.clear();
        self.level_starts.push(0);
        let mut at = 0u32;
        for &c in level_counts {
            at += c;
            self.level_starts.push(at);
        }
        self.level_errors = level_errors.to_vec();
        self.object_count = self.object_count.max(level_counts.len());
        self.reserve();
        Ok(())
    }

    /// Native form of [`Core::load_staged`].
    pub fn try_load_staged(&mut self, kind: u32) -> Result<(), String> {
        let slot = self
            .staging
            .get_mut(kind as usize)
            .ok_or_else(|| format!("unknown blob kind {kind}"))?;
        let bytes = std::mem::take(slot);
        match kind {
            0 => self.try_load_octree(&bytes),
            1 => self.try_load_collision(&bytes),
            _ => self.try_load_pick(&bytes),
        }
    }

    /// The staging buffer of blob `kind` (what the viewer writes through its view);
    /// empty for an unknown kind.
    pub fn staging_mut(&mut self, kind: u32) -> &mut [u8] {
        match self.staging.get_mut(kind as usize) {
            Some(slot) => slot,
            None => &mut [],
        }
    }

    /// Sets the walker's body; lengths in metres.
    pub fn try_set_walker(
        &mut self,
        eye_height_m: f32,
        radius_m: f32,
        step_height_m: f32,
        max_drop_m: f32,
    ) -> Result<(), String> {
        self.walker = Walker::new(WalkerOptions {
            eye_height_m,
            radius_m,
            step_height_m,
            max_drop_m,
            ..WalkerOptions::default()
        })
        .map_err(|e| e.to_string())?;
        Ok(())
    }

    /// The input scratch buffer (the view-projection matrix of the next cull).
    pub fn input_mut(&mut self) -> &mut [f32] {
        &mut self.input
    }

    /// The output scratch buffer.
    #[must_use]
    pub fn out(&self) -> &[f32] {
        &self.out
    }

    /// The ids written by the last cull.
    #[must_use]
    pub fn visible(&self) -> &[u32] {
        &self.visible
    }

    /// The levels written by the last cull (at the tolerance, and widened).
    #[must_use]
    pub fn levels(&self) -> (&[u8], &[u8]) {
        (&self.levels, &self.levels_loose)
    }

    fn reserve(&mut self) {
        let n = self.object_count;
        for v in [&mut self.levels, &mut self.levels_loose] {
            v.reserve(n.saturating_sub(v.len()));
        }
        self.visible.reserve(n.saturating_sub(self.visible.len()));
    }

    fn errors_of(&self, id: u32) -> &[f32] {
        let i = id as usize;
        match (self.level_starts.get(i), self.level_starts.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.level_errors[a as usize..b as usize],
            _ => &[],
        }
    }

    fn write_hit(&mut self, hit: &Hit) -> i32 {
        let o = &mut self.out;
        o[0..3].copy_from_slice(&hit.point.to_array());
        o[3] = hit.distance;
        o[4..7].copy_from_slice(&hit.normal.to_array());
        o[7] = hit.object as f32;
        o[8] = hit.triangle as f32;
        i32::try_from(hit.object).unwrap_or(i32::MAX)
    }
}

#[wasm_bindgen]
impl Core {
    /// An empty core: nothing visible, nothing to collide with, the default walker.
    #[wasm_bindgen(constructor)]
    #[must_use]
    pub fn new() -> Core {
        Core {
            octree: None,
            collision: None,
            pick: None,
            walker: Walker::new(WalkerOptions::default()).expect("default walker options"),
            object_count: 0,
            boxes: Vec::new(),
            level_starts: vec![0],
            level_errors: Vec::new(),
            lod: LodSettings {
                camera: LodCamera {
                    eye: Vec3::ZERO,
                    viewport_height_px: 800.0,
                    fov_y_rad: 1.0,
                    max_error_px: 1.0,
                },
                hysteresis: 0.25,
            },
            input: vec![0.0; INPUT_LEN],
            out: vec![0.0; OUT_LEN],
            visible: Vec::new(),
            levels: Vec::new(),
            levels_loose: Vec::new(),
            staging: Default::default(),
        }
    }

    /// Makes a zeroed `len`-byte staging buffer for blob `kind` (see [`BLOB_KINDS`]) and
    /// returns its byte address (0 for an unknown kind): the viewer downloads a blob
    /// into it through a view, then calls [`Core::load_staged`], so the blob is never
    /// copied through JS (a large collision index would otherwise be held twice more in
    /// the JS heap while it is handed over). Each kind has its own buffer, so blobs of
    /// different kinds can download at the same time.
    pub fn stage(&mut self, kind: u32, len: usize) -> usize {
        match self.staging.get_mut(kind as usize) {
            Some(slot) => {
                *slot = Vec::new();
                *slot = vec![0; len];
                slot.as_ptr() as usize
            }
            None => 0,
        }
    }

    /// Loads the staged blob of `kind` as the octree (0), the collision index (1) or the
    /// pick index (2), then frees its staging buffer.
    #[wasm_bindgen(js_name = loadStaged)]
    pub fn load_staged(&mut self, kind: u32) -> Result<(), JsError> {
        self.try_load_staged(kind).map_err(|e| JsError::new(&e))
    }

    /// Loads the octree blob.
    #[wasm_bindgen(js_name = loadOctree)]
    pub fn load_octree(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.try_load_octree(bytes).map_err(|e| JsError::new(&e))
    }

    /// Loads the collision index blob.
    #[wasm_bindgen(js_name = loadCollision)]
    pub fn load_collision(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.try_load_collision(bytes).map_err(|e| JsError::new(&e))
    }

    /// Loads the pick index blob.
    #[wasm_bindgen(js_name = loadPick)]
    pub fn load_pick(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.try_load_pick(bytes).map_err(|e| JsError::new(&e))
    }

    /// Sets every object's box and level errors (see `try_set_objects`).
    #[wasm_bindgen(js_name = setObjects)]
    pub fn set_objects(
        &mut self,
        boxes: &[f32],
        level_counts: &[u32],
        level_errors: &[f32],
    ) -> Result<(), JsError> {
        self.try_set_objects(boxes, level_counts, level_errors)
            .map_err(|e| JsError::new(&e))
    }

    /// Sets the walker's body (metres).
    #[wasm_bindgen(js_name = setWalker)]
    pub fn set_walker(
        &mut self,
        eye_height_m: f32,
        radius_m: f32,
        step_height_m: f32,
        max_drop_m: f32,
    ) -> Result<(), JsError> {
        self.try_set_walker(eye_height_m, radius_m, step_height_m, max_drop_m)
            .map_err(|e| JsError::new(&e))
    }

    /// Sets the LOD camera of the next culls: the eye, the viewport height in device
    /// pixels, the vertical field of view (radians), the tolerated screen-space error
    /// (pixels) and the hysteresis band (a fraction: 0.25 widens the tolerance by 25 %).
    #[wasm_bindgen(js_name = setLodCamera)]
    #[allow(clippy::too_many_arguments)]
    pub fn set_lod_camera(
        &mut self,
        eye_x: f32,
        eye_y: f32,
        eye_z: f32,
        viewport_height_px: f32,
        fov_y_rad: f32,
        max_error_px: f32,
        hysteresis: f32,
    ) {
        self.lod = LodSettings {
            camera: LodCamera {
                eye: Vec3::new(eye_x, eye_y, eye_z),
                viewport_height_px: viewport_height_px.max(1.0),
                fov_y_rad: fov_y_rad.clamp(1e-3, 3.1),
                max_error_px: max_error_px.max(0.0),
            },
            hysteresis: hysteresis.max(0.0),
        };
    }

    /// Number of objects (the largest id plus one).
    #[wasm_bindgen(getter, js_name = objectCount)]
    #[must_use]
    pub fn object_count(&self) -> u32 {
        self.object_count as u32
    }

    /// Whether a collision index is loaded.
    #[wasm_bindgen(getter, js_name = hasCollision)]
    #[must_use]
    pub fn has_collision(&self) -> bool {
        self.collision.is_some()
    }

    /// Whether a pick index is loaded.
    #[wasm_bindgen(getter, js_name = hasPick)]
    #[must_use]
    pub fn has_pick(&self) -> bool {
        self.pick.is_some()
    }

    /// Culls against the view-projection matrix in the input buffer (OpenGL depth
    /// range) and chooses levels for what is visible. `culling = false` makes every
    /// object visible; `lod = false` gives every object level 0 (the finest). Returns
    /// how many objects are visible; their ids and levels are in the output views.
    /// Allocation-free.
    pub fn cull(&mut self, culling: bool, lod: bool) -> u32 {
        let n = self.object_count;
        if culling {
            let vp = Mat4::from_cols_slice(&self.input);
            match (
                &self.octree,
                Frustum::from_view_projection(vp, DepthRange::NegativeOneToOne),
            ) {
                (Some(tree), Some(frustum)) => tree.cull(&frustum, &mut self.visible),
                _ => self.visible.clear(),
            }
        } else {
            self.visible.clear();
            self.visible.extend(0..n as u32);
        }
        self.levels.clear();
        self.levels_loose.clear();
        let camera = self.lod.camera;
        let loose = LodCamera {
            max_error_px: camera.max_error_px * (1.0 + self.lod.hysteresis),
            ..camera
        };
        for k in 0..self.visible.len() {
            let id = self.visible[k];
            let (fine, wide) = match (lod, self.boxes.get(id as usize)) {
                (true, Some(aabb)) => {
                    let errors = self.errors_of(id);
                    (
                        select_level(errors, aabb, &camera),
                        select_level(errors, aabb, &loose),
                    )
                }
                _ => (0, 0),
            };
            self.levels.push(fine.min(255) as u8);
            self.levels_loose.push(wide.min(255) as u8);
        }
        self.visible.len() as u32
    }

    /// Moves the eye at `(x, y, z)` by the horizontal motion `(dx, dz)` through the
    /// collision index (sliding, stairs, gravity); the new eye is in `out[0..3]`.
    /// Returns false (and leaves the eye where it was) without a collision index.
    pub fn step(&mut self, x: f32, y: f32, z: f32, dx: f32, dz: f32) -> bool {
        let eye = Vec3::new(x, y, z);
        let Some(index) = &self.collision else {
            self.out[0..3].copy_from_slice(&eye.to_array());
            return false;
        };
        let next = self.walker.step(index, eye, Vec3::new(dx, 0.0, dz));
        self.out[0..3].copy_from_slice(&next.to_array());
        true
    }

    /// True when the straight motion from `a` to `b` meets a triangle.
    #[wasm_bindgen(js_name = isBlocked)]
    #[allow(clippy::too_many_arguments)]
    #[must_use]
    pub fn is_blocked(&self, ax: f32, ay: f32, az: f32, bx: f32, by: f32, bz: f32) -> bool {
        self.collision
            .as_ref()
            .is_some_and(|c| c.is_blocked(Vec3::new(ax, ay, az), Vec3::new(bx, by, bz)))
    }

    /// The first triangle on the segment from `a` to `b`: its object id (−1 for none);
    /// the hit is in the output buffer.
    #[wasm_bindgen(js_name = firstHit)]
    #[allow(clippy::too_many_arguments)]
    pub fn first_hit(&mut self, ax: f32, ay: f32, az: f32, bx: f32, by: f32, bz: f32) -> i32 {
        let segment = Segment::new(Vec3::new(ax, ay, az), Vec3::new(bx, by, bz));
        match self
            .collision
            .as_ref()
            .and_then(|c| c.segment_first_hit(&segment))
        {
            Some(hit) => self.write_hit(&hit),
            None => -1,
        }
    }

    /// The object the ray from `o` along `d` meets first within `max_distance`, in the
    /// pick index (else the collision index): its id (−1 for none); the hit is in the
    /// output buffer.
    #[allow(clippy::too_many_arguments)]
    pub fn pick(
        &mut self,
        ox: f32,
        oy: f32,
        oz: f32,
        dx: f32,
        dy: f32,
        dz: f32,
        max_distance: f32,
    ) -> i32 {
        let Some(ray) = Ray::new(Vec3::new(ox, oy, oz), Vec3::new(dx, dy, dz)) else {
            return -1;
        };
        match self.pick_index().and_then(|c| c.pick(&ray, max_distance)) {
            Some(hit) => self.write_hit(&hit),
            None => -1,
        }
    }

    /// [`Core::pick`], or when the ray hits nothing, the object nearest to it within
    /// the cone of half-angle `angular_radius_rad` (a fingertip covers many pixels).
    #[wasm_bindgen(js_name = pickNear)]
    #[allow(clippy::too_many_arguments)]
    pub fn pick_near(
        &mut self,
        ox: f32,
        oy: f32,
        oz: f32,
        dx: f32,
        dy: f32,
        dz: f32,
        angular_radius_rad: f32,
        max_distance: f32,
    ) -> i32 {
        let Some(ray) = Ray::new(Vec3::new(ox, oy, oz), Vec3::new(dx, dy, dz)) else {
            return -1;
        };
        match self
            .pick_index()
            .and_then(|c| c.pick_near(&ray, angular_radius_rad, max_distance))
        {
            Some(hit) => self.write_hit(&hit),
            None => -1,
        }
    }

    /// The collision index's bounds `[min xyz, max xyz]` in the output buffer; false
    /// without an index.
    #[wasm_bindgen(js_name = collisionBounds)]
    pub fn collision_bounds(&mut self) -> bool {
        let Some(c) = &self.collision else {
            return false;
        };
        let b = c.bounds();
        self.out[0..3].copy_from_slice(&b.min.to_array());
        self.out[3..6].copy_from_slice(&b.max.to_array());
        true
    }

    /// Byte address of the input buffer ([`INPUT_LEN`] `f32`) in linear memory.
    #[wasm_bindgen(js_name = inputPtr)]
    #[must_use]
    pub fn input_ptr(&self) -> usize {
        self.input.as_ptr() as usize
    }

    /// Byte address of the output buffer ([`OUT_LEN`] `f32`) in linear memory.
    #[wasm_bindgen(js_name = outPtr)]
    #[must_use]
    pub fn out_ptr(&self) -> usize {
        self.out.as_ptr() as usize
    }

    /// Byte address of the visible ids (`u32`); stable between loads.
    #[wasm_bindgen(js_name = visiblePtr)]
    #[must_use]
    pub fn visible_ptr(&self) -> usize {
        self.visible.as_ptr() as usize
    }

    /// How many ids the last cull wrote.
    #[wasm_bindgen(js_name = visibleLen)]
    #[must_use]
    pub fn visible_len(&self) -> u32 {
        self.visible.len() as u32
    }

    /// Byte address of the levels at the tolerance (`u8`, one per visible id).
    #[wasm_bindgen(js_name = levelsPtr)]
    #[must_use]
    pub fn levels_ptr(&self) -> usize {
        self.levels.as_ptr() as usize
    }

    /// Byte address of the levels at the widened tolerance (`u8`, one per visible id).
    #[wasm_bindgen(js_name = levelsLoosePtr)]
    #[must_use]
    pub fn levels_loose_ptr(&self) -> usize {
        self.levels_loose.as_ptr() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshwalk_geom::{look_at_rh, perspective_rh_gl};
    use meshwalk_spatial::{CollisionOptions, MeshInput, Octree, OctreeOptions};

    /// A row of unit boxes along +x, 10 m apart: ids 0..n.
    fn row(n: usize) -> Vec<Aabb> {
        (0..n)
            .map(|i| {
                let x = i as f32 * 10.0;
                Aabb::new(Vec3::new(x, 0.0, -1.0), Vec3::new(x + 1.0, 1.0, 0.0))
            })
            .collect()
    }

    fn core_with(boxes: &[Aabb]) -> Core {
        let tree = Octree::build(boxes, OctreeOptions::default()).unwrap();
        let mut core = Core::new();
        core.try_load_octree(&LinearOctree::from_octree(&tree).to_bytes())
            .unwrap();
        let flat: Vec<f32> = boxes
            .iter()
            .flat_map(|b| b.min.to_array().into_iter().chain(b.max.to_array()))
            .collect();
        let counts = vec![3u32; boxes.len()];
        let errors: Vec<f32> = boxes.iter().flat_map(|_| [0.0, 0.01, 0.1]).collect();
        core.try_set_objects(&flat, &counts, &errors).unwrap();
        core
    }

    fn look(core: &mut Core, eye: Vec3, target: Vec3) {
        let vp = perspective_rh_gl(1.0, 1.0, 0.1, 1000.0) * look_at_rh(eye, target, Vec3::Y);
        core.input_mut().copy_from_slice(&vp.to_cols_array());
        core.set_lod_camera(eye.x, eye.y, eye.z, 1000.0, 1.0, 1.0, 0.25);
    }

    #[test]
    fn culls_what_is_behind_the_eye_and_toggles_off() {
        let boxes = row(10);
        let mut core = core_with(&boxes);
        // Standing at x = 45 looking towards +x: boxes 5..9 ahead, 0..4 behind.
        look(
            &mut core,
            Vec3::new(45.0, 0.5, -0.5),
            Vec3::new(100.0, 0.5, -0.5),
        );
        let n = core.cull(true, true);
        let mut seen = core.visible().to_vec();
        seen.sort_unstable();
        assert_eq!(seen, vec![5, 6, 7, 8, 9]);
        assert_eq!(n, 5);
        assert_eq!(core.cull(false, true), 10, "culling off: every object");
        assert_eq!(core.visible(), &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
    }

    #[test]
    fn levels_get_coarser_with_distance_and_loose_is_never_finer() {
        let boxes = row(10);
        let mut core = core_with(&boxes);
        look(
            &mut core,
            Vec3::new(-5.0, 0.5, -0.5),
            Vec3::new(100.0, 0.5, -0.5),
        );
        core.cull(true, true);
        let by_id = |core: &Core| {
            let mut v: Vec<(u32, u8, u8)> = core
                .visible()
                .iter()
                .zip(core.levels().0.iter().zip(core.levels().1))
                .map(|(&id, (&a, &b))| (id, a, b))
                .collect();
            v.sort_unstable();
            v
        };
        let levels = by_id(&core);
        assert_eq!(levels.len(), 10);
        for w in levels.windows(2) {
            assert!(w[0].1 <= w[1].1, "coarser with distance: {levels:?}");
        }
        for &(_, fine, loose) in &levels {
            assert!(loose >= fine);
        }
        assert_eq!(levels[0].1, 0, "5 m away at 1 px: the finest");
        assert_eq!(levels[9].1, 2, "95 m away: the coarsest");
        core.cull(true, false);
        assert!(by_id(&core).iter().all(|&(_, a, b)| a == 0 && b == 0));
    }

    #[test]
    fn culling_does_not_reallocate() {
        let boxes = row(50);
        let mut core = core_with(&boxes);
        let ptrs = (
            core.visible_ptr(),
            core.levels_ptr(),
            core.levels_loose_ptr(),
        );
        for i in 0..100 {
            let a = i as f32 * 0.1;
            look(
                &mut core,
                Vec3::new(250.0, 0.5, -0.5),
                Vec3::new(250.0 + a.cos(), 0.5, a.sin()),
            );
            core.cull(i % 2 == 0, true);
        }
        assert_eq!(
            ptrs,
            (
                core.visible_ptr(),
                core.levels_ptr(),
                core.levels_loose_ptr()
            )
        );
    }

    #[test]
    fn bad_object_tables_are_refused() {
        let mut core = Core::new();
        assert!(core.try_set_objects(&[0.0; 5], &[], &[]).is_err());
        assert!(core.try_set_objects(&[0.0; 6], &[2], &[0.0]).is_err());
        assert!(core.try_set_objects(&[0.0; 6], &[1], &[f32::NAN]).is_err());
        assert!(core.try_load_octree(b"nope").is_err());
        assert!(core.try_load_collision(b"MWCI").is_err());
        assert!(core.try_set_walker(-1.0, 0.25, 0.35, 50.0).is_err());
    }

    /// A floor 20 × 20 m at y = 0 and a wall across x = 5.
    fn room() -> Core {
        let floor_p = [
            Vec3::new(-10.0, 0.0, -10.0),
            Vec3::new(10.0, 0.0, -10.0),
            Vec3::new(10.0, 0.0, 10.0),
            Vec3::new(-10.0, 0.0, 10.0),
        ];
        let wall_p = [
            Vec3::new(5.0, 0.0, -10.0),
            Vec3::new(5.0, 0.0, 10.0),
            Vec3::new(5.0, 4.0, 10.0),
            Vec3::new(5.0, 4.0, -10.0),
        ];
        let quad = [0u32, 1, 2, 0, 2, 3];
        let index = CollisionIndex::build(
            &[
                MeshInput {
                    positions: &floor_p,
                    indices: &quad,
                },
                MeshInput {
                    positions: &wall_p,
                    indices: &quad,
                },
            ],
            &CollisionOptions::default(),
        )
        .unwrap();
        let mut core = Core::new();
        core.try_load_collision(&index.to_bytes()).unwrap();
        core
    }

    #[test]
    fn staged_blobs_load_and_free_the_staging_buffer() {
        let boxes = row(3);
        let tree =
            LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default()).unwrap());
        let bytes = tree.to_bytes();
        let mut core = Core::new();
        core.stage(0, bytes.len());
        core.stage(1, 4);
        core.staging_mut(0).copy_from_slice(&bytes);
        core.try_load_staged(0).unwrap();
        assert_eq!(core.object_count(), 3);
        assert!(core.staging_mut(0).is_empty());
        assert_eq!(core.staging_mut(1).len(), 4, "each kind has its own buffer");
        assert!(
            core.try_load_staged(1).is_err(),
            "four zero bytes are no collision index"
        );
        core.stage(2, 4);
        assert!(core.try_load_staged(2).is_err(), "nor a pick index");
        assert!(!core.has_pick());
        assert_eq!(core.stage(7, 4), 0);
        assert!(core.try_load_staged(7).is_err());
    }

    #[test]
    fn walking_at_a_wall_stops_in_front_of_it() {
        let mut core = room();
        let mut eye = [0.0f32, 1.7, 0.0];
        for _ in 0..200 {
            assert!(core.step(eye[0], eye[1], eye[2], 0.5, 0.0));
            eye.copy_from_slice(&core.out()[0..3]);
        }
        assert!(
            eye[0] < 5.0 - 0.2 && eye[0] > 4.0,
            "in front of the wall: {eye:?}"
        );
        assert!((eye[1] - 1.7).abs() < 1e-3, "on the floor: {eye:?}");
        assert!(core.is_blocked(0.0, 1.0, 0.0, 6.0, 1.0, 0.0));
        assert!(!core.is_blocked(0.0, 1.0, 0.0, 4.0, 1.0, 0.0));
    }

    #[test]
    fn pick_names_the_wall_and_first_hit_finds_the_floor() {
        let mut core = room();
        assert_eq!(core.pick(0.0, 1.7, 0.0, 1.0, 0.0, 0.0, 100.0), 1);
        assert!((core.out()[0] - 5.0).abs() < 1e-4);
        assert!((core.out()[3] - 5.0).abs() < 1e-4);
        assert_eq!(
            core.pick(0.0, 1.7, 0.0, -1.0, 0.0, 0.0, 100.0),
            -1,
            "nothing behind"
        );
        assert_eq!(core.pick_near(0.0, 1.7, 0.0, 1.0, 0.1, 0.0, 0.2, 100.0), 1);
        assert_eq!(core.first_hit(0.0, 10.0, 0.0, 0.0, -10.0, 0.0), 0);
        assert!(core.out()[1].abs() < 1e-4);
        assert!(core.collision_bounds());
        assert!(core.out()[3] >= 10.0);
    }

    /// A pick index holding only a roof (object 2) over the room, at y = 3.
    fn roof_pick() -> Vec<u8> {
        let roof = [
            Vec3::new(-10.0, 3.0, -10.0),
            Vec3::new(10.0, 3.0, -10.0),
            Vec3::new(10.0, 3.0, 10.0),
            Vec3::new(-10.0, 3.0, 10.0),
        ];
        let none: [Vec3; 0] = [];
        let empty = MeshInput {
            positions: &none,
            indices: &[],
        };
        CollisionIndex::build(
            &[
                empty,
                empty,
                MeshInput {
                    positions: &roof,
                    indices: &[0, 1, 2, 0, 2, 3],
                },
            ],
            &CollisionOptions {
                eye_height_m: 4.0,
                obstacle_height_m: 4.0,
                cell_size_m: None,
            },
        )
        .unwrap()
        .to_bytes()
    }

    #[test]
    fn picking_uses_the_pick_index_and_walking_the_collision_index() {
        let mut core = room();
        let bytes = roof_pick();
        core.stage(2, bytes.len());
        core.staging_mut(2).copy_from_slice(&bytes);
        core.try_load_staged(2).unwrap();
        assert!(core.has_pick() && core.has_collision());
        // Looking up from the eye: the roof (only in the pick index) is picked...
        assert_eq!(core.pick(0.0, 1.7, 0.0, 0.0, 1.0, 0.0, 100.0), 2);
        assert!((core.out()[1] - 3.0).abs() < 1e-4);
        assert_eq!(core.pick_near(0.0, 1.7, 0.0, 0.0, 1.0, 0.0, 0.1, 100.0), 2);
        // ... the wall (only in the collision index) is not...
        assert_eq!(core.pick(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 100.0), -1);
        // ... and the walker still meets the wall and stands on the floor.
        assert!(core.is_blocked(0.0, 1.0, 0.0, 6.0, 1.0, 0.0));
        assert!(
            !core.is_blocked(0.0, 1.7, 0.0, 0.0, 3.5, 0.0),
            "no roof to walk into"
        );
        assert_eq!(core.first_hit(0.0, 10.0, 0.0, 0.0, -10.0, 0.0), 0);
        assert!(core.step(0.0, 1.7, 0.0, 0.5, 0.0));
        assert!((core.out()[1] - 1.7).abs() < 1e-3);
    }

    #[test]
    fn without_an_index_nothing_moves_or_hits() {
        let mut core = Core::new();
        assert!(!core.step(1.0, 2.0, 3.0, 1.0, 1.0));
        assert_eq!(&core.out()[0..3], &[1.0, 2.0, 3.0]);
        assert_eq!(core.pick(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 10.0), -1);
        assert!(!core.is_blocked(0.0, 0.0, 0.0, 1.0, 0.0, 0.0));
        assert_eq!(core.cull(true, true), 0);
    }
}
