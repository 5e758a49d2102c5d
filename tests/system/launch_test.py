#!/usr/bin/env python3
"""Multi-process tests of roundup: run the real roundup-launch (world, mission
UAVs and targets as separate processes over Fast DDS) and check what a user
checks after a run: the exit code, summary.json, the output files, that every
process is gone and that no Fast DDS shared-memory file of the run's domain
is left in /dev/shm.

Usage (CTest passes the paths, see system.cmake):
  launch_test.py CASE --index N --launch PATH --sim PATH --scenarios DIR --out DIR

Each case uses DDS domains of its own, derived from its index and this
driver's pid (20..220), skipping a domain whose shared-memory port files
exist (somebody else is using it), so parallel runs of the suite do not see
each other. Standard library only.
"""

import argparse
import ctypes
import fcntl
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

# Keys of summary.json that depend on the wall clock or the transport, not on
# the simulation (dropped before comparing a DDS run with roundup-sim; only the
# DDS world writes most of them). command_deadlines_missed counts the Deadline
# QoS misses of the command topic (world_node.cpp), a transport counter.
WALL_CLOCK_KEYS = ("wall_time_s", "discovery_s", "ticks_per_second", "world_compute_ms_per_tick",
                   "lockstep_wait_ms_per_tick", "dds_samples", "interrupted", "command_deadlines_missed",
                   "rejected_samples", "rejected_samples_by_process", "lockstep_stall_extensions")

CSV_HEADER = "tick,time,id,role,x,y,heading,v,assigned_target"
OUTPUT_FILES = ("scenario.yaml", "summary.json", "trajectories.csv", "obstacles.csv", "events.ndjson",
                "trajectories.svg", "snapshots.svg")
DOMAIN_LO, DOMAIN_HI = 20, 220

ARGS = None


class Failure(Exception):
    """A test assertion failed; the message says what was expected and what happened."""


def log(msg):
    print(msg, flush=True)


def tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            content = f.read().splitlines()
    except OSError as e:
        return f"    (cannot read {path}: {e})\n"
    return "".join(f"    {line}\n" for line in content[-lines:]) or "    (empty)\n"


# --- DDS domains and /dev/shm ----------------------------------------------------------

SHM_PORT_RE = re.compile(r"^(?:sem\.)?fastrtps_port(\d+)(?:_el|_sl|_mutex)?$")


def shm_port_files(domain):
    """Fast DDS shared-memory port files of `domain` (ports 7400 + 250 d .. + 250)."""
    lo = 7400 + 250 * domain
    found = []
    try:
        names = os.listdir("/dev/shm")
    except OSError:
        return found
    for name in names:
        m = SHM_PORT_RE.match(name)
        if m and lo <= int(m.group(1)) < lo + 250:
            found.append(name)
    return sorted(found)


def pick_domains(index, count=1):
    """`count` distinct domains in DOMAIN_LO..DOMAIN_HI from the test index and our pid."""
    span = DOMAIN_HI - DOMAIN_LO + 1
    start = (os.getpid() + 37 * index) % span
    chosen = []
    for i in range(span):
        d = DOMAIN_LO + (start + 53 * i) % span  # 53 is coprime with 201: visits every domain
        if d in chosen or shm_port_files(d):
            continue
        chosen.append(d)
        if len(chosen) == count:
            return chosen
    raise Failure(f"no free DDS domain in {DOMAIN_LO}..{DOMAIN_HI} (every one has shared-memory port files)")


