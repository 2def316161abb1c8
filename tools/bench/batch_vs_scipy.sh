#!/usr/bin/env bash
# Issue 11's batch target: `convo simulate` of the 72 × 7000 set (the engine benches'
# set (b), 1 kHz) over 20 000 cycles against scipy.signal.fftconvolve per pair, whole
# process each (tools/bench/README.md).
#
#   pip install scipy                        # numpy too; once (not needed by CI)
#   bash tools/bench/batch_vs_scipy.sh [--runs 5] [--cycles 20000]
#
# Builds the release binary if CONVO_BIN is not given (cargo build --release -p
# convo-cli), writes the set and IN.csv with the convo-signatures example bench_sets
# into a temporary folder (removed at the end), then runs batch_vs_scipy.py.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=5 cycles=20000
while [ $# -gt 0 ]; do
    case "$1" in
        --runs) runs=$2; shift 2 ;;
        --cycles) cycles=$2; shift 2 ;;
        *) echo "usage: $0 [--runs N] [--cycles N]" >&2; exit 2 ;;
    esac
done
PY="${PYTHON:-python3}"
"$PY" -c 'import numpy, scipy' 2>/dev/null || { echo "needs numpy and scipy: pip install scipy" >&2; exit 1; }
if [ -z "${CONVO_BIN:-}" ]; then
    cargo build --quiet --release -p convo-cli
    CONVO_BIN="$(cargo metadata --format-version 1 --no-deps |
        "$PY" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/convo"
fi
work=$(mktemp -d /tmp/convo-batch-vs-scipy.XXXXXX)
trap 'rm -rf "$work"' EXIT
cargo run --quiet -p convo-signatures --example bench_sets -- "$work" --only b --cycles "$cycles"
"$PY" tools/bench/batch_vs_scipy.py --set "$work/b_6dof_72x7000.set" \
    --input "$work/b_6dof_72x7000-in.csv" --convo "$CONVO_BIN" --runs "$runs"
"$CONVO_BIN" --version 2>/dev/null || true
