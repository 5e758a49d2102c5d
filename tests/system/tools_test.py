#!/usr/bin/env python3
"""Multi-process tests of the observation and deployment tools (label `system`):
roundup-echo (--list, TOPIC, --hz), the QoS profiles of deploy/qos and --profile,
roundup-launch --discovery-server, roundup-record / roundup-replay. Every case runs
real processes over Fast DDS next to a real roundup-launch run, on DDS domains of
its own (harness.pick_domains), kills only the pids it started, and checks that
none is left and that no shared-memory file of its domains stays in /dev/shm.

Usage (CTest passes the paths, see system.cmake):
  tools_test.py CASE --index N --bin DIR --scenarios DIR --qos DIR --out DIR
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import harness as h

TOPICS = ("scenario", "clock", "sensor", "command", "state", "perception", "claim", "bid", "event", "status")
TYPES = {"scenario": "Scenario", "clock": "Clock", "sensor": "SensorFrame", "command": "Command",
         "state": "State", "perception": "Perception", "claim": "Claim", "bid": "Bid", "event": "Event", "status": "Status"}


def finish(run, tools=()):
    """Wait for a launch (and then for `tools` on its domain) and check what every run must give."""
    run.wait()
    for t in tools:
        t.wait()
        t.expect_rc(0)
    run.check_cleanup()
    run.expect_rc(0)
    run.check_mission_ok(run.summary())


def participants(listing):
    return {(p["role"], p["id"]) for p in listing["participants"] if p["role"]}


def expected_roles():
    return {("world", -1), ("launch", -1), ("agent", 1), ("agent", 2), ("agent", 3), ("target", 101)}


# --- cases ---------------------------------------------------------------------------


def check_echo_list(listing):
    """--list: every process with its role and id, every topic with its type and the design QoS."""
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
    # The periodic topics' writers are transient-local, their readers volatile (dds/src/node.cpp, writer_qos).
    sensor_readers = topics["roundup/sensor"].get("readers") or [{"transient_local": True}]
    if (not (w["event"]["transient_local"] and w["scenario"]["transient_local"]) or w["clock"]["transient_local"]
            or not w["sensor"]["transient_local"] or any(r["transient_local"] for r in sensor_readers)):
        listing.fail(f"expected event and scenario transient-local, clock volatile, sensor writers transient-local "
                     f"and its readers volatile: writers {w}, sensor readers {sensor_readers}")
    if w["command"]["deadline_s"] != 2.0 or w["sensor"]["deadline_s"] != 0:
        listing.fail(f"expected a 2 s deadline on the command writers only, got command {w['command']}, "
                     f"sensor {w['sensor']}")
    h.log(f"[echo-list] {len(j['participants'])} participants, {len(topics)} topics")


def check_echo_state(state):
    """TOPIC: 40 JSON samples of UAV 2 only, in tick order, with the IDL's fields."""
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


def check_echo_hz(hz):
    """--hz: the clock ticks at time_scale / dt = 4 / 0.1 = 40 Hz; the world writes one state sample per
    UAV (4) per tick."""
    final = {r["topic"]: r for r in hz.json_lines() if r["final"]}
    clock, st = final["roundup/clock"]["hz"], final["roundup/state"]["hz"]
    # (bounds wide enough for a loaded machine, narrow enough to catch a wrong rate or a lost topic)
    if not 15 <= clock <= 50:
        hz.fail(f"expected the clock at about 40 Hz, measured {clock:.1f} Hz")
    if not 2.5 <= st / clock <= 4.5:
        hz.fail(f"expected about 4 state samples per clock tick, measured {st:.1f} / {clock:.1f} Hz")
    if final["roundup/sensor"]["bytes_per_s"] <= 0:
        hz.fail(f"expected sensor bandwidth > 0, got {final['roundup/sensor']}")
    h.log(f"[echo-hz] clock {clock:.1f} Hz, state {st:.1f} Hz, sensor {final['roundup/sensor']['bytes_per_s'] / 1024:.1f} KiB/s")