def remove_stale_shm(domain):
    """After we had to kill a run: remove the port files of `domain` that no live process holds
    (their `_el` lock is free), and let `fastdds shm clean` take the unlocked segments."""
    removed = []
    for name in shm_port_files(domain):
        if not re.match(r"^fastrtps_port\d+$", name):
            continue
        base = os.path.join("/dev/shm", name)
        try:
            with open(base + "_el", "rb") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # raises if a live process holds it
        except BlockingIOError:
            continue
        except OSError:
            pass  # no lock file: nobody holds it
        for f in (base, base + "_el", base + "_sl", f"/dev/shm/sem.{name}_mutex"):
            try:
                os.remove(f)
                removed.append(os.path.basename(f))
            except OSError:
                pass
    if shutil.which("fastdds"):
        subprocess.run(["fastdds", "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       timeout=30, check=False)
    return removed


# --- processes -------------------------------------------------------------------------


def become_subreaper():
    """Children the launcher leaves behind are re-parented to us rather than to PID 1 (which, in a
    container, may never reap them), so that we can tell a running one from a dead one and reap it."""
    try:
        PR_SET_CHILD_SUBREAPER = 36
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def reap(pid, block=False):
    """Reap `pid` if it is an exited child of ours (re-parented orphan); True if it was reaped."""
    try:
        r, _ = os.waitpid(pid, 0 if block else os.WNOHANG)
        return r == pid
    except ChildProcessError:
        return False


def proc_state(pid):
    """(state letter, command line) of a live pid, or None if it is gone or is not ours any more."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass  # exists but belongs to another user: a reused pid, checked below
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            cmd = f.read().replace(b"\0", b" ").decode(errors="replace").strip()
    except (OSError, IndexError):
        return None
    if state != "Z" and "roundup-" not in cmd:
        return None  # the pid was reused by an unrelated process
    return state, cmd


class Launch:
    """One roundup-launch run: its process, its output folder, the pids it printed."""

    def __init__(self, name, scenario, domain, extra=(), timeout=90.0):
        self.name = name
        self.scenario = scenario
        self.domain = domain
        self.out = os.path.join(ARGS.out, name)
        self.stdout_path = self.out + ".stdout"
        self.stderr_path = self.out + ".stderr"
        self.timeout = timeout
        self.cmd = [ARGS.launch, scenario, "--domain", str(domain), "--out", self.out, *extra]
        self.proc = None
        self.rc = None
        self.elapsed = None
        self.pids = {}

    def start(self):
        shutil.rmtree(self.out, ignore_errors=True)
        log(f"[{self.name}] $ {' '.join(self.cmd)}")
        self._t0 = time.monotonic()
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            # A session of its own: on a timeout we kill its whole group (the
            # launcher puts each child in a group of its own; those we kill by pid).
            self.proc = subprocess.Popen(self.cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                         start_new_session=True)
        return self

    def stderr(self):
        try:
            with open(self.stderr_path, errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stdout(self):
        try:
            with open(self.stdout_path, errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def parse_pids(self):
        """{"world": pid, "agent 1": pid, ..., "target 101": pid} from 'processes: world=PID agent 1=PID ...'."""
        m = re.search(r"processes:(.*)", self.stderr())
        if not m:
            return {}
        return {k: int(v) for k, v in re.findall(r"((?:world|agent \d+|target \d+))=(-?\d+)", m.group(1))}

    def wait(self):
        try:
            self.rc = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.kill_everything()
            raise Failure(f"[{self.name}] roundup-launch did not finish within {self.timeout:.0f} s; "
                          f"killed it and its children\n{self.diagnostics()}")
        finally:
            self.elapsed = time.monotonic() - self._t0
            self.pids = self.parse_pids()
        log(f"[{self.name}] exit code {self.rc} after {self.elapsed:.1f} s")
        return self.rc

    def kill_everything(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        for pid in self.parse_pids().values():
            if pid > 0 and proc_state(pid) is not None:
                for kill in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, signal.SIGKILL)):
                    try:
                        kill()
                    except (ProcessLookupError, PermissionError):
                        pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        time.sleep(0.2)
        for pid in self.parse_pids().values():
            if pid > 0:
                reap(pid)
        removed = remove_stale_shm(self.domain)
        if removed:
            log(f"[{self.name}] removed {len(removed)} shared-memory files of domain {self.domain} "
                f"left by the killed processes")

    def logs_tail(self, lines=12):
        logs = os.path.join(self.out, "logs")
        if not os.path.isdir(logs):
            return "  (no logs folder)\n"
        names = sorted(os.listdir(logs), key=lambda n: (n != "world.log", n))
        return "".join(f"  --- {os.path.join(logs, n)} (last {lines} lines)\n{tail(os.path.join(logs, n), lines)}"
                       for n in names)

    def diagnostics(self):
        return (f"  command: {' '.join(self.cmd)}\n  exit code: {self.rc}\n"
                f"  --- stderr\n{tail(self.stderr_path, 25)}  --- stdout\n{tail(self.stdout_path, 15)}"
                f"{self.logs_tail()}")

    def fail(self, what):
        raise Failure(f"[{self.name}] {what}\n{self.diagnostics()}")

    # --- checks every run gets ---

    def check_cleanup(self, expect_pids=True):
        """Every process the launcher printed is gone, and no shm port file of the domain is left."""
        if expect_pids and not self.pids:
            self.fail("expected 'processes: world=PID agent 1=PID ...' on stderr, found none")
        if expect_pids and "world" not in self.pids:
            self.fail(f"no world pid in the processes line: {self.pids}")
        for pid in self.pids.values():
            if pid > 0:
                reap(pid)  # an orphan that exited after the launcher: dead, not left running
        alive = {name: (pid, proc_state(pid)) for name, pid in self.pids.items() if pid > 0}
        alive = {name: v for name, v in alive.items() if v[1] is not None}
        if alive:
            desc = ", ".join(f"{n} (pid {p}, state {s[0]}: {s[1]})" for n, (p, s) in alive.items())
            for _, (pid, _) in alive.items():  # do not leave them running after the test
                for kill in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, signal.SIGKILL)):
                    try:
                        kill()
                    except (ProcessLookupError, PermissionError):
                        pass
                reap(pid, block=True)
            self.fail(f"expected every child to be gone after roundup-launch exited; still alive: {desc}")
        left = shm_port_files(self.domain)
        if left:
            self.fail(f"expected no Fast DDS shared-memory port file of domain {self.domain} in /dev/shm "
                      f"(ports {7400 + 250 * self.domain}..{7400 + 250 * self.domain + 249}); left: {left}")

    def expect_rc(self, *codes):
        if self.rc not in codes:
            self.fail(f"expected exit code {' or '.join(map(str, codes))}, got {self.rc}")

    def summary(self):
        path = os.path.join(self.out, "summary.json")
        try:
            with open(path) as f:
                return json.load(f)
        except (OSError, ValueError) as e:
            self.fail(f"expected a readable {path}: {e}")

    def check_mission_ok(self, s):
        if s.get("success") is not True:
            self.fail(f"expected summary success true, got {s.get('success')!r} "
                      f"(outcome {s.get('outcome')!r}, {s.get('failure_detail')!r})")
        total = s.get("collisions", {}).get("total")
        if total != 0:
            self.fail(f"expected 0 collisions, got {s.get('collisions')}")

    def read_csv(self):
        path = os.path.join(self.out, "trajectories.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        if not lines or lines[0] != CSV_HEADER:
            self.fail(f"expected trajectories.csv header {CSV_HEADER!r}, got {lines[:1]!r}")
        rows = [line.split(",") for line in lines[1:] if line]
        bad = [r for r in rows if len(r) != len(CSV_HEADER.split(","))]
        if bad:
            self.fail(f"trajectories.csv has rows with a wrong field count, e.g. {bad[0]}")
        return rows

    def check_ids(self, rows, mission, targets):
        ids = {}
        for r in rows:
            ids.setdefault(int(r[2]), set()).add(r[3])
        want = {**{i: {"mission"} for i in mission}, **{t: {"target"} for t in targets}}
        if ids != want:
            self.fail(f"expected trajectories.csv ids/roles {sorted(want.items())}, got {sorted(ids.items())}")


# --- helpers --------------------------------------------------------------------------


def scenario(name):
    return os.path.join(ARGS.scenarios, name)


def strip_wall(summary):
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK_KEYS}


def run_sim(name, scen, extra=()):
    out = os.path.join(ARGS.out, name)
    shutil.rmtree(out, ignore_errors=True)
    cmd = [ARGS.sim, scen, "--out", out, *extra]
    log(f"[{name}] $ {' '.join(cmd)}")
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        raise Failure(f"[{name}] roundup-sim did not finish within 120 s: {' '.join(cmd)}")
    if r.returncode not in (0, 1):
        raise Failure(f"[{name}] roundup-sim exited {r.returncode}: {' '.join(cmd)}\n{r.stderr[-2000:]}")
    return out


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


def first_difference(a, b):
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return f"line {i + 1}:\n      launch: {x}\n      sim:    {y}"
    return f"lengths differ: {len(la)} vs {len(lb)} lines"


def dict_difference(a, b):
    keys = sorted(set(a) | set(b))
    return "\n".join(f"      {k}: launch {json.dumps(a.get(k))[:200]} vs sim {json.dumps(b.get(k))[:200]}"
                     for k in keys if a.get(k) != b.get(k))


# --- the cases ------------------------------------------------------------------------


def case_smoke():
    """smoke.yaml, lockstep: success, no collision, every output file, CSV and SVG well formed."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("smoke", scenario("smoke.yaml"), d).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0)
    if set(run.pids) != {"world", "agent 1", "agent 2", "agent 3", "target 101"}:
        run.fail(f"expected the processes world, agent 1..3, target 101; the launcher printed {run.pids}")
    s = run.summary()
    run.check_mission_ok(s)
    for f in OUTPUT_FILES + tuple(f"logs/{n}.log" for n in ("world", "agent-1", "agent-2", "agent-3",
                                                            "target-101")):
        p = os.path.join(run.out, f)
        if not os.path.isfile(p) or os.path.getsize(p) == 0:
            run.fail(f"expected a non-empty {p}")
    rows = run.read_csv()
    run.check_ids(rows, [1, 2, 3], [101])
    svg = os.path.join(run.out, "trajectories.svg")
    try:
        root = ET.parse(svg).getroot()
    except ET.ParseError as e:
        run.fail(f"expected {svg} to parse as XML: {e}")
    if not root.tag.endswith("svg"):
        run.fail(f"expected an <svg> root in {svg}, got <{root.tag}>")
    path_ids = {p.get("data-id") for p in root.iter() if p.tag.split("}")[-1] == "path"}
    n_paths = sum(1 for p in root.iter() if p.tag.split("}")[-1] == "path")
    for uav in ("1", "2", "3", "101"):
        if uav not in path_ids:
            run.fail(f"expected a <path data-id=\"{uav}\"> for UAV {uav} in {svg}; path ids: {sorted(filter(None, path_ids))}")
    if n_paths < 4:
        run.fail(f"expected at least one <path> per UAV (4) in {svg}, found {n_paths}")
    if "mission SUCCEEDED" not in run.stdout():
        run.fail("expected 'mission SUCCEEDED' on stdout")


def case_default():
    """The default study scenario (9 vs 3, dispersed escape, static + dynamic obstacles), lockstep."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("dispersed-mixed", scenario("dispersed-mixed.yaml"), d, timeout=150).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0)
    s = run.summary()
    run.check_mission_ok(s)
    run.check_ids(run.read_csv(), range(1, 10), [101, 102, 103])
    rate = s.get("claim_agreement", {}).get("rate")
    if rate != 1.0:
        run.fail(f"expected claim_agreement rate 1.0 (every mission UAV computed the same allocation), "
                 f"got {s.get('claim_agreement')}")


def case_bench():
    """--bench: bench.json with ticks/s, discovery time, CPU, peak memory and the scheduling policy each
    process really ran with (SCHED_BATCH by default, the default policy with --sched normal)."""
    (d,) = pick_domains(ARGS.index)
    for policy, extra in (("batch", ["--bench"]), ("normal", ["--bench", "--sched", "normal"])):
        run = Launch(f"bench-{policy}", scenario("smoke.yaml"), d, extra).start()
        run.wait()
        run.check_cleanup()
        run.expect_rc(0)
        path = os.path.join(run.out, "bench.json")
        try:
            with open(path) as f:
                b = json.load(f)
        except (OSError, ValueError) as e:
            run.fail(f"expected a JSON {path}: {e}")
        if not b.get("ticks_per_second", 0) > 0 or not b.get("discovery_s", 0) > 0:
            run.fail(f"expected positive ticks_per_second and discovery_s in {path}, got {b}")
        if b.get("sched") != policy:
            run.fail(f"expected sched {policy!r} in {path}, got {b.get('sched')!r}")
        procs = b.get("processes", [])
        if sorted(p.get("name") for p in procs) != sorted(["world", "agent 1", "agent 2", "agent 3", "target 101"]):
            run.fail(f"expected the 5 processes of smoke.yaml in {path}, got {[p.get('name') for p in procs]}")
        for p in procs:
            if p.get("sched") != policy:
                run.fail(f"expected {p['name']} to run with policy {policy!r}, the kernel said {p.get('sched')!r}")
            if not (p.get("cpu_s", 0) > 0 and 1 < p.get("max_rss_mb", 0) < 1000):
                run.fail(f"expected a CPU time and a peak RSS for {p['name']}, got {p}")
        # CPU per tick of the run alone (first to last status): positive, and no more than all the CPU the
        # processes used, start-up and outputs included.
        cpt, span = b.get("cpu_ms_per_tick"), b.get("cpu_ticks")
        total_ms = 1000 * sum(p.get("cpu_s", 0) for p in procs)
        if not (isinstance(cpt, (int, float)) and isinstance(span, list) and len(span) == 2 and span[1] > span[0]
                and 0 < cpt * (span[1] - span[0]) <= total_ms):
            run.fail(f"expected cpu_ms_per_tick > 0 over cpu_ticks [first, last] within the processes' "
                     f"{total_ms:.0f} ms of CPU in {path}, got {cpt} over {span}")
        if "CPU per tick while running" not in run.stdout():
            run.fail("expected the CPU per tick line in the benchmark table on stdout")
        if f"scheduling {policy}" not in run.stdout() or "lockstep ticks per second" not in run.stdout():
            run.fail(f"expected the benchmark table (scheduling {policy}) on stdout")


def case_lone_pursuer():
    """One mission UAV, on both clocks: it is the only reader of its own perception writer, which made Fast DDS
    2.9.1 abort it on its first write (docs/design-notes.md "Fast DDS"); it must fly the whole run."""
    d1, d2 = pick_domains(ARGS.index, 2)
    for name, d, extra in (("lone-lockstep", d1, ()), ("lone-realtime", d2, ("--clock", "realtime",
                                                                              "--set", "runtime.time_scale=4"))):
        run = Launch(name, scenario("smoke.yaml"), d,
                     ["--set", "uav.count=1", "--set", "mission.min_pursuers=1", "--set", "time.t_max=5", *extra],
                     timeout=60).start()
        run.wait()
        run.check_cleanup()
        if "killed by signal" in run.stderr() or "Assertion" in run.stderr():
            run.fail("expected no process to abort; the launcher reported one")
        run.expect_rc(1)  # one pursuer cannot round up the target: the mission fails at t_max
        s = run.summary()
        if s.get("outcome") != "failed" or s.get("sim_time", 0) < 4.9 or s.get("uavs_lost"):
            run.fail(f"expected the run to reach t_max = 5 s with UAV 1 live, got outcome {s.get('outcome')!r}, "
                     f"sim_time {s.get('sim_time')}, uavs_lost {s.get('uavs_lost')}")
        run.check_ids(run.read_csv(), [1], [101])


def case_realtime():
    """smoke.yaml on the realtime clock, 4x faster than the wall clock."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("realtime", scenario("smoke.yaml"), d,
                 ["--clock", "realtime", "--set", "runtime.time_scale=4"], timeout=90).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0)
    s = run.summary()
    if s.get("clock") != "realtime":
        run.fail(f"expected summary clock 'realtime', got {s.get('clock')!r}")
    run.check_mission_ok(s)
    run.check_ids(run.read_csv(), [1, 2, 3], [101])


