import path from 'node:path';
import { defineConfig } from 'vite';

// The demo imports the package by name: Node's self-reference resolves 'lambdatwist' and
// 'lambdatwist/three' to this repository's dist/ (built by `npm run build`). Two pages: the
// P3P demo (index.html) and the live marker AR page (marker.html); public/ holds the printable
// marker.
export default defineConfig({
  root: __dirname,
  base: './',
  optimizeDeps: { exclude: ['lambdatwist'] },
  build: {
    outDir: '../build/demo',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1000,
    rollupOptions: {
      input: { index: path.join(__dirname, 'index.html'), marker: path.join(__dirname, 'marker.html') },
    },
  },
  oxc: { target: 'es2022' }, // Vite 8 transforms with Oxc (its `esbuild` option is deprecated and typed without target)
});
