// The walkthrough: each frame the core culls and chooses levels, the walker moves
// through the collision index, a long press picks in the pick index, and three.js draws
// only what the core chose.

import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { SpatialCore } from './engine/core';
import { bestLoaded, nextLevel } from './engine/lod';
import { fullDetailTriangles, parseManifest, type Manifest } from './engine/manifest';
import { FileQueue, fetchBytes } from './engine/stream';
import { snapToGround, type GroundResult } from './geo/ground';
import { wgs84ToModel, yawFromAzimuth } from './geo/georef';
import { GestureTracker } from './input/gestures';
import { Keys, Motion } from './input/motion';
import { ObjectTable } from './render/objects';
import { emptyStats, type FrameStats, type LabelState, type LoadingState } from './state';

/** How long "Locate me" waits for a fix before saying there is none. */
const LOCATE_TIMEOUT_MS = 15000;

export interface ViewerOptions {
  manifestUrl: string;
  /** Largest device-pixel ratio drawn (fill rate on phones). */
  maxPixelRatio: number;
  /** Screen-space error tolerated by LOD, device pixels. */
  maxErrorPx: number;
  /** LOD hysteresis band (fraction of the tolerance). */
  hysteresis: number;
  culling: boolean;
  lod: boolean;
  /** Geometry kept in memory at most, bytes (finer levels shown longest ago are dropped). */
  gpuBudgetBytes: number;
}

export interface ViewerEvents {
  loading(s: LoadingState): void;
  frame(s: FrameStats, now: number): void;
  label(l: LabelState | null): void;
  /** Shows `text` for `ms` (the toast's own few seconds when not given). */
  message(text: string, ms?: number): void;
}

const DEG = Math.PI / 180;
const FOV_DEG = 60;
/** Picking: a fingertip's radius in CSS px, and how far a pick reaches (m). */
const FINGER_PX = 22;
const PICK_RANGE_M = 3000;

