/// <reference types="vitest/config" />
import { defineConfig } from "vite";

// The built app is served by `kinegraph studio` at `/` and `/p/{id}`; its assets live
// under `/static/`, an absolute base, so they load from any page path.
export default defineConfig({
  base: "/static/",
  build: {
    outDir: "../kinegraph/studio/static",
    emptyOutDir: true,
    target: "es2022",
    chunkSizeWarningLimit: 1200,
  },
  server: {
    // `npm run dev` against a running `kinegraph studio` on its default port
    proxy: {
      "/api": "http://127.0.0.1:8600",
      "/yjs": { target: "ws://127.0.0.1:8600", ws: true },
    },
  },
  test: {
    include: ["test/**/*.test.ts"],
    environment: "node",
  },
});
