// The only importer of the WebAssembly core (DESIGN.md: src/engine). Wraps
// meshwalk-wasm's `Core` with typed-array views over its linear memory, so that per
// frame nothing is copied and no JS object is allocated: the matrix is written into the
// core's input buffer, and the visible ids and levels are read in place.

import init, { Core } from './pkg/meshwalk_wasm.js';
import type { HitOut, SegmentQuery } from '../geo/ground';

const OUT_LEN = 12;
const INPUT_LEN = 16;

/** Blob kinds of `fetchBlob`: 0 octree, 1 collision index (walking), 2 pick index. */
export type BlobKind = 0 | 1 | 2;

export interface CullResult {
  /** How many entries of `ids`, `tight` and `loose` are valid. */
  count: number;
  ids: Uint32Array;
  tight: Uint8Array;
  loose: Uint8Array;
}

export class SpatialCore implements SegmentQuery {
  private readonly core: Core;
  private readonly memory: WebAssembly.Memory;
  private buffer: ArrayBuffer | null = null;
  private input = new Float32Array(0);
  private out = new Float32Array(0);
  private readonly result: CullResult = {
    count: 0,
    ids: new Uint32Array(0),
    tight: new Uint8Array(0),
    loose: new Uint8Array(0),
  };

  private constructor(memory: WebAssembly.Memory) {
    this.memory = memory;
    this.core = new Core();
  }

  /** Instantiates the module (fetched beside the viewer's JS) and an empty core. */
  static async create(wasm?: URL | string | BufferSource): Promise<SpatialCore> {
    const exports = await init(wasm === undefined ? undefined : { module_or_path: wasm });
    return new SpatialCore(exports.memory);
  }

  loadOctree(bytes: Uint8Array): void {
    this.core.loadOctree(bytes);
    this.buffer = null;
  }

  loadCollision(bytes: Uint8Array): void {
    this.core.loadCollision(bytes);
    this.buffer = null;
  }

  loadPick(bytes: Uint8Array): void {
    this.core.loadPick(bytes);
    this.buffer = null;
  }

  /**
   * Downloads a blob straight into the core's memory and loads it (kind 0: octree,
   * 1: collision index, 2: pick index). `bytes` is the manifest's size; the body must
   * match it. Each kind has its own staging buffer, so different kinds may download at
   * the same time (not two of one kind).
   */
  async fetchBlob(url: string, kind: BlobKind, bytes: number, onBytes: (n: number) => void): Promise<void> {
    const res = await fetch(url);
    if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
    const ptr = this.core.stage(kind, bytes);
    let at = 0;
    const put = (chunk: Uint8Array): void => {
      if (at + chunk.byteLength > bytes) throw new Error(`${url}: longer than the manifest's ${bytes} bytes`);
      // A fresh view per chunk: nothing else allocates meanwhile, but a view is cheap.
      new Uint8Array(this.memory.buffer, ptr + at, chunk.byteLength).set(chunk);
      at += chunk.byteLength;
      onBytes(chunk.byteLength);
    };
    if (res.body) {
      const reader = res.body.getReader();
      for (;;) {
        const { done, value } = await reader.read();
        if (done) break;
        put(value);
      }
    } else {
      put(new Uint8Array(await res.arrayBuffer()));
    }
    if (at !== bytes) throw new Error(`${url}: ${at} bytes, the manifest says ${bytes}`);
    this.core.loadStaged(kind);
    this.buffer = null;
  }

  setObjects(boxes: Float32Array, levelCounts: Uint32Array, levelErrors: Float32Array): void {
    this.core.setObjects(boxes, levelCounts, levelErrors);
    this.buffer = null;
  }

  setWalker(eyeHeightM: number, radiusM: number, stepHeightM: number, maxDropM: number): void {
    this.core.setWalker(eyeHeightM, radiusM, stepHeightM, maxDropM);
  }

  get objectCount(): number {
    return this.core.objectCount;
  }

  get hasCollision(): boolean {
    return this.core.hasCollision;
  }

  /** Whether the pick index is in (without it, picking looks in the collision index). */
  get hasPick(): boolean {
    return this.core.hasPick;
  }

  /** Views are re-created only after a load or when the memory grew. */
  private views(): void {
    if (this.buffer === this.memory.buffer) return;
    const buf = this.memory.buffer;
    this.buffer = buf as ArrayBuffer;
    const n = this.core.objectCount;
    this.input = new Float32Array(buf, this.core.inputPtr(), INPUT_LEN);
    this.out = new Float32Array(buf, this.core.outPtr(), OUT_LEN);
    this.result.ids = new Uint32Array(buf, this.core.visiblePtr(), n);
    this.result.tight = new Uint8Array(buf, this.core.levelsPtr(), n);
    this.result.loose = new Uint8Array(buf, this.core.levelsLoosePtr(), n);
  }

  /** Sets the LOD camera (see meshwalk-wasm `setLodCamera`). */
  setLodCamera(
    x: number,
    y: number,
    z: number,
    viewportHeightPx: number,
    fovYRad: number,
    maxErrorPx: number,
    hysteresis: number,
  ): void {
    this.core.setLodCamera(x, y, z, viewportHeightPx, fovYRad, maxErrorPx, hysteresis);
  }

  /** Culls against `viewProjection` (16 floats, column-major); the result is reused. */
  cull(viewProjection: ArrayLike<number>, culling: boolean, lod: boolean): CullResult {
    this.views();
    for (let i = 0; i < INPUT_LEN; i++) this.input[i] = viewProjection[i]!;
    this.result.count = this.core.cull(culling, lod);
    this.views();
    return this.result;
  }

  /** Moves the eye by (dx, dz) through the collision index; the new eye into `eye`. */
  step(eye: { x: number; y: number; z: number }, dx: number, dz: number): void {
    this.core.step(eye.x, eye.y, eye.z, dx, dz);
    this.views();
    eye.x = this.out[0]!;
    eye.y = this.out[1]!;
    eye.z = this.out[2]!;
  }

  isBlocked(ax: number, ay: number, az: number, bx: number, by: number, bz: number): boolean {
    return this.core.isBlocked(ax, ay, az, bx, by, bz);
  }

  isCovered(x: number, z: number, fromY: number, toY: number): boolean {
    if (!(fromY > toY)) return false;
    return this.core.pick(x, fromY, z, 0, -1, 0, fromY - toY) >= 0;
  }

  firstHit(ax: number, ay: number, az: number, bx: number, by: number, bz: number, hit: HitOut): number {
    const id = this.core.firstHit(ax, ay, az, bx, by, bz);
    if (id >= 0) {
      this.views();
      hit.y = this.out[1]!;
      hit.normalY = this.out[5]!;
    }
    return id;
  }

  /**
   * The object under a ray (exact hit, else the nearest within the cone) in the pick
   * index (every object's coarsest level; the collision index when none is loaded); −1
   * for none. The hit point goes into `point`.
   */
  pick(
    ox: number,
    oy: number,
    oz: number,
    dx: number,
    dy: number,
    dz: number,
    coneRad: number,
    maxDistance: number,
    point: { x: number; y: number; z: number },
  ): number {
    const id = this.core.pickNear(ox, oy, oz, dx, dy, dz, coneRad, maxDistance);
    if (id >= 0) {
      this.views();
      point.x = this.out[0]!;
      point.y = this.out[1]!;
      point.z = this.out[2]!;
    }
    return id;
  }

  /** Bytes of the module's linear memory (octree, collision and pick indices, buffers). */
  get memoryBytes(): number {
    return this.memory.buffer.byteLength;
  }
}
