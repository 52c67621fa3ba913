// Fetching the package: the manifest, the two blobs and the coarse bundle first (one
// request gives a complete view, docs/FORMAT.md), then finer bundles as the view asks
// for them — nearest objects first, a few requests at a time.

import type { Manifest } from './manifest';

/** Reads a response body, reporting bytes as they arrive. */
export async function fetchBytes(url: string, onBytes: (n: number) => void): Promise<Uint8Array> {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  if (!res.body) {
    const buf = new Uint8Array(await res.arrayBuffer());
    onBytes(buf.byteLength);
    return buf;
  }
  const reader = res.body.getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    total += value.byteLength;
    onBytes(value.byteLength);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) {
    out.set(c, at);
    at += c.byteLength;
  }
  return out;
}

const NONE = 0;
const LOADING = 1;
const LOADED = 2;
const FAILED = 3;

/**
 * Tries a file gets before it is given up on, and the wait before the second: doubled
 * for each later one (1, 2, 4 s). A phone network drops a request now and then, and a
 * file given up on at its first failure left its objects coarse for the whole visit.
 */
export const MAX_ATTEMPTS = 4;
export const FIRST_RETRY_MS = 1000;

/** The refinement queue: each frame the viewer says which files it wants and how badly. */
export class FileQueue {
  private readonly state: Uint8Array;
  private readonly priority: Float64Array;
  private readonly wantedList: number[] = [];
  active = 0;
  /** Files fetched and adopted, bytes of them. */
  loadedFiles = 0;
  loadedBytes = 0;
  /** Files given up on after [`MAX_ATTEMPTS`] failed tries. */
  failures = 0;
  private readonly attempts: Uint8Array;
  /** When each failed file may be tried again (`now()` time, ms). */
  private readonly retryAt: Float64Array;

  constructor(
    private readonly manifest: Manifest,
    private readonly load: (file: number) => Promise<void>,
    readonly maxActive = 4,
    private readonly now: () => number = () => performance.now(),
  ) {
    this.state = new Uint8Array(manifest.files.length);
    this.priority = new Float64Array(manifest.files.length).fill(Infinity);
    this.attempts = new Uint8Array(manifest.files.length);
    this.retryAt = new Float64Array(manifest.files.length);
  }

  isLoaded(file: number): boolean {
    return this.state[file] === LOADED;
  }

  /** Marks a file loaded by someone else (the coarse bundle). */
  markLoaded(file: number): void {
    if (this.state[file] !== LOADED) {
      this.state[file] = LOADED;
      this.loadedFiles++;
      this.loadedBytes += this.manifest.files[file]?.bytes ?? 0;
    }
  }

  /** Forgets every file (they are fetched again as the view wants them). */
  reset(): void {
    this.state.fill(NONE);
    this.loadedFiles = 0;
    this.loadedBytes = 0;
    this.generation++;
  }

  /** Bumped by reset: a fetch started before it does not mark its file loaded. */
  private generation = 0;

  /** Marks a file no longer (wholly) loaded: its nodes were evicted. */
  markUnloaded(file: number): void {
    if (this.state[file] === LOADED) {
      this.state[file] = NONE;
      this.loadedFiles--;
    }
  }

  /** Starts a frame's wishes. */
  begin(): void {
    for (const f of this.wantedList) this.priority[f] = Infinity;
    this.wantedList.length = 0;
  }

  /** Asks for `file`; lower `priority` (distance, m) is fetched sooner. */
  want(file: number, priority: number): void {
    if (this.state[file] !== NONE) return;
    const p = this.priority[file]!;
    if (p === Infinity) this.wantedList.push(file);
    if (priority < p) this.priority[file] = priority;
  }

  /** Files wanted this frame and not yet loaded or loading. */
  get pending(): number {
    return this.wantedList.length;
  }

  /** Files the view still waits for: loading, or wanted and not yet started. */
  get outstanding(): number {
    return this.active + this.wantedList.filter((f) => this.state[f] === NONE).length;
  }

  /** Starts the most wanted fetches, up to `maxActive` at once. */
  pump(): void {
    const now = this.now();
    while (this.active < this.maxActive) {
      let best = -1;
      let bestP = Infinity;
      for (const f of this.wantedList) {
        const p = this.priority[f]!;
        if (this.state[f] === NONE && p < bestP && this.retryAt[f]! <= now) {
          best = f;
          bestP = p;
        }
      }
      if (best < 0) return;
      this.state[best] = LOADING;
      this.active++;
      const generation = this.generation;
      this.load(best).then(
        () => {
          this.active--;
          if (generation === this.generation) this.markLoaded(best);
        },
        (e: unknown) => {
          this.active--;
          if (generation !== this.generation) return;
          const attempts = ++this.attempts[best]!;
          const path = this.manifest.files[best]?.path;
          if (attempts >= MAX_ATTEMPTS) {
            this.state[best] = FAILED;
            this.failures++;
            console.warn(`meshwalk: ${path}: ${String(e)}; given up after ${attempts} tries`);
            return;
          }
          this.state[best] = NONE;
          this.retryAt[best] = this.now() + FIRST_RETRY_MS * 2 ** (attempts - 1);
          console.warn(`meshwalk: ${path}: ${String(e)}; trying again`);
        },
      );
    }
  }
}
