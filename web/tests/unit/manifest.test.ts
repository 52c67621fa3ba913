import { describe, expect, it } from 'vitest';
import { ManifestError, fullDetailTriangles, parseManifest } from '../../src/engine/manifest';

function minimal(): Record<string, unknown> {
  return {
    format: 'meshwalk-scene-package',
    version: 1,
    generator: 'test',
    bounds: { min: [0, 0, 0], max: [1, 1, 1] },
    georeference: null,
    spawn: { position: [0, 0, 0], yaw_deg: 0 },
    eye_height_m: 1.7,
    materials: [],
    files: [{ path: 'lod/coarse.glb', bytes: 1, sha256: '', level: null, octree_node: null, objects: [0], materials: [] }],
    objects: [
      {
        id: 0,
        name: 'Box',
        description: null,
        properties: {},
        aabb: { min: [0, 0, 0], max: [1, 1, 1] },
        levels: [{ triangles: 12, error_m: 0, file: 0, node: 0 }],
      },
    ],
    octree: { file: 'octree.bin', bytes: 1, sha256: '', nodes: 1, items: 1 },
    collision: { file: 'collision.bin', bytes: 1, sha256: '', triangles: 12, cell_size_m: 1, height_limit_m: 2.5 },
    totals: { objects: 1, source_triangles: 12, coarse_triangles: 12, files: 1, bytes: 3, coarse_bytes: 2 },
    a_key_from_the_future: true,
  };
}

describe('manifest', () => {
  it('reads a version 1 manifest and ignores unknown keys', () => {
    const m = parseManifest(minimal());
    expect(m.objects[0]!.name).toBe('Box');
    expect(fullDetailTriangles(m)).toBe(12);
  });

  it('refuses a newer major version, saying which it reads', () => {
    expect(() => parseManifest({ ...minimal(), version: 2 })).toThrow(/version 2; this viewer reads version 1/);
  });

  it('refuses what is not a package, or is inconsistent', () => {
    expect(() => parseManifest({})).toThrow(ManifestError);
    expect(() => parseManifest(null)).toThrow(ManifestError);
    const bad = minimal();
    (bad.objects as { id: number }[])[0]!.id = 3;
    expect(() => parseManifest(bad)).toThrow(/objects\[0\] has id 3/);
    const badFile = minimal();
    (badFile.objects as { levels: { file: number }[] }[])[0]!.levels[0]!.file = 9;
    expect(() => parseManifest(badFile)).toThrow(/level file 9 out of range/);
    expect(() => parseManifest({ ...minimal(), eye_height_m: 0 })).toThrow(/eye_height_m/);
  });
});
