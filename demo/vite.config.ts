import { defineConfig } from 'vite';

// The demo imports the package by name: Node's self-reference resolves 'lambdatwist' and
// 'lambdatwist/three' to this repository's dist/ (built by `npm run build`).
export default defineConfig({
  root: __dirname,
  base: './',
  optimizeDeps: { exclude: ['lambdatwist'] },
  build: { outDir: '../build/demo', emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 1000 },
  esbuild: { target: 'es2022' },
});
