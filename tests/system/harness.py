"""The shared harness of the system-test drivers (launch_test.py, fault_test.py, tools_test.py): argument
parsing, DDS domains of a test's own, the processes a test starts (roundup-launch runs and tools, each in
a session of its own, killed only by the pids we started), the checks every run gets (every process gone,
no Fast DDS shared-memory file of its domain left in /dev/shm), and reading a run's outputs.

Each driver calls main(doc, cases, ...); a case is a function that raises Failure when a check fails.
Standard library only.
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
import time
import xml.etree.ElementTree as ET

CSV_HEADER = "tick,time,id,role,x,y,heading,v,assigned_target"
DOMAIN_LO, DOMAIN_HI = 20, 220

# The parsed command line of the driver (main): index, out, scenarios, launch, bin and, per driver, sim
# or qos.
ARGS = None


class Failure(Exception):
    """A test assertion failed; the message says what was expected and what happened."""


class Skip(Exception):
    """The case cannot run here (not root, no ip/tc): CTest reports it as skipped."""


def log(msg):
    print(msg, flush=True)


def tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            content = f.read().splitlines()
    except OSError as e:
        return f"    (cannot read {path}: {e})\n"
    return "".join(f"    {line}\n" for line in content[-lines:]) or "    (empty)\n"


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def out_path(name):
    return os.path.join(ARGS.out, name)


def scenario(name):
    return os.path.join(ARGS.scenarios, name)


def first_difference(a, b):
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return f"line {i + 1}:\n      launch: {x}\n      sim:    {y}"
    return f"lengths differ: {len(la)} vs {len(lb)} lines"


def svg_path_ids(path):
    """The data-id of every <path> of an SVG file, and the number of paths."""
    root = ET.parse(path).getroot()
    paths = [p for p in root.iter() if p.tag.split("}")[-1] == "path"]
    return {p.get("data-id") for p in paths}, len(paths), root


# --- DDS domains and /dev/shm ----------------------------------------------------------

SHM_PORT_RE = re.compile(r"^(?:sem\.)?fastrtps_port(\d+)(?:_el|_sl|_mutex)?$")
SEGMENT_RE = re.compile(r"^fastrtps_[0-9a-f]+$")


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
    """`count` distinct domains in DOMAIN_LO..DOMAIN_HI from the test index and our pid, skipping a
    domain whose shared-memory port files exist (somebody else is using it)."""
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


def domains(count=1):
    """`count` free domains of this test (from --index)."""
    return pick_domains(ARGS.index, count)


def domain():
    """The free domain of this test (from --index)."""
    return domains(1)[0]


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


def stale_segments():
    """Fast DDS shared-memory segments (fastrtps_<hex>) whose lock no live process holds: left by a
    killed process. Segments are not named after a domain, so a run is checked for new stale ones."""
    stale = set()
    for name in os.listdir("/dev/shm"):
        if not SEGMENT_RE.match(name):
            continue
        try:
            with open(os.path.join("/dev/shm", name + "_el"), "rb") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                fcntl.flock(lock, fcntl.LOCK_UN)
        except BlockingIOError:
            continue  # held: a live process's
        except OSError:
            pass
        stale.add(name)
    return stale


def check_domain_clean(domain, what):
    left = shm_port_files(domain)
    if left:
        remove_stale_shm(domain)
        raise Failure(f"expected no Fast DDS shared-memory port file of domain {domain} after {what}; left: {left}")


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


def kill_pid(pid):
    """SIGKILL to the group of `pid` (each of the launcher's children leads one) and to `pid` itself."""
    for kill in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, signal.SIGKILL)):
        try:
            kill()
        except (ProcessLookupError, PermissionError):
            pass


