#!/usr/bin/env python3
"""JSBSim's nonlinear step against convo's cycle for the same aircraft, in one run.

Issue 11's target: c172p (JSBSim's own linearisation at 100 kt, 3000 ft) at 120 Hz, convo's
median cycle at most half of JSBSim's own nonlinear step measured in the same run.

    python3 tools/jsbsim/step_timing.py [--steps 20000] [--model examples/c172p-100kt-3000ft.json]
        [--convo target/release/convo] [--set EXISTING.set] [--json]

1. JSBSim 1.3.3: c172p trimmed as linearize.py trims it (its ``trimmed_fdm``: straight and
   level, engines running, JSBSim's full trim), then ``fdm.run()`` timed per step with
   ``time.perf_counter_ns`` for ``--steps`` steps at JSBSim's dt (1/120 s), with elevator
   and aileron doublets (±0.1 for 1 s each, every 10 s, from the trimmed commands: larger
   than c172's elevator hysteresis, so the surfaces move and the aircraft is not at rest).
   Python's own cost is in that figure, so the same run also times an empty timed
   interval (two ``perf_counter_ns`` calls) and a trivial property read
   (``fdm["velocities/u-fps"]``, one Python → C++ call). **The comparison uses JSBSim's
   step less the property read's median** ("JSBSim step, net"): the timer and one call's
   overhead removed, the smaller and so the stricter figure for convo.
2. convo: ``convo build MODEL -o SET`` (no options: whatever the builder makes of the
   model by default; or ``--set`` to time an existing set), then
   ``convo bench SET --cycles STEPS --json``; the figure is the median cycle (respond +
   advance) of the planner's choice (the strategy ``plan.strategy`` names, else the
   last one measured), with the direct form's beside it.

Prints one table and the ratio (``--json``: the same as JSON). Both sides run one after
the other in this process's run, on the same machine and load (printed). A benchmark
script, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from linearize import LinearizeError, quiet_jsbsim, trimmed_fdm

ROOT = Path(__file__).resolve().parents[2]
DOUBLET = 0.1  # command-norm amplitude of the doublets
PERIOD_S = 10.0  # one doublet of each control per period


def pct(v: list[float], q: float) -> float:
    s = sorted(v)
    return s[min(len(s) - 1, int(q * (len(s) - 1)))]


def summary(ns: list[float]) -> dict:
    return {"median_ns": statistics.median(ns), "p99_ns": pct(ns, 0.99),
            "mean_ns": statistics.fmean(ns), "max_ns": max(ns)}


def time_jsbsim(args) -> dict:
    with quiet_jsbsim(args.verbose):
        fdm = trimmed_fdm(args.aircraft, args.speed_kt, args.altitude_ft)
        dt = fdm.get_delta_t()
        trim_e = fdm["fcs/elevator-cmd-norm"]
        trim_a = fdm["fcs/aileron-cmd-norm"]
        per = max(1, round(PERIOD_S / dt))
        one = max(1, round(1.0 / dt))
        steps, timer, get = [], [], []
        clock = time.perf_counter_ns
        for n in range(args.steps):
            k = n % per
            # elevator doublet in seconds 1-3 of each period, aileron in seconds 5-7
            fdm["fcs/elevator-cmd-norm"] = trim_e + (DOUBLET if one <= k < 2 * one else
                                                     -DOUBLET if 2 * one <= k < 3 * one else 0.0)
            fdm["fcs/aileron-cmd-norm"] = trim_a + (DOUBLET if 5 * one <= k < 6 * one else
                                                    -DOUBLET if 6 * one <= k < 7 * one else 0.0)
            t0 = clock()
            t1 = clock()
            fdm["velocities/u-fps"]
            t2 = clock()
            fdm.run()
            t3 = clock()
            timer.append(t1 - t0)
            get.append(t2 - t1)
            steps.append(t3 - t2)
        final = {"h_ft": fdm["position/h-sl-ft"], "vt_kt": fdm["velocities/vt-fps"] / 1.6878098571,
                 "phi_deg": fdm["attitude/phi-deg"], "theta_deg": fdm["attitude/theta-deg"]}
    return {"dt_s": dt, "steps": args.steps, "run": summary(steps), "timer": summary(timer),
            "property_get": summary(get), "final": final}


class ConvoFailed(Exception):
    """A convo command failed; the message is its command line and stderr."""


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise ConvoFailed(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()[:2000]}")
    return r


def bench_json(stdout: str) -> dict:
    """`convo bench --json`'s object (anything printed before it ignored)."""
    start = stdout.find("{")
    if start < 0:
        sys.exit(f"step_timing.py: convo bench printed no JSON:\n{stdout[:2000]}")
    return json.JSONDecoder().raw_decode(stdout[start:])[0]


