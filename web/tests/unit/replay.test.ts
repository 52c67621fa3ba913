// Walk replay, natively and in WebAssembly (issue 4, item 8): the native walker tests
// replay crates/spatial/tests/traces/*.trace against the blob beside each trace and
// check the recorded `end` bit for bit; here the same traces run through the wasm core
// the viewer ships, which must reach the very same bits.

import * as fs from 'node:fs';
import * as path from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const TRACES = path.resolve(HERE, '../../../crates/spatial/tests/traces');
const PKG = path.resolve(HERE, '../../src/engine/pkg');

async function wasmCore() {
  const glue = path.join(PKG, 'meshwalk_wasm.js');
  if (!fs.existsSync(glue)) {
    throw new Error(`${glue} is missing: run tools/build-wasm.sh (make test does)`);
  }
  const wasm = await import(glue);
  wasm.initSync({ module: fs.readFileSync(path.join(PKG, 'meshwalk_wasm_bg.wasm')) });
  return wasm;
}

function sceneOf(trace: string): string {
  const line = trace.split('\n').find((l) => l.startsWith('scene '));
  if (!line) throw new Error('trace names no scene');
  return line.slice('scene '.length).trim();
}

describe('walk replay in WebAssembly', () => {
  const traces = fs.readdirSync(TRACES).filter((f) => f.endsWith('.trace')).sort();

  it('finds the native traces', () => {
    expect(traces.length).toBeGreaterThanOrEqual(3);
  });

  for (const file of traces) {
    it(`${file} ends on the native bits`, async () => {
      const { Core } = await wasmCore();
      const text = fs.readFileSync(path.join(TRACES, file), 'utf8');
      const core = new Core();
      core.loadCollision(fs.readFileSync(path.join(TRACES, `${sceneOf(text)}.collision.bin`)));
      const answer = new Float32Array(core.replayTrace(text));
      const bits = new Uint32Array(answer.buffer);
      expect(Array.from(bits.slice(0, 3))).toEqual(Array.from(bits.slice(3, 6)));
      core.free();
    });
  }
});
