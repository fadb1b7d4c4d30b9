#!/usr/bin/env python3
"""Soak and chaos bench: a whole simulated room, live over DDS, for a long time.

Runs `pomnet sim` output played by one pomnet-edge-camera per camera,
pomnet-edge-uwb fed the sim's UWB log over UDP, a primary and a standby
pomnet-fusion-server (ownership strengths 100 and 50), a `pomnet record` under
test and an observer `pomnet record` (occupancy, uwb, status and silhouettes, uncompressed,
never killed: the bench's own view of what flowed), all on the loopback DDS
profile at the room's 25 frames/s. Every process's resident memory is sampled
over time.

--chaos kills (SIGKILL) and restarts, at random every --chaos-interval seconds
on average, an edge camera, edge-uwb, the recorder or the primary fusion
server (each in turn, in a shuffled order) and prints each kill's recovery
time: the next set with that camera / the standby's first set / the next UWB
reading / the new recording's first message.

At the end it prints, per process, the resident memory growth after the
warm-up (--warmup, default the first 5 minutes), the sets solved against the
frame slots expected, every missing slot explained by a fusion counter or a
chaos window, and checks every recording with `pomnet info`.

The sim's videos end: a camera whose video ends is restarted on the next
segment in step (started ahead, its frame 0 held back until its start time,
its 1 s background warm-up overlapping the end of the previous segment), so a
clip of --sim-duration seconds loops for as long as --duration asks. For an
hour without loops, simulate the hour once (--sim-duration 3660, slow) and
reuse it (--keep-sim).

A camera restarted after a kill starts its video from the beginning at the
first frame slot --restart-lead (1.5) s ahead (the capture times stay on the room's frame grid,
the content is not in step with the other cameras until its next loop): the
bench measures sets, recovery and memory, not accuracy.

Example (the hour, with chaos):
  bench/soak/soak.py --bin-dir build --duration 3600 --chaos --out /tmp/soak
Smoke (4 minutes, chaos every ~40 s):
  bench/soak/soak.py --bin-dir build --duration 240 --warmup 60 --chaos --chaos-interval 40
"""

import argparse
import bisect
import fcntl
import json
import os
import random
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
NS = 1_000_000_000


def now_ns():
    return time.time_ns()


def log(msg):
    print(msg, flush=True)


# ---------------------------------------------------------------- processes

class Proc:
    """One child process with its log file; SIGKILL or SIGTERM to end it."""

    def __init__(self, role, argv, log_path):
        self.role = role
        self.argv = argv
        self.log_path = log_path
        self.logf = open(log_path, "ab")
        self.logf.write(("\n$ " + " ".join(argv) + "\n").encode())
        self.logf.flush()
        self.p = subprocess.Popen(argv, stdout=self.logf, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL)
        self.started_ns = now_ns()
        self.pid = self.p.pid
        self.rss = []  # (t_ns, kB)

    def alive(self):
        return self.p.poll() is None

    def kill(self):
        if self.alive():
            self.p.send_signal(signal.SIGKILL)
        self.p.wait()
        self.logf.close()

    def stop(self, timeout=10):
        if self.alive():
            self.p.send_signal(signal.SIGTERM)
            try:
                self.p.wait(timeout)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
                self.logf.close()
                return None
        self.logf.close()
        return self.p.returncode

    def sample_rss(self, t):
        try:
            with open("/proc/%d/status" % self.pid) as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        self.rss.append((t, int(line.split()[1])))
                        return
        except OSError:
            pass


# ---------------------------------------------------------------- MCAP + CDR