def time_convo(args, scratch: str) -> dict:
    out = {}
    set_path = args.set
    if set_path is None:
        set_path = os.path.join(scratch, "c172p.set")
        t0 = time.perf_counter()
        r = run([args.convo, "build", args.model, *args.build_arg, "-o", set_path])
        out["build_s"] = time.perf_counter() - t0
        out["build_stderr_lines"] = len(r.stderr.splitlines())
        out["build_warnings"] = [line for line in r.stderr.splitlines() if "warn" in line.lower()][:5]
        out["set_bytes"] = sum(f.stat().st_size for f in Path(set_path).iterdir())
    b = bench_json(run([args.convo, "bench", set_path, "--cycles", str(args.steps), "--json"]).stdout)
    strategies = b.get("strategies", [])
    if not strategies:
        sys.exit("step_timing.py: convo bench measured no strategy")
    planned = (b.get("plan") or {}).get("strategy")
    chosen = next((s for s in strategies if s.get("strategy") == planned), strategies[-1])
    out.update({"bench": b, "chosen": chosen, "direct": strategies[0]})
    return out


def us(ns: float) -> str:
    return f"{ns / 1e3:9.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aircraft", default="c172p")
    ap.add_argument("--speed-kt", type=float, default=100.0)
    ap.add_argument("--altitude-ft", type=float, default=3000.0)
    ap.add_argument("--steps", type=int, default=20000, help="JSBSim steps and convo cycles")
    ap.add_argument("--model", default=str(ROOT / "examples/c172p-100kt-3000ft.json"))
    ap.add_argument("--convo", default=os.environ.get("CONVO_BIN", str(ROOT / "target/release/convo")))
    ap.add_argument("--set", default=None, help="an existing set (skips convo build)")
    ap.add_argument("--build-arg", action="append", default=[],
                    help="an extra argument to convo build, as --build-arg=ARG (repeatable; none by default)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--verbose", action="store_true", help="JSBSim's chatter on stderr")
    args = ap.parse_args(argv)
    if args.steps < 100:
        ap.error("--steps: give at least 100")
    load0 = os.getloadavg()
    try:
        j = time_jsbsim(args)
    except LinearizeError as err:
        print(f"step_timing.py: error: {err}", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="convo-step-timing-") as scratch:
        try:
            c = time_convo(args, scratch)
        except ConvoFailed as err:
            c = {"error": str(err)}
    load1 = os.getloadavg()
    if "error" in c:
        if args.json:
            print(json.dumps({"jsbsim": j, "convo": c, "load_average": [load0[0], load1[0]]}, indent=1))
        else:
            for label, key in (("JSBSim fdm.run() (Python call included)", "run"),
                               ("empty timed interval", "timer"), ("trivial property read", "property_get")):
                s = j[key]
                print(f"{label:<44} median {us(s['median_ns'])} µs, p99 {us(s['p99_ns'])} µs")
            print(f"JSBSim step, net (run less property read): "
                  f"{us(j['run']['median_ns'] - j['property_get']['median_ns'])} µs")
        print(f"step_timing.py: convo side not measured: {c['error']}", file=sys.stderr)
        return 1
    net = j["run"]["median_ns"] - j["property_get"]["median_ns"]
    cyc = c["chosen"]["cycle"]["median_ns"]
    result = {"jsbsim": j, "jsbsim_net_median_ns": net, "convo": c,
              "convo_over_jsbsim_net": cyc / net, "target": 0.5,
              "load_average": [load0[0], load1[0]], "cpus": os.cpu_count()}
    if args.json:
        print(json.dumps(result, indent=1))
        return 0
    b = c["bench"]
    print(f"{args.aircraft}, {args.speed_kt:g} kt, {args.altitude_ft:g} ft, JSBSim dt {j['dt_s']:.6g} s; "
          f"{args.steps} steps / cycles; load average {load0[0]:.2f} -> {load1[0]:.2f} "
          f"({os.cpu_count()} CPUs)")
    if "build_s" in c:
        print(f"convo build {' '.join([args.model, *args.build_arg])}: {c['build_s']:.1f} s, "
              f"{c['set_bytes'] / 2**20:.1f} MiB, {c['build_stderr_lines']} lines on stderr")
        for w in c["build_warnings"]:
            print(f"  {w[:150]}")
    print(f"set: {b.get('pairs')} pairs, {b.get('taps')} taps, dt {b.get('dt_s')} s; "
          f"plan {(b.get('plan') or {}).get('strategy')}")
    print(f"{'':44} {'median µs':>9} {'p99 µs':>9}")
    rows = [("JSBSim fdm.run() (Python call included)", j["run"]),
            ("  empty timed interval (perf_counter_ns)", j["timer"]),
            ("  trivial property read fdm[...]", j["property_get"])]
    for s in b["strategies"]:
        rows.append((f"convo bench cycle, {s.get('strategy')}", s["cycle"]))
    for label, s in rows:
        print(f"{label:<44} {us(s['median_ns'])} {us(s['p99_ns'])}")
    print(f"{'JSBSim step, net (run less property read)':<44} {us(net)}")
    print(f"convo ({c['chosen'].get('strategy')}) / JSBSim net: {cyc / net:.2f} (target <= 0.5); "
          f"against the raw run(): {cyc / j['run']['median_ns']:.2f}")
    f = j["final"]
    print(f"JSBSim after the run: h {f['h_ft']:.0f} ft, Vt {f['vt_kt']:.1f} kt, "
          f"phi {f['phi_deg']:.1f} deg, theta {f['theta_deg']:.1f} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
