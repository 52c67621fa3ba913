import { defineConfig } from 'vitest/config';

// Browser tests: one file at a time, one browser, bounded in time (software GL is slow).
// MESHWALK_BENCH=1 runs the benchmark (tests/e2e/*.bench-e2e.ts) instead of the tests.
export default defineConfig({
  test: {
    root: new URL('../..', import.meta.url).pathname,
    include: process.env.MESHWALK_BENCH ? ['tests/e2e/**/*.bench-e2e.ts'] : ['tests/e2e/**/*.e2e.ts'],
    environment: 'node',
    fileParallelism: false,
    testTimeout: process.env.MESHWALK_BENCH ? 600_000 : 60_000,
    hookTimeout: 240_000,
  },
});
