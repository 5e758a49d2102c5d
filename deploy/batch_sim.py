#!/usr/bin/env python3
"""Seed sweep over the paper's 12 scenarios with the one-process runner.

    deploy/batch_sim.py --seeds 12 [--method greedy] [--set KEY=VALUE ...]

Runs build/bin/roundup-sim for every scenario x seed (two at a time) and
prints, per scenario, the successes, the runs with a collision involving a
mission UAV, and the first failures; then the totals. A quick check of a
parameter change, not the study of the paper (see docs/).
"""
import argparse
import concurrent.futures as cf
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = [f"{e}-{o}" for e in ("dispersed", "formation", "group")
             for o in ("free", "static", "dynamic", "mixed")]


def run(sim, scenario, seed, extra):
    path = os.path.join(ROOT, "deploy", "scenarios", scenario + ".yaml")
    r = subprocess.run([sim, path, "--seed", str(seed), "--no-out"] + extra, capture_output=True, text=True,
                       timeout=600)
    try:
        j = json.loads(r.stdout)
    except json.JSONDecodeError:
        return dict(scenario=scenario, seed=seed, ok=False, collided=False,
                    why="roundup-sim failed: " + r.stderr.strip()[-200:], time=None)
    c = j["collisions"]
    mission_collisions = c["total"] - c.get("target_obstacle", 0) - c.get("target_target", 0)
    return dict(scenario=scenario, seed=seed, ok=j["outcome"] == "succeeded",
                collided=mission_collisions > 0, time=j["time_to_roundup"],
                why=j.get("failure_detail") or j.get("reason", ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..N (default 5)")
    ap.add_argument("--method", choices=["hungarian", "greedy"], default="hungarian")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="parameter override, repeatable")
    ap.add_argument("--sim", default=os.path.join(ROOT, "build", "bin", "roundup-sim"))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    a = ap.parse_args()
    if not os.access(a.sim, os.X_OK):
        sys.exit(f"batch_sim: {a.sim} not found; build first (deploy/setup.sh)")
    extra = ["--method", a.method] + [x for kv in a.set for x in ("--set", kv)]
    jobs = [(s, k) for s in SCENARIOS for k in range(1, a.seeds + 1)]
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        res = list(pool.map(lambda sk: run(a.sim, sk[0], sk[1], extra), jobs))
    ok_total = coll_total = 0
    times = []
    for s in SCENARIOS:
        rs = [r for r in res if r["scenario"] == s]
        ok = sum(r["ok"] for r in rs)
        coll = sum(r["collided"] for r in rs)
        ok_total += ok
        coll_total += coll
        times += [r["time"] for r in rs if r["ok"]]
        fails = [f"seed {r['seed']}: {r['why']}" for r in rs if not r["ok"]][:2]
        print(f"{s:18s} {ok:3d}/{len(rs)} succeeded, {coll} with a collision   {'; '.join(fails)}")
    mean = sum(times) / len(times) if times else float("nan")
    print(f"TOTAL {ok_total}/{len(res)} succeeded, {coll_total} runs with a collision, "
          f"mean time to roundup {mean:.1f} s")


if __name__ == "__main__":
    main()