def case_echo():
    """roundup-echo --list / TOPIC / --hz against a realtime smoke run (4x the wall clock)."""
    d = h.domain()
    with h.Group() as g:
        run = g.add(h.Launch("echo-run", h.scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4"])).start()
        time.sleep(1.0)
        listing = g.add(h.Tool("echo-list", "roundup-echo", ["--list", "--json", "--duration", 3, "--domain", d], 30)).start()
        state = g.add(h.Tool("echo-state", "roundup-echo", ["state", "--id", 2, "--count", 40, "--domain", d], 30)).start()
        hz = g.add(h.Tool("echo-hz", "roundup-echo", ["--hz", "--json", "--duration", 3, "--domain", d], 30)).start()
        for t in (listing, state, hz):
            t.wait()
            t.expect_rc(0)
        finish(run)

    check_echo_list(listing)
    check_echo_state(state)
    check_echo_hz(hz)

    # Bad input: a clear message naming the unknown topic, exit code 2.
    bad = h.Tool("echo-bad", "roundup-echo", ["nosuch", "--domain", d, "--count", 1], 20).start()
    bad.wait()
    bad.expect_rc(2)
    if "nosuch" not in bad.stderr() or "roundup/state" not in bad.stderr():
        bad.fail("expected the error to name 'nosuch' and list the topics")
    h.check_domain_clean(d, "the tools exited")


def watch_shm(run, domain):
    """Poll /dev/shm while `run` goes on: the shared-memory port files of `domain` seen."""
    seen = set()
    while run.proc.poll() is None:
        seen.update(h.shm_port_files(domain))
        time.sleep(0.02)
    return seen


def case_profiles():
    """--profile: udp-only.xml keeps every process off shared memory, default.xml uses it; a bad profile is exit 2."""
    d = h.domain()
    with h.Group() as g:
        seen = {}
        for prof in ("udp-only", "default"):
            run = g.add(h.Launch(f"profile-{prof}", h.scenario("smoke.yaml"), d,
                               ["--profile", os.path.join(h.ARGS.qos, prof + ".xml")])).start()
            seen[prof] = watch_shm(run, d)
            finish(run)
            h.log(f"[profile-{prof}] shared-memory port files of domain {d} during the run: {len(seen[prof])}")
        if seen["udp-only"]:
            raise h.Failure(f"expected no shared-memory port file with udp-only.xml, saw {sorted(seen['udp-only'])}")
        if not seen["default"]:
            raise h.Failure("expected shared-memory port files with default.xml (SHM transport), saw none: "
                          "the check above would prove nothing")
        # The same profile through the environment, for a tool.
        bad_xml = os.path.join(h.ARGS.out, "broken.xml")
        with open(bad_xml, "w") as f:
            f.write("<dds><profiles><participant profile_name='x'>\n")
        run = g.add(h.Launch("profile-bad", h.scenario("smoke.yaml"), d, ["--profile", bad_xml])).start()
        run.wait()
        run.expect_rc(2)
        if "broken.xml" not in run.stderr() or "profile" not in run.stderr():
            run.fail("expected the error to name the profile file")
        if run.parse_pids():
            run.fail("expected nothing spawned with a bad profile")
        echo = h.Tool("profile-bad-echo", "roundup-echo", ["--list", "--domain", d], 20,
                    env={"FASTRTPS_DEFAULT_PROFILES_FILE": bad_xml}).start()
        echo.wait()
        echo.expect_rc(2)
        if "broken.xml" not in echo.stderr():
            echo.fail("expected the error to name the profile file of FASTRTPS_DEFAULT_PROFILES_FILE")
    h.check_domain_clean(d, "the runs")


def case_discovery_server():
    """--discovery-server: the run succeeds with every process a client of roundup-discovery-server; a
    tool sees them through the server, and not through multicast discovery."""
    d = h.domain()
    port = 20000 + 7 * d + os.getpid() % 7
    with h.Group() as g:
        run = g.add(h.Launch("ds-run", h.scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4",
                            "--discovery-server", f"127.0.0.1:{port}"])).start()
        time.sleep(1.5)
        env = {"ROS_DISCOVERY_SERVER": f"127.0.0.1:{port}"}
        via_server = g.add(h.Tool("ds-list", "roundup-echo", ["--list", "--json", "--duration", 2.5, "--domain", d],
                                30, env=env)).start()
        multicast = g.add(h.Tool("ds-list-multicast", "roundup-echo",
                               ["--list", "--json", "--duration", 2.5, "--domain", d], 30)).start()
        state = g.add(h.Tool("ds-state", "roundup-echo", ["state", "--count", 20, "--domain", d], 30, env=env)).start()
        for t in (via_server, multicast, state):
            t.wait()
            t.expect_rc(0)
        finish(run)
    m = re.search(r"discovery server 127\.0\.0\.1:(\d+) \(pid (\d+)\)", run.stderr())
    if not m or int(m.group(1)) != port:
        run.fail(f"expected 'discovery server 127.0.0.1:{port} (pid N)' on stderr")
    server_pid = int(m.group(2))
    h.reap(server_pid)
    if h.proc_state(server_pid) is not None:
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
    h.log(f"[ds] {len(got)} participants through the server, {len(participants(jm))} by multicast")
    h.check_domain_clean(d, "the run")


def read_recording(rec):
    with open(os.path.join(rec, "recording.json")) as f:
        meta = json.load(f)
    data = {}
    for topic, t in meta["topics"].items():
        with open(os.path.join(rec, t["file"])) as f:
            data[topic] = [json.loads(line) for line in f if line.strip()]
        if len(data[topic]) != t["samples"]:
            raise h.Failure(f"{rec}: recording.json says {t['samples']} samples of {topic}, the file has "
                          f"{len(data[topic])}")
    return meta, data


def record_smoke_run(rec, domain):
    """roundup-record of a smoke run on `domain` into `rec`: (the run, recording.json, the samples, the
    wall time the recording started)."""
    t_rec0 = time.time()
    with h.Group() as g:
        recorder = g.add(h.Tool("record", "roundup-record", [rec, "--until-finished", "--domain", domain],
                                90)).start()
        time.sleep(1.0)
        # Realtime at 10x (100 ticks/s): a lockstep run at full speed on a loaded machine outruns an
        # observer, and keep-last writers do not wait for it (recording.json counts the gaps).
        run = g.add(h.Launch("record-run", h.scenario("smoke.yaml"), domain,
                             ["--clock", "realtime", "--set", "runtime.time_scale=10"])).start()
        finish(run, [recorder])
    meta, data = read_recording(rec)
    return run, meta, data, t_rec0


def check_recorded_clock(run, meta, data, t_rec0):
    """A clock sample per tick from about the start to the end, and increasing reception timestamps
    of every UAV's state; the first tick recorded."""
    s = run.summary()
    ticks = s.get("ticks") or round(s["sim_time"] / 0.1)
    # Every tick from the first recorded one to the last. The world does not wait for observers: the
    # recorder's readers match its volatile writers a little after the start, usually at tick 0, but up
    # to 0.4 s of wall time later (40 ticks at 100 ticks/s) on a loaded machine: allow 0.5 s.
    late_ticks = round(0.5 * 10 / 0.1)  # 0.5 s wall at time_scale 10, dt 0.1 s
    clock_ticks = sorted(c["data"]["tick"] for c in data["roundup/clock"])
    if clock_ticks[0] > late_ticks or clock_ticks[-1] != ticks or meta["clock_ticks_missing"] != 0 or \
            len(clock_ticks) != clock_ticks[-1] - clock_ticks[0] + 1:
        raise h.Failure(f"expected a clock sample per tick from about 0 to {ticks}, recorded "
                        f"{len(clock_ticks)} from {clock_ticks[0]} to {clock_ticks[-1]} "
                        f"(clock_ticks_missing {meta['clock_ticks_missing']})")
    if not any(c["data"]["finished"] for c in data["roundup/clock"]):
        raise h.Failure("expected the recorded clock to end with finished = true")
    for uav in (1, 2, 3, 101):  # samples come out per instance (uav_id), in reception order within one
        rx = [e["rx_ns"] for e in data["roundup/state"] if e["data"]["uav_id"] == uav]
        if rx != sorted(rx) or not t_rec0 * 1e9 < rx[0] <= rx[-1] < time.time() * 1e9:
            raise h.Failure(f"expected increasing reception timestamps (ns since the epoch, during the test) "
                            f"of uav {uav}'s state, got {rx[:3]}...{rx[-3:]}")
    return clock_ticks[0]


def check_recorded_state(run, data, first_tick):
    """The recorded ground truth is the world's own trajectories.csv (to its 3 decimals); its rows from
    `first_tick` on, {(tick, id): (x, y)}."""
    csv = {}
    for row in run.read_csv():
        if int(row[0]) >= first_tick:  # from the first tick the recorder saw
            csv[(int(row[0]), int(row[2]))] = (float(row[4]), float(row[5]))
    state = {(e["data"]["tick"], e["data"]["uav_id"]): e["data"]["position"] for e in data["roundup/state"]}
    common = set(csv) & set(state)
    if len(common) < 0.9 * len(csv):
        raise h.Failure(f"expected the recorded state to cover >= 90 % of the {len(csv)} trajectories.csv rows "
                        f"from tick {first_tick} on, covers {len(common)}")
    bad = [k for k in common if abs(csv[k][0] - state[k]["x"]) > 6e-4 or abs(csv[k][1] - state[k]["y"]) > 6e-4]
    if bad:
        k = sorted(bad)[0]
        raise h.Failure(f"expected recorded positions equal to trajectories.csv; tick {k[0]} uav {k[1]}: "
                        f"csv {csv[k]}, recorded {state[k]}")
    return csv


def check_replay(rec, rec2, domain, meta, data, counts):
    """Replay onto `domain` at the recorded pace while a second recorder listens there: it gets it all."""
    with h.Group() as g:
        dur = meta["duration_s"]
        recorder2 = g.add(h.Tool("record-replayed", "roundup-record",
                                 [rec2, "--duration", dur + 5, "--domain", domain], 120)).start()
        replay = g.add(h.Tool("replay", "roundup-replay", [rec, "--rate", 1, "--delay", 2, "--domain", domain],
                              120)).start()
        replay.wait()
        replay.expect_rc(0)
        recorder2.wait()
        recorder2.expect_rc(0)
    _, data2 = read_recording(rec2)
    counts2 = {t: len(v) for t, v in data2.items()}
    h.log(f"[replay] re-recorded {counts2}")
    for topic, n in counts.items():
        got = counts2.get(topic, 0)
        if topic == "roundup/state":  # best effort
            ok = got >= 0.95 * n
        else:
            ok = got == n
        if not ok:
            raise h.Failure(f"expected the replay to carry {n} samples of {topic}, the second recording got {got}")
        # Samples come out per instance, so compare them as sets of samples.
        key = lambda e: json.dumps(e["data"], sort_keys=True)  # noqa: E731
        if topic != "roundup/state" and sorted(map(key, data2[topic])) != sorted(map(key, data[topic])):
            raise h.Failure(f"expected the replayed {topic} samples equal to the recorded ones")


def check_render(rec, render, csv):
    """--render: the figure again, from the recording alone."""
    r = h.Tool("render", "roundup-replay", [rec, "--render", render], 60).start()
    r.wait()
    r.expect_rc(0)
    with open(os.path.join(render, "trajectories.csv")) as f:
        rows = f.read().splitlines()[1:]
    if len(rows) < 0.9 * len(csv):
        r.fail(f"expected about {len(csv)} rows in the rendered trajectories.csv, got {len(rows)}")
    ids, _, _ = h.svg_path_ids(os.path.join(render, "trajectories.svg"))
    if not {"1", "2", "3", "101"} <= ids:
        r.fail(f"expected a path per UAV in the rendered SVG, got {sorted(filter(None, ids))}")


def case_record_replay():
    """roundup-record a lockstep smoke run; the recorded state is the world's trajectories.csv; roundup-replay
    plays it onto another domain where roundup-record gets it all again; --render draws the figure again."""
    d1, d2 = h.domains(2)
    rec, rec2, render = (h.out_path(n) for n in ("rec", "rec-replayed", "rendered"))
    for p in (rec, rec2, render):
        shutil.rmtree(p, ignore_errors=True)
    run, meta, data, t_rec0 = record_smoke_run(rec, d1)
    counts = {t: len(v) for t, v in data.items()}
    h.log(f"[record] {counts}")
    for topic in ("roundup/scenario", "roundup/status", "roundup/event"):
        if counts.get(topic, 0) < 1:
            raise h.Failure(f"expected at least one {topic} sample in the recording, got {counts}")
    first_tick = check_recorded_clock(run, meta, data, t_rec0)
    csv = check_recorded_state(run, data, first_tick)
    check_replay(rec, rec2, d2, meta, data, counts)
    check_render(rec, render, csv)
    for d in (d1, d2):
        h.check_domain_clean(d, "record and replay")


def case_cyclone():
    """Eclipse Cyclone DDS (C, types from idl/roundup.idl by Cyclone's idlc) reads roundup/state during a run:
    valid samples, equal to the world's trajectories.csv."""
    d = h.domain()
    with h.Group() as g:
        run = g.add(h.Launch("cyclone-run", h.scenario("smoke.yaml"), d,
                           ["--clock", "realtime", "--set", "runtime.time_scale=4"])).start()
        reader = g.add(h.Tool("cyclone-reader", "roundup-cyclone-state-reader", [d, 200, 20], 40)).start()
        finish(run, [reader])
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
    h.log(f"[cyclone] 200 samples read by Cyclone DDS, {matched} compared equal to trajectories.csv")
    h.check_domain_clean(d, "the run")


SKIP = 77  # CTest SKIP_RETURN_CODE of the netns test


def sh(*cmd, check=True):
    r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, timeout=30)
    if check and r.returncode != 0:
        raise h.Failure(f"$ {' '.join(map(str, cmd))} exited {r.returncode}: {r.stderr.strip()}")
    return r.stdout