def case_realtime_limited_sensing():
    """9 vs 3 on the realtime clock with 60 m -> 40 m sensing: no UAV sees every target
    at the start, so the agents rely on fusion, yet they must end up agreeing."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("realtime-limited", scenario("dispersed-free.yaml"), d,
                 ["--clock", "realtime", "--set", "runtime.time_scale=2", "--set", "uav.sensing_range=40"],
                 timeout=120).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0)
    s = run.summary()
    run.check_mission_ok(s)
    ag = s.get("claim_agreement", {})
    if not ag.get("ticks_checked"):
        run.fail(f"expected ticks with every live UAV's claim, got {ag}")
    if ag.get("rate") is None or ag["rate"] < 0.9 or ag.get("agreed_at_end", 0) < 10:
        run.fail(f"expected the agents to agree (rate >= 0.9, the last >= 10 checked ticks agreed), got {ag}")
    if ag.get("same_input_different_allocation") != 0:
        run.fail(f"two UAVs with the same inputs computed different allocations: {ag}")


def case_auction():
    """method auction over DDS (bids on roundup/bid), group-free seed 1 (9 vs 3, two clusters), lockstep."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("auction", scenario("group-free.yaml"), d, ["--method", "auction"], timeout=150).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0)
    s = run.summary()
    run.check_mission_ok(s)
    au = s.get("auction", {})
    if not au.get("bids") or au.get("bid_messages", 0) < 9 * 100:
        run.fail(f"expected bids over roundup/bid from every UAV, got {au}")
    if not s.get("oracle", {}).get("scored"):
        run.fail(f"expected periods scored against the oracle, got {s.get('oracle')}")


