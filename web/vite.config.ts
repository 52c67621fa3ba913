import { defineConfig } from 'vite';

// Relative base: the built viewer is copied into any SITE folder and served from
// wherever that folder is hosted, beside manifest.json.
export default defineConfig({
  base: './',
  build: {
    target: 'es2022',
    outDir: 'dist',
    emptyOutDir: true,
    // The wasm module is fetched as a file (wasm-bindgen's `new URL(…, import.meta.url)`),
    // never inlined as base64.
    assetsInlineLimit: 0,
    chunkSizeWarningLimit: 1024,
  },
  server: { host: '127.0.0.1' },
});
