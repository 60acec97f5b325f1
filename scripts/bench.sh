#!/usr/bin/env bash
# npm run bench: browser speed in headless Chromium (reported, not gating CI) with native baselines of the same
# decoders in the same run (PyTorch eager and onnxruntime in python/.venv). Builds the app, serves it,
# measures, writes docs/performance-browser.json and the "## Browser" section of docs/performance.md; then
# `inrmotion bench cli` times the command line's --help and argument errors (python/benchmarks/bench_cli.json).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh python node browser
# A private build: other work in this tree may rebuild dist/ while the benchmark runs.
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
npx vite build --logLevel warn --outDir "$OUT/dist" --emptyOutDir
# --baseline REV: also build commit REV (its app and model folder) and alternate cold loads of both builds.
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --baseline) mkdir -p "$OUT/base"; git archive "$2" | tar -x -C "$OUT/base"; ln -s "$ROOT/node_modules" "$OUT/base/node_modules"
                (cd "$OUT/base" && npx vite build --logLevel warn --outDir "$OUT/base-dist" --emptyOutDir)
                args+=(--baseline-dist "$OUT/base-dist" --baseline-rev "$2"); shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
node scripts/bench-browser.mjs --dist "$OUT/dist" "${args[@]}"
# The command line's start-up (--help, argument errors): python/benchmarks/bench_cli.json, docs/performance.md.
# Not with --only (one browser measurement).
[[ " ${args[*]-} " == *" --only "* ]] || python/.venv/bin/python -m inrmotion bench cli