def case_equivalence():
    """roundup-sim and roundup-launch (lockstep) give the same run."""
    (d,) = pick_domains(ARGS.index)
    for tag, scen, extra in (("smoke", "smoke.yaml", []),
                             ("formation-free-seed2", "formation-free.yaml", ["--seed", "2"]),
                             ("group-mixed-seed3-auction", "group-mixed.yaml", ["--seed", "3", "--method", "auction"])):
        sim_out = run_sim(f"equiv-{tag}-sim", scenario(scen), extra)
        run = Launch(f"equiv-{tag}-launch", scenario(scen), d, extra).start()
        run.wait()
        run.check_cleanup()
        run.expect_rc(0, 1)
        a = read(os.path.join(run.out, "trajectories.csv"), "rb")
        b = read(os.path.join(sim_out, "trajectories.csv"), "rb")
        if a != b:
            run.fail(f"expected byte-identical trajectories.csv from roundup-launch ({run.out}) and "
                     f"roundup-sim ({sim_out}); first difference at "
                     f"{first_difference(a.decode(), b.decode())}")
        sa, sb = strip_wall(run.summary()), strip_wall(json.loads(read(os.path.join(sim_out, "summary.json"))))
        if sa != sb:
            run.fail(f"expected identical summary.json (without {', '.join(WALL_CLOCK_KEYS)}); "
                     f"differences:\n{dict_difference(sa, sb)}")
        if read(os.path.join(run.out, "obstacles.csv")) != read(os.path.join(sim_out, "obstacles.csv")):
            run.fail("expected identical obstacles.csv")
        # The same events. Their order within one tick is the claims' arrival
        # order over DDS (see the report), so compare them as multisets.
        ea = read(os.path.join(run.out, "events.ndjson")).splitlines()
        eb = read(os.path.join(sim_out, "events.ndjson")).splitlines()
        if sorted(ea) != sorted(eb):
            run.fail(f"expected the same events in events.ndjson; only in launch: "
                     f"{sorted(set(ea) - set(eb))[:5]}, only in sim: {sorted(set(eb) - set(ea))[:5]}")
        if ea != eb:
            log(f"[{run.name}] note: same events, in a different order within a tick than roundup-sim")
        log(f"[{run.name}] identical to roundup-sim: trajectories.csv ({len(a)} bytes), summary.json, "
            f"obstacles.csv, events")


