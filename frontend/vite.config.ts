/// <reference types="vitest/config" />
import react from "@vitejs/plugin-react";
import { defineConfig } from "vite";

// `npm run dev` proxies the API to a backend on :8000; `make frontend` builds dist/ which
// FastAPI serves at / (api/app.py mount_frontend).
export default defineConfig({
  plugins: [react()],
  server: { proxy: { "/api": "http://127.0.0.1:8000" } },
  build: { outDir: "dist", emptyOutDir: true, chunkSizeWarningLimit: 5000 },
  test: { include: ["src/**/*.test.ts"], environment: "node" },
});
