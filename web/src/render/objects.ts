// The scene's objects as three.js sees them: per object id and level, the Object3D that
// a GLB bundle brought (or null until it arrives). Which of them is visible is decided
// each frame by the core's cull, not by three.js (frustumCulled is off everywhere).

import * as THREE from 'three';
import type { GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { FileEntry, Manifest } from '../engine/manifest';

/** A finer level's node that may be evicted to keep GPU memory within budget. */
interface Resident {
  node: THREE.Object3D;
  id: number;
  level: number;
  file: number;
  bytes: number;
  lastShown: number;
}

/** Drops an attribute's CPU copy once three.js has uploaded it. */
function releaseArray(this: { array: unknown }): void {
  this.array = EMPTY;
}
const EMPTY = new Float32Array(0);

export class ObjectTable {
  readonly root = new THREE.Group();
  /** levels[id][level]: the level's node, null until its bundle is in. */
  readonly levels: (THREE.Object3D | null)[][];
  /** Hysteresis state: the level each object wants (−1: never seen). */
  readonly wanted: Int16Array;
  /** Canonical three.js material per manifest material (first bundle to bring it). */
  private readonly materials: (THREE.Material | null)[];
  private shown: THREE.Object3D[] = [];
  private next: THREE.Object3D[] = [];
  /** Geometry bytes uploaded (positions, normals, uvs, indices), for the memory estimate. */
  geometryBytes = 0;
  textureBytes = 0;
  /** Finer levels in memory (the coarse bundle's are never evicted). */
  private readonly resident: Resident[] = [];
  private readonly residentOf = new Map<THREE.Object3D, Resident>();
  private frameNo = 0;
  evicted = 0;

  /**
   * With `releaseCpuCopies`, each vertex and index array is dropped once uploaded to the
   * GPU (three.js's onUpload), so geometry is held once, not twice; a lost WebGL
   * context then needs the bundles fetched again ({@link ObjectTable.clear}).
   */
  constructor(
    readonly manifest: Manifest,
    readonly releaseCpuCopies = true,
  ) {
    this.levels = manifest.objects.map((o) => o.levels.map(() => null));
    this.wanted = new Int16Array(manifest.objects.length).fill(-1);
    this.materials = manifest.materials.map(() => null);
    this.root.matrixAutoUpdate = false;
    this.root.name = 'meshwalk-objects';
  }

  isLoaded(id: number, level: number): boolean {
    return this.levels[id]?.[level] != null;
  }

  /** Adopts the nodes of a parsed bundle: node k is object file.objects[k]. */
  async adopt(file: FileEntry, gltf: GLTF, fileIndex: number): Promise<void> {
    const parser = gltf.parser;
    for (let k = 0; k < file.objects.length; k++) {
      const id = file.objects[k]!;
      const object = this.manifest.objects[id];
      if (!object) continue;
      const level = file.level ?? object.levels.length - 1;
      if (this.levels[id]![level]) continue;
      const node = (await parser.getDependency('node', k)) as THREE.Object3D;
      node.removeFromParent();
      node.visible = false;
      node.traverse((o) => {
        o.matrixAutoUpdate = false;
        o.frustumCulled = false;
        const mesh = o as THREE.Mesh;
        if (mesh.isMesh) this.adoptMesh(mesh, file, parser.associations);
      });
      node.updateMatrixWorld(true);
      this.root.add(node);
      this.levels[id]![level] = node;
      if (file.level !== null) {
        const r: Resident = { node, id, level, file: fileIndex, bytes: this.lastMeshBytes, lastShown: this.frameNo };
        this.resident.push(r);
        this.residentOf.set(node, r);
      }
      this.lastMeshBytes = 0;
    }
  }

  private lastMeshBytes = 0;

  /** Shares one material (and texture) per manifest material across bundles. */
  private adoptMesh(mesh: THREE.Mesh, file: FileEntry, associations: Map<unknown, { materials?: number }>): void {
    const g = mesh.geometry;
    let bytes = 0;
    for (const name in g.attributes) {
      const a = g.attributes[name] as THREE.BufferAttribute;
      bytes += a.array.byteLength;
      if (this.releaseCpuCopies && a.isBufferAttribute) a.onUpload(releaseArray);
    }
    if (g.index) {
      bytes += g.index.array.byteLength;
      if (this.releaseCpuCopies) g.index.onUpload(releaseArray);
    }
    this.geometryBytes += bytes;
    this.lastMeshBytes += bytes;
    const material = mesh.material as THREE.Material;
    const glbIndex = associations.get(material)?.materials;
    const manifestIndex = glbIndex === undefined ? undefined : file.materials[glbIndex];
    if (manifestIndex === undefined) return;
    const canonical = this.materials[manifestIndex];
    if (!canonical) {
      this.materials[manifestIndex] = material;
      const map = (material as THREE.MeshStandardMaterial).map;
      if (map?.image) {
        const img = map.image as { width?: number; height?: number };
        this.textureBytes += Math.round((img.width ?? 0) * (img.height ?? 0) * 4 * 1.33);
      }
      return;
    }
    if (canonical !== material) {
      mesh.material = canonical;
      (material as THREE.MeshStandardMaterial).map?.dispose();
      material.dispose();
    }
  }

  /**
   * Forgets every node (after a WebGL context loss, when the GPU copies are gone and
   * the CPU copies were released). Nothing is disposed: the old GL objects died with
   * the context, and the JS objects are left to the garbage collector. Shared materials
   * and their textures stay (three.js re-uploads textures from their images).
   */
  clear(): void {
    for (const n of [...this.root.children]) n.removeFromParent();
    for (const l of this.levels) l.fill(null);
    this.wanted.fill(-1);
    this.resident.length = 0;
    this.residentOf.clear();
    this.shown.length = 0;
    this.next.length = 0;
    this.geometryBytes = 0;
  }

  /** Starts a frame's selection. */
  begin(): void {
    this.next.length = 0;
    this.frameNo++;
  }

  /** Marks object `id` to be drawn at `level` this frame. */
  show(id: number, level: number): void {
    const node = this.levels[id]?.[level];
    if (node) this.next.push(node);
  }

  /** Ends the selection: hides what was shown and is not any more, shows the rest. */
  commit(): void {
    for (const n of this.shown) n.visible = false;
    for (const n of this.next) {
      n.visible = true;
      const r = this.residentOf.get(n);
      if (r) r.lastShown = this.frameNo;
    }
    const t = this.shown;
    this.shown = this.next;
    this.next = t;
  }

  /**
   * Keeps geometry within `budgetBytes` (phone browsers kill pages near 300 MB,
   * 3DTilesRendererJS #396): evicts the finer levels shown longest ago — never one
   * shown this frame, never a coarse one — down to 90 % of the budget. Calls
   * `unloaded(file)` for each bundle that lost a node, so that it can be fetched again.
   */
  evict(budgetBytes: number, unloaded: (file: number) => void): void {
    if (this.geometryBytes <= budgetBytes) return;
    this.resident.sort((a, b) => a.lastShown - b.lastShown);
    let drop = 0;
    while (drop < this.resident.length && this.geometryBytes > 0.9 * budgetBytes) {
      const r = this.resident[drop]!;
      if (r.lastShown >= this.frameNo) break;
      r.node.removeFromParent();
      r.node.traverse((o) => {
        const mesh = o as THREE.Mesh;
        if (mesh.isMesh) mesh.geometry.dispose();
      });
      this.levels[r.id]![r.level] = null;
      this.residentOf.delete(r.node);
      this.geometryBytes -= r.bytes;
      this.evicted++;
      unloaded(r.file);
      drop++;
    }
    this.resident.splice(0, drop);
  }

  /** Every three.js material in use (for context-loss recovery and highlight). */
  forEachMaterial(f: (m: THREE.Material) => void): void {
    for (const m of this.materials) if (m) f(m);
  }
}
