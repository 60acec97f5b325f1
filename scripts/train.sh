#!/usr/bin/env bash
# npm run train: reproduce the shipped model end to end.
#   train default-mlp + default-transformer -> fit their GMMs -> export public/models/default -> tests/vectors
# Usage: bash scripts/train.sh [--skip-train]   (--skip-train reuses runs/<preset> that already have a checkpoint)
# Environment: INRMOTION_RUNS (default runs), INRMOTION_MODEL_OUT (default public/models/default),
#              INRMOTION_VECTORS_OUT (default tests/vectors).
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
log() { printf '[train] %s\n' "$*"; }
export PYTHONHASHSEED=0

# Both presets train side by side, 1 thread each (docs/training.md, "Reproducibility"): about 12 + 54 min of
# work in ~55 min on 2 idle cores. Epoch-true, so the result does not depend on the machine's load.
pids=()
for preset in default-mlp default-transformer; do
  run="$RUNS/$preset"
  if [ "$skip_train" = 1 ] && [ -f "$run/checkpoint.pt" ]; then
    log "reusing $run (--skip-train)"
  else
    log "training $preset -> $run (log: $run.log)"
    mkdir -p "$RUNS"
    "$PY" -m inrmotion train --preset "$preset" --out "$run" --no-progress > "$run.log" 2>&1 &
    pids+=($!)
  fi
done
for pid in "${pids[@]}"; do
  wait "$pid" || { log "a training run failed: see $RUNS/default-*.log"; exit 1; }
done
for preset in default-mlp default-transformer; do
  run="$RUNS/$preset"
  log "fitting GMMs -> $run/gmm/ (log: $run/gmm/fit_log.json)"
  "$PY" -m inrmotion fit --run "$run"
done

log "exporting -> $OUT"
"$PY" -m inrmotion export --run "$RUNS/default-mlp" --run "$RUNS/default-transformer" --out "$OUT" --name default
log "test vectors -> $VECTORS/"
"$PY" -m inrmotion.export.vectors --model "$OUT" --out "$VECTORS"

log "done:"
log "  runs:        $RUNS/default-mlp, $RUNS/default-transformer (config, checkpoint, losses, summary, gmm/)"
log "  model:       $OUT ($(du -sh "$OUT" | cut -f1); manifest: $OUT/manifest.json)"
log "  vectors:     $VECTORS/{prng,sampling,fk,decoder}.json"
log "  try it:      npm start"
