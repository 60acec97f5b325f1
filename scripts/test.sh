#!/usr/bin/env bash
# The one test command (npm test): set-up, then every suite. Exits non-zero if any suite fails.
# Each runner keeps its own output (and final line); a closing summary lists every suite's passed / failed /
# skipped counts and each skipped test with its reason (scripts/test_summary.py), so a green run shows what it
# did not check.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh || { echo "set-up failed" >&2; exit 1; }

REPORTS="$(mktemp -d "${TMPDIR:-/tmp}/inrmotion-test-reports.XXXXXX")"
trap 'rm -rf "$REPORTS"' EXIT
status=0
results=()
run_suite() {
  local name="$1"; shift
  echo
  echo "=== $name: $* ==="
  if "$@"; then echo "=== $name: passed ==="; results+=("$name=passed")
  else echo "=== $name: FAILED ==="; status=1; results+=("$name=FAILED"); fi
}

export PYTHONHASHSEED=0
# -rs: pytest's own summary names each skip's reason too
run_suite pytest python/.venv/bin/python -m pytest tests/python -q -rs --junitxml="$REPORTS/pytest.xml"
vitest_run() {  # the JSON reporter's "report written" line would follow vitest's own final lines: drop it
  # (through a pipe vitest sees no terminal: keep its colours when there is one; FORCE_COLOR="" would force them)
  if [ -t 1 ] && [ -z "${NO_COLOR+x}" ]; then export FORCE_COLOR="${FORCE_COLOR:-1}"; fi
  npx vitest run --reporter=default --reporter=json --outputFile.json="$REPORTS/vitest.json" \
    | grep -v --line-buffered '^JSON report written to '
}
run_suite vitest vitest_run
run_suite typecheck npx tsc --noEmit -p tsconfig.json
run_suite ruff python/.venv/bin/ruff check python/  # python/ruff.toml: zero findings
# The config's reporter (line on CI, list elsewhere) plus a JSON report for the summary.
export PLAYWRIGHT_JSON_OUTPUT_NAME="$REPORTS/playwright.json"
run_suite playwright npx playwright test --reporter="$([ -n "${CI:-}" ] && echo line || echo list),json"

echo
suites=()
for r in "${results[@]}"; do
  case "$r" in typecheck=*|ruff=*) suites+=("$r") ;; *) suites+=("${r%%=*}") ;; esac
done
python/.venv/bin/python scripts/test_summary.py "$REPORTS" "${suites[@]}" || echo "(the summary could not be printed)"
echo
if [ "$status" = 0 ]; then echo "all suites passed"; else echo "some suites FAILED"; fi
exit "$status"
