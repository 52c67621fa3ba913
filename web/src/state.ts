// What the viewer shows, as plain data: read by the HUD and by window.meshwalk.

export interface FrameStats {
  /** Frames per second (smoothed) and the smoothed time between frames, ms. */
  fps: number;
  frameMs: number;
  drawCalls: number;
  /** Triangles drawn this frame, and of the whole scene at full detail. */
  triangles: number;
  trianglesTotal: number;
  /** Objects drawn this frame, and in the scene. */
  visible: number;
  objects: number;
  /** Time in the core's cull + LOD choice, and in the walker's collision step, ms. */
  cullMs: number;
  collisionMs: number;
  /** Estimate of the page's memory: geometry + textures + wasm memory + JS heap where known. */
  memoryBytes: number;
  /** Its parts: geometry + textures uploaded, WebAssembly memory, JS heap (0 where unknown). */
  gpuBytes: number;
  wasmBytes: number;
  jsHeapBytes: number;
  /** Frames drawn since the page opened. */
  frame: number;
}

export type LoadingPhase = 'manifest' | 'coarse' | 'refining' | 'complete' | 'error';

export interface LoadingState {
  state: LoadingPhase;
  /** 0..1 of the first complete view (coarse bundle + blobs), then of the files wanted. */
  progress: number;
  /** ms from navigation to the first frame showing the complete coarse view (null before). */
  firstViewMs: number | null;
  /** Whether the walker can move and picking works (the collision and pick indices are loaded). */
  walkable: boolean;
  /** Files in the package. */
  files: number;
  filesLoaded: number;
  /** Files loaded plus those the view still waits for: what "Refining… N/M" counts to. */
  filesWanted: number;
  bytesLoaded: number;
  error: string | null;
}

export interface LabelState {
  id: number;
  name: string;
  description: string | null;
}

export function emptyStats(): FrameStats {
  return {
    fps: 0,
    frameMs: 0,
    drawCalls: 0,
    triangles: 0,
    trianglesTotal: 0,
    visible: 0,
    objects: 0,
    cullMs: 0,
    collisionMs: 0,
    memoryBytes: 0,
    gpuBytes: 0,
    wasmBytes: 0,
    jsHeapBytes: 0,
    frame: 0,
  };
}
