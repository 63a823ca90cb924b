#!/usr/bin/env python3
"""sph-export read back by a third-party reader (meshio) and compared with the recording.

Records a small run with the real sph-server (meshes included), exports it as vtu, ply and csv,
and checks every exported file against the recorded messages, which this script reads on its own
from the byte layout in docs/recording.md (not through the C++ reader).

Usage: export_meshio_test.py SPH_SERVER SPH_EXPORT GENERATED_PROTO_DIR
"""
import csv
import os
import re
import signal
import struct
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

import meshio
import numpy as np

SERVER, EXPORT, GEN = sys.argv[1:4]
sys.path.insert(0, GEN)
import sph_pb2  # noqa: E402  (generated at build time)


def read_recording(path):
    """[(topic, body)] of the message records, by the layout of docs/recording.md."""
    data = open(path, "rb").read()
    assert data[:8] == b"SPHREC\r\n", "not a recording"
    at, out = 32, []
    while at + 48 <= len(data):
        sync, kind, compression, topic_len, stored = struct.unpack_from("<4sBBHI", data, at)
        if sync != b"SPHR" or kind != 1:
            break
        assert compression == 0, "this test reads stored (uncompressed) recordings"
        topic = data[at + 48:at + 48 + topic_len].decode()
        body = data[at + 48 + topic_len:at + 48 + topic_len + stored]
        out.append((topic, body))
        at += 48 + topic_len + stored
    return out


def floats(b, width):
    return np.frombuffer(b, dtype="<f4").reshape(-1, width)


class ExportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="sph_export_test_")
        cls.rec = os.path.join(cls.dir, "run.sphrec")
        proc = subprocess.Popen(
            [SERVER, "--threads", "1", "--set", "particle_count=300", "--record", cls.rec,
             "--record-mesh", "--pub", "tcp://127.0.0.1:*", "--cmd", "tcp://127.0.0.1:*"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = proc.stdout.readline()
        assert line.startswith("listening"), line + proc.stderr.read()
        time.sleep(2.0)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        proc.stdout.close()
        proc.stderr.close()
        messages = read_recording(cls.rec)
        cls.frames, cls.meshes = [], []
        for topic, body in messages:
            if topic == "particles/speed":
                f = sph_pb2.ParticleFrame()
                f.ParseFromString(body)
                cls.frames.append(f)
            elif topic == "mesh":
                m = sph_pb2.MeshFrame()
                m.ParseFromString(body)
                cls.meshes.append(m)
        assert len(cls.frames) >= 4 and len(cls.meshes) >= 1, (len(cls.frames), len(cls.meshes))

    def export(self, fmt, *extra):
        out = os.path.join(self.dir, fmt + "_" + "_".join(extra).replace("-", ""))
        r = subprocess.run([EXPORT, self.rec, "--format", fmt, "--out", out, *extra],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("sph-export: wrote", r.stderr)
        with open(os.path.join(out, "frames.csv")) as f:
            rows = list(csv.DictReader(f))
        return out, [r for r in rows if r["kind"] == "particles"], [
            r for r in rows if r["kind"] == "mesh"]

    def check_particles(self, rows, frames, read_points):
        self.assertEqual(len(rows), len(frames))
        for row, frame in zip(rows, frames):
            self.assertEqual(int(row["frame"]), frame.frame)
            points, speed = read_points(row["file"])
            np.testing.assert_array_equal(points.astype("<f4"), floats(frame.positions, 3))
            np.testing.assert_array_equal(speed.astype("<f4"), floats(frame.speed, 1)[:, 0])

    def check_meshes(self, out, rows, meshes):
        self.assertEqual(len(rows), len(meshes))
        for row, mesh in zip(rows, meshes):
            m = meshio.read(os.path.join(out, row["file"]))
            np.testing.assert_array_equal(m.points.astype("<f4"), floats(mesh.vertices, 3))
            tris = m.get_cells_type("triangle")
            expected = np.frombuffer(mesh.indices, dtype="<u4").reshape(-1, 3)
            np.testing.assert_array_equal(tris, expected)

    def test_vtu_points_speed_meshes_and_series(self):
        out, rows, mesh_rows = self.export("vtu")

        def read(name):
            m = meshio.read(os.path.join(out, name))
            self.assertEqual(len(m.get_cells_type("vertex")), len(m.points))
            return m.points, m.point_data["speed"]

        self.check_particles(rows, self.frames, read)
        self.check_meshes(out, mesh_rows, self.meshes)
        series = ET.parse(os.path.join(out, "particles.pvd")).getroot()
        steps = [(float(d.get("timestep")), d.get("file")) for d in series.iter("DataSet")]
        self.assertEqual([f for _, f in steps], [r["file"] for r in rows])
        for (t, _), frame in zip(steps, self.frames):
            self.assertAlmostEqual(t, frame.sim_time, places=7)
        self.assertTrue(os.path.exists(os.path.join(out, "mesh.pvd")))

    def test_ply_points_and_faces(self):
        out, rows, mesh_rows = self.export("ply")

        def read(name):
            m = meshio.read(os.path.join(out, name))
            return m.points, m.point_data["speed"]

        self.check_particles(rows, self.frames, read)
        self.check_meshes(out, mesh_rows, self.meshes)

    def test_csv_round_trips_exactly(self):
        out, rows, mesh_rows = self.export("csv")
        self.assertEqual(mesh_rows, [])

        def read(name):
            table = np.loadtxt(os.path.join(out, name), delimiter=",", skiprows=1, ndmin=2)
            return table[:, :3], table[:, 3]

        self.check_particles(rows, self.frames, read)

    def test_every_and_time_range_select_frames(self):
        t0, t1 = self.frames[1].sim_time, self.frames[-2].sim_time
        out, rows, _ = self.export("ply", "--every", "2", "--from", repr(t0), "--to", repr(t1))
        in_range = [f for f in self.frames if t0 <= f.sim_time <= t1]
        self.assertEqual([int(r["frame"]) for r in rows], [f.frame for f in in_range[::2]])


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