def case_bad_input():
    """Bad scenarios and overrides: exit code 2, a message naming the key, nothing spawned."""
    (d,) = pick_domains(ARGS.index)
    os.makedirs(ARGS.out, exist_ok=True)
    bad_value = os.path.join(ARGS.out, "bad-value.yaml")
    unknown_key = os.path.join(ARGS.out, "unknown-key.yaml")
    with open(bad_value, "w") as f:
        f.write("name: bad-value\nuav: {v_max: -3}\n")
    with open(unknown_key, "w") as f:
        f.write("name: unknown-key\nuav: {vmax: 3}\n")
    cases = [
        ("bad-value", bad_value, [], ["uav.v_max", "-3"]),
        ("unknown-key", unknown_key, [], ["uav.vmax", "did you mean", "uav.v_max"]),
        ("missing-file", os.path.join(ARGS.out, "no-such-scenario.yaml"), [], ["no-such-scenario.yaml"]),
        ("bad-override", scenario("smoke.yaml"), ["--set", "uav.count=abc"], ["uav.count", "abc"]),
    ]
    for name, scen, extra, needles in cases:
        run = Launch(f"bad-{name}", scen, d, extra, timeout=30).start()
        run.wait()
        run.expect_rc(2)
        err = run.stderr()
        for n in needles:
            if n not in err:
                run.fail(f"expected stderr to name {n!r}")
        if "processes:" in err:
            run.fail("expected nothing to be spawned, but the launcher printed a processes line")
        if os.path.exists(os.path.join(run.out, "logs")):
            run.fail(f"expected no logs folder in {run.out} (nothing spawned)")
        run.check_cleanup(expect_pids=False)
        log(f"[{run.name}] exit 2: {err.strip().splitlines()[-1] if err.strip() else ''}")


