// After `vite build`: a `<file>.gz` beside each compressible file of dist/ (gzip level 9, done
// once per build), which FastAPI sends with `Content-Encoding: gzip` to a client that accepts
// gzip (backend/gyroqual/api/app.py mount_frontend). Text formats only: images and fonts are
// compressed already; below 1 kB gzip buys nothing (the server's own threshold,
// backend/gyroqual/api/compression.py).
import { readdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { gzipSync } from "node:zlib";

const PRECOMPRESS = /\.(js|mjs|css|html|svg|json|txt|map)$/;
const MIN_BYTES = 1024;
const dist = new URL("../dist/", import.meta.url).pathname;

let plain = 0;
let packed = 0;
for (const entry of readdirSync(dist, { recursive: true, withFileTypes: true })) {
  const path = join(entry.parentPath, entry.name);
  if (!entry.isFile() || !PRECOMPRESS.test(path)) continue;
  const body = readFileSync(path);
  if (body.length < MIN_BYTES) continue;
  const gz = gzipSync(body, { level: 9 });
  writeFileSync(`${path}.gz`, gz);
  plain += body.length;
  packed += gz.length;
}
console.log(`precompressed dist/: ${plain} bytes -> ${packed} bytes gzip`);
