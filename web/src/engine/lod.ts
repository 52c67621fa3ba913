// LOD switching with hysteresis, so that an object standing at a threshold distance does
// not flicker between two levels.
//
// The core chooses, per visible object, `tight`: the coarsest level whose projected
// error is within the tolerance T, and `loose`: the same at T·(1 + h). Levels are
// indexed finest first, so tight ≤ loose. An object keeps its current level while that
// level lies in [tight, loose]: it coarsens only once the next coarser level fits T (not
// merely T·(1 + h)), and refines only once its level no longer fits even T·(1 + h). Once
// it switches it goes to `tight`, a factor (1 + h) in distance away from the switch back.

/** The level to draw next, given the current one (−1: none yet). */
export function nextLevel(current: number, tight: number, loose: number): number {
  if (current < 0) return tight;
  return current >= tight && current <= loose ? current : tight;
}

/**
 * The level to draw while `desired` may not be loaded yet (`levels[l]` non-null when
 * level l is loaded): `desired` if loaded, else the
 * nearest coarser loaded level, else the nearest finer one; −1 when none is loaded.
 */
export function bestLoaded(desired: number, levels: ArrayLike<unknown>): number {
  const count = levels.length;
  for (let l = desired; l < count; l++) if (levels[l] != null) return l;
  for (let l = Math.min(desired, count) - 1; l >= 0; l--) if (levels[l] != null) return l;
  return -1;
}
