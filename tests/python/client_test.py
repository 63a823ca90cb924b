#!/usr/bin/env python3
"""The Python client (clients/python/sph_client.py) against the real sph-server: state,
parameters, pause/step/resume, restart, loading a scene, frames as numpy arrays, CURVE keys, a
missing server, and the example script.

Usage: client_test.py SPH_SERVER SPHCTL SCENES_DIR CLIENT_DIR GENERATED_PROTO_DIR
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import unittest

SERVER, SPHCTL, SCENES, CLIENT_DIR, GEN = sys.argv[1:6]
sys.path[:0] = [GEN, CLIENT_DIR]
import numpy as np  # noqa: E402
import sph_client  # noqa: E402


class Server:
    """sph-server on ephemeral loopback ports, a few hundred particles, one thread."""

    def __init__(self, *extra):
        self.proc = subprocess.Popen(
            [SERVER, "--threads", "1", "--set", "particle_count=300", "--pub",
             "tcp://127.0.0.1:*", "--cmd", "tcp://127.0.0.1:*", *extra],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening"):
            self.proc.kill()
            raise RuntimeError("sph-server did not come up: " + line)
        words = dict(w.split("=", 1) for w in line.split()[1:] if "=" in w)
        self.pub, self.cmd = words["pub"], words["cmd"]

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=20)
        self.proc.stdout.close()


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def client(self, **kw):
        return sph_client.Client(self.server.cmd, self.server.pub, timeout=10, **kw)

    def test_state_and_parameters(self):
        with self.client() as sph:
            state = sph.get_state()
            self.assertGreater(state.particle_count, 0)
            self.assertIn("viscosity", sph.parameters())

    def test_set_applies_and_bad_values_are_refused(self):
        with self.client() as sph:
            state = sph.set(viscosity=0.125)
            self.assertAlmostEqual(
                [p.value for p in state.parameters if p.name == "viscosity"][0], 0.125)
            self.assertAlmostEqual(sph.parameters()["viscosity"], 0.125)
            with self.assertRaises(sph_client.SphError) as e:
                sph.set({"no_such_parameter": 1})
            self.assertEqual(e.exception.code, "BAD_PARAMETER")
            self.assertIn("no_such_parameter", e.exception.message)

    def test_pause_step_resume_restart(self):
        with self.client() as sph:
            self.assertTrue(sph.pause().paused)
            before = sph.get_state().frame
            self.assertEqual(sph.step(3).frame, before + 3)
            self.assertFalse(sph.resume().paused)
            sph.pause()
            self.assertEqual(sph.restart().frame, 0)
            sph.resume()

    def test_frames_are_numpy_arrays_matching_the_state(self):
        with self.client() as sph:
            n = sph.get_state().particle_count
            sph.subscribe(sph_client.TOPIC_PARTICLES_SPEED)
            frames = list(sph.frames(count=3))
            for f in frames:
                self.assertIsInstance(f.positions, np.ndarray)
                self.assertEqual(f.positions.shape, (n, 3))
                self.assertEqual(f.positions.dtype, np.float32)
                self.assertEqual(f.speed.shape, (n,))
                self.assertTrue(np.isfinite(f.positions).all())
            self.assertLessEqual(frames[0].frame, frames[-1].frame)

    def test_load_scene_from_a_file_and_from_text(self):
        with open(os.path.join(SCENES, "still_water.json")) as f:
            scene = json.load(f)
        scene["parameters"]["particle_count"] = 400
        with self.client() as sph:
            state = sph.load_scene(json.dumps(scene))
            self.assertEqual(state.scene_name, "still_water")
            scene["name"] = "from_a_file"
            path = os.path.join(tempfile.mkdtemp(prefix="sph_py_scene_"), "scene.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            self.assertEqual(sph.load_scene(path).scene_name, "from_a_file")
            with self.assertRaises(sph_client.SphError) as e:
                sph.load_scene('{"name": "broken", "box": 3}')
            self.assertEqual(e.exception.code, "BAD_SCENE")

    def test_bodies_add_move_remove_and_their_poses_in_frames(self):
        with self.client() as sph:
            body = sph.add_body("sphere", [-0.3, 0.3, 0], kind="kinematic", radius=0.05,
                                velocity=[0.1, 0, 0])
            shapes = {b.id: b for b in sph.bodies()}
            self.assertEqual(shapes[body].shape, "sphere")
            self.assertEqual(shapes[body].kind, "kinematic")
            self.assertAlmostEqual(shapes[body].radius, 0.05, places=6)
            sph.subscribe(sph_client.TOPIC_PARTICLES)
            first = sph.next_frame()
            while body not in first.bodies:  # frames queued before the body came
                first = sph.next_frame()
            later = first
            while later.sim_time < first.sim_time + 0.02:
                later = sph.next_frame()
            # It moves along x at its velocity, in the box frame of the pose.
            dx = later.bodies[body].position[0] - first.bodies[body].position[0]
            self.assertAlmostEqual(dx, 0.1 * (later.sim_time - first.sim_time), delta=1e-3)
            sph.pause()  # the pose stays where the move put it
            sph.move_body(body, at=[0, 0.3, 0], velocity=[0, 0, 0])
            pose = {b.id: b.pose for b in sph.bodies()}[body]
            self.assertAlmostEqual(pose.position[0], 0, places=5)
            self.assertEqual(list(pose.velocity), [0, 0, 0])
            with self.assertRaises(sph_client.SphError) as e:
                sph.move_body(body + 1000, at=[0, 0, 0])
            self.assertEqual(e.exception.code, "BAD_PARAMETER")
            self.assertIn("no body with id %d" % (body + 1000), e.exception.message)
            with self.assertRaises(sph_client.SphError) as e:
                sph.add_body("sphere", [0, 0, 0])
            self.assertEqual(e.exception.code, "BAD_SCENE")
            self.assertIn("radius", e.exception.message)
            sph.remove_body(body)
            self.assertNotIn(body, [b.id for b in sph.bodies()])
            sph.resume()

    def test_example_prints_kinetic_energy(self):
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([GEN, CLIENT_DIR]))
        r = subprocess.run(
            [sys.executable, os.path.join(CLIENT_DIR, "examples", "kinetic_energy.py"), "--cmd",
             self.server.cmd, "--pub", self.server.pub, "--frames", "3"],
            capture_output=True, text=True, timeout=60, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = [l for l in r.stdout.splitlines() if "kinetic energy" in l]
        self.assertEqual(len(lines), 3, r.stdout)


class NoServerTest(unittest.TestCase):
    def test_missing_server_is_no_server(self):
        with sph_client.Client("tcp://127.0.0.1:1", "tcp://127.0.0.1:1", timeout=0.3) as sph:
            with self.assertRaises(sph_client.NoServer):
                sph.get_state()
            with self.assertRaises(sph_client.NoServer):
                sph.next_frame()


class CurveTest(unittest.TestCase):
    def test_keys_let_in_and_no_keys_keep_out(self):
        keys = tempfile.mkdtemp(prefix="sph_py_keys_")
        for name in ("server", "laptop"):
            subprocess.run([SPHCTL, "keygen", name, "--dir", keys], check=True,
                           capture_output=True)
        server = Server("--curve-secret", os.path.join(keys, "server.key_secret"),
                        "--allow-steer", os.path.join(keys, "laptop.key"))
        try:
            with sph_client.Client(server.cmd, server.pub, timeout=5,
                                   curve_key=os.path.join(keys, "laptop.key_secret"),
                                   server_key=os.path.join(keys, "server.key")) as sph:
                self.assertTrue(sph.get_state().may_steer)
                self.assertTrue(sph.pause().paused)
                self.assertEqual(sph.next_frame().positions.shape[1], 3)
            with sph_client.Client(server.cmd, server.pub, timeout=0.5) as plain:
                with self.assertRaises(sph_client.NoServer):
                    plain.get_state()
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
