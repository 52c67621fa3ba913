// Where a GPS fix puts the walker: the walkable ground nearest to the fix within the
// fix's reported accuracy, never a roof, the inside of a building or of a wall.
//
// A point (x, z) is walkable ground when a ray down from above the scene meets, in the
// collision index, an upward-facing surface with no room under it (a roof has a floor
// or the ground a storey below it; a bridge deck too — the walker is put beside them,
// not on them; paving laid on a lawn, or a terrace lower than the eye, is ground), with
// nothing over it up to the eye in the pick index (every object, roofs included: the
// collision index keeps only what a walker on the ground can reach, so inside a closed
// building its floor looked like open ground), and the body's radius around the eye is
// clear of walls. Candidates are tried on rings of growing radius around the fix, up
// to the accuracy (clamped), nearest first.

import type { Aabb, Vec3 } from '../engine/manifest';

/** The core's segment query, as the viewer's engine offers it. */
export interface SegmentQuery {
  /** First hit on the segment a→b: object id or −1; the point's y and normal's y in `hit`. */
  firstHit(ax: number, ay: number, az: number, bx: number, by: number, bz: number, hit: HitOut): number;
  isBlocked(ax: number, ay: number, az: number, bx: number, by: number, bz: number): boolean;
  /** Whether any object (the pick index: roofs, canopies) crosses the vertical from `fromY` down to `toY` at (x, z). */
  isCovered(x: number, z: number, fromY: number, toY: number): boolean;
}

export interface HitOut {
  y: number;
  normalY: number;
}

export interface GroundOptions {
  eyeHeightM: number;
  radiusM: number;
  /** Smallest and largest search radius, metres (the accuracy is clamped into it). */
  minSearchM: number;
  maxSearchM: number;
}

export const DEFAULT_GROUND: GroundOptions = { eyeHeightM: 1.7, radiusM: 0.25, minSearchM: 3, maxSearchM: 40 };

export type GroundResult =
  | { kind: 'ground'; feet: Vec3; distanceM: number }
  | { kind: 'outside'; distanceM: number }
  | { kind: 'no-ground' };

const MIN_UP_NORMAL = 0.6; // slopes up to ~53°

/** Distance in the horizontal plane from (x, z) to the box's footprint (0 inside). */
export function footprintDistance(b: Aabb, x: number, z: number): number {
  const dx = Math.max(b.min[0] - x, 0, x - b.max[0]);
  const dz = Math.max(b.min[2] - z, 0, z - b.max[2]);
  return Math.hypot(dx, dz);
}

export function isWalkable(q: SegmentQuery, bounds: Aabb, x: number, z: number, o: GroundOptions, hit: HitOut): number | null {
  const top = bounds.max[1] + 1;
  const bottom = bounds.min[1] - 1;
  if (q.firstHit(x, top, z, x, bottom, z, hit) < 0) return null;
  const y = hit.y;
  if (hit.normalY < MIN_UP_NORMAL) return null;
  const eye = y + o.eyeHeightM;
  if (q.firstHit(x, y - o.eyeHeightM, z, x, bottom, z, hit) >= 0) return null;
  if (q.isCovered(x, z, top, eye)) return null;
  const knee = y + 0.5;
  const r = o.radiusM + 0.05;
  for (const h of [eye, knee]) {
    if (
      q.isBlocked(x, h, z, x + r, h, z) ||
      q.isBlocked(x, h, z, x - r, h, z) ||
      q.isBlocked(x, h, z, x, h, z + r) ||
      q.isBlocked(x, h, z, x, h, z - r)
    ) {
      return null;
    }
  }
  if (q.isBlocked(x, y + 0.05, z, x, eye, z)) return null;
  return y;
}

/** The walkable ground for a fix at model (x, z) with `accuracyM` (GPS 1σ radius). */
export function snapToGround(
  q: SegmentQuery,
  bounds: Aabb,
  x: number,
  z: number,
  accuracyM: number,
  o: GroundOptions = DEFAULT_GROUND,
): GroundResult {
  const search = Math.min(o.maxSearchM, Math.max(o.minSearchM, Number.isFinite(accuracyM) ? accuracyM : o.maxSearchM));
  const outside = footprintDistance(bounds, x, z);
  if (outside > search) return { kind: 'outside', distanceM: outside };
  const hit: HitOut = { y: 0, normalY: 0 };
  const step = Math.max(0.5, search / 16);
  for (let r = 0; r <= search + 1e-9; r += step) {
    const count = r === 0 ? 1 : Math.max(8, Math.ceil((2 * Math.PI * r) / step));
    for (let k = 0; k < count; k++) {
      const a = (2 * Math.PI * k) / count;
      const cx = x + r * Math.cos(a);
      const cz = z + r * Math.sin(a);
      const y = isWalkable(q, bounds, cx, cz, o, hit);
      if (y !== null) return { kind: 'ground', feet: [cx, y, cz], distanceM: r };
    }
  }
  return outside > 0 ? { kind: 'outside', distanceM: outside } : { kind: 'no-ground' };
}