def mcap_messages(path):
    """(topic, log_time, data) of an MCAP file whose chunks are uncompressed
    (the observer's); stops quietly at a cut-off record."""
    with open(path, "rb") as f:
        buf = f.read()
    channels, schemas = {}, {}
    out = []

    def records(b, pos, end):
        while pos + 9 <= end:
            op = b[pos]
            (length,) = struct.unpack_from("<Q", b, pos + 1)
            body = pos + 9
            if body + length > end:
                return
            yield op, body, length
            pos = body + length

    def handle(op, b, body, length):
        if op == 0x04:  # Channel
            cid, sid = struct.unpack_from("<HH", b, body)
            (tl,) = struct.unpack_from("<I", b, body + 4)
            channels[cid] = b[body + 8: body + 8 + tl].decode()
        elif op == 0x05:  # Message
            cid, _seq, log_time, _pub = struct.unpack_from("<HIQQ", b, body)
            out.append((channels.get(cid, "?"), log_time, b[body + 22: body + length]))
        elif op == 0x06:  # Chunk
            p = body + 8 + 8 + 8 + 4
            (cl,) = struct.unpack_from("<I", b, p)
            comp = b[p + 4: p + 4 + cl].decode()
            p += 4 + cl
            (rl,) = struct.unpack_from("<Q", b, p)
            p += 8
            if comp != "":
                raise RuntimeError(path + ": compressed chunk (%s); the observer writes none" % comp)
            for op2, body2, len2 in records(b, p, p + rl):
                handle(op2, b, body2, len2)

    if buf[:8] != b"\x89MCAP0\r\n":
        raise RuntimeError(path + ": not an MCAP file")
    for op, body, length in records(buf, 8, len(buf)):
        handle(op, buf, body, length)
    del schemas
    return out


class Cdr:
    """XCDR1 little-endian reader (what Fast DDS 2.9 writes for these types)."""

    def __init__(self, data):
        if len(data) < 4 or data[1] != 0x01:
            raise ValueError("not little-endian CDR")
        self.b = data
        self.p = 4

    def align(self, n):
        off = self.p - 4
        self.p += (-off) % n

    def u(self, fmt, size):
        self.align(size)
        (v,) = struct.unpack_from("<" + fmt, self.b, self.p)
        self.p += size
        return v

    def string(self):
        n = self.u("I", 4)
        s = self.b[self.p: self.p + n - 1].decode(errors="replace") if n else ""
        self.p += n
        return s

    def strings(self):
        return [self.string() for _ in range(self.u("I", 4))]


def decode_occupancy(data):
    c = Cdr(data)
    room = c.string()
    c.u("H", 2)
    set_time = c.u("q", 8)
    set_number = c.u("Q", 8)
    cx = c.u("I", 4)
    cy = c.u("I", 4)
    c.u("d", 8), c.u("d", 8), c.u("d", 8)
    n = c.u("I", 4)
    c.align(4)
    c.p += 4 * n
    c.u("I", 4)
    c.u("B", 1)
    used = c.strings()
    missing = c.strings()
    tags = c.strings()
    del cx, cy
    return {"room": room, "set_time": set_time, "set_number": set_number, "cameras_used": used,
            "cameras_missing": missing, "tags_used": tags}


def decode_silhouette(data):
    c = Cdr(data)
    c.string()
    camera = c.string()
    c.u("H", 2)
    return camera, c.u("q", 8)


def decode_status(data):
    c = Cdr(data)
    node = c.string()
    c.u("H", 2)
    kind = c.string()
    room = c.string()
    c.string()
    pid = c.u("i", 4)
    t = c.u("q", 8)
    c.u("d", 8)
    state = c.string()
    c.u("d", 8)
    c.u("I", 4)
    counters = {}
    for _ in range(c.u("I", 4)):
        name = c.string()
        counters[name] = c.u("Q", 8)
    return {"node": node, "kind": kind, "room": room, "pid": pid, "time": t, "state": state,
            "counters": counters}


# ---------------------------------------------------------------- UWB feeder