class Hosts:
    """Network namespaces joined by veth pairs to a bridge in a namespace of its own, made and torn down
    here: nothing is added to the namespace the test runs in."""

    def __init__(self, names):
        tag = f"ru{os.getpid()}"  # full pid: an earlier run's leftovers are told apart by it
        self.tag = tag
        self.bridge_ns = f"{tag}br"
        self.ns = {host: f"{tag}{host}" for host in names}
        self.dev = {host: f"{tag}{host}0" for host in names}  # the host's end of its veth pair
        a, b = 16 + os.getpid() % 200, (os.getpid() // 200) % 250
        self.ip = {host: f"10.{a}.{b}.{i + 1}" for i, host in enumerate(names)}
        self.made = []

    def up(self):
        sh("ip", "netns", "add", self.bridge_ns)
        self.made.append(self.bridge_ns)
        brx = ("ip", "netns", "exec", self.bridge_ns)
        sh(*brx, "ip", "link", "set", "lo", "up")
        sh(*brx, "ip", "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
        sh(*brx, "ip", "link", "set", "br0", "up")
        for host, ns in self.ns.items():
            sh("ip", "netns", "add", ns)
            self.made.append(ns)
            peer = f"{self.tag}{host}1"
            sh("ip", "link", "add", self.dev[host], "netns", ns, "type", "veth", "peer", "name", peer,
               "netns", self.bridge_ns)
            sh(*brx, "ip", "link", "set", peer, "master", "br0")
            sh(*brx, "ip", "link", "set", peer, "up")
            x = ("ip", "netns", "exec", ns)
            sh(*x, "ip", "link", "set", "lo", "up")
            sh(*x, "ip", "addr", "add", f"{self.ip[host]}/24", "dev", self.dev[host])
            sh(*x, "ip", "link", "set", self.dev[host], "up")
            sh(*x, "ip", "route", "add", "224.0.0.0/4", "dev", self.dev[host])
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
            for host, ns in self.ns.items():
                sh("ip", "netns", "exec", ns, "tc", "qdisc", "replace", "dev", self.dev[host], "root", "netem",
                   "delay", f"{delay_ms}ms", "loss", f"{loss_pct}%")
            return f"tc netem delay {delay_ms} ms, loss {loss_pct} %"
        if not shutil.which("nft"):
            raise h.Skip(f"tc netem is not available ({probe.stderr.strip()}) and nft (nftables) is not installed")
        h.log(f"[netns] tc netem is not available in this kernel ({probe.stderr.strip()}): {loss_pct} % loss with "
            f"nftables instead, and NO added delay")
        for host, ns in self.ns.items():
            x = ("ip", "netns", "exec", ns, "nft")
            sh(*x, "add", "table", "inet", "roundup_loss")
            sh(*x, "add", "chain", "inet", "roundup_loss", "out", "{ type filter hook output priority 0; }")
            sh(*x, "add", "rule", "inet", "roundup_loss", "out", "meta", "l4proto", "udp", "numgen", "random",
               "mod", "100", "<", str(loss_pct), "counter", "drop")
        self.nft = True
        return f"nftables {loss_pct} % loss of outgoing UDP (no delay: no netem in this kernel)"

    def clear_netem(self):
        for host, ns in self.ns.items():
            sh("ip", "netns", "exec", ns, "tc", "qdisc", "del", "dev", self.dev[host], "root", check=False)
            if getattr(self, "nft", False):
                sh("ip", "netns", "exec", ns, "nft", "delete", "table", "inet", "roundup_loss", check=False)

    def counters(self):
        """Per host: packets/bytes sent and received on its link, and what netem dropped."""
        out = {}
        for host, ns in self.ns.items():
            st = json.loads(sh("ip", "netns", "exec", ns, "ip", "-s", "-j", "link", "show", "dev", self.dev[host]))[0]
            q = sh("ip", "netns", "exec", ns, "tc", "-s", "qdisc", "show", "dev", self.dev[host])
            if getattr(self, "nft", False):
                q = sh("ip", "netns", "exec", ns, "nft", "list", "table", "inet", "roundup_loss", check=False)
                q = q.replace("counter packets", "dropped")
            m = re.search(r"dropped (\d+)", q)
            out[host] = {"tx_packets": st["stats64"]["tx"]["packets"], "tx_bytes": st["stats64"]["tx"]["bytes"],
                      "rx_packets": st["stats64"]["rx"]["packets"], "rx_bytes": st["stats64"]["rx"]["bytes"],
                      "netem_dropped": int(m.group(1)) if m else 0}
        return out

    def down(self):
        for ns in reversed(self.made):
            sh("ip", "netns", "del", ns, check=False)
        self.made = []


def netns_run(hosts, name, domain, placement, extra_world=(), timeout=120):
    """The world, agents and targets of smoke.yaml spread over the namespaces, over UDP only."""
    out = os.path.join(h.ARGS.out, name)
    shutil.rmtree(out, ignore_errors=True)
    env = {"ROUNDUP_BIN": h.ARGS.bin, "ROUNDUP_SCENARIO": h.scenario("smoke.yaml"), "ROUNDUP_OUT": out,
           "ROUNDUP_DOMAIN": str(domain), "ROUNDUP_PROFILE": os.path.join(h.ARGS.qos, "udp-only.xml"),
           "ROUNDUP_STARTUP_TIMEOUT": "30"}
    run_role = os.path.join(os.path.dirname(h.ARGS.qos), "run-role.sh")
    procs = {}
    with h.Group() as g:
        for host, roles in placement.items():
            for role in roles:
                args = ["netns", "exec", hosts.ns[host], run_role, role]
                e = dict(env, ROUNDUP_ARGS=" ".join(extra_world)) if role == "world" else env
                procs[role] = g.add(h.Tool(f"{name}-{role}", shutil.which("ip"), args, timeout, env=e))
        t0 = time.monotonic()
        for role in sorted(procs, key=lambda r: r != "world"):
            procs[role].start()
        for role, p in procs.items():
            p.wait()
        elapsed = time.monotonic() - t0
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
        raise h.Skip("needs root (ip netns, tc)")
    for tool in ("ip", "tc"):
        if not shutil.which(tool):
            raise h.Skip(f"needs '{tool}' (iproute2)")
    # Namespaces of an earlier run of this test that was killed before its clean-up (ru<pid>...,
    # with no such process any more): removed, so that they do not pile up.
    for ns in sh("ip", "netns", "list", check=False).split():
        m = re.match(r"^ru(\d+)(br|w|a|b)$", ns)
        if m and not os.path.exists(f"/proc/{m.group(1)}"):
            h.log(f"[netns] removing {ns}, left by an earlier run")
            sh("ip", "netns", "del", ns, check=False)
    d = h.domain()
    hosts = Hosts(["w", "a", "b"])
    placement = {"w": ["world"], "a": ["agent-1", "agent-2"], "b": ["agent-3", "target-101"]}
    report = []
    try:
        try:
            hosts.up()
        except h.Failure as e:
            raise h.Skip(f"cannot make network namespaces here: {e}")
        h.log(f"[netns] namespaces {sorted(hosts.ns.values())} + {hosts.bridge_ns}, hosts {hosts.ip}")
        # The lossy run on the realtime clock (2x): in lockstep every lost sample holds the tick until
        # Fast DDS repairs it, and a UAV silent for runtime.tick_deadline is declared lost.
        for name, netem, extra in (("netns-plain", False, ()),
                                   ("netns-netem", True, ("--set", "clock=realtime", "--set", "runtime.time_scale=2"))):
            applied = hosts.netem(20, 5) if netem else "none"
            h.log(f"[{name}] network: {applied}")
            before = hosts.counters()
            s, elapsed = netns_run(hosts, name, d, placement, extra)
            after = hosts.counters()
            traffic = {host: {k: after[host][k] - before[host][k] for k in after[host]} for host in after}
            report.append((name, s, elapsed, traffic))
            line = ", ".join(f"{host}: tx {t['tx_packets']} pkts / {t['tx_bytes'] / 1e6:.2f} MB, rx {t['rx_packets']} pkts"
                             f", netem dropped {t['netem_dropped']}" for host, t in traffic.items())
            h.log(f"[{name}] mission {s['outcome']} in {s['sim_time']} s simulated, {s['ticks']} ticks, "
                f"{elapsed:.1f} s wall ({s.get('ticks_per_second', 0):.0f} ticks/s); traffic {line}")
            if sum(t["rx_packets"] for t in traffic.values()) < s["ticks"]:
                raise h.Failure(f"[{name}] expected the run's traffic on the namespaces' links (>= one packet per "
                              f"tick), counted {traffic}")
            if netem and sum(t["netem_dropped"] for t in traffic.values()) == 0:
                raise h.Failure(f"[{name}] expected netem to drop some packets (5 % loss), counted {traffic}")
            hosts.clear_netem()
    finally:
        hosts.down()
    left = [ns for ns in sh("ip", "netns", "list").split() if ns.startswith(hosts.tag)]
    if left:
        raise h.Failure(f"expected every namespace of the test removed, left: {left}")
    h.check_domain_clean(d, "the runs")


CASES = {"echo": case_echo, "profiles": case_profiles, "discovery_server": case_discovery_server,
         "record_replay": case_record_replay, "cyclone": case_cyclone,
         "netns": case_netns}


if __name__ == "__main__":
    sys.exit(h.main(__doc__, CASES, ("bin", "scenarios", "qos", "out"), skip=(h.Skip, SKIP)))
