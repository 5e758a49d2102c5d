#!/usr/bin/env python3
"""Scaling benchmark: 13, 25, 41, 66 and 131 processes on this host over DDS.

For each size, one lockstep run and one realtime run of a swarm scenario
with `roundup-launch --bench`, and prints per size: discovery time, lockstep
ticks/s, CPU per tick of all processes, peer deliveries per tick (the
perceptions every agent took, added up), the peak total PSS of all processes
(sampled once a second from /proc/PID/smaps_rollup) and the realtime run's
late ticks. Writes OUT/scale.json, OUT/scale.md (the table) and
OUT/scale.svg (the plot). Usage: deploy/bench-scale.sh [--sizes 13,41]
[--out DIR] [--domain N] [--lockstep-s S] [--realtime-s S] [--transport T].
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# processes -> (scenario, overrides): the paper's density (9 UAVs and 15
# obstacles on 200 m x 200 m) scaled with the swarm, the swarm scenarios' 80 m radio.
SIZES = {
    13: ("deploy/scenarios/dispersed-free.yaml", []),
    25: ("deploy/scenarios/swarm-30v10.yaml",
         ["uav.count=18", "target.count=6", "arena.width=280", "arena.height=280", "start.max=260",
          "obstacles.static_count=10", "obstacles.dynamic_count=19"]),
    41: ("deploy/scenarios/swarm-30v10.yaml", []),
    66: ("deploy/scenarios/swarm-30v10.yaml",
         ["uav.count=50", "target.count=15", "arena.width=460", "arena.height=460", "start.max=440",
          "obstacles.static_count=26", "obstacles.dynamic_count=52"]),
    131: ("deploy/scenarios/swarm-100v30.yaml", []),
}


def descendants(pid):
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            for tid in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{tid}/children") as f:
                    kids = [int(k) for k in f.read().split()]
                out += kids
                todo += kids
        except OSError:
            continue
    return out


def total_pss_mb(pids):
    total = 0
    for p in pids:
        try:
            with open(f"/proc/{p}/smaps_rollup") as f:
                m = re.search(r"^Pss:\s+(\d+) kB", f.read(), re.M)
                total += int(m.group(1)) if m else 0
        except OSError:
            continue
    return total / 1024.0


def run(args, out_dir, timeout_s):
    """roundup-launch ARGS, its peak total PSS (MB) and exit code."""
    cmd = [os.path.join(ROOT, "build/bin/roundup-launch")] + args + ["--out", out_dir, "--bench", "--quiet"]
    log = open(out_dir + ".log", "w")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    peak = [0.0]

    def sample():
        while proc.poll() is None:
            peak[0] = max(peak[0], total_pss_mb(descendants(proc.pid)))
            time.sleep(1.0)

    t = threading.Thread(target=sample, daemon=True)
    t.start()
    try:
        rc = proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.terminate()  # the launcher stops and reaps its children
        try:
            rc = proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
    t.join(timeout=5)
    log.close()
    return peak[0], rc


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def perceptions_taken(out_dir):
    total = 0
    logs = os.path.join(out_dir, "logs")
    for name in os.listdir(logs) if os.path.isdir(logs) else []:
        if name.startswith("agent-"):
            with open(os.path.join(logs, name), errors="replace") as f:
                m = re.search(r"peer samples received: (\d+) perceptions", f.read())
                total += int(m.group(1)) if m else 0
    return total


def measure(n, opt, domain):
    scenario, sets = SIZES[n]
    base = [scenario, "--domain", str(domain), "--transport", opt.transport]
    for s in sets:
        base += ["--set", s]
    row = {"processes": n}
    lock_dir = os.path.join(opt.out, f"{n}-lockstep")
    pss, rc = run(base + ["--clock", "lockstep", "--set", f"time.t_max={opt.lockstep_s}"], lock_dir, 900)
    s, b = load(lock_dir + "/summary.json"), load(lock_dir + "/bench.json")
    ticks = s.get("ticks") or 0
    row.update(lockstep_exit=rc, discovery_s=b.get("discovery_s"), ticks_per_s=s.get("ticks_per_second"),
               cpu_ms_per_tick=b.get("cpu_ms_per_tick"), pss_mb=round(pss),
               deliveries_per_tick=round(perceptions_taken(lock_dir) / ticks) if ticks else None)
    rt_dir = os.path.join(opt.out, f"{n}-realtime")
    pss, rc = run(base + ["--clock", "realtime", "--set", f"time.t_max={opt.realtime_s}"], rt_dir, 900)
    rt = load(rt_dir + "/summary.json").get("realtime") or {}
    row.update(realtime_exit=rc, realtime_discovery_s=load(rt_dir + "/bench.json").get("discovery_s"),
               realtime_ticks=rt.get("ticks"), late_ticks=rt.get("late_ticks"),
               max_lateness_ms=rt.get("max_lateness_ms"), realtime_pss_mb=round(pss))
    return row


def fmt(v, spec="{:.1f}"):
    return "-" if v is None else spec.format(v)


def table(rows):
    lines = ["| processes | discovery (s) | lockstep ticks/s | CPU per tick (ms) | deliveries per tick | "
             "peak PSS, all (MB) | realtime late ticks |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        late = "-" if r.get("late_ticks") is None else f"{r['late_ticks']} of {r['realtime_ticks']}"
        lines.append(f"| {r['processes']} | {fmt(r['discovery_s'])} | {fmt(r['ticks_per_s'], '{:.3g}')} | "
                     f"{fmt(r['cpu_ms_per_tick'])} | {fmt(r['deliveries_per_tick'], '{:.0f}')} | "
                     f"{max(r['pss_mb'], r['realtime_pss_mb'])} | {late} |")
    return "\n".join(lines) + "\n"


def svg(rows):
    """Discovery time and CPU per tick against processes, log-log."""
    w, h, left, bottom, top, right = 560, 340, 60, 40, 30, 150
    xs = [r["processes"] for r in rows]
    series = [("discovery (s)", "discovery_s", "#1f77b4"), ("CPU per tick (ms)", "cpu_ms_per_tick", "#d62728"),
              ("ticks/s", "ticks_per_s", "#2ca02c")]
    vals = [r[k] for r in rows for _, k, _ in series if r.get(k)]
    lo, hi = math.log10(min(vals + [0.1])), math.log10(max(vals + [10]))
    xlo, xhi = math.log10(min(xs)), math.log10(max(xs) if max(xs) > min(xs) else min(xs) * 10)

    def px(x):
        return left + (math.log10(x) - xlo) / (xhi - xlo) * (w - left - right)

    def py(y):
        return h - bottom - (math.log10(y) - lo) / (hi - lo) * (h - bottom - top)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" '
           'font-size="11"><rect width="100%" height="100%" fill="white"/>',
           f'<text x="{left}" y="18" font-size="13">Scaling on one host (log-log), deploy/bench-scale.sh</text>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{w - right}" y2="{h - bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h - bottom}" stroke="black"/>',
           f'<text x="{(w - right + left) / 2}" y="{h - 8}" text-anchor="middle">DDS processes</text>']
    for x in xs:
        out.append(f'<text x="{px(x):.0f}" y="{h - bottom + 14}" text-anchor="middle">{x}</text>')
    for e in range(math.floor(lo), math.ceil(hi) + 1):
        if lo <= e <= hi:
            out.append(f'<text x="{left - 6}" y="{py(10 ** e) + 4:.0f}" text-anchor="end">{10 ** e:g}</text>')
    for i, (label, key, color) in enumerate(series):
        pts = [(px(r["processes"]), py(r[key])) for r in rows if r.get(key)]
        if pts:
            out.append(f'<polyline fill="none" stroke="{color}" stroke-width="2" points="'
                       + " ".join(f"{x:.1f},{y:.1f}" for x, y in pts) + '"/>')
            out += [f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="{color}"/>' for x, y in pts]
        out.append(f'<text x="{w - right + 10}" y="{top + 16 * i + 10}" fill="{color}">{label}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="13,25,41,66,131", help="process counts, of " + ",".join(map(str, SIZES)))
    ap.add_argument("--out", default="runs/bench-scale")
    ap.add_argument("--domain", type=int, default=60, help="first DDS domain id; one per size")
    ap.add_argument("--lockstep-s", type=float, default=5.0, help="simulated seconds of each lockstep run")
    ap.add_argument("--realtime-s", type=float, default=10.0, help="simulated seconds of each realtime run")
    ap.add_argument("--transport", default="udp", choices=["udp", "shm"])
    opt = ap.parse_args()
    try:
        sizes = [int(s) for s in opt.sizes.split(",")]
    except ValueError:
        sys.exit(f"bench-scale: --sizes '{opt.sizes}': expected process counts separated by commas")
    bad = [s for s in sizes if s not in SIZES]
    if bad:
        sys.exit(f"bench-scale: no scenario for {bad} processes; known sizes: {sorted(SIZES)}")
    os.makedirs(opt.out, exist_ok=True)
    rows = []
    for i, n in enumerate(sizes):
        print(f"bench-scale: {n} processes ...", flush=True)
        rows.append(measure(n, opt, opt.domain + i))
        print(table(rows[-1:]).splitlines()[-1], flush=True)
    with open(os.path.join(opt.out, "scale.json"), "w") as f:
        json.dump(rows, f, indent=1)
    with open(os.path.join(opt.out, "scale.md"), "w") as f:
        f.write(table(rows))
    with open(os.path.join(opt.out, "scale.svg"), "w") as f:
        f.write(svg(rows))
    print(table(rows))
    print(f"bench-scale: wrote {opt.out}/scale.json, scale.md and scale.svg")


if __name__ == "__main__":
    main()