def case_greedy():
    """The 'traditional' nearest-target method over DDS runs to completion."""
    (d,) = pick_domains(ARGS.index)
    run = Launch("greedy", scenario("formation-free.yaml"), d, ["--method", "greedy"], timeout=150).start()
    run.wait()
    run.check_cleanup()
    run.expect_rc(0, 1)
    s = run.summary()
    if s.get("method") != "greedy":
        run.fail(f"expected summary method 'greedy', got {s.get('method')!r}")
    if (run.rc == 0) != (s.get("success") is True):
        run.fail(f"exit code {run.rc} does not match summary success {s.get('success')!r}")
    run.check_ids(run.read_csv(), range(1, 10), [101, 102, 103])


def start_realtime_smoke(name, domain):
    """A realtime smoke run, returned a second after its world logged 'starting' (well under way)."""
    run = Launch(name, scenario("smoke.yaml"), domain, ["--clock", "realtime", "--set", "runtime.time_scale=1"],
                 timeout=90).start()
    world_log = os.path.join(run.out, "logs", "world.log")
    deadline = time.monotonic() + 30
    started = False
    while time.monotonic() < deadline and run.proc.poll() is None:
        try:
            if "starting" in read(world_log):
                started = True
                break
        except OSError:
            pass
        time.sleep(0.1)
    if not started:
        run.kill_everything()
        run.rc = run.proc.returncode
        run.fail("expected the world to log 'starting' within 30 s (or the launcher exited first)")
    time.sleep(1.0)
    return run