def wait_for_log(path, needle, timeout, proc, poll=0.05):
    """True once the file at `path` contains `needle`; False after `timeout` s or when `proc` exited."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if needle in read(path):
                return True
        except OSError:
            pass
        time.sleep(poll)
    return False


class Process:
    """One process the test starts: a session of its own, stdout and stderr in ARGS.out/NAME.stdout and
    .stderr, killed (its group) on a timeout."""

    def __init__(self, name, cmd, timeout, env=None):
        self.name = name
        self.cmd = list(cmd)
        self.timeout = timeout
        self.stdout_path = out_path(name) + ".stdout"
        self.stderr_path = out_path(name) + ".stderr"
        self.env = None if env is None else {**os.environ, **env}
        self.proc = None
        self.rc = None

    def start(self):
        log(f"[{self.name}] $ {' '.join(self.cmd)}")
        self._t0 = time.monotonic()
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            self.proc = subprocess.Popen(self.cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                         start_new_session=True, env=self.env)
        return self

    def stdout(self):
        try:
            return read(self.stdout_path, "r")
        except OSError:
            return ""

    def stderr(self):
        try:
            return read(self.stderr_path, "r")
        except OSError:
            return ""

    def running(self):
        return self.proc is not None and self.proc.poll() is None

    def diagnostics(self):
        return (f"  command: {' '.join(self.cmd)}\n  exit code: {self.rc}\n"
                f"  --- stderr\n{tail(self.stderr_path, 20)}  --- stdout\n{tail(self.stdout_path, 10)}")

    def fail(self, what):
        raise Failure(f"[{self.name}] {what}\n{self.diagnostics()}")

    def expect_rc(self, *codes):
        if self.rc not in codes:
            self.fail(f"expected exit code {' or '.join(map(str, codes))}, got {self.rc}")


class Tool(Process):
    """One tool process (roundup-echo, -record, -replay, -forge, ...) from ARGS.bin."""

    def __init__(self, name, exe, args, timeout, env=None):
        super().__init__(name, [os.path.join(ARGS.bin, exe), *map(str, args)], timeout, env)

    def wait(self, what=None):
        """Its exit code; on a timeout it is killed and the case fails (saying `what` was expected)."""
        try:
            self.rc = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise Failure(f"[{self.name}] {what or f'did not finish within {self.timeout} s'}; killed it\n"
                          f"{self.diagnostics()}")
        log(f"[{self.name}] exit code {self.rc}")
        return self.rc

    def kill(self):
        if self.running():
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait(timeout=10)

    def json_lines(self):
        out = []
        for i, line in enumerate(self.stdout().splitlines()):
            try:
                out.append(json.loads(line))
            except ValueError as e:
                self.fail(f"stdout line {i + 1} is not JSON ({e}): {line[:200]!r}")
        return out


class Group:
    """Tools and launches of one case: on leaving it (with or without a failure) every one still
    running is killed."""

    def __init__(self):
        self.items = []

    def add(self, item):
        self.items.append(item)
        return item

    def kill_all(self):
        for it in self.items:
            if isinstance(it, Tool):
                it.kill()
            elif it.running():
                it.kill_everything()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.kill_all()
        return False


class Launch(Process):
    """One roundup-launch run: its process, its output folder, the pids it printed."""

    def __init__(self, name, scenario, domain, extra=(), timeout=90.0):
        self.scenario = scenario
        self.domain = domain
        self.out = out_path(name)
        super().__init__(name, [ARGS.launch, scenario, "--domain", str(domain), "--out", self.out, *extra], timeout)
        self.elapsed = None
        self.pids = {}

    def start(self):
        shutil.rmtree(self.out, ignore_errors=True)
        # A session of its own: on a timeout we kill its whole group (the
        # launcher puts each child in a group of its own; those we kill by pid).
        return super().start()

    def parse_pids(self):
        """{"world": pid, "agent 1": pid, ..., "target 101": pid} from 'processes: world=PID agent 1=PID ...'."""
        m = re.search(r"processes:(.*)", self.stderr())
        if not m:
            return {}
        return {k: int(v) for k, v in re.findall(r"((?:world|agent \d+|target \d+))=(-?\d+)", m.group(1))}

    def wait(self, timeout=None):
        """Its exit code; on a timeout it and its children are killed and the case fails."""
        timeout = self.timeout if timeout is None else timeout
        try:
            self.rc = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill_everything()
            raise Failure(f"[{self.name}] roundup-launch did not finish within {timeout:.0f} s; "
                          f"killed it and its children\n{self.diagnostics()}")
        finally:
            self.elapsed = time.monotonic() - self._t0
            self.pids = self.parse_pids()
        log(f"[{self.name}] exit code {self.rc} after {self.elapsed:.1f} s")
        return self.rc

    def finish(self, *codes):
        """Wait for the run, check that it left nothing behind and exited with one of `codes`."""
        self.wait()
        self.check_cleanup()
        self.expect_rc(*codes)
        return self

    def kill_everything(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        for pid in self.parse_pids().values():
            if pid > 0 and proc_state(pid) is not None:
                kill_pid(pid)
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
                kill_pid(pid)
                reap(pid, block=True)
            self.fail(f"expected every child to be gone after roundup-launch exited; still alive: {desc}")
        left = shm_port_files(self.domain)
        if left:
            self.fail(f"expected no Fast DDS shared-memory port file of domain {self.domain} in /dev/shm "
                      f"(ports {7400 + 250 * self.domain}..{7400 + 250 * self.domain + 249}); left: {left}")

    def check_nothing_spawned(self, needles):
        """A rejected input: exit code 2, stderr says every text of `needles`, no process, no logs."""
        self.expect_rc(2)
        err = self.stderr()
        for n in needles:
            if n not in err:
                self.fail(f"expected stderr to contain {n!r}")
        if "processes:" in err:
            self.fail("expected nothing to be spawned, but the launcher printed a processes line")
        if os.path.exists(os.path.join(self.out, "logs")):
            self.fail(f"expected no logs folder in {self.out} (nothing spawned)")
        self.check_cleanup(expect_pids=False)
        log(f"[{self.name}] exit 2: {err.strip().splitlines()[-1][:160] if err.strip() else ''}")

    # --- its outputs ---

    def read_json(self, name):
        path = os.path.join(self.out, name)
        try:
            with open(path) as f:
                return json.load(f)
        except (OSError, ValueError) as e:
            self.fail(f"expected a readable {path}: {e}")

    def summary(self):
        return self.read_json("summary.json")

    def events(self):
        path = os.path.join(self.out, "events.ndjson")
        try:
            with open(path) as f:
                return [json.loads(line) for line in f if line.strip()]
        except (OSError, ValueError) as e:
            self.fail(f"expected a readable {path}: {e}")

    def log_text(self, name):
        return read(os.path.join(self.out, "logs", name))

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


def run_sim(name, scen, extra=()):
    """roundup-sim (ARGS.sim) of `scen` into ARGS.out/NAME; its folder. Exit 0 or 1 (mission failed) only."""
    out = out_path(name)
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


def expect_rejected(name, scen, domain, extra, needles):
    """roundup-launch refuses a bad scenario, override or flag: see Launch.check_nothing_spawned."""
    run = Launch(name, scen, domain, extra, timeout=30).start()
    run.wait()
    run.check_nothing_spawned(needles)


# --- the driver ------------------------------------------------------------------------

# The options a driver may take: (flag, help).
OPTIONS = {
    "launch": "path of roundup-launch",
    "sim": "path of roundup-sim",
    "bin": "folder of the roundup-* executables",
    "scenarios": "deploy/scenarios folder",
    "qos": "deploy/qos folder",
    "out": "output folder of this test (emptied first)",
}


def parse_args(doc, cases, options):
    """The command line `CASE --index N --OPTION VALUE ...` of a driver taking `options`; ARGS.bin and
    ARGS.launch are each filled in from the other."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=sorted(cases))
    ap.add_argument("--index", type=int, required=True, help="the test's index (for its DDS domain)")
    for name in options:
        ap.add_argument("--" + name, required=True, help=OPTIONS[name])
    args = ap.parse_args()
    if "bin" not in options:
        args.bin = os.path.dirname(args.launch)
    if "launch" not in options:
        args.launch = os.path.join(args.bin, "roundup-launch")
    return args


def run_case(cases, case, out, skip=()):
    """Runs one case of a driver: we become the subreaper of what it starts, it gets a clean output
    folder, and PASS / FAIL (exit 1) / SKIP (an exception of `skip`, a (type, exit code) pair) is
    printed with its time."""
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


def main(doc, cases, options, skip=()):
    """Parse the command line, check the executables, run the case; the exit code of the driver."""
    global ARGS
    ARGS = parse_args(doc, cases, options)
    for name in ("launch", "sim"):
        exe = getattr(ARGS, name, None)
        if name in options and not os.access(exe, os.X_OK):
            print(f"FAIL: {exe} is not an executable", flush=True)
            return 1
    return run_case(cases, ARGS.case, ARGS.out, skip)
