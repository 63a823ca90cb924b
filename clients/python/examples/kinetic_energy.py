#!/usr/bin/env python3
"""Watches a run and prints the fluid's kinetic energy per frame (the server's StepStats), and the
same quantity from the frame's own speeds up to the particle mass, 0.5 * sum(|v|^2).

    PYTHONPATH=build/clients/python/gen:clients/python \\
        python3 clients/python/examples/kinetic_energy.py [--pub EP] [--cmd EP] [--frames N]
"""
import argparse

import sph_client


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cmd", default=sph_client.DEFAULT_CMD)
    ap.add_argument("--pub", default=sph_client.DEFAULT_PUB)
    ap.add_argument("--frames", type=int, default=0, help="stop after N frames (0: never)")
    ap.add_argument("--curve-key", help="this client's secret certificate (CURVE)")
    ap.add_argument("--server-key", help="the server's public certificate (CURVE)")
    args = ap.parse_args()
    with sph_client.Client(args.cmd, args.pub, curve_key=args.curve_key,
                           server_key=args.server_key) as sph:
        state = sph.get_state()
        print("scene %s, %d particles" % (state.scene_name, state.particle_count), flush=True)
        sph.subscribe(sph_client.TOPIC_PARTICLES_SPEED)
        for frame in sph.frames(count=args.frames or None):
            specific = 0.5 * float((frame.speed.astype("f8") ** 2).sum())
            print("t = %8.4f s  frame %6d  kinetic energy %.6g J  (0.5 sum v^2 = %.6g m^2/s^2)"
                  % (frame.sim_time, frame.frame, frame.stats.kinetic_energy, specific),
                  flush=True)


if __name__ == "__main__":
    main()
