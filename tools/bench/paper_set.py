#!/usr/bin/env python3
"""Issue 11's target "the paper's application (18 pairs, 2–7 s, 25 Hz): unchanged or
faster", and the planner's choice against the direct form on it, measured with
`convo bench` (release binary) on two sets:

* the hover example, `convo build examples/hover-vtol.json --tol 1e-3` (the root README's
  first set: 12 pairs, 1419 taps, 25 Hz);
* the engine benches' set (a), 18 pairs of 50–175 taps (1688), 25 Hz, written by the
  convo-signatures example `bench_sets` (`--set-a DIR/a_paper_18x25Hz.set` to give one).

    python3 tools/bench/paper_set.py [--convo target/release/convo] [--cycles 20000] [--runs 3]

For each set and run: `convo bench SET --cycles N --json`, which flies the direct form and,
when the planner chooses otherwise, the planner's choice, from trim in one process.
Prints the plan (`convo inspect`'s `plan:` line) and, per strategy, the median over the
runs that flew it of the per-run median respond, advance and cycle (respond + advance),
with the cycle p99; the planner's choice in each run (its cost model is calibrated on the
machine in each run, so on a loaded machine it may differ between runs); then each other
strategy's cycle median over the direct form's.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--convo", default=os.environ.get("CONVO_BIN", str(ROOT / "target/release/convo")))
    ap.add_argument("--cycles", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--set-a", default=None, help="set (a) already written (skips cargo run)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="convo-paper-set-") as tmp:
        hover = Path(tmp, "hover.set")
        run([a.convo, "build", ROOT / "examples/hover-vtol.json", "--tol", "1e-3", "-o", hover])
        set_a = a.set_a
        if set_a is None:
            run(["cargo", "run", "--quiet", "-p", "convo-signatures", "--example", "bench_sets", "--",
                 tmp, "--only", "a", "--cycles", "1"], cwd=ROOT)
            set_a = Path(tmp, "a_paper_18x25Hz.set")
        print(f"load average {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs); "
              f"{a.cycles} cycles per strategy, {a.runs} runs")
        for label, s in (("hover example", hover), ("benches' set (a)", set_a)):
            plan = next(l for l in run([a.convo, "inspect", s]).splitlines() if l.startswith("plan:"))
            runs = [json.loads(run([a.convo, "bench", s, "--cycles", str(a.cycles), "--json"]))
                    for _ in range(a.runs)]
            b = runs[0]
            print(f"\n{label}: {b['pairs']} pairs, {b['taps']} taps, dt {b['dt_s']} s\n  {plan}")
            print(f"  {'strategy':<12} {'respond p50':>12} {'advance p50':>12} {'cycle p50':>10} "
                  f"{'cycle p99':>10}   (ns, median over runs)")
            med = {}
            names = list(dict.fromkeys(st["strategy"] for r in runs for st in r["strategies"]))
            for name in names:
                got = [st for r in runs for st in r["strategies"] if st["strategy"] == name]
                m = {k: statistics.median(st[k]["median_ns"] for st in got)
                     for k in ("respond", "advance", "cycle")}
                p99 = statistics.median(st["cycle"]["p99_ns"] for st in got)
                med[name] = m["cycle"]
                print(f"  {name:<12} {m['respond']:>12.0f} {m['advance']:>12.0f} "
                      f"{m['cycle']:>10.0f} {p99:>10.0f}   ({len(got)} of {a.runs} runs)")
            chosen = [r["plan"]["strategy"] for r in runs]
            print(f"  planner's choice per run (calibrated in each run): {', '.join(chosen)}")
            for name in names:
                if name != "direct" and "direct" in med:
                    print(f"  {name} / direct, cycle median: {med[name] / med['direct']:.2f}")
        print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
