// Benchmark (npm run bench): on the demo campus in headless Chromium (software GL),
// frame time along one scripted walk with culling + LOD on and with both off, in the
// same run; and the time from navigation to the first complete coarse view.
//
// The walk is recorded once with real key presses (W and the arrows) and replayed as
// waypoints (window.meshwalk.setPosition) in each mode, after a warm-up pass that
// fetches every level the mode needs, so both modes draw the same views from a full
// cache. Frame time is the mean interval between animation frames (vsync off).
// Results: printed, and written to web/test-results/bench.json.

import { execFileSync, type ChildProcess } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, expect, it } from 'vitest';
import { RESULTS, ROOT, WEB, launchPhone, openViewer, serve, sleep, type Phone } from './harness';

let url = '';
let server: ChildProcess | undefined;
const FRAMES = 6;

function meshwalkBin(): string {
  if (process.env.MESHWALK_BIN) return process.env.MESHWALK_BIN;
  const release = path.join(ROOT, 'target/release/meshwalk');
  if (fs.existsSync(release)) return release;
  execFileSync(process.env.CARGO ?? 'cargo', ['build', '--release', '-q', '-p', 'meshwalk-cli'], { cwd: ROOT, stdio: 'inherit' });
  return release;
}

beforeAll(async () => {
  const meshwalk = meshwalkBin();
  let site = process.env.MESHWALK_SITE;
  if (!site) {
    site = path.join(os.tmpdir(), 'meshwalk-bench-demo');
    execFileSync(meshwalk, ['demo', '--no-serve', '-o', site, '--viewer', path.join(WEB, 'dist')], { stdio: 'inherit' });
  }
  const s = await serve(meshwalk, site);
  url = s.url;
  server = s.server;
}, 600_000);

afterAll(() => {
  server?.kill();
});

type Waypoint = { x: number; y: number; z: number; heading: number };

async function frameTimes(phone: Phone, frames: number): Promise<number[]> {
  return phone.page.evaluate(
    (n) =>
      new Promise<number[]>((resolve) => {
        const ts: number[] = [];
        const f = (t: number): void => {
          ts.push(t);
          if (ts.length < n + 1) requestAnimationFrame(f);
          else resolve(ts.slice(1).map((v, i) => v - ts[i]!));
        };
        requestAnimationFrame(f);
      }),
    frames,
  );
}

async function idle(phone: Phone, timeoutMs: number): Promise<void> {
  await phone.page
    .waitForFunction(() => window.meshwalk!.loading.state === 'complete', null, { timeout: timeoutMs })
    .catch(() => {});
}

async function record(phone: Phone): Promise<Waypoint[]> {
  const points: Waypoint[] = [];
  const sample = async (): Promise<void> => {
    const p = await phone.page.evaluate(() => ({ p: window.meshwalk!.position, h: window.meshwalk!.heading }));
    points.push({ x: p.p[0], y: p.p[1], z: p.p[2], heading: p.h });
  };
  const k = phone.page.keyboard;
  // Forward, a turn to the right, forward, a turn to the left, forward: ~20 m of campus.
  for (const [key, ms] of [['KeyW', 3000], ['ArrowRight', 700], ['KeyW', 3000], ['ArrowLeft', 1400], ['KeyW', 3000]] as const) {
    await k.down(key);
    const end = Date.now() + ms;
    while (Date.now() < end) {
      await sample();
      await sleep(900);
    }
    await k.up(key);
  }
  return points;
}

async function measure(phone: Phone, path: Waypoint[], culling: boolean, lod: boolean) {
  await phone.page.evaluate(([c, l]) => window.meshwalk!.configure({ culling: c, lod: l }), [culling, lod] as const);
  // Warm-up: every level this mode wants along the walk.
  for (const w of path) {
    await phone.page.evaluate((p) => window.meshwalk!.setPosition(p.x, p.z, { y: p.y, headingDeg: p.heading }), w);
    await frameTimes(phone, 2);
    await idle(phone, 20000);
  }
  const times: number[] = [];
  let triangles = 0;
  let drawCalls = 0;
  let cullMs = 0;
  for (const w of path) {
    await phone.page.evaluate((p) => window.meshwalk!.setPosition(p.x, p.z, { y: p.y, headingDeg: p.heading }), w);
    await frameTimes(phone, 2);
    times.push(...(await frameTimes(phone, FRAMES)));
    const s = await phone.page.evaluate(() => window.meshwalk!.stats);
    triangles += s.triangles;
    drawCalls += s.drawCalls;
    cullMs += s.cullMs;
  }
  const sorted = [...times].sort((a, b) => a - b);
  const n = path.length;
  return {
    meanMs: times.reduce((a, b) => a + b, 0) / times.length,
    medianMs: sorted[Math.floor(sorted.length / 2)]!,
    p95Ms: sorted[Math.floor(sorted.length * 0.95)]!,
    triangles: Math.round(triangles / n),
    drawCalls: Math.round(drawCalls / n),
    cullMs: cullMs / n,
  };
}

it('culling + LOD make the scripted walk ≥ 3× faster; the first coarse view comes in < 2 s', async () => {
  const firstViews: number[] = [];
  for (let i = 0; i < 3; i++) {
    const phone = await launchPhone();
    await phone.page.goto(`${url}?dpr=1`);
    await phone.page.waitForFunction(() => window.meshwalk?.loading.firstViewMs != null, null, { timeout: 60000 });
    firstViews.push(await phone.page.evaluate(() => window.meshwalk!.loading.firstViewMs!));
    await phone.close();
  }
  const phone = await launchPhone({ benchmark: true });
  await openViewer(phone, url, '?dpr=1');
  const stats0 = await phone.page.evaluate(() => window.meshwalk!.stats);
  const walk = await record(phone);
  const on = await measure(phone, walk, true, true);
  const memoryOn = await phone.page.evaluate(() => {
    const s = window.meshwalk!.stats;
    return { total: s.memoryBytes, gpu: s.gpuBytes, wasm: s.wasmBytes, jsHeap: s.jsHeapBytes };
  });
  const cullingOnly = await measure(phone, walk, true, false);
  const lodOnly = await measure(phone, walk, false, true);
  const off = await measure(phone, walk, false, false);
  const memory = await phone.page.evaluate(() => window.meshwalk!.stats.memoryBytes);
  await phone.close();
  const firstViewMs = [...firstViews].sort((a, b) => a - b)[1]!;
  const result = {
    device: 'headless Chromium, SwiftShader (software GL), 390×844 CSS px drawn at DPR 1',
    scene: { objects: stats0.objects, trianglesFullDetail: stats0.trianglesTotal },
    waypoints: walk.length,
    framesPerWaypoint: FRAMES,
    cullingAndLodOn: on,
    cullingOnly,
    lodOnly,
    cullingAndLodOff: off,
    speedup: off.meanMs / on.meanMs,
    firstCoarseViewMs: { median: firstViewMs, runs: firstViews },
    memoryAfterWalkCullingAndLodOn: memoryOn,
    memoryBytesAfterBothWalks: memory,
  };
  fs.mkdirSync(RESULTS, { recursive: true });
  fs.writeFileSync(path.join(RESULTS, 'bench.json'), JSON.stringify(result, null, 2));
  console.log(JSON.stringify(result, null, 2));
  expect(result.speedup).toBeGreaterThanOrEqual(3);
  expect(firstViewMs).toBeLessThan(2000);
});
