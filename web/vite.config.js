// Relative base: the built page loads its assets as ./assets/..., so it works behind an
// SSH tunnel or any path prefix. The dev server proxies api/ to a running throwmap-server.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    chunkSizeWarningLimit: 1200,
    sourcemap: false,
  },
  server: {
    proxy: { '/api': process.env.THROWMAP_API ?? 'http://127.0.0.1:8080' },
  },
});
