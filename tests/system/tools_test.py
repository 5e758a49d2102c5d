#!/usr/bin/env python3
"""Multi-process tests of the observation and deployment tools (label `system`):
roundup-echo (--list, TOPIC, --hz), the QoS profiles of deploy/qos and --profile,
roundup-launch --discovery-server, roundup-record / roundup-replay. Every case runs
real processes over Fast DDS next to a real roundup-launch run, on DDS domains of
its own (launch_test.pick_domains), kills only the pids it started, and checks that
none is left and that no shared-memory file of its domains stays in /dev/shm.

Usage (CTest passes the paths, see system.cmake):
  tools_test.py CASE --index N --bin DIR --scenarios DIR --qos DIR --out DIR
"""

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import launch_test as lt
from launch_test import Failure, Launch, log, pick_domains, remove_stale_shm, shm_port_files, tail

ARGS = None
TOPICS = ("scenario", "clock", "sensor", "command", "state", "perception", "claim", "bid", "event", "status")
TYPES = {"scenario": "Scenario", "clock": "Clock", "sensor": "SensorFrame", "command": "Command",
         "state": "State", "perception": "Perception", "claim": "Claim", "bid": "Bid", "event": "Event", "status": "Status"}


class Tool:
    """One tool process (roundup-echo, -record, -replay): its own session, output in files."""

    def __init__(self, name, exe, args, timeout, env=None):
        self.name = name
        self.cmd = [os.path.join(ARGS.bin, exe), *map(str, args)]
        self.timeout = timeout
        self.out_path = os.path.join(ARGS.out, name + ".stdout")
        self.err_path = os.path.join(ARGS.out, name + ".stderr")
        self.env = None if env is None else {**os.environ, **env}
        self.proc = None
        self.rc = None

    def start(self):
        log(f"[{self.name}] $ {' '.join(self.cmd)}")
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            self.proc = subprocess.Popen(self.cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                         start_new_session=True, env=self.env)
        return self

    def wait(self):
        try:
            self.rc = self.proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise Failure(f"[{self.name}] did not finish within {self.timeout} s; killed it\n{self.diagnostics()}")
        log(f"[{self.name}] exit code {self.rc}")
        return self.rc

    def kill(self):
        if self.proc and self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait(timeout=10)

    def stdout(self):
        with open(self.out_path, errors="replace") as f:
            return f.read()

    def stderr(self):
        with open(self.err_path, errors="replace") as f:
            return f.read()

    def diagnostics(self):
        return (f"  command: {' '.join(self.cmd)}\n  exit code: {self.rc}\n"
                f"  --- stderr\n{tail(self.err_path, 20)}  --- stdout\n{tail(self.out_path, 10)}")

    def fail(self, what):
        raise Failure(f"[{self.name}] {what}\n{self.diagnostics()}")

    def expect_rc(self, *codes):
        if self.rc not in codes:
            self.fail(f"expected exit code {' or '.join(map(str, codes))}, got {self.rc}")

    def json_lines(self):
        out = []
        for i, line in enumerate(self.stdout().splitlines()):
            try:
                out.append(json.loads(line))
            except ValueError as e:
                self.fail(f"stdout line {i + 1} is not JSON ({e}): {line[:200]!r}")
        return out


class Group:
    """Tools and launches of one case: on any failure every one still running is killed."""

    def __init__(self):
        self.items = []

    def add(self, item):
        self.items.append(item)
        return item

    def kill_all(self):
        for it in self.items:
            if isinstance(it, Tool):
                it.kill()
            elif it.proc is not None and it.proc.poll() is None:
                it.kill_everything()


def scenario(name):
    return os.path.join(ARGS.scenarios, name)


def launch(name, scen, domain, extra=(), timeout=90.0):
    return Launch(name, scen, domain, list(extra), timeout=timeout)


def finish(group, run, tools=()):
    """Wait for a launch (and then for `tools` on its domain) and check what every run must give."""
    run.wait()
    for t in tools:
        t.wait()
        t.expect_rc(0)
    run.check_cleanup()
    run.expect_rc(0)
    run.check_mission_ok(run.summary())


def check_domain_clean(domain, what):
    left = shm_port_files(domain)
    if left:
        remove_stale_shm(domain)
        raise Failure(f"expected no Fast DDS shared-memory port file of domain {domain} after {what}; left: {left}")


