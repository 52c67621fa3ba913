// The scene package manifest (docs/FORMAT.md, version 1), as the viewer reads it.
// Readers ignore unknown keys; a larger major version is refused.

export type Vec3 = [number, number, number];

export interface Aabb {
  min: Vec3;
  max: Vec3;
}

export interface Georeference {
  latitude_deg: number;
  longitude_deg: number;
  altitude_m: number;
  /** Azimuth of the model's −Z axis, degrees clockwise from true north. */
  heading_deg: number;
  origin_model: Vec3;
}

export interface Level {
  triangles: number;
  error_m: number;
  file: number;
  node: number;
}

export interface ObjectEntry {
  id: number;
  name: string;
  description: string | null;
  properties: Record<string, string>;
  aabb: Aabb;
  /** Finest first; the last one is in files[0] (coarse.glb). */
  levels: Level[];
}

export interface MaterialEntry {
  name: string;
  base_color: [number, number, number, number];
  alpha_mode: 'OPAQUE' | 'BLEND';
  texture: { uri: string; mime_type: string } | null;
}

export interface FileEntry {
  path: string;
  bytes: number;
  sha256: string;
  /** Level of every object in the file; null for coarse.glb (each object's last). */
  level: number | null;
  octree_node: number | null;
  /** Node k of the GLB is object objects[k]. */
  objects: number[];
  /** GLB material m is manifest material materials[m]. */
  materials: number[];
}

export interface BlobEntry {
  file: string;
  bytes: number;
  sha256: string;
}

export interface Manifest {
  format: 'meshwalk-scene-package';
  version: number;
  generator: string;
  bounds: Aabb;
  georeference: Georeference | null;
  spawn: { position: Vec3; yaw_deg: number };
  eye_height_m: number;
  materials: MaterialEntry[];
  files: FileEntry[];
  objects: ObjectEntry[];
  octree: BlobEntry & { nodes: number; items: number };
  /** The walking collision index (full detail, triangles a ground walker can reach). */
  collision: BlobEntry & { triangles: number; cell_size_m: number; height_limit_m: number };
  /**
   * The pick index (every object's coarsest level). Every package this builder writes has
   * it; a package from before it has none, and the viewer then picks in the collision index.
   */
  pick?: BlobEntry & { triangles: number };
  totals: {
    objects: number;
    source_triangles: number;
    coarse_triangles: number;
    files: number;
    bytes: number;
    coarse_bytes: number;
  };
}

export const SUPPORTED_VERSION = 1;

/** A manifest this viewer cannot use, with the reason a person can act on. */
export class ManifestError extends Error {
  override name = 'ManifestError';
}

function isVec3(v: unknown): v is Vec3 {
  return Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && Number.isFinite(x));
}

function isAabb(v: unknown): v is Aabb {
  const b = v as Aabb | null;
  return typeof b === 'object' && b !== null && isVec3(b.min) && isVec3(b.max);
}

/**
 * Checks what the viewer relies on (not the whole schema: the builder's tests validate
 * against it) and returns the manifest typed.
 */
export function parseManifest(json: unknown): Manifest {
  const m = json as Partial<Manifest> | null;
  if (typeof m !== 'object' || m === null || m.format !== 'meshwalk-scene-package') {
    throw new ManifestError('not a meshwalk scene package manifest');
  }
  if (typeof m.version !== 'number' || Math.floor(m.version) > SUPPORTED_VERSION) {
    throw new ManifestError(
      `scene package version ${String(m.version)}; this viewer reads version ${SUPPORTED_VERSION}`,
    );
  }
  if (!isAabb(m.bounds) || !m.spawn || !isVec3(m.spawn.position)) {
    throw new ManifestError('manifest without bounds or spawn');
  }
  if (!(typeof m.eye_height_m === 'number' && m.eye_height_m > 0)) {
    throw new ManifestError('manifest without a positive eye_height_m');
  }
  if (!Array.isArray(m.files) || m.files.length === 0 || !Array.isArray(m.objects)) {
    throw new ManifestError('manifest without files or objects');
  }
  if (!m.octree || !m.collision || !Array.isArray(m.materials)) {
    throw new ManifestError('manifest without octree, collision index or materials');
  }
  m.objects.forEach((o, i) => {
    if (o.id !== i) throw new ManifestError(`objects[${i}] has id ${o.id}`);
    if (!isAabb(o.aabb)) throw new ManifestError(`object ${i} has no box`);
    if (!Array.isArray(o.levels) || o.levels.length === 0) {
      throw new ManifestError(`object ${i} has no levels`);
    }
    for (const l of o.levels) {
      if (!(l.file >= 0 && l.file < m.files!.length)) {
        throw new ManifestError(`object ${i}: level file ${l.file} out of range`);
      }
    }
  });
  return m as Manifest;
}

/** Triangles of every object at full detail (level 0). */
export function fullDetailTriangles(m: Manifest): number {
  let total = 0;
  for (const o of m.objects) total += o.levels[0]?.triangles ?? 0;
  return total;
}
