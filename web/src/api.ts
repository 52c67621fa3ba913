// window.meshwalk: the page's scripting surface (docs/VIEWER.md). Reading it never
// changes the view; tests, ours and anyone else's, read what the viewer shows and set
// the position, while real input (touch, mouse, keys) still does the walking and picking.

import type { Viewer } from './viewer';
import type { FrameStats, LabelState, LoadingState } from './state';

const DEG = 180 / Math.PI;

export interface MeshwalkApi {
  readonly version: 1;
  /** The eye, model frame, metres. */
  readonly position: [number, number, number];
  /** The feet (eye minus eye height). */
  readonly feet: [number, number, number];
  /** Heading in degrees clockwise from the model's −Z, seen from above, in [0, 360). */
  readonly heading: number;
  /** Pitch in degrees, positive up. */
  readonly pitch: number;
  /** The label shown (long press), or null. */
  readonly label: LabelState | null;
  /** The message shown (locate me, errors), or ''. */
  readonly message: string;
  /** The last frame's statistics (a copy). */
  readonly stats: FrameStats;
  /** The loading state (a copy). */
  readonly loading: LoadingState;
  /** Octree culling and LOD switches (what the HUD toggles). */
  readonly settings: { culling: boolean; lod: boolean; hud: boolean };
  /** Objects of the scene: id, name and box. */
  objects(): { id: number; name: string; min: number[]; max: number[] }[];
  /** Resolves at the first frame showing the complete coarse view. */
  readonly ready: Promise<void>;
  /**
   * Stands the walker with its feet on the ground at (x, z) (below `y` when given),
   * facing `headingDeg` when given; false when there is no ground there.
   */
  setPosition(x: number, z: number, opts?: { y?: number; headingDeg?: number }): boolean;
  /** Changes culling / LOD / HUD, as the HUD's switches do. */
  configure(settings: Partial<{ culling: boolean; lod: boolean; hud: boolean }>): void;
}

export interface ApiHooks {
  message(): string;
  hud(): boolean;
  setHud(v: boolean): void;
  setOptions(culling: boolean, lod: boolean): void;
}

export function makeApi(viewer: Viewer, hooks: ApiHooks): MeshwalkApi {
  const eyeHeight = (): number => viewer.manifest?.eye_height_m ?? 0;
  return {
    version: 1,
    get position(): [number, number, number] {
      return [viewer.eye.x, viewer.eye.y, viewer.eye.z];
    },
    get feet(): [number, number, number] {
      return [viewer.eye.x, viewer.eye.y - eyeHeight(), viewer.eye.z];
    },
    get heading() {
      return viewer.yaw * DEG;
    },
    get pitch() {
      return viewer.pitch * DEG;
    },
    get label() {
      return viewer.label ? { ...viewer.label } : null;
    },
    get message() {
      return hooks.message();
    },
    get stats() {
      return { ...viewer.stats };
    },
    get loading() {
      return { ...viewer.loading };
    },
    get settings() {
      return { culling: viewer.culling, lod: viewer.lod, hud: hooks.hud() };
    },
    objects() {
      return (viewer.manifest?.objects ?? []).map((o) => ({ id: o.id, name: o.name, min: [...o.aabb.min], max: [...o.aabb.max] }));
    },
    ready: viewer.ready,
    setPosition(x, z, opts) {
      return viewer.setPosition(x, z, opts?.y, opts?.headingDeg);
    },
    configure(s) {
      if (s.culling !== undefined) viewer.culling = s.culling;
      if (s.lod !== undefined) viewer.lod = s.lod;
      if (s.hud !== undefined) hooks.setHud(s.hud);
      hooks.setOptions(viewer.culling, viewer.lod);
    },
  };
}

declare global {
  interface Window {
    meshwalk?: MeshwalkApi;
  }
}