def participants(listing):
    return {(p["role"], p["id"]) for p in listing["participants"] if p["role"]}


def expected_roles():
    return {("world", -1), ("launch", -1), ("agent", 1), ("agent", 2), ("agent", 3), ("target", 101)}


# --- cases ---------------------------------------------------------------------------


def case_echo():
    """roundup-echo --list / TOPIC / --hz against a realtime smoke run (4x the wall clock)."""
    (d,) = pick_domains(ARGS.index)
    g = Group()
    try:
        run = g.add(launch("echo-run", scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4"])).start()
        time.sleep(1.0)
        listing = g.add(Tool("echo-list", "roundup-echo", ["--list", "--json", "--duration", 3, "--domain", d], 30)).start()
        state = g.add(Tool("echo-state", "roundup-echo", ["state", "--id", 2, "--count", 40, "--domain", d], 30)).start()
        hz = g.add(Tool("echo-hz", "roundup-echo", ["--hz", "--json", "--duration", 3, "--domain", d], 30)).start()
        for t in (listing, state, hz):
            t.wait()
            t.expect_rc(0)
        finish(g, run)
    finally:
        g.kill_all()

    # --list: every process with its role and id, every topic with its type and the design QoS.
    (j,) = listing.json_lines()
    got = participants(j)
    if not expected_roles() <= got:
        listing.fail(f"expected participants {sorted(expected_roles())} (role, id), got {sorted(got)}")
    topics = {t["name"]: t for t in j["topics"]}
    for short in TOPICS:
        t = topics.get("roundup/" + short)
        if t is None:
            listing.fail(f"expected topic roundup/{short} in --list, got {sorted(topics)}")
        if t["types"] != ["roundup::msg::" + TYPES[short]]:
            listing.fail(f"expected roundup/{short} of type roundup::msg::{TYPES[short]}, got {t['types']}")
        if not t["writers"]:
            listing.fail(f"expected a writer of roundup/{short}, got none")
    w = {short: topics["roundup/" + short]["writers"][0] for short in TOPICS}
    if w["state"]["reliable"] or not w["clock"]["reliable"]:
        listing.fail(f"expected state best effort and clock reliable, got {w['state']} / {w['clock']}")
    # The periodic topics' writers are transient-local, their readers volatile (dds_node.cpp, writer_qos).
    sensor_readers = topics["roundup/sensor"].get("readers") or [{"transient_local": True}]
    if (not (w["event"]["transient_local"] and w["scenario"]["transient_local"]) or w["clock"]["transient_local"]
            or not w["sensor"]["transient_local"] or any(r["transient_local"] for r in sensor_readers)):
        listing.fail(f"expected event and scenario transient-local, clock volatile, sensor writers transient-local "
                     f"and its readers volatile: writers {w}, sensor readers {sensor_readers}")
    if w["command"]["deadline_s"] != 2.0 or w["sensor"]["deadline_s"] != 0:
        listing.fail(f"expected a 2 s deadline on the command writers only, got command {w['command']}, "
                     f"sensor {w['sensor']}")
    log(f"[echo-list] {len(j['participants'])} participants, {len(topics)} topics")

    # TOPIC: 40 JSON samples of UAV 2 only, in tick order, with the IDL's fields.
    samples = state.json_lines()
    if len(samples) != 40:
        state.fail(f"expected 40 samples (--count 40), got {len(samples)}")
    keys = {"uav_id", "tick", "role", "position", "heading", "speed", "alive", "assigned_target"}
    for s in samples:
        if set(s) != keys or s["uav_id"] != 2 or s["role"] != 0 or set(s["position"]) != {"x", "y"}:
            state.fail(f"expected state samples of uav 2 with fields {sorted(keys)}, got {s}")
    ticks = [s["tick"] for s in samples]
    if ticks != sorted(ticks) or len(set(ticks)) < 30:
        state.fail(f"expected increasing ticks, got {ticks}")

    # --hz: the clock ticks at time_scale / dt = 4 / 0.1 = 40 Hz; the world writes
    # one state sample per UAV (4) per tick.
    final = {r["topic"]: r for r in hz.json_lines() if r["final"]}
    clock, st = final["roundup/clock"]["hz"], final["roundup/state"]["hz"]
    # (bounds wide enough for a loaded machine, narrow enough to catch a wrong rate or a lost topic)
    if not 15 <= clock <= 50:
        hz.fail(f"expected the clock at about 40 Hz, measured {clock:.1f} Hz")
    if not 2.5 <= st / clock <= 4.5:
        hz.fail(f"expected about 4 state samples per clock tick, measured {st:.1f} / {clock:.1f} Hz")
    if final["roundup/sensor"]["bytes_per_s"] <= 0:
        hz.fail(f"expected sensor bandwidth > 0, got {final['roundup/sensor']}")
    log(f"[echo-hz] clock {clock:.1f} Hz, state {st:.1f} Hz, sensor {final['roundup/sensor']['bytes_per_s'] / 1024:.1f} KiB/s")

    # Bad input: a clear message naming the unknown topic, exit code 2.
    bad = Tool("echo-bad", "roundup-echo", ["nosuch", "--domain", d, "--count", 1], 20).start()
    bad.wait()
    bad.expect_rc(2)
    if "nosuch" not in bad.stderr() or "roundup/state" not in bad.stderr():
        bad.fail("expected the error to name 'nosuch' and list the topics")
    check_domain_clean(d, "the tools exited")


def watch_shm(run, domain):
    """Poll /dev/shm while `run` goes on: the shared-memory port files of `domain` seen."""
    seen = set()
    while run.proc.poll() is None:
        seen.update(shm_port_files(domain))
        time.sleep(0.02)
    return seen


def case_profiles():
    """--profile: udp-only.xml keeps every process off shared memory, default.xml uses it; a bad profile is exit 2."""
    (d,) = pick_domains(ARGS.index)
    g = Group()
    try:
        seen = {}
        for prof in ("udp-only", "default"):
            run = g.add(launch(f"profile-{prof}", scenario("smoke.yaml"), d,
                               ["--profile", os.path.join(ARGS.qos, prof + ".xml")])).start()
            seen[prof] = watch_shm(run, d)
            finish(g, run)
            log(f"[profile-{prof}] shared-memory port files of domain {d} during the run: {len(seen[prof])}")
        if seen["udp-only"]:
            raise Failure(f"expected no shared-memory port file with udp-only.xml, saw {sorted(seen['udp-only'])}")
        if not seen["default"]:
            raise Failure("expected shared-memory port files with default.xml (SHM transport), saw none: "
                          "the check above would prove nothing")
        # The same profile through the environment, for a tool.
        bad_xml = os.path.join(ARGS.out, "broken.xml")
        with open(bad_xml, "w") as f:
            f.write("<dds><profiles><participant profile_name='x'>\n")
        run = g.add(launch("profile-bad", scenario("smoke.yaml"), d, ["--profile", bad_xml])).start()
        run.wait()
        run.expect_rc(2)
        if "broken.xml" not in run.stderr() or "profile" not in run.stderr():
            run.fail("expected the error to name the profile file")
        if run.parse_pids():
            run.fail("expected nothing spawned with a bad profile")
        echo = Tool("profile-bad-echo", "roundup-echo", ["--list", "--domain", d], 20,
                    env={"FASTRTPS_DEFAULT_PROFILES_FILE": bad_xml}).start()
        echo.wait()
        echo.expect_rc(2)
        if "broken.xml" not in echo.stderr():
            echo.fail("expected the error to name the profile file of FASTRTPS_DEFAULT_PROFILES_FILE")
    finally:
        g.kill_all()
    check_domain_clean(d, "the runs")


def case_discovery_server():
    """--discovery-server: the run succeeds with every process a client of roundup-discovery-server; a
    tool sees them through the server, and not through multicast discovery."""
    (d,) = pick_domains(ARGS.index)
    port = 20000 + 7 * d + os.getpid() % 7
    g = Group()
    try:
        run = g.add(launch("ds-run", scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4",
                            "--discovery-server", f"127.0.0.1:{port}"])).start()
        time.sleep(1.5)
        env = {"ROS_DISCOVERY_SERVER": f"127.0.0.1:{port}"}
        via_server = g.add(Tool("ds-list", "roundup-echo", ["--list", "--json", "--duration", 2.5, "--domain", d],
                                30, env=env)).start()
        multicast = g.add(Tool("ds-list-multicast", "roundup-echo",
                               ["--list", "--json", "--duration", 2.5, "--domain", d], 30)).start()
        state = g.add(Tool("ds-state", "roundup-echo", ["state", "--count", 20, "--domain", d], 30, env=env)).start()
        for t in (via_server, multicast, state):
            t.wait()
            t.expect_rc(0)
        finish(g, run)
    finally:
        g.kill_all()
    m = re.search(r"discovery server 127\.0\.0\.1:(\d+) \(pid (\d+)\)", run.stderr())
    if not m or int(m.group(1)) != port:
        run.fail(f"expected 'discovery server 127.0.0.1:{port} (pid N)' on stderr")
    server_pid = int(m.group(2))
    lt.reap(server_pid)
    if lt.proc_state(server_pid) is not None:
        os.kill(server_pid, signal.SIGKILL)
        run.fail(f"expected the discovery server (pid {server_pid}) gone after the run")
    (j,) = via_server.json_lines()
    got = participants(j)
    if not expected_roles() <= got:
        via_server.fail(f"expected every process through the server: {sorted(expected_roles())}, got {sorted(got)}")
    (jm,) = multicast.json_lines()
    if participants(jm) & expected_roles():
        multicast.fail(f"expected no roundup process on multicast discovery (they are clients), "
                       f"got {sorted(participants(jm))}")
    if len(state.json_lines()) != 20:
        state.fail("expected 20 state samples through the discovery server")
    log(f"[ds] {len(got)} participants through the server, {len(participants(jm))} by multicast")
    check_domain_clean(d, "the run")


def read_recording(rec):
    with open(os.path.join(rec, "recording.json")) as f:
        meta = json.load(f)
    data = {}
    for topic, t in meta["topics"].items():
        with open(os.path.join(rec, t["file"])) as f:
            data[topic] = [json.loads(line) for line in f if line.strip()]
        if len(data[topic]) != t["samples"]:
            raise Failure(f"{rec}: recording.json says {t['samples']} samples of {topic}, the file has "
                          f"{len(data[topic])}")
    return meta, data


def case_record_replay():
    """roundup-record a lockstep smoke run; the recorded state is the world's trajectories.csv; roundup-replay
    plays it onto another domain where roundup-record gets it all again; --render draws the figure again."""
    d1, d2 = pick_domains(ARGS.index, 2)
    rec, rec2, render = (os.path.join(ARGS.out, n) for n in ("rec", "rec-replayed", "rendered"))
    for p in (rec, rec2, render):
        shutil.rmtree(p, ignore_errors=True)
    g = Group()
    t_rec0 = time.time()
    try:
        recorder = g.add(Tool("record", "roundup-record", [rec, "--until-finished", "--domain", d1], 90)).start()
        time.sleep(1.0)
        # Realtime at 10x (100 ticks/s): a lockstep run at full speed on a loaded machine outruns an
        # observer, and keep-last writers do not wait for it (recording.json counts the gaps).
        run = g.add(launch("record-run", scenario("smoke.yaml"), d1,
                           ["--clock", "realtime", "--set", "runtime.time_scale=10"])).start()
        finish(g, run, [recorder])
    finally:
        g.kill_all()
    meta, data = read_recording(rec)
    counts = {t: len(v) for t, v in data.items()}
    log(f"[record] {counts}")
    s = run.summary()
    ticks = s.get("ticks") or round(s["sim_time"] / 0.1)
    for topic in ("roundup/scenario", "roundup/status", "roundup/event"):
        if counts.get(topic, 0) < 1:
            raise Failure(f"expected at least one {topic} sample in the recording, got {counts}")
    # Every tick from the first recorded one to the last. The world does not wait for observers: the
    # recorder's readers match its volatile writers a little after the start, usually at tick 0, but up
    # to 0.4 s of wall time later (40 ticks at 100 ticks/s) was seen on a loaded machine in a CI dry run:
    # allow 0.5 s.
    late_ticks = round(0.5 * 10 / 0.1)  # 0.5 s wall at time_scale 10, dt 0.1 s
    clock_ticks = sorted(c["data"]["tick"] for c in data["roundup/clock"])
    if clock_ticks[0] > late_ticks or clock_ticks[-1] != ticks or meta["clock_ticks_missing"] != 0 or \
            len(clock_ticks) != clock_ticks[-1] - clock_ticks[0] + 1:
        raise Failure(f"expected a clock sample per tick from about 0 to {ticks}, recorded "
                      f"{len(clock_ticks)} from {clock_ticks[0]} to {clock_ticks[-1]} "
                      f"(clock_ticks_missing {meta['clock_ticks_missing']})")
    if not any(c["data"]["finished"] for c in data["roundup/clock"]):
        raise Failure("expected the recorded clock to end with finished = true")
    for uav in (1, 2, 3, 101):  # samples come out per instance (uav_id), in reception order within one
        rx = [e["rx_ns"] for e in data["roundup/state"] if e["data"]["uav_id"] == uav]
        if rx != sorted(rx) or not t_rec0 * 1e9 < rx[0] <= rx[-1] < time.time() * 1e9:
            raise Failure(f"expected increasing reception timestamps (ns since the epoch, during the test) "
                          f"of uav {uav}'s state, got {rx[:3]}...{rx[-3:]}")
    # The recorded ground truth is the world's own trajectories.csv (to its 3 decimals).
    csv = {}
    for row in run.read_csv():
        if int(row[0]) >= clock_ticks[0]:  # from the first tick the recorder saw
            csv[(int(row[0]), int(row[2]))] = (float(row[4]), float(row[5]))
    state = {(e["data"]["tick"], e["data"]["uav_id"]): e["data"]["position"] for e in data["roundup/state"]}
    common = set(csv) & set(state)
    if len(common) < 0.9 * len(csv):
        raise Failure(f"expected the recorded state to cover >= 90 % of the {len(csv)} trajectories.csv rows "
                      f"from tick {clock_ticks[0]} on, covers {len(common)}")
    bad = [k for k in common if abs(csv[k][0] - state[k]["x"]) > 6e-4 or abs(csv[k][1] - state[k]["y"]) > 6e-4]
    if bad:
        k = sorted(bad)[0]
        raise Failure(f"expected recorded positions equal to trajectories.csv; tick {k[0]} uav {k[1]}: "
                      f"csv {csv[k]}, recorded {state[k]}")

    # Replay onto d2 at the recorded pace while a second recorder listens there.
    g = Group()
    try:
        dur = meta["duration_s"]
        recorder2 = g.add(Tool("record-replayed", "roundup-record",
                               [rec2, "--duration", dur + 5, "--domain", d2], 120)).start()
        replay = g.add(Tool("replay", "roundup-replay", [rec, "--rate", 1, "--delay", 2, "--domain", d2],
                            120)).start()
        replay.wait()
        replay.expect_rc(0)
        recorder2.wait()
        recorder2.expect_rc(0)
    finally:
        g.kill_all()
    _, data2 = read_recording(rec2)
    counts2 = {t: len(v) for t, v in data2.items()}
    log(f"[replay] re-recorded {counts2}")
    for topic, n in counts.items():
        got = counts2.get(topic, 0)
        if topic == "roundup/state":  # best effort
            ok = got >= 0.95 * n
        else:
            ok = got == n
        if not ok:
            raise Failure(f"expected the replay to carry {n} samples of {topic}, the second recording got {got}")
        # Samples come out per instance, so compare them as sets of samples.
        key = lambda e: json.dumps(e["data"], sort_keys=True)  # noqa: E731
        if topic != "roundup/state" and sorted(map(key, data2[topic])) != sorted(map(key, data[topic])):
            raise Failure(f"expected the replayed {topic} samples equal to the recorded ones")

    # --render: the figure again, from the recording alone.
    r = Tool("render", "roundup-replay", [rec, "--render", render], 60).start()
    r.wait()
    r.expect_rc(0)
    with open(os.path.join(render, "trajectories.csv")) as f:
        rows = f.read().splitlines()[1:]
    if len(rows) < 0.9 * len(csv):
        r.fail(f"expected about {len(csv)} rows in the rendered trajectories.csv, got {len(rows)}")
    root = ET.parse(os.path.join(render, "trajectories.svg")).getroot()
    ids = {p.get("data-id") for p in root.iter() if p.tag.split("}")[-1] == "path"}
    if not {"1", "2", "3", "101"} <= ids:
        r.fail(f"expected a path per UAV in the rendered SVG, got {sorted(filter(None, ids))}")
    for d in (d1, d2):
        check_domain_clean(d, "record and replay")


def case_cyclone():
    """Eclipse Cyclone DDS (C, types from idl/roundup.idl by Cyclone's idlc) reads roundup/state during a run:
    valid samples, equal to the world's trajectories.csv."""
    (d,) = pick_domains(ARGS.index)
    g = Group()
    try:
        run = g.add(launch("cyclone-run", scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4"])).start()
        reader = g.add(Tool("cyclone-reader", "roundup-cyclone-state-reader", [d, 200, 20], 40)).start()
        finish(g, run, [reader])
    finally:
        g.kill_all()
    rows = {}
    for row in run.read_csv():
        rows[(int(row[0]), int(row[2]))] = (float(row[4]), float(row[5]), row[3])
    lines = [line.split() for line in reader.stdout().splitlines()]
    if len(lines) != 200:
        reader.fail(f"expected 200 sample lines, got {len(lines)}")
    matched = 0
    for uav, tick, role, x, y, _heading, alive, _assigned in lines:
        key = (int(tick), int(uav))
        if int(uav) not in (1, 2, 3, 101) or alive != "1":
            reader.fail(f"expected alive UAVs 1, 2, 3, 101 only, got {' '.join((uav, tick, role, alive))}")
        if key in rows:
            cx, cy, crole = rows[key]
            if abs(cx - float(x)) > 6e-4 or abs(cy - float(y)) > 6e-4 or crole != ("target" if role == "1" else "mission"):
                reader.fail(f"expected Cyclone's tick {tick} uav {uav} = trajectories.csv ({cx}, {cy}, {crole}), "
                            f"got ({x}, {y}, role {role})")
            matched += 1
    if matched < 180:
        reader.fail(f"expected (almost) every Cyclone sample in trajectories.csv, found {matched} of 200")
    log(f"[cyclone] 200 samples read by Cyclone DDS, {matched} compared equal to trajectories.csv")
    check_domain_clean(d, "the run")


SKIP = 77  # CTest SKIP_RETURN_CODE of the netns test


class Skip(Exception):
    """The case cannot run here (not root, no ip/tc): CTest reports it as skipped."""


def sh(*cmd, check=True):
    r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, timeout=30)
    if check and r.returncode != 0:
        raise Failure(f"$ {' '.join(map(str, cmd))} exited {r.returncode}: {r.stderr.strip()}")
    return r.stdout


class Hosts:
    """Network namespaces joined by veth pairs to a bridge in a namespace of its own, made and torn down
    here: nothing is added to the namespace the test runs in."""

    def __init__(self, names):
        tag = f"ru{os.getpid()}"  # full pid: an earlier run's leftovers are told apart by it
        self.tag = tag
        self.bridge_ns = f"{tag}br"
        self.ns = {h: f"{tag}{h}" for h in names}
        self.dev = {h: f"{tag}{h}0" for h in names}  # the host's end of its veth pair
        a, b = 16 + os.getpid() % 200, (os.getpid() // 200) % 250
        self.ip = {h: f"10.{a}.{b}.{i + 1}" for i, h in enumerate(names)}
        self.made = []

    def up(self):
        sh("ip", "netns", "add", self.bridge_ns)
        self.made.append(self.bridge_ns)
        brx = ("ip", "netns", "exec", self.bridge_ns)
        sh(*brx, "ip", "link", "set", "lo", "up")
        sh(*brx, "ip", "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
        sh(*brx, "ip", "link", "set", "br0", "up")
        for h, ns in self.ns.items():
            sh("ip", "netns", "add", ns)
            self.made.append(ns)
            peer = f"{self.tag}{h}1"
            sh("ip", "link", "add", self.dev[h], "netns", ns, "type", "veth", "peer", "name", peer,
               "netns", self.bridge_ns)
            sh(*brx, "ip", "link", "set", peer, "master", "br0")
            sh(*brx, "ip", "link", "set", peer, "up")
            x = ("ip", "netns", "exec", ns)
            sh(*x, "ip", "link", "set", "lo", "up")
            sh(*x, "ip", "addr", "add", f"{self.ip[h]}/24", "dev", self.dev[h])
            sh(*x, "ip", "link", "set", self.dev[h], "up")
            sh(*x, "ip", "route", "add", "224.0.0.0/4", "dev", self.dev[h])
        return self

    def netem(self, delay_ms, loss_pct):
        """Delay and loss on every host's outgoing link with tc netem; where the kernel has no netem
        qdisc (sch_netem), the loss alone with nftables (random drop of outgoing UDP). Returns what was
        applied, for the report."""
        first = next(iter(self.ns))
        probe = subprocess.run(["ip", "netns", "exec", self.ns[first], "tc", "qdisc", "replace", "dev",
                                self.dev[first], "root", "netem", "delay", f"{delay_ms}ms", "loss", f"{loss_pct}%"],
                               capture_output=True, text=True, timeout=30)
        if probe.returncode == 0:
            for h, ns in self.ns.items():
                sh("ip", "netns", "exec", ns, "tc", "qdisc", "replace", "dev", self.dev[h], "root", "netem",
                   "delay", f"{delay_ms}ms", "loss", f"{loss_pct}%")
            return f"tc netem delay {delay_ms} ms, loss {loss_pct} %"
        if not shutil.which("nft"):
            raise Skip(f"tc netem is not available ({probe.stderr.strip()}) and nft (nftables) is not installed")
        log(f"[netns] tc netem is not available in this kernel ({probe.stderr.strip()}): {loss_pct} % loss with "
            f"nftables instead, and NO added delay")
        for h, ns in self.ns.items():
            x = ("ip", "netns", "exec", ns, "nft")
            sh(*x, "add", "table", "inet", "roundup_loss")
            sh(*x, "add", "chain", "inet", "roundup_loss", "out", "{ type filter hook output priority 0; }")
            sh(*x, "add", "rule", "inet", "roundup_loss", "out", "meta", "l4proto", "udp", "numgen", "random",
               "mod", "100", "<", str(loss_pct), "counter", "drop")
        self.nft = True
        return f"nftables {loss_pct} % loss of outgoing UDP (no delay: no netem in this kernel)"

    def clear_netem(self):
        for h, ns in self.ns.items():
            sh("ip", "netns", "exec", ns, "tc", "qdisc", "del", "dev", self.dev[h], "root", check=False)
            if getattr(self, "nft", False):
                sh("ip", "netns", "exec", ns, "nft", "delete", "table", "inet", "roundup_loss", check=False)

    def counters(self):
        """Per host: packets/bytes sent and received on its link, and what netem dropped."""
        out = {}
        for h, ns in self.ns.items():
            st = json.loads(sh("ip", "netns", "exec", ns, "ip", "-s", "-j", "link", "show", "dev", self.dev[h]))[0]
            q = sh("ip", "netns", "exec", ns, "tc", "-s", "qdisc", "show", "dev", self.dev[h])
            if getattr(self, "nft", False):
                q = sh("ip", "netns", "exec", ns, "nft", "list", "table", "inet", "roundup_loss", check=False)
                q = q.replace("counter packets", "dropped")
            m = re.search(r"dropped (\d+)", q)
            out[h] = {"tx_packets": st["stats64"]["tx"]["packets"], "tx_bytes": st["stats64"]["tx"]["bytes"],
                      "rx_packets": st["stats64"]["rx"]["packets"], "rx_bytes": st["stats64"]["rx"]["bytes"],
                      "netem_dropped": int(m.group(1)) if m else 0}
        return out

    def down(self):
        for ns in reversed(self.made):
            sh("ip", "netns", "del", ns, check=False)
        self.made = []


def netns_run(hosts, name, domain, placement, extra_world=(), timeout=120):
    """The world, agents and targets of smoke.yaml spread over the namespaces, over UDP only."""
    out = os.path.join(ARGS.out, name)
    shutil.rmtree(out, ignore_errors=True)
    env = {"ROUNDUP_BIN": ARGS.bin, "ROUNDUP_SCENARIO": scenario("smoke.yaml"), "ROUNDUP_OUT": out,
           "ROUNDUP_DOMAIN": str(domain), "ROUNDUP_PROFILE": os.path.join(ARGS.qos, "udp-only.xml"),
           "ROUNDUP_STARTUP_TIMEOUT": "30"}
    run_role = os.path.join(os.path.dirname(ARGS.qos), "run-role.sh")
    g = Group()
    procs = {}
    try:
        for host, roles in placement.items():
            for role in roles:
                args = ["netns", "exec", hosts.ns[host], run_role, role]
                e = dict(env, ROUNDUP_ARGS=" ".join(extra_world)) if role == "world" else env
                procs[role] = g.add(Tool(f"{name}-{role}", shutil.which("ip"), args, timeout, env=e))
        t0 = time.monotonic()
        for role in sorted(procs, key=lambda r: r != "world"):
            procs[role].start()
        for role, p in procs.items():
            p.wait()
        elapsed = time.monotonic() - t0
    finally:
        g.kill_all()
    world = procs["world"]
    world.expect_rc(0)
    for role, p in procs.items():
        p.expect_rc(0)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    if s.get("success") is not True or s.get("collisions", {}).get("total") != 0:
        world.fail(f"expected the mission to succeed without collision, got {s.get('outcome')!r}, "
                   f"collisions {s.get('collisions')}")
    return s, elapsed


def case_netns():
    """The project's own hosts: the world in one network namespace, the agents and the target in two others,
    joined by veth pairs and a bridge, over UDP; once plain, once with tc netem 20 ms delay and 5 % loss."""
    if os.geteuid() != 0:
        raise Skip("needs root (ip netns, tc)")
    for tool in ("ip", "tc"):
        if not shutil.which(tool):
            raise Skip(f"needs '{tool}' (iproute2)")
    # Namespaces of an earlier run of this test that was killed before its clean-up (ru<pid>...,
    # with no such process any more): removed, so that they do not pile up.
    for ns in sh("ip", "netns", "list", check=False).split():
        m = re.match(r"^ru(\d+)(br|w|a|b)$", ns)
        if m and not os.path.exists(f"/proc/{m.group(1)}"):
            log(f"[netns] removing {ns}, left by an earlier run")
            sh("ip", "netns", "del", ns, check=False)
    (d,) = pick_domains(ARGS.index)
    hosts = Hosts(["w", "a", "b"])
    placement = {"w": ["world"], "a": ["agent-1", "agent-2"], "b": ["agent-3", "target-101"]}
    report = []
    try:
        try:
            hosts.up()
        except Failure as e:
            raise Skip(f"cannot make network namespaces here: {e}")
        log(f"[netns] namespaces {sorted(hosts.ns.values())} + {hosts.bridge_ns}, hosts {hosts.ip}")
        # The lossy run on the realtime clock (2x): in lockstep every lost sample holds the tick until
        # Fast DDS repairs it, and a UAV silent for runtime.tick_deadline is declared lost.
        for name, netem, extra in (("netns-plain", False, ()),
                                   ("netns-netem", True, ("--set", "clock=realtime", "--set", "runtime.time_scale=2"))):
            applied = hosts.netem(20, 5) if netem else "none"
            log(f"[{name}] network: {applied}")
            before = hosts.counters()
            s, elapsed = netns_run(hosts, name, d, placement, extra)
            after = hosts.counters()
            traffic = {h: {k: after[h][k] - before[h][k] for k in after[h]} for h in after}
            report.append((name, s, elapsed, traffic))
            line = ", ".join(f"{h}: tx {t['tx_packets']} pkts / {t['tx_bytes'] / 1e6:.2f} MB, rx {t['rx_packets']} pkts"
                             f", netem dropped {t['netem_dropped']}" for h, t in traffic.items())
            log(f"[{name}] mission {s['outcome']} in {s['sim_time']} s simulated, {s['ticks']} ticks, "
                f"{elapsed:.1f} s wall ({s.get('ticks_per_second', 0):.0f} ticks/s); traffic {line}")
            if sum(t["rx_packets"] for t in traffic.values()) < s["ticks"]:
                raise Failure(f"[{name}] expected the run's traffic on the namespaces' links (>= one packet per "
                              f"tick), counted {traffic}")
            if netem and sum(t["netem_dropped"] for t in traffic.values()) == 0:
                raise Failure(f"[{name}] expected netem to drop some packets (5 % loss), counted {traffic}")
            hosts.clear_netem()
    finally:
        hosts.down()
    left = [ns for ns in sh("ip", "netns", "list").split() if ns.startswith(hosts.tag)]
    if left:
        raise Failure(f"expected every namespace of the test removed, left: {left}")
    check_domain_clean(d, "the runs")


CASES = {"echo": case_echo, "profiles": case_profiles, "discovery_server": case_discovery_server,
         "record_replay": case_record_replay, "cyclone": case_cyclone,
         "netns": case_netns}


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=sorted(CASES))
    ap.add_argument("--index", type=int, required=True)
    ap.add_argument("--bin", required=True, help="folder of the roundup-* executables")
    ap.add_argument("--scenarios", required=True)
    ap.add_argument("--qos", required=True, help="deploy/qos folder")
    ap.add_argument("--out", required=True)
    ARGS = ap.parse_args()
    lt.ARGS = argparse.Namespace(launch=os.path.join(ARGS.bin, "roundup-launch"), out=ARGS.out, index=ARGS.index)
    return lt.run_case(CASES, ARGS.case, ARGS.out, skip=(Skip, SKIP))


if __name__ == "__main__":
    sys.exit(main())
