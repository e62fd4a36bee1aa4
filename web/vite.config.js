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
    // The server answers only to its own Host and Origin (DNS-rebinding and cross-site
    // guards): the proxy sends the target's Host and drops the dev page's Origin.
    proxy: {
      '/api': {
        target: process.env.THROWMAP_API ?? 'http://127.0.0.1:8080',
        changeOrigin: true,
        configure: (proxy) => proxy.on('proxyReq', (req) => req.removeHeader('origin')),
      },
    },
  },
});
