#!/usr/bin/env bash
# Regenerate src/api/schema.ts from the backend's OpenAPI (stable operation ids).
# Run after a backend route or schema changes: npm run gen:api
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="$tmp/openapi.json"
../.venv/bin/python - "$out" <<'PY'
import json, sys, tempfile
from gyroqual.api.app import create_app
from gyroqual.settings import Settings
with tempfile.TemporaryDirectory() as db:
    app = create_app(Settings(database_url=f"sqlite:///{db}/openapi.db"))
    json.dump(app.openapi(), open(sys.argv[1], "w"), indent=1)
PY
npx openapi-typescript "$out" -o src/api/schema.ts
