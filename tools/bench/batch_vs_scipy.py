#!/usr/bin/env python3
"""Issue 11's batch target, measured: `convo simulate SET IN.csv` against
`scipy_simulate.py` (scipy.signal.fftconvolve per pair) on the same files, each timed
as a whole process (start-up, reading, computing, writing), runs alternated so both see
the same load; prints the median wall time of each, the ratio, user+sys CPU time, the
load average, and the largest difference between the two outputs.

    python3 tools/bench/batch_vs_scipy.py --set S.set --input IN.csv [--convo BIN] [--runs 5]

Usually run by `tools/bench/batch_vs_scipy.sh`, which makes the 72 × 7000 set first.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def timed(cmd):
    """(wall s, user+sys s of the child, its stderr) of one whole process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, r.stderr


def read_out(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", required=True)
    ap.add_argument("--input", required=True)
    ap.add_argument("--convo", default=str(HERE.parents[1] / "target/release/convo"))
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="convo-batch-") as tmp:
        out_c, out_s = Path(tmp, "convo.csv"), Path(tmp, "scipy.csv")
        convo = [a.convo, "simulate", "--set", a.set, "--input", a.input, "--output", str(out_c)]
        scipy = [sys.executable, str(HERE / "scipy_simulate.py"), a.set, a.input, "-o", str(out_s),
                 "--phases"]
        load0 = os.getloadavg()
        runs = {"convo": [], "scipy": []}
        for _ in range(a.runs):
            runs["convo"].append(timed(convo))
            runs["scipy"].append(timed(scipy))
        load1 = os.getloadavg()
        hc, yc = read_out(out_c)
        hs, ys = read_out(out_s)
    if hc != hs or yc.shape != ys.shape:
        sys.exit(f"the outputs differ in layout: {hc} {yc.shape} against {hs} {ys.shape}")
    diff = np.abs(yc[:, 1:] - ys[:, 1:]).max()
    scale = np.abs(ys[:, 1:]).max()
    med = {k: statistics.median(w for w, _, _ in v) for k, v in runs.items()}
    cpu = {k: statistics.median(c for _, c, _ in v) for k, v in runs.items()}
    phases = [json.loads(e.strip().splitlines()[-1]) for _, _, e in runs["scipy"]]
    print(f"set {a.set}, input {a.input} ({len(yc)} rows), {a.runs} runs each, alternated")
    print(f"load average {load0[0]:.2f} before, {load1[0]:.2f} after ({os.cpu_count()} CPUs)")
    print(f"{'process':<40} {'wall median':>12} {'min':>9} {'max':>9} {'user+sys':>9}")
    for k, label in (("convo", "convo simulate (block FFT)"), ("scipy", "scipy fftconvolve per pair")):
        w = [x for x, _, _ in runs[k]]
        print(f"{label:<40} {med[k]:>11.3f}s {min(w):>8.3f}s {max(w):>8.3f}s {cpu[k]:>8.3f}s")
    print(f"scipy / convo: {med['scipy'] / med['convo']:.2f}x wall (medians), "
          f"{cpu['scipy'] / cpu['convo']:.2f}x CPU")
    print("scipy's phases (median s, in-process): " + ", ".join(
        f"{p} {statistics.median(ph[p] for ph in phases):.3f}" for p in phases[0]))
    print(f"scipy's convolution alone / convo's whole process: "
          f"{statistics.median(ph['convolve'] for ph in phases) / med['convo']:.2f}x")
    print(f"largest difference {diff:.3e} ({diff / scale:.1e} of the largest |output|, {scale:.3e})")


if __name__ == "__main__":
    main()