// Scratch objects: the frame loop allocates nothing.
const vp = new THREE.Matrix4();
const ndc = new THREE.Vector2();
const raycaster = new THREE.Raycaster();
const turnPitch = { turn: 0, pitch: 0 };
const motion = { dx: 0, dz: 0 };
const hitPoint = { x: 0, y: 0, z: 0 };

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(FOV_DEG, 1, 0.1, 5000);
  manifest: Manifest | null = null;
  core: SpatialCore | null = null;
  table: ObjectTable | null = null;
  queue: FileQueue | null = null;

  /** The eye, model frame. */
  readonly eye = { x: 0, y: 1.7, z: 0 };
  /** Heading, radians clockwise from −Z seen from above; pitch, radians up. */
  yaw = 0;
  pitch = 0;
  readonly stats: FrameStats = emptyStats();
  readonly loading: LoadingState = {
    state: 'manifest',
    progress: 0,
    firstViewMs: null,
    walkable: false,
    files: 0,
    filesLoaded: 0,
    filesWanted: 0,
    bytesLoaded: 0,
    error: null,
  };
  label: LabelState | null = null;
  culling: boolean;
  lod: boolean;

  readonly keys = new Keys();
  readonly motion = new Motion();
  readonly gestures: GestureTracker;

  private readonly loader = new GLTFLoader();
  private readonly highlight = new THREE.Box3Helper(new THREE.Box3(), 0xffc400);
  private lastTime = -1;
  private running = false;
  private contextLost = false;
  private coarseReady = false;
  private trianglesTotal = 0;
  private rafId = 0;
  private compassDeg: number | null = null;
  private readonly baseUrl: string;
  private readonly events: ViewerEvents;
  private readonly options: ViewerOptions;
  private resolveReady!: () => void;
  /** Resolves at the first frame that shows the complete coarse view. */
  readonly ready = new Promise<void>((r) => (this.resolveReady = r));

  constructor(canvas: HTMLCanvasElement, options: ViewerOptions, events: ViewerEvents) {
    this.options = options;
    this.events = events;
    this.culling = options.culling;
    this.lod = options.lod;
    this.baseUrl = new URL('.', new URL(options.manifestUrl, location.href)).href;
    this.renderer = new THREE.WebGLRenderer({
      canvas,
      antialias: (window.devicePixelRatio || 1) < 2,
      powerPreference: 'high-performance',
      preserveDrawingBuffer: false,
    });
    this.renderer.info.autoReset = true;
    this.scene.background = new THREE.Color(0x8fb8de);
    this.scene.fog = new THREE.Fog(0x8fb8de, 400, 4000);
    const hemi = new THREE.HemisphereLight(0xdfefff, 0x6b5a45, 1.6);
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(0.5, 1, 0.3);
    this.scene.add(hemi, sun);
    this.camera.rotation.order = 'YXZ';
    // Nothing in the scene moves but the camera (updated by hand each frame): three.js
    // need not walk every node's matrices per frame. Nodes are updated when adopted.
    this.scene.matrixWorldAutoUpdate = false;
    this.scene.updateMatrixWorld(true);
    this.highlight.visible = false;
    this.highlight.frustumCulled = false;
    this.scene.add(this.highlight);
    this.gestures = new GestureTracker({
      longPress: (x, y) => this.pickAt(x, y),
      longPressRetracted: () => this.closeLabel(),
      tap: () => this.closeLabel(),
    });
    this.bindInput(canvas);
    this.resize();
  }

  // ---- loading -------------------------------------------------------------------

  /** Loads the package: manifest, then core + blobs + coarse bundle in parallel. */
  async load(): Promise<void> {
    try {
      const manifestUrl = this.options.manifestUrl;
      const res = await fetch(manifestUrl);
      if (!res.ok) throw new Error(`the scene's manifest ${manifestUrl} is not on the server (HTTP ${res.status})`);
      // A Wi-Fi login page or a cut-off download, said as such rather than as the JSON
      // parser's "Unexpected token '<'".
      const json: unknown = await res.json().catch(() => {
        throw new Error(`the scene's manifest ${manifestUrl} is not JSON (a network's login page, or a cut-off download?)`);
      });
      const m = parseManifest(json);
      this.manifest = m;
      this.table = new ObjectTable(m);
      this.scene.add(this.table.root);
      this.trianglesTotal = fullDetailTriangles(m);
      this.loading.files = m.files.length;
      this.placeAtSpawn();
      this.setLoading('coarse');
      // The first walkable view: the coarse bundle, the octree, the collision index and
      // the pick index.
      const expected = Math.max(
        1,
        m.octree.bytes + m.collision.bytes + (m.pick?.bytes ?? 0) + (m.files[0]?.bytes ?? 0),
      );
      let got = 0;
      const onBytes = (n: number): void => {
        got += n;
        this.loading.bytesLoaded += n;
        this.loading.progress = Math.min(1, got / expected);
        this.events.loading(this.loading);
      };
      const url = (p: string): string => new URL(p, this.baseUrl).href;
      const coarse = fetchBytes(url(m.files[0]!.path), onBytes);
      const c = await SpatialCore.create();
      // The blobs go straight into the core's memory; the octree (a few kB) first.
      await c.fetchBlob(url(m.octree.file), 0, m.octree.bytes, onBytes);
      // Walking (and picking) starts when the collision index and the pick index are in,
      // whenever that is; the two download side by side (each has its own staging buffer).
      Promise.all([
        c.fetchBlob(url(m.collision.file), 1, m.collision.bytes, onBytes).catch((e: unknown) => {
          throw new Error(`collision index: ${String(e)}`);
        }),
        m.pick
          ? c.fetchBlob(url(m.pick.file), 2, m.pick.bytes, onBytes).catch((e: unknown) => {
              throw new Error(`pick index: ${String(e)}`);
            })
          : Promise.resolve(),
      ]).then(
        () => {
          this.loading.walkable = true;
          c.step(this.eye, 0, 0); // onto the ground below the spawn point
          this.events.loading(this.loading);
        },
        (e: unknown) => this.fail(e instanceof Error ? e.message : String(e)),
      );
      const { boxes, counts, errors } = objectTables(m);
      c.setObjects(boxes, counts, errors);
      c.setWalker(m.eye_height_m, 0.25, 0.35, 50);
      this.core = c;
      this.queue = new FileQueue(m, (f) => this.loadFile(f));
      await this.adoptBytes(0, await coarse);
      this.queue.markLoaded(0);
      this.coarseReady = true;
    } catch (e) {
      this.fail(e instanceof Error ? e.message : String(e));
    }
  }

  /** Fetches the meshes again after a context loss: the coarse bundle, then as wanted. */
  private async reloadMeshes(): Promise<void> {
    const m = this.manifest;
    if (!m || !this.table || !this.queue) return;
    this.table.clear();
    this.queue.reset();
    const bytes = await fetchBytes(new URL(m.files[0]!.path, this.baseUrl).href, () => {});
    await this.adoptBytes(0, bytes);
    this.queue.markLoaded(0);
  }

  private async loadFile(f: number): Promise<void> {
    const file = this.manifest!.files[f]!;
    const bytes = await fetchBytes(new URL(file.path, this.baseUrl).href, (n) => (this.loading.bytesLoaded += n));
    await this.adoptBytes(f, bytes);
  }

  private async adoptBytes(f: number, bytes: Uint8Array): Promise<void> {
    const file = this.manifest!.files[f]!;
    // A cut-off download is said as such, not as the GLB parser's "Invalid typed array
    // length: 192"; a finer level then is tried again (the queue retries failures).
    if (bytes.byteLength !== file.bytes) {
      throw new Error(`${file.path}: ${bytes.byteLength} of its ${file.bytes} bytes arrived`);
    }
    const whole = bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength;
    const buf = (whole ? bytes.buffer : bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength)) as ArrayBuffer;
    const gltf = await this.loader.parseAsync(buf, this.baseUrl);
    await this.table!.adopt(file, gltf, f);
  }

  private fail(message: string): void {
    console.error(`meshwalk: ${message}`);
    this.loading.error = message;
    this.setLoading('error');
    this.events.message(`Could not load the scene: ${message}. Reload the page to try again.`, 30_000);
  }

  private setLoading(state: LoadingState['state']): void {
    if (this.loading.state === 'error') return;
    this.loading.state = state;
    this.events.loading(this.loading);
  }

  // ---- the frame -----------------------------------------------------------------

  start(): void {
    if (this.running) return;
    this.running = true;
    this.lastTime = -1;
    this.rafId = requestAnimationFrame(this.frame);
  }

  stop(): void {
    this.running = false;
    cancelAnimationFrame(this.rafId);
    this.gestures.reset();
    this.keys.clear();
    this.motion.stop();
  }

  private readonly frame = (now: number): void => {
    if (!this.running) return;
    this.rafId = requestAnimationFrame(this.frame);
    const dt = this.lastTime < 0 ? 0 : (now - this.lastTime) / 1000;
    this.lastTime = now;
    this.gestures.tick(now);
    this.walk(dt);
    this.updateCamera();
    if (this.contextLost || !this.core || !this.table) return;
    this.select();
    this.renderer.render(this.scene, this.camera);
    const s = this.stats;
    s.drawCalls = this.renderer.info.render.calls;
    s.triangles = this.renderer.info.render.triangles;
    s.trianglesTotal = this.trianglesTotal;
    s.frame++;
    if (dt > 0) {
      const a = 0.1;
      s.frameMs = s.frameMs === 0 ? dt * 1000 : s.frameMs + a * (dt * 1000 - s.frameMs);
      s.fps = 1000 / s.frameMs;
    }
    s.gpuBytes = this.table.geometryBytes + this.table.textureBytes;
    s.wasmBytes = this.core.memoryBytes;
    s.jsHeapBytes = jsHeapBytes();
    s.memoryBytes = s.gpuBytes + s.wasmBytes + s.jsHeapBytes;
    this.afterFrame(now);
    this.events.frame(s, now);
  };

  private afterFrame(now: number): void {
    const q = this.queue!;
    const wanted = q.loadedFiles + q.outstanding;
    if (q.loadedFiles !== this.loading.filesLoaded || wanted !== this.loading.filesWanted) {
      // The bar counts files as they come (it was drawn only when the state changed).
      this.loading.filesLoaded = q.loadedFiles;
      this.loading.filesWanted = wanted;
      this.events.loading(this.loading);
    }
    if (this.coarseReady && this.loading.firstViewMs === null) {
      this.loading.firstViewMs = now;
      this.resolveReady();
    }
    const busy = q.pending > 0 || q.active > 0 || !this.loading.walkable;
    const state = busy ? 'refining' : 'complete';
    if (this.loading.state !== state && this.loading.state !== 'error' && this.coarseReady) {
      this.setLoading(state);
    }
  }

  /** Turns and walks by the frame's input; collision time into the stats. */
  private walk(dt: number): void {
    this.gestures.take(turnPitch);
    const rate = this.motion.config.turnRate;
    this.yaw = wrapAngle(this.yaw + turnPitch.turn + this.keys.turn * rate * dt);
    this.pitch = this.motion.clampPitch(this.pitch + turnPitch.pitch);
    const walkAxis = this.keys.walk !== 0 ? this.keys.walk : this.gestures.walk;
    this.motion.advance(dt, walkAxis, this.keys.strafe, this.keys.run, this.yaw, motion);
    const core = this.core;
    if ((motion.dx !== 0 || motion.dz !== 0) && core && this.loading.walkable) {
      const t0 = performance.now();
      core.step(this.eye, motion.dx, motion.dz);
      this.stats.collisionMs = performance.now() - t0;
    } else {
      this.stats.collisionMs = 0;
    }
  }

  private updateCamera(): void {
    this.camera.position.set(this.eye.x, this.eye.y, this.eye.z);
    this.camera.rotation.set(this.pitch, -this.yaw, 0);
    this.camera.updateMatrixWorld();
  }

  /** Culls, chooses levels with hysteresis, asks for missing bundles, shows the rest. */
  private select(): void {
    const core = this.core!;
    const table = this.table!;
    const queue = this.queue!;
    const m = this.manifest!;
    vp.multiplyMatrices(this.camera.projectionMatrix, this.camera.matrixWorldInverse);
    const heightPx = this.renderer.domElement.height;
    const t0 = performance.now();
    core.setLodCamera(this.eye.x, this.eye.y, this.eye.z, heightPx, this.camera.fov * DEG, this.options.maxErrorPx, this.options.hysteresis);
    const r = core.cull(vp.elements, this.culling, this.lod);
    this.stats.cullMs = performance.now() - t0;
    table.begin();
    queue.begin();
    let shown = 0;
    for (let k = 0; k < r.count; k++) {
      const id = r.ids[k]!;
      const object = m.objects[id];
      if (!object) continue;
      const n = object.levels.length;
      const desired = Math.min(n - 1, this.lod ? nextLevel(table.wanted[id]!, r.tight[k]!, r.loose[k]!) : 0);
      table.wanted[id] = desired;
      const level = bestLoaded(desired, table.levels[id]!);
      if (level !== desired) {
        const b = object.aabb;
        const d = Math.hypot(
          clamp(this.eye.x, b.min[0], b.max[0]) - this.eye.x,
          clamp(this.eye.y, b.min[1], b.max[1]) - this.eye.y,
          clamp(this.eye.z, b.min[2], b.max[2]) - this.eye.z,
        );
        queue.want(object.levels[desired]!.file, d);
      }
      if (level >= 0) {
        table.show(id, level);
        shown++;
      }
    }
    table.commit();
    table.evict(this.options.gpuBudgetBytes, (f) => queue.markUnloaded(f));
    queue.pump();
    this.stats.visible = shown;
    this.stats.objects = m.objects.length;
  }

  // ---- walking and placing -------------------------------------------------------

  private placeAtSpawn(): void {
    const m = this.manifest!;
    const [x, y, z] = m.spawn.position;
    this.eye.x = x;
    this.eye.y = y + m.eye_height_m;
    this.eye.z = z;
    this.yaw = (m.spawn.yaw_deg ?? 0) * DEG;
    this.pitch = 0;
  }

  /** Drops the eye onto the ground below it (a zero step settles it). */
  settle(): void {
    if (this.core && this.loading.walkable) this.core.step(this.eye, 0, 0);
  }

  /**
   * Puts the feet at (x, z) on the ground below `y` (default: the top of the scene),
   * facing `headingDeg` when given. Returns false when there is no ground there.
   */
  setPosition(x: number, z: number, y?: number, headingDeg?: number): boolean {
    const m = this.manifest;
    const core = this.core;
    if (!m || !core) return false;
    if (headingDeg !== undefined) this.yaw = wrapAngle(headingDeg * DEG);
    const top = y ?? m.bounds.max[1] + 1;
    const hit = { y: 0, normalY: 0 };
    if (!this.loading.walkable || core.firstHit(x, top, z, x, m.bounds.min[1] - 1, z, hit) < 0) {
      if (y === undefined) return false;
      this.eye.x = x;
      this.eye.y = y + m.eye_height_m;
      this.eye.z = z;
      this.motion.stop();
      return true;
    }
    this.eye.x = x;
    this.eye.y = hit.y + m.eye_height_m;
    this.eye.z = z;
    this.motion.stop();
    this.settle();
    return true;
  }

  /** "Locate me": the GPS fix through the georeference, snapped to walkable ground. */
  locate(): void {
    const m = this.manifest;
    if (!m || !this.core || !this.loading.walkable) {
      this.events.message('The scene is still loading.');
      return;
    }
    const geo = m.georeference;
    if (!geo) {
      this.events.message('This scene has no georeference: it does not say where on Earth it is.');
      return;
    }
    if (!('geolocation' in navigator)) {
      this.events.message('This browser cannot tell where you are.');
      return;
    }
    // Shown for as long as the answer may take: it went after 5 s of a 15 s wait, and
    // the screen said nothing while the phone was still looking.
    this.events.message('Finding where you are…', LOCATE_TIMEOUT_MS + 1000);
    navigator.geolocation.getCurrentPosition(
      (pos) => {
        const p = wgs84ToModel(geo, pos.coords.latitude, pos.coords.longitude, null, [0, 0, 0]);
        const result = snapToGround(this.core!, m.bounds, p[0], p[2], pos.coords.accuracy, {
          eyeHeightM: m.eye_height_m,
          radiusM: 0.25,
          minSearchM: 3,
          maxSearchM: 40,
        });
        this.applyFix(result, pos.coords.accuracy, pos.coords.heading);
      },
      (err) => {
        this.events.message(
          err.code === err.PERMISSION_DENIED
            ? 'Location permission was refused. Allow location for this site to jump to where you are.'
            : err.code === err.TIMEOUT
              ? 'No location fix yet: try again outdoors.'
              : 'Your location is not available right now.',
        );
      },
      { enableHighAccuracy: true, timeout: LOCATE_TIMEOUT_MS, maximumAge: 0 },
    );
  }

  private applyFix(result: GroundResult, accuracy: number, gpsHeading: number | null): void {
    const m = this.manifest!;
    if (result.kind === 'outside') {
      const d = result.distanceM;
      const far = d >= 1000 ? `${(d / 1000).toFixed(1)} km` : `${Math.round(d)} m`;
      this.events.message(`You are outside the model's area (about ${far} from its edge).`);
      return;
    }
    if (result.kind === 'no-ground') {
      this.events.message('No walkable ground near your location in the model.');
      return;
    }
    const [x, y, z] = result.feet;
    this.eye.x = x;
    this.eye.y = y + m.eye_height_m;
    this.eye.z = z;
    this.motion.stop();
    this.settle();
    const azimuth = this.compassDeg ?? (gpsHeading !== null && Number.isFinite(gpsHeading) ? gpsHeading : null);
    if (azimuth !== null && m.georeference) this.yaw = yawFromAzimuth(m.georeference, azimuth) * DEG;
    this.events.message(`You are here (±${Math.round(accuracy)} m).`);
  }

  // ---- picking -------------------------------------------------------------------

  /** Long press at CSS (x, y): the object under the finger, through the core. */
  pickAt(x: number, y: number): void {
    const core = this.core;
    const m = this.manifest;
    if (!core || !m || !this.loading.walkable) return;
    const rect = this.renderer.domElement.getBoundingClientRect();
    ndc.set(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, this.camera);
    const o = raycaster.ray.origin;
    const d = raycaster.ray.direction;
    const cone = Math.atan((FINGER_PX / (rect.height / 2)) * Math.tan((this.camera.fov * DEG) / 2));
    const id = core.pick(o.x, o.y, o.z, d.x, d.y, d.z, cone, PICK_RANGE_M, hitPoint);
    const object = id >= 0 ? m.objects[id] : undefined;
    if (!object) {
      this.closeLabel();
      return;
    }
    this.label = { id, name: object.name, description: object.description };
    const b = object.aabb;
    this.highlight.box.min.set(b.min[0], b.min[1], b.min[2]);
    this.highlight.box.max.set(b.max[0], b.max[1], b.max[2]);
    this.highlight.visible = true;
    this.highlight.updateMatrixWorld(true);
    this.events.label(this.label);
    navigator.vibrate?.(15);
  }

  closeLabel(): void {
    if (!this.label) return;
    this.label = null;
    this.highlight.visible = false;
    this.events.label(null);
  }

  // ---- the page ------------------------------------------------------------------

  resize(): void {
    const w = Math.max(1, window.innerWidth);
    const h = Math.max(1, window.innerHeight);
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, this.options.maxPixelRatio));
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  private bindInput(canvas: HTMLCanvasElement): void {
    const g = this.gestures;
    const kind = (e: PointerEvent): 'touch' | 'mouse' | 'pen' =>
      e.pointerType === 'mouse' ? 'mouse' : e.pointerType === 'pen' ? 'pen' : 'touch';
    canvas.addEventListener('pointerdown', (e) => {
      canvas.setPointerCapture?.(e.pointerId);
      g.down(e.pointerId, e.clientX, e.clientY, e.timeStamp, kind(e));
      e.preventDefault();
      // The long press fires on time even when frames are slow (the frame loop ticks too).
      setTimeout(() => g.tick(performance.now()), g.config.longPressMs + 20);
    });
    canvas.addEventListener('pointermove', (e) => {
      // Every move the event stands for, in order: after a busy frame the first of them
      // tells, by its timestamp, whether the finger left before the long press was due.
      const moves = e.getCoalescedEvents?.() ?? [];
      for (const m of moves.length > 0 ? moves : [e]) g.move(e.pointerId, m.clientX, m.clientY, m.timeStamp);
    });
    const end = (e: PointerEvent): void => g.up(e.pointerId, e.clientX, e.clientY, e.timeStamp);
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', (e) => g.cancel(e.pointerId, e.timeStamp));
    canvas.addEventListener('contextmenu', (e) => {
      // A phone's own long press: ours, if the finger is still and held long enough.
      g.tick(e.timeStamp);
      e.preventDefault();
    });
    // iOS Safari still scrolls and zooms on touchmove unless the default is prevented.
    canvas.addEventListener('touchmove', (e) => e.preventDefault(), { passive: false });
    canvas.addEventListener('gesturestart', (e) => e.preventDefault());
    window.addEventListener('keydown', (e) => {
      if (e.target instanceof HTMLInputElement) return;
      if (e.code.startsWith('Arrow') || e.code === 'Space') e.preventDefault();
      this.keys.press(e.code);
    });
    window.addEventListener('keyup', (e) => this.keys.release(e.code));
    window.addEventListener('blur', () => {
      this.keys.clear();
      g.reset();
    });
    window.addEventListener('resize', () => this.resize());
    window.addEventListener('orientationchange', () => this.resize());
    window.visualViewport?.addEventListener('resize', () => this.resize());
    document.addEventListener('visibilitychange', () => (document.hidden ? this.stop() : this.start()));
    canvas.addEventListener('webglcontextlost', (e) => {
      e.preventDefault();
      this.contextLost = true;
      this.events.message('The graphics context was lost; restoring…');
    });
    canvas.addEventListener('webglcontextrestored', () => {
      // three.js re-creates its GL state on restore. The geometry's CPU copies were
      // released after upload, so the bundles are fetched again, coarse first (the
      // browser's cache usually has them).
      void this.reloadMeshes().then(
        () => {
          this.contextLost = false;
          this.resize();
          this.events.message('Graphics restored.');
        },
        (e: unknown) => this.fail(`reloading after a context loss: ${String(e)}`),
      );
    });
    const compass = (e: DeviceOrientationEvent): void => {
      const webkit = (e as DeviceOrientationEvent & { webkitCompassHeading?: number }).webkitCompassHeading;
      if (typeof webkit === 'number') this.compassDeg = webkit;
      else if (e.absolute && e.alpha !== null) this.compassDeg = (360 - e.alpha) % 360;
    };
    window.addEventListener('deviceorientationabsolute', compass as EventListener);
    window.addEventListener('deviceorientation', compass);
  }
}

function objectTables(m: Manifest): { boxes: Float32Array; counts: Uint32Array; errors: Float32Array } {
  const n = m.objects.length;
  const boxes = new Float32Array(6 * n);
  const counts = new Uint32Array(n);
  let total = 0;
  for (const o of m.objects) total += o.levels.length;
  const errors = new Float32Array(total);
  let at = 0;
  m.objects.forEach((o, i) => {
    boxes.set(o.aabb.min, 6 * i);
    boxes.set(o.aabb.max, 6 * i + 3);
    counts[i] = o.levels.length;
    for (const l of o.levels) errors[at++] = l.error_m;
  });
  return { boxes, counts, errors };
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}

function wrapAngle(a: number): number {
  const t = 2 * Math.PI;
  return ((a % t) + t) % t;
}

function jsHeapBytes(): number {
  const mem = (performance as Performance & { memory?: { usedJSHeapSize: number } }).memory;
  return mem?.usedJSHeapSize ?? 0;
}
