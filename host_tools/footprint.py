#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Footprint of a running tachyd: peak RSS idle, after work on the
lab scene, with a 1e5-triangle CAD model loaded (cad.load) and with the same
mesh as the simulated scene, and the CPU time tachyd spends streaming 50 Hz
angles to 32 subscribers, against the same window with no subscriber. Linux
only (reads /proc/PID/status and stat).

  host_tools/footprint.py --tachyd build/release/bin/tachyd [--json] [--seconds 10]
"""
import argparse
import json
import os
import re
import selectors
import socket
import subprocess
import sys
import tempfile
import time

TICKS = os.sysconf("SC_CLK_TCK")


def room_obj(path, cell_m=0.06, size=(8.0, 6.0, 3.0)):
    """A closed box room with every face cut into cell_m cells of two triangles (about 1e5 at 6 cm)."""
    vertices, faces = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        nu = max(1, round(size[u] / cell_m))
        nv = max(1, round(size[v] / cell_m))
        for side in (0.0, size[axis]):
            base = len(vertices)
            for j in range(nv + 1):
                for i in range(nu + 1):
                    p = [0.0, 0.0, 0.0]
                    p[axis] = side
                    p[u] = size[u] * i / nu
                    p[v] = size[v] * j / nv
                    vertices.append(p)
            for j in range(nv):
                for i in range(nu):
                    a = base + j * (nu + 1) + i + 1  # OBJ indices start at 1
                    b, c, d = a + 1, a + nu + 2, a + nu + 1
                    faces += [(a, b, c), (a, c, d)] if side else [(a, c, b), (a, d, c)]
    with open(path, "w") as out:
        out.writelines(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in vertices)
        out.writelines(f"f {a} {b} {c}\n" for a, b, c in faces)
    return len(faces)


class Tachyd:
    def __init__(self, binary, workdir, extra):
        self.log_path = os.path.join(workdir, "tachyd.log")
        self.log = open(self.log_path, "w")
        journal = tempfile.mkdtemp(dir=workdir)
        self.proc = subprocess.Popen([binary, "--listen", "127.0.0.1:0", "--journal", journal] + extra,
                                     stdout=self.log, stderr=subprocess.STDOUT)
        self.port = self._wait_for_port(60.0)

    def _wait_for_port(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with open(self.log_path) as f:
                m = re.search(r"listening on 127\.0\.0\.1:(\d+)", f.read())
            if m:
                return int(m.group(1))
            if self.proc.poll() is not None:
                raise RuntimeError("tachyd exited:\n" + open(self.log_path).read())
            time.sleep(0.02)
        raise RuntimeError("tachyd did not start listening within %.0f s" % timeout_s)

    def status_kib(self, key):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
        raise RuntimeError(f"no {key} in /proc status")

    def cpu_s(self):
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


class Client:
    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=30)
        self.buffer = b""
        self.next_id = 1

    def call(self, method, params=None):
        request = {"jsonrpc": "2.0", "id": self.next_id, "method": method}
        if params is not None:
            request["params"] = params
        self.next_id += 1
        self.sock.sendall((json.dumps(request) + "\n").encode())
        while True:
            line = self.read_line()
            message = json.loads(line)
            if message.get("id") == request["id"]:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message["result"]

    def read_line(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise RuntimeError("tachyd closed the connection")
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line


def scan_and_wait(client, points):
    client.call("control.acquire")
    job = client.call("scan.circle", {"radius_rad": 0.3, "points": points, "center_hz": 0.5, "center_v": 1.5})
    job_id = job["job_id"]
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        state = client.call("job.status", {"job_id": job_id})["state"]
        if state not in ("queued", "running"):
            return state
        time.sleep(0.05)
    raise RuntimeError("scan did not end")


def cpu_window(daemon, seconds, subscribers):
    """tachyd CPU seconds per wall second over `seconds`, with `subscribers` 50 Hz angle streams; events received."""
    clients = [Client(daemon.port) for _ in range(subscribers)]
    for c in clients:
        c.call("events.subscribe", {"topics": ["angles"], "rate_hz": 50})
    selector = selectors.DefaultSelector()
    for c in clients:
        c.sock.setblocking(False)
        selector.register(c.sock, selectors.EVENT_READ)
    events = 0
    cpu0, t0 = daemon.cpu_s(), time.monotonic()
    while time.monotonic() - t0 < seconds:
        for key, _ in selector.select(timeout=0.1):
            data = key.fileobj.recv(1 << 20)
            events += data.count(b"event.angles")
    wall = time.monotonic() - t0
    cpu = daemon.cpu_s() - cpu0
    for c in clients:
        c.sock.close()
    return cpu / wall, events / wall


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tachyd", required=True)
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each CPU window")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    out = {}
    with tempfile.TemporaryDirectory() as work:
        daemon = Tachyd(args.tachyd, work, ["--scene", "lab"])
        try:
            Client(daemon.port).call("system.ping")
            time.sleep(0.5)
            out["rss_idle_lab_peak_kib"] = daemon.status_kib("VmHWM")
            out["scan_state"] = scan_and_wait(Client(daemon.port), 200)
            out["rss_lab_after_scan_peak_kib"] = daemon.status_kib("VmHWM")
            idle_cpu, _ = cpu_window(daemon, args.seconds, 0)
            stream_cpu, rate = cpu_window(daemon, args.seconds, 32)
            out["cpu_idle_fraction"] = idle_cpu
            out["cpu_32_subscribers_50hz_fraction"] = stream_cpu
            out["angle_events_per_s_received"] = rate
            out["rss_after_streaming_peak_kib"] = daemon.status_kib("VmHWM")
            mesh = os.path.join(work, "room_1e5.obj")
            out["mesh_triangles"] = room_obj(mesh)
            loader = Client(daemon.port)
            loader.call("control.acquire")
            out["cad_triangles"] = loader.call("cad.load", {"path": mesh})["triangles"]
            out["rss_lab_with_1e5_cad_peak_kib"] = daemon.status_kib("VmHWM")
        finally:
            daemon.stop()
        daemon = Tachyd(args.tachyd, work, ["--scene", mesh])
        try:
            Client(daemon.port).call("system.ping")
            out["rss_1e5_triangle_scene_peak_kib"] = daemon.status_kib("VmHWM")
        finally:
            daemon.stop()
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for key, value in out.items():
            print(f"{key:40s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