def case_ctrl_c():
    """Ctrl-C (SIGINT) to the launcher during a realtime run: exit 1 within 15 s, an interrupted summary,
    every child gone."""
    (d,) = pick_domains(ARGS.index)
    run = start_realtime_smoke("ctrl-c", d)
    log(f"[{run.name}] world started; sending SIGINT to roundup-launch (pid {run.proc.pid})")
    t_int = time.monotonic()
    run.proc.send_signal(signal.SIGINT)
    try:
        run.rc = run.proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        run.kill_everything()
        run.rc = run.proc.returncode
        run.pids = run.parse_pids()
        run.fail("expected roundup-launch to exit within 15 s of SIGINT; killed it")
    run.elapsed = time.monotonic() - run._t0
    run.pids = run.parse_pids()
    log(f"[{run.name}] exit code {run.rc} {time.monotonic() - t_int:.1f} s after SIGINT")
    run.check_cleanup()
    run.expect_rc(1)
    s = run.summary()
    if s.get("interrupted") is not True:
        run.fail(f"expected summary.json 'interrupted': true, got {s.get('interrupted')!r}")
    if s.get("success") is True:
        run.fail("expected an interrupted run not to be a success")


def case_killed_launcher():
    """kill -9 of the launcher during a realtime run: its children exit by themselves, and the next run
    on the same domain removes the shared-memory port files they left, says so, and leaves none."""
    (d,) = pick_domains(ARGS.index)
    killed = start_realtime_smoke("killed-launcher", d)
    log(f"[{killed.name}] world started; sending SIGKILL to roundup-launch (pid {killed.proc.pid})")
    os.kill(killed.proc.pid, signal.SIGKILL)
    try:
        killed.rc = killed.proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        killed.kill_everything()
        killed.fail("expected roundup-launch to die at once of SIGKILL")
    killed.pids = killed.parse_pids()
    if not killed.pids:
        killed.kill_everything()
        killed.fail("expected 'processes: world=PID ...' on stderr before the kill, found none")
    # Orphaned, the children lose their launcher: each must notice and exit by itself.
    deadline = time.monotonic() + 30
    alive = dict(killed.pids)
    while alive and time.monotonic() < deadline:
        for name, pid in list(alive.items()):
            reap(pid)
            if proc_state(pid) is None:
                del alive[name]
        time.sleep(0.2)
    if alive:
        killed.kill_everything()
        killed.fail(f"expected every child to exit within 30 s of the launcher's kill -9; still alive: "
                    f"{sorted(alive)} (killed them)")
    left = [n for n in shm_port_files(d) if re.match(r"^fastrtps_port\d+$", n)]
    log(f"[{killed.name}] every child exited; {len(left)} port files of domain {d} left: {left}")
    after = Launch("after-killed-launcher", scenario("smoke.yaml"), d, timeout=90).start()
    after.wait()
    after.check_cleanup()
    after.expect_rc(0)
    said = re.search(rf"removed (\d+) shared-memory files of DDS domain {d} left by an earlier run that was killed",
                     after.stderr())
    if left and not said:
        after.fail(f"expected the run after the kill to report removing the {len(left)} port files left in "
                   f"domain {d} ({left})")
    if not left and said:
        after.fail("reported removing shared-memory files although none was left")


