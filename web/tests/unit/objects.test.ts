import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import type { GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { ObjectTable } from '../../src/render/objects';
import type { FileEntry, Manifest } from '../../src/engine/manifest';

// Three objects, two levels each: level 1 (coarse) in files[0], level 0 of object i in
// files[1 + i]. Each fine mesh is one triangle: 3 × 3 floats = 36 bytes of positions.
function manifest(): Manifest {
  const objects = [0, 1, 2].map((id) => ({
    id,
    name: `o${id}`,
    description: null,
    properties: {},
    aabb: { min: [id, 0, 0], max: [id + 1, 1, 1] },
    levels: [
      { triangles: 1, error_m: 0, file: 1 + id, node: 0 },
      { triangles: 1, error_m: 0.1, file: 0, node: id },
    ],
  }));
  const file = (level: number | null, objs: number[]): FileEntry => ({
    path: 'x.glb',
    bytes: 1,
    sha256: '',
    level,
    octree_node: null,
    objects: objs,
    materials: [],
  });
  return {
    objects,
    files: [file(null, [0, 1, 2]), file(0, [0]), file(0, [1]), file(0, [2])],
    materials: [],
  } as unknown as Manifest;
}

function gltf(count: number): GLTF {
  const nodes = Array.from({ length: count }, () => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
    return new THREE.Mesh(g, new THREE.MeshBasicMaterial());
  });
  return { parser: { getDependency: async (_: string, k: number) => nodes[k], associations: new Map() } } as unknown as GLTF;
}

describe('object table', () => {
  it('shows exactly the selected nodes, hiding the previous frame’s', async () => {
    const m = manifest();
    const t = new ObjectTable(m);
    await t.adopt(m.files[0]!, gltf(3), 0);
    expect(t.isLoaded(0, 1) && t.isLoaded(2, 1)).toBe(true);
    expect(t.isLoaded(0, 0)).toBe(false);
    t.begin();
    t.show(0, 1);
    t.show(2, 1);
    t.commit();
    expect(t.levels.map((l) => l[1]!.visible)).toEqual([true, false, true]);
    t.begin();
    t.show(1, 1);
    t.commit();
    expect(t.levels.map((l) => l[1]!.visible)).toEqual([false, true, false]);
    expect(t.root.children.every((c) => c.frustumCulled === false)).toBe(true);
  });

  it('evicts the finer levels shown longest ago, never coarse ones or this frame’s', async () => {
    const m = manifest();
    const t = new ObjectTable(m);
    await t.adopt(m.files[0]!, gltf(3), 0);
    for (let id = 0; id < 3; id++) await t.adopt(m.files[1 + id]!, gltf(1), 1 + id);
    expect(t.geometryBytes).toBe(6 * 36);
    // Frames: object 0 fine, then 1 fine, then 2 fine (shown now).
    for (const id of [0, 1, 2]) {
      t.begin();
      t.show(id, 0);
      t.commit();
    }
    const unloaded: number[] = [];
    t.evict(5 * 36, (f) => unloaded.push(f)); // over budget by one mesh: down to ≤ 4.5 meshes
    expect(unloaded).toEqual([1, 2]);
    expect([t.isLoaded(0, 0), t.isLoaded(1, 0), t.isLoaded(2, 0)]).toEqual([false, false, true]);
    expect([0, 1, 2].every((id) => t.isLoaded(id, 1))).toBe(true);
    t.evict(0, (f) => unloaded.push(f)); // the node shown this frame stays
    expect(t.isLoaded(2, 0)).toBe(true);
    expect(t.geometryBytes).toBe(4 * 36);
  });
});