def read_uwb_csv(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("tag"):
                continue
            p = line.strip().split(",")
            if len(p) < 6:
                continue
            rows.append((int(p[1]), int(p[0]), float(p[2]), float(p[3]), float(p[4]), float(p[5])))
    rows.sort()
    return rows


class UwbFeeder(threading.Thread):
    """Sends the sim's readings as 40-byte location packets in real time,
    looping the log with the cameras' segment schedule."""

    def __init__(self, rows, sim_start, first_segment_ns, period_ns, skip_ns, port):
        super().__init__(daemon=True)
        self.rows, self.sim_start = rows, sim_start
        self.first, self.period, self.skip = first_segment_ns, period_ns, skip_ns
        self.port = port
        self.stop_flag = threading.Event()
        self.sent = 0

    def run(self):
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        seg = 0
        while not self.stop_flag.is_set():
            base = self.first + seg * self.period  # wall ns of scene time 0
            for t, tag, x, y, z, sigma in self.rows:
                scene = t - self.sim_start
                if seg > 0 and scene < self.skip:
                    continue
                if scene >= self.period + self.skip:
                    break
                due = base + scene
                while True:
                    wait = (due - now_ns()) / NS
                    if self.stop_flag.is_set():
                        return
                    if wait <= 0:
                        break
                    time.sleep(min(wait, 0.2))
                pkt = struct.pack(">HHQIffffq", 0xE298, 0x026B, tag, 1, x, y, z, sigma * sigma, due)
                try:
                    sock.sendto(pkt, ("127.0.0.1", self.port))
                    self.sent += 1
                except OSError:
                    pass
            seg += 1


def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


# ---------------------------------------------------------------- the room

class Room:
    def __init__(self, a, exe, sim_dir, cameras, fps, frames):
        self.a, self.exe, self.sim_dir = a, exe, sim_dir
        self.cameras, self.fps = cameras, fps
        self.period = round(NS / fps)
        self.clip_ns = frames * self.period
        self.warm_ns = 25 * self.period  # edge camera --warmup default: 25 frames
        self.seg_ns = self.clip_ns - self.warm_ns  # a segment's published span
        self.logs = os.path.join(a.out, "logs")
        self.dds = ["--profile", a.profile, "--domain", str(a.domain)]
        self.procs = []  # every Proc ever started
        self.cam = {}  # camera -> {"proc", "start", "next"}
        self.recordings = []
        self.rec_n = 0
        self.port = free_udp_port()
        self.shm_before = set(shm_segments())

    def spawn(self, role, argv):
        p = Proc(role, argv, os.path.join(self.logs, role.replace("/", "_") + ".log"))
        self.procs.append(p)
        return p

    def start_camera(self, cam, start_ns):
        return self.spawn("edge-camera/" + cam, [
            self.exe["edge_camera"], "--room", self.a.room, "--camera", cam, "--source",
            os.path.join(self.sim_dir, "video", cam + ".avi"), "--start-time", "%dns" % start_ns,
            "--log-level", "warn"] + self.dds)

    def start_fusion(self, which):
        strength = "100" if which == "primary" else "50"
        return self.spawn("fusion-" + which, [
            self.exe["fusion_server"], "--room", self.a.room, "--log-level", "warn",
            "--ownership-strength", strength, "--node-name", "fusion-" + which] + self.dds)

    def start_uwb(self):
        return self.spawn("edge-uwb", [
            self.exe["edge_uwb"], "--room", self.a.room, "--input", "udp://127.0.0.1:%d" % self.port,
            "--log-level", "warn"] + self.dds)

    def start_recorder(self):
        self.rec_n += 1
        path = os.path.join(self.a.out, "recordings", "rec_%03d.mcap" % self.rec_n)
        self.recordings.append(path)
        return self.spawn("recorder", [self.exe["pomnet"], "record", "--out", path, "--quiet"] + self.dds)

    def next_slot(self, after_ns):
        k = -(-(after_ns - self.t0) // self.period)
        return self.t0 + k * self.period

    def start(self):
        self.t0 = now_ns() + 6 * NS  # every process up and discovered by then
        self.t0 -= self.t0 % self.period
        os.makedirs(os.path.join(self.a.out, "recordings"), exist_ok=True)
        self.observer = self.spawn("observer", [
            self.exe["pomnet"], "record", "--out", os.path.join(self.a.out, "observer.mcap"),
            "--topics", "pomnet/occupancy,pomnet/uwb,pomnet/status,pomnet/silhouettes", "--compression", "none",
            "--quiet"] + self.dds)
        self.fusion = {"primary": self.start_fusion("primary"), "standby": self.start_fusion("standby")}
        self.uwb = self.start_uwb()
        self.recorder = self.start_recorder()
        for cam in self.cameras:
            self.cam[cam] = {"proc": self.start_camera(cam, self.t0), "start": self.t0, "next": None}

    def tick(self):
        """Loops the videos: the next segment starts 3 s ahead of its start
        time, which is where the previous one's warm-up ends."""
        t = now_ns()
        for cam, c in self.cam.items():
            nxt_start = c["start"] + self.seg_ns
            if c["next"] is None and t >= nxt_start - 3 * NS:
                c["next"] = (self.start_camera(cam, nxt_start), nxt_start)
            if c["next"] is not None and t >= c["next"][1] + self.warm_ns:
                if c["proc"].alive():
                    c["proc"].stop(5)
                c["proc"], c["start"] = c["next"]
                c["next"] = None


# ---------------------------------------------------------------- main

def find_exe(bin_dir):
    cands = {
        "pomnet": ["tools/pomnet", "pomnet"],
        "edge_camera": ["edge-camera/pomnet-edge-camera", "pomnet-edge-camera"],
        "edge_uwb": ["edge-uwb/pomnet-edge-uwb", "pomnet-edge-uwb"],
        "fusion_server": ["fusion-server/pomnet-fusion-server", "pomnet-fusion-server"],
    }
    out = {}
    for k, paths in cands.items():
        for p in paths:
            full = os.path.join(bin_dir, p)
            if os.access(full, os.X_OK):
                out[k] = full
                break
        else:
            sys.exit("soak: no %s under %s (--bin-dir: a build folder or a folder of executables)"
                     % (paths[-1], bin_dir))
    return out


def read_manifest(sim_dir):
    m = {}
    with open(os.path.join(sim_dir, "manifest.txt")) as f:
        for line in f:
            if ":" in line:
                k, v = line.split(":", 1)
                m[k.strip()] = v.strip()
    return m


def lease_domain():
    """A domain no other test process holds: the lease scheme of
    tests/support/test_domain.hpp (flock on /tmp/pomnet-test-leases/domain-N,
    N in 100..232, held until this process exits)."""
    d = "/tmp/pomnet-test-leases"
    os.makedirs(d, exist_ok=True)
    for n in range(100, 233):
        fd = os.open(os.path.join(d, "domain-%d" % n), os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return n  # fd kept open: the lock lasts as long as the bench
        except OSError:
            os.close(fd)
    sys.exit("soak: every test domain 100..232 is leased")


def percent(a, b):
    return 100.0 * (b - a) / a if a else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.split("\n")[2:]))
    ap.add_argument("--duration", type=float, default=3600, help="seconds of live room (default 3600)")
    ap.add_argument("--warmup", type=float, default=300,
                    help="memory growth is measured after this many seconds (default 300)")
    ap.add_argument("--chaos", action="store_true", help="kill and restart processes at random")
    ap.add_argument("--chaos-interval", type=float, default=180,
                    help="mean seconds between kills (default 180; each gap drawn from 0.5..1.5 x)")
    ap.add_argument("--seed", type=int, default=1, help="random seed of the chaos (default 1)")
    ap.add_argument("--sample-every", type=float, default=10, help="memory sampling period, s (default 10)")
    ap.add_argument("--bin-dir", default=os.path.join(SOURCE, "build"),
                    help="a build folder or a folder with the four executables (default SOURCE/build)")
    ap.add_argument("--room", default=os.path.join(SOURCE, "deploy/rooms/paper-room.textproto"))
    ap.add_argument("--scenario", default=os.path.join(SOURCE, "deploy/scenarios/paper.textproto"))
    ap.add_argument("--sim-duration", type=float, default=60,
                    help="seconds of video to simulate; looped when shorter than --duration (default 60)")
    ap.add_argument("--sim-dir", help="use this pomnet sim output instead of simulating")
    ap.add_argument("--keep-sim", action="store_true", help="reuse OUT/sim when it is there")
    ap.add_argument("--profile", default=os.path.join(SOURCE, "deploy/profiles/loopback.xml"),
                    help="Fast DDS profile (default deploy/profiles/loopback.xml: loopback only)")
    ap.add_argument("--domain", default="42",
                    help="DDS domain (default 42), or 'lease' for a free one of the tests' 100..232")
    ap.add_argument("--out", default="/tmp/pomnet-soak", help="working folder (default /tmp/pomnet-soak)")
    ap.add_argument("--restart-lead", type=float, default=1.5,
                    help="a camera restarted after a kill starts at the first frame slot this many seconds "
                         "ahead, so that it is up before its frame 0 (default 1.5)")
    ap.add_argument("--max-recovery-edge", type=float, default=2.0, help="target, s (default 2)")
    ap.add_argument("--max-recovery-fusion", type=float, default=1.0, help="target, s (default 1)")
    a = ap.parse_args()
    a.room, a.profile, a.scenario = map(os.path.abspath, (a.room, a.profile, a.scenario))
    a.domain = lease_domain() if a.domain == "lease" else int(a.domain)
    exe = find_exe(a.bin_dir)
    rnd = random.Random(a.seed)

    sim_dir = a.sim_dir or os.path.join(a.out, "sim")
    if not a.keep_sim and not a.sim_dir and os.path.isdir(a.out):
        shutil.rmtree(a.out)
    for d in ("logs", "recordings"):
        shutil.rmtree(os.path.join(a.out, d), ignore_errors=True)
        os.makedirs(os.path.join(a.out, d))
    if os.path.exists(os.path.join(a.out, "observer.mcap")):
        os.remove(os.path.join(a.out, "observer.mcap"))
    if not os.path.exists(os.path.join(sim_dir, "manifest.txt")):
        log("[1/4] simulating %.0f s into %s" % (a.sim_duration, sim_dir))
        r = subprocess.run([exe["pomnet"], "sim", a.scenario, "--room", a.room, "--out", sim_dir,
                            "--duration", str(a.sim_duration), "--no-masks", "--quiet"])
        if r.returncode != 0:
            sys.exit("soak: pomnet sim failed")
    else:
        log("[1/4] using the simulation in %s" % sim_dir)
    m = read_manifest(sim_dir)
    cameras = m["cameras"].split()
    fps = float(m["fps"])
    frames = int(m["frames"])
    room = Room(a, exe, sim_dir, cameras, fps, frames)
    rows = read_uwb_csv(os.path.join(sim_dir, "uwb.csv"))

    log("[2/4] starting the room on domain %d (%s): %d edge cameras, edge-uwb (udp %d), "
        "fusion primary + standby, recorder, observer" % (a.domain, os.path.basename(a.profile),
                                                          len(cameras), room.port))
    room.start()
    feeder = UwbFeeder(rows, int(m["start_time_ns"]), room.t0, room.seg_ns, room.warm_ns, room.port)
    feeder.start()
    t0 = room.t0
    end = t0 + int(a.duration * NS)
    log("[3/4] running %.0f s from T0 = now + 6 s%s" % (
        a.duration, ", chaos every ~%.0f s" % a.chaos_interval if a.chaos else ""))

    kills = []  # dicts: target, t_kill, t_restart, ...
    targets = []
    next_kill = t0 + int(rnd.uniform(0.5, 1.5) * a.chaos_interval * NS)
    next_sample = now_ns()
    last_line = 0
    while now_ns() < end:
        time.sleep(0.05)
        t = now_ns()
        room.tick()
        if t >= next_sample:
            for p in room.procs:
                if p.alive():
                    p.sample_rss(t)
            next_sample = t + int(a.sample_every * NS)
        for name, p in (("fusion primary", room.fusion["primary"]), ("fusion standby", room.fusion["standby"]),
                        ("edge-uwb", room.uwb), ("recorder", room.recorder), ("observer", room.observer)):
            if not p.alive():
                log("  ! %s exited on its own (code %s); see %s" % (name, p.p.returncode, p.log_path))
                sys.exit(1)
        if a.chaos and t >= next_kill and t < end - min(20 * NS, (end - t0) // 4):
            if not targets:
                targets = ["camera", "uwb", "recorder", "fusion"]
                rnd.shuffle(targets)
            what = targets.pop()
            k = {"target": what, "t_kill": t}
            if what == "camera":
                cam = rnd.choice(cameras)
                c = room.cam[cam]
                k["name"] = "edge-camera " + cam
                k["camera"] = cam
                c["proc"].kill()
                if c["next"] is not None:
                    c["next"][0].kill()
                    c["next"] = None
                start = room.next_slot(now_ns() + int(a.restart_lead * NS))
                c["proc"], c["start"] = room.start_camera(cam, start), start
            elif what == "uwb":
                k["name"] = "edge-uwb"
                room.uwb.kill()
                room.uwb = room.start_uwb()
            elif what == "recorder":
                k["name"] = "recorder"
                k["file"] = room.recordings[-1]
                room.recorder.kill()
                room.recorder = room.start_recorder()
                k["new_file"] = room.recordings[-1]
            else:
                k["name"] = "fusion primary"
                room.fusion["primary"].kill()
                room.fusion["primary"] = room.start_fusion("primary")
            k["t_restart"] = now_ns()
            kills.append(k)
            log("  t = %6.1f s  chaos: killed %s (SIGKILL), restarted" % ((t - t0) / NS, k["name"]))
            next_kill = t + int(rnd.uniform(0.5, 1.5) * a.chaos_interval * NS)
        if t - last_line > 30 * NS and t > t0:
            last_line = t
            log("  t = %6.1f s  processes alive: %d" % ((t - t0) / NS, sum(p.alive() for p in room.procs)))

    t_stop = now_ns()
    feeder.stop_flag.set()
    log("[4/4] stopping (SIGTERM) and checking")
    codes = {}
    for cam, c in room.cam.items():
        if c["next"] is not None:
            c["next"][0].stop()
        codes["edge-camera " + cam] = c["proc"].stop()
    codes["edge-uwb"] = room.uwb.stop()
    codes["recorder"] = room.recorder.stop()
    time.sleep(1)
    codes["fusion primary"] = room.fusion["primary"].stop()
    codes["fusion standby"] = room.fusion["standby"].stop()
    codes["observer"] = room.observer.stop()
    bad = {k: v for k, v in codes.items() if v != 0}
    log("  clean stops: %d of %d%s" % (len(codes) - len(bad), len(codes),
                                        "" if not bad else "; not clean: " + ", ".join(
                                            "%s (%s)" % kv for kv in bad.items())))
    report(a, room, kills, t0, t_stop, feeder)


def report(a, room, kills, t0, t_stop, feeder):
    ok = True
    msgs = mcap_messages(os.path.join(a.out, "observer.mcap"))
    sets, uwb_times, status = [], [], []
    frames = {}  # capture time -> cameras whose silhouette of it was published
    for topic, lt, data in msgs:
        if topic == "pomnet/occupancy":
            o = decode_occupancy(data)
            o["log_time"] = lt
            sets.append(o)
        elif topic == "pomnet/uwb":
            uwb_times.append(lt)
        elif topic == "pomnet/silhouettes":
            cam, t = decode_silhouette(data)
            frames.setdefault(t, set()).add(cam)
        elif topic == "pomnet/status":
            s = decode_status(data)
            s["log_time"] = lt
            status.append(s)
    sets.sort(key=lambda s: s["log_time"])
    uwb_times.sort()
    set_logs = [s["log_time"] for s in sets]

    # ---- memory
    log("\nResident memory (VmRSS, sampled every %.0f s), growth after the first %.0f s:" % (
        a.sample_every, a.warmup))
    log("  %-24s %8s %10s %10s %10s %8s" % ("process", "pid", "lived s", "at warmup", "at end", "growth"))
    short = []
    for p in room.procs:
        # Each process's own warm-up: a restarted one is measured from its start + --warmup.
        warm_at = max(t0, p.started_ns) + int(a.warmup * NS)
        after = [(t, kb) for t, kb in p.rss if t >= warm_at]
        lived = ((p.rss[-1][0] - p.started_ns) / NS) if p.rss else 0
        if len(after) < 2:
            short.append("%s %d (%.0f s)" % (p.role, p.pid, lived))
            continue
        g = percent(after[0][1], after[-1][1])
        log("  %-24s %8d %10.0f %8.1f MB %8.1f MB %+7.1f%%" % (p.role, p.pid, lived, after[0][1] / 1024,
                                                                after[-1][1] / 1024, g))
    with open(os.path.join(a.out, "rss.csv"), "w") as f:
        f.write("role,pid,t_s,rss_kb\n")
        for p in room.procs:
            for t, kb in p.rss:
                f.write("%s,%d,%.1f,%d\n" % (p.role, p.pid, (t - t0) / NS, kb))
    if short:
        log("  not measured, lived less than their warm-up + one sample: " + ", ".join(short))
    log("  (every sample: %s)" % os.path.join(a.out, "rss.csv"))

    # ---- recovery
    if kills:
        log("\nChaos: %d kills" % len(kills))
        log("  %-8s %-22s %s" % ("t s", "killed", "recovery"))
    rec_info = {}
    for k in kills:
        tk = k["t_kill"]
        rec = None
        what = ""
        if k["target"] == "camera":
            # A set of frames captured after the restart (the killed
            # process's last frames may still be solved after the kill).
            for s in sets:
                if s["set_time"] > k["t_restart"] and k["camera"] in s["cameras_used"]:
                    rec = s["log_time"] - tk
                    break
            what = "next set with %s (a --restart-lead of %.1f s and the 1 s background warm-up included)" % (
                k["camera"], a.restart_lead)
            target = a.max_recovery_edge
        elif k["target"] == "uwb":
            i = bisect.bisect_right(uwb_times, k["t_restart"])
            rec = uwb_times[i] - tk if i < len(uwb_times) else None
            what = "next UWB reading"
            target = a.max_recovery_edge
        elif k["target"] == "fusion":
            i = bisect.bisect_right(set_logs, tk)
            prev = set_logs[i - 1] if i > 0 else None
            rec = set_logs[i] - tk if i < len(set_logs) else None
            what = "next set (the standby's)"
            j = bisect.bisect_right(set_logs, tk + 15 * NS)
            window = set_logs[max(i - 1, 0):j]
            if len(window) > 1:
                what += "; longest gap between sets in the 15 s after: %.2f s (the handback included)" % (
                    max(b - a_ for a_, b in zip(window, window[1:])) / NS)
            target = a.max_recovery_fusion
        else:
            info = pomnet_info(room.exe["pomnet"], k["new_file"])
            start = info.get("start_ns")
            rec = start - tk if start else None
            old = pomnet_info(room.exe["pomnet"], k["file"])
            lost = (tk - old["end_ns"]) / NS if old.get("end_ns") else None
            rec_info[k["file"]] = old
            what = "new file's first message; killed file ends %s before the kill" % (
                "%.2f s" % lost if lost is not None else "?")
            target = a.max_recovery_edge
        flag = ""
        if rec is None or rec / NS > target:
            flag = "  (over the %.0f s target)" % target
            if k["target"] != "recorder":
                ok = False
        log("  %-8.1f %-22s %s: %s%s" % ((tk - t0) / NS, k["name"],
                                         "%.2f s" % (rec / NS) if rec is not None else "never", what, flag))

    # ---- sets solved vs expected
    first = t0 + room.warm_ns
    # Up to 3 s before the stop: the last heartbeats (once a second) then
    # hold the counters of every set up to there.
    last = min(t_stop, max(set_logs) if set_logs else t_stop) - 3 * NS
    slots = set(range(first, last, room.period))
    seen = {}
    dup = 0
    for s in sets:
        if s["set_time"] in seen:
            dup += 1
        seen.setdefault(s["set_time"], s)
    got = [t for t in slots if t in seen]
    missing = sorted(t for t in slots if t not in seen)
    incomplete = sum(1 for t in got if seen[t]["cameras_missing"])
    log("\nSets (frame slots of the room's %g frames/s from the end of the warm-up to 3 s before the stop):"
        % room.fps)
    log("  expected %d, solved %d (%d with a camera missing, %d repeated), missing %d" % (
        len(slots), len(got), incomplete, dup, len(missing)))

    # Explain the missing slots: a failover window (between a primary's kill
    # and the next set), a handback, or a fusion counter of the server that
    # owned the room then (sets_skipped_behind, ...).
    windows = []
    for k in kills:
        if k["target"] == "fusion":
            i = bisect.bisect_right(set_logs, k["t_kill"])
            e = set_logs[i] if i < len(set_logs) else t_stop
            windows.append((k["t_kill"] - NS // 2, e, "fusion failover at %.1f s" % ((k["t_kill"] - t0) / NS)))
    # Counters: each node's last heartbeat per pid (a killed process's last one).
    last_status = {}
    for s in status:
        last_status[(s["node"], s["pid"])] = s
    fusion_counters = {}
    for (node, pid), s in last_status.items():
        if s["kind"] == "fusion-server" and s["room"]:
            for name, v in s["counters"].items():
                if name.startswith(("sets_skipped", "dropped", "solve_errors", "sets_capped")):
                    fusion_counters.setdefault(name, {})[(node, pid)] = v
    explained = {}
    rest = []
    half = room.period // 2
    frame_times = sorted(frames)

    def cameras_of(t):
        i = bisect.bisect_left(frame_times, t - half)
        out = set()
        while i < len(frame_times) and frame_times[i] <= t + half:
            out |= frames[frame_times[i]]
            i += 1
        return out

    def published(t):
        return bool(cameras_of(t))

    no_frames = "no camera published a frame for it (all in restart / warm-up)"
    for t in missing:
        for w0, w1, why in windows:
            if w0 <= t <= w1 + 2 * NS:
                explained[why] = explained.get(why, 0) + 1
                break
        else:
            if not published(t):
                explained[no_frames] = explained.get(no_frames, 0) + 1
            else:
                rest.append(t)
    # Sets the owning server skipped: primary's counters (standby's while it owned).
    skipped = 0
    for name, per in sorted(fusion_counters.items()):
        total = sum(v for (node, _), v in per.items() if node.startswith("fusion-primary"))
        if total:
            log("  counter %-28s %6d (primaries, all pids)" % (name, total))
        if name == "sets_skipped_behind":
            skipped = total
    if skipped and rest:
        n = min(skipped, len(rest))
        explained["sets_skipped_behind (solver behind; counter)"] = n
        rest = rest[n:]
    for why, n in explained.items():
        log("  missing explained: %-50s %d" % (why, n))
    if rest:
        ok = False
        log("  UNEXPLAINED missing slots: %d (first: %s)" % (len(rest), ", ".join(
            "t = %.2f s with %d cameras' frames" % ((t - t0) / NS, len(cameras_of(t))) for t in rest[:10])))
    else:
        log("  every missing slot explained")

    # ---- recordings
    log("\nRecordings (pomnet info):")
    readable = 0
    for path in room.recordings + [os.path.join(a.out, "observer.mcap")]:
        info = rec_info.get(path) or pomnet_info(room.exe["pomnet"], path)
        if info.get("ok"):
            readable += 1
        log("  %-40s %s" % (os.path.relpath(path, a.out), info.get("summary", "?")))
    log("  %d of %d readable" % (readable, len(room.recordings) + 1))
    ok = ok and readable == len(room.recordings) + 1
    log("\nUWB packets sent: %d; observer messages: %d sets, %d readings, %d heartbeats, %d distinct silhouette capture times" % (
        feeder.sent, len(sets), len(uwb_times), len(status), len(frames)))
    shm = set(shm_segments()) - room.shm_before
    log("/dev/shm/fastrtps_* segments left since the start: %d (a SIGKILLed process leaves its own)" % len(shm))
    log("\nsoak: %s" % ("PASS" if ok else "FAIL"))
    sys.exit(0 if ok else 1)


def shm_segments():
    return [f for f in os.listdir("/dev/shm") if f.startswith("fastrtps_")] if os.path.isdir("/dev/shm") else []


def pomnet_info(pomnet, path):
    r = subprocess.run([pomnet, "info", path], capture_output=True, text=True)
    out = {"ok": r.returncode == 0}
    msgs = state = ""
    for line in r.stdout.splitlines():
        if line.startswith("Start:") and "(" in line:
            out["start_ns"] = int(line.split("(")[1].split()[0])
        elif line.startswith("End:") and "(" in line:
            out["end_ns"] = int(line.split("(")[1].split()[0])
        elif line.startswith("Messages:"):
            msgs = line.split(":", 1)[1].strip()
        elif line.startswith("State:"):
            state = line.split(":", 1)[1].strip().split(";")[0]
    out["summary"] = ("%s messages, %s" % (msgs, state)) if r.returncode == 0 else (
        "UNREADABLE: " + (r.stderr.strip().splitlines() or ["?"])[-1])
    return out


if __name__ == "__main__":
    main()