def case_parallel():
    """Two runs at the same time on two domains do not interfere: each is identical to its roundup-sim run."""
    d1, d2 = pick_domains(ARGS.index, 2)
    plans = [("parallel-smoke", "smoke.yaml", d1, []), ("parallel-formation", "formation-free.yaml", d2, [])]
    sims = {name: run_sim(name + "-sim", scenario(scen), extra) for name, scen, _, extra in plans}
    runs = [Launch(name, scenario(scen), d, extra, timeout=150) for name, scen, d, extra in plans]
    for r in runs:
        r.start()
    for r in runs:
        r.wait()
    for r in runs:
        r.check_cleanup()
        r.expect_rc(0, 1)
        if f"DDS domain {r.domain}" not in r.stderr():
            r.fail(f"expected the launcher to report DDS domain {r.domain}")
        a = read(os.path.join(r.out, "trajectories.csv"))
        b = read(os.path.join(sims[r.name], "trajectories.csv"))
        if a != b:
            r.fail(f"expected trajectories.csv identical to roundup-sim's ({sims[r.name]}) although another run "
                   f"was going on at the same time; first difference at {first_difference(a, b)}")
        s = r.summary()
        expected_n = 3 if r.name == "parallel-smoke" else 9
        if s.get("mission_uavs") != expected_n:
            r.fail(f"expected {expected_n} mission UAVs in the summary (no UAV of the other run), "
                   f"got {s.get('mission_uavs')}")


CASES = {
    "realtime_limited_sensing": case_realtime_limited_sensing,
    "auction": case_auction,
    "smoke": case_smoke,
    "bench": case_bench,
    "default": case_default,
    "realtime": case_realtime,
    "lone_pursuer": case_lone_pursuer,
    "equivalence": case_equivalence,
    "bad_input": case_bad_input,
    "greedy": case_greedy,
    "ctrl_c": case_ctrl_c,
    "killed_launcher": case_killed_launcher,
    "parallel": case_parallel,
}


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=sorted(CASES))
    ap.add_argument("--index", type=int, required=True, help="the test's index (for its DDS domain)")
    ap.add_argument("--launch", required=True, help="path of roundup-launch")
    ap.add_argument("--sim", required=True, help="path of roundup-sim")
    ap.add_argument("--scenarios", required=True, help="deploy/scenarios folder")
    ap.add_argument("--out", required=True, help="output folder of this test (emptied first)")
    ARGS = ap.parse_args()
    for exe in (ARGS.launch, ARGS.sim):
        if not os.access(exe, os.X_OK):
            print(f"FAIL: {exe} is not an executable", flush=True)
            return 1
    return run_case(CASES, ARGS.case, ARGS.out)


def run_case(cases, case, out, skip=()):
    """Runs one case of a driver (this one, fault_test.py, tools_test.py): we become the subreaper of
    what it starts, it gets a clean output folder, and PASS / FAIL (exit 1) / SKIP (an exception of
    `skip`, a (type, exit code) pair) is printed with its time."""
    become_subreaper()
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out, exist_ok=True)
    t0 = time.monotonic()
    try:
        cases[case]()
    except Failure as e:
        print(f"FAIL ({case}, {time.monotonic() - t0:.1f} s): {e}", flush=True)
        return 1
    except (skip[0] if skip else ()) as e:  # an empty tuple catches nothing
        print(f"SKIP ({case}): {e}", flush=True)
        return skip[1]
    print(f"PASS ({case}, {time.monotonic() - t0:.1f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
