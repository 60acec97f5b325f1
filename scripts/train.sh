#!/usr/bin/env bash
# npm run train: reproduce the shipped model end to end.
#   train default-mlp + default-transformer (side by side), then default-actor (the ACTOR baseline) on the core
#   the MLP frees -> fit the INR runs' GMMs -> pack all three into reports/shipped-runs/ -> export
#   public/models/default (with ACTOR) -> tests/vectors. The reports: README, "Reproduce the shipped reports".
# Usage: bash scripts/train.sh [--skip-train]   (--skip-train reuses runs/<preset> that already have a checkpoint)
# Environment: INRMOTION_RUNS (default runs), INRMOTION_MODEL_OUT (default public/models/default),
#              INRMOTION_VECTORS_OUT (default tests/vectors), INRMOTION_PACKED_OUT (default reports/shipped-runs).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh python

skip_train=0
for arg in "$@"; do
  case "$arg" in
    --skip-train) skip_train=1 ;;
    *) echo "train.sh: unknown argument '$arg' (expected --skip-train)" >&2; exit 2 ;;
  esac
done

PY="$ROOT/python/.venv/bin/python"
RUNS="${INRMOTION_RUNS:-runs}"
OUT="${INRMOTION_MODEL_OUT:-public/models/default}"
VECTORS="${INRMOTION_VECTORS_OUT:-tests/vectors}"
PACKED="${INRMOTION_PACKED_OUT:-reports/shipped-runs}"
log() { printf '[train] %s\n' "$*"; }
export PYTHONHASHSEED=0

# The INR presets train side by side, 1 thread each (docs/training.md, "Reproducibility"): about 12 + 56 min of
# work on 2 idle cores; ACTOR (~45 min) starts when the MLP is done. Epoch-true, so the result does not depend
# on the machine's load.
train() {  # preset -> runs/<preset> (skipped with --skip-train when a checkpoint exists)
  local run="$RUNS/$1"
  if [ "$skip_train" = 1 ] && [ -f "$run/checkpoint.pt" ]; then
    log "reusing $run (--skip-train)"
    return 0
  fi
  log "training $1 -> $run (log: $run.log)"
  mkdir -p "$RUNS"
  "$PY" -m inrmotion train --preset "$1" --out "$run" --no-progress > "$run.log" 2>&1
}
(train default-mlp && train default-actor) & first=$!
train default-transformer & second=$!
wait "$first" && wait "$second" || { log "a training run failed: see $RUNS/default-*.log"; exit 1; }
for preset in default-mlp default-transformer; do
  run="$RUNS/$preset"
  log "fitting GMMs -> $run/gmm/ (log: $run/gmm/fit_log.json)"
  "$PY" -m inrmotion fit --run "$run"
done
for preset in default-mlp default-transformer default-actor; do
  log "packing $RUNS/$preset -> $PACKED/$preset"
  rm -rf "$PACKED/$preset"
  "$PY" -m inrmotion pack --run "$RUNS/$preset" --out "$PACKED/$preset"
done

log "exporting -> $OUT"
"$PY" -m inrmotion export --run "$RUNS/default-mlp" --run "$RUNS/default-transformer" \
  --actor-run "$RUNS/default-actor" --out "$OUT" --name default --force --replace-shipped
log "test vectors -> $VECTORS/"
"$PY" -m inrmotion vectors --model "$OUT" --out "$VECTORS"

log "done:"
log "  runs:        $RUNS/default-{mlp,transformer,actor} (config, checkpoint, losses, summary, gmm/)"
log "  packed:      $PACKED/default-{mlp,transformer,actor} (commit these: fit/evaluate/export read them)"
log "  model:       $OUT ($(du -sh "$OUT" | cut -f1); manifest: $OUT/manifest.json)"
log "  vectors:     $VECTORS/{prng,sampling,fk,decoder}.json"
log "  try it:      npm start"
