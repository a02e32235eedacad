#!/usr/bin/python3
"""Writes a `ratvision slam --replay` CSV of a route that revisits: laps of
`--templates` frames around a closed loop, the first lap a new template
per frame, every later lap the same templates again in order (St Lucia
scale by default: 60,000 frames, 10,000 templates). The loop turns
`--drift` too fast (0.002: 0.2%), so the link that closes it disagrees
with the chain, as real odometry does.

    bench/make_replay.py --out /tmp/replay60k.csv
"""
import argparse
import math


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--frames", type=int, default=60000)
    p.add_argument("--templates", type=int, default=10000, help="frames per lap, one template each")
    p.add_argument("--speed", type=float, default=2.0, help="m/s (0.2 m per frame at 10 Hz)")
    p.add_argument("--hz", type=float, default=10.0, help="camera_hz of the back-end config")
    p.add_argument("--drift", type=float, default=0.002, help="share by which the loop turns too fast")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    vrot = (1.0 + a.drift) * 2 * math.pi / (a.templates / a.hz)
    with open(a.out, "w") as f:
        f.write("frame,template,vtrans,vrot\n")
        for frame in range(a.frames):
            f.write("%d,%d,%r,%r\n" % (frame, frame % a.templates, a.speed, vrot))


if __name__ == "__main__":
    main()
