#!/usr/bin/env python3
"""`convo simulate` done the plain way, as the competitor of issue 11's batch target:
every pair's output by `scipy.signal.fftconvolve` of its input column with its kernel,
summed per output, integrated `order` times, written as `convo simulate` writes OUT.csv.

    python3 tools/bench/scipy_simulate.py SET IN.csv -o OUT.csv

Reads the set as the README's "Signature sets" format section documents it (no convo
code): `manifest.toml` (pairs: input, output, taps, order, offset; outputs: order) and
`kernels.bin` (little-endian f64, pair after pair at its offset), or `kernels.csv` when
the binary is absent. IN.csv: header `t` then input names (an input without a column is
zero); row n holds F_n. OUT.csv row N is G_N = Σ_{K≤N} F_K·w[N−K] (stored-form kernel
w), summed r times for an output of integration order r, labelled t = t0 + N·dt.

Needs numpy and scipy (`pip install scipy`); a benchmark tool, not a test.
"""

import time

_START = time.perf_counter()

import argparse  # noqa: E402 (timed from the start)
import json  # noqa: E402
import sys  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.signal import fftconvolve  # noqa: E402

_IMPORTED = time.perf_counter()


def load_set(path):
    """(manifest, {pair index: stored kernel})."""
    path = Path(path)
    with open(path / "manifest.toml", "rb") as f:
        man = tomllib.load(f)
    if "tail" in man or any("tail" in p for p in man["pairs"]):
        sys.exit(f"{path}: the set has a modal tail, which this reference does not read")
    pairs = man["pairs"]
    kernels = {}
    bin_path = path / "kernels.bin"
    if bin_path.exists():
        data = np.fromfile(bin_path, dtype="<f8")
        for i, p in enumerate(pairs):
            start = p["offset"] // 8
            kernels[i] = data[start:start + p["taps"]]
    else:
        with open(path / "kernels.csv") as f:
            header = f.readline().strip().split(",")
        cols = np.genfromtxt(path / "kernels.csv", delimiter=",", skip_header=1)
        cols = cols.reshape(len(cols), -1)
        for i, p in enumerate(pairs):
            kernels[i] = cols[:p["taps"], header.index(p["column"])]
    return man, kernels


def read_inputs(path, names):
    with open(path) as f:
        header = [h.strip() for h in f.readline().strip().split(",")]
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    u = np.zeros((len(rows), len(names)))
    for j, name in enumerate(names):
        if name in header:
            u[:, j] = rows[:, header.index(name)]
    return rows[:, 0], u


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("set")
    ap.add_argument("input")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--phases", action="store_true",
                    help="print the seconds of each phase as JSON on stderr")
    a = ap.parse_args()
    phases = {"import": _IMPORTED - _START}
    t0 = time.perf_counter()
    man, kernels = load_set(a.set)
    in_names = [c["name"] for c in man["inputs"]]
    out_names = [c["name"] for c in man["outputs"]]
    t, u = read_inputs(a.input, in_names)
    t1 = time.perf_counter()
    n = len(t)
    y = np.zeros((n, len(out_names)))
    for i, p in enumerate(man["pairs"]):
        j, o = in_names.index(p["input"]), out_names.index(p["output"])
        y[:, o] += fftconvolve(u[:, j], kernels[i])[:n]
    for o, c in enumerate(man["outputs"]):
        for _ in range(int(c.get("order", 0))):
            y[:, o] = np.cumsum(y[:, o])
    t2 = time.perf_counter()
    labels = t[0] + np.arange(n) * man["dt"]
    np.savetxt(a.output, np.column_stack([labels, y]), delimiter=",", fmt="%.17g",
               header=",".join(["t"] + out_names), comments="")
    if a.phases:
        phases.update(read=t1 - t0, convolve=t2 - t1, write=time.perf_counter() - t2)
        print(json.dumps(phases), file=sys.stderr)


if __name__ == "__main__":
    main()
