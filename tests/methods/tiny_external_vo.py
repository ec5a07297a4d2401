"""A stand-in for an external VO program (used by the `external` tests).

Usage: tiny_external_vo.py FRAMES_LIST CALIB OUT [--fail] [--sleep S] [--half]
Reads the frame list and calibration the `external` method writes and writes a TUM
trajectory moving 0.1 m per frame along a gentle arc.
"""

import math
import sys
import time


def main(argv: list[str]) -> int:
    frames_list, calib, out = argv[:3]
    if "--fail" in argv:
        print("tiny_external_vo: simulated crash", file=sys.stderr)
        return 3
    if "--sleep" in argv:
        time.sleep(float(argv[argv.index("--sleep") + 1]))
    fx, fy, cx, cy = map(float, open(calib).read().split()[:4])
    assert fx > 0 and fy > 0
    stamps = [float(line.split()[0]) for line in open(frames_list) if line.strip()]
    if "--half" in argv:
        stamps = stamps[: len(stamps) // 2]
    with open(out, "w") as fh:
        for i, t in enumerate(stamps):
            yaw = 0.02 * i
            x, z = math.sin(yaw) * i * 0.1, math.cos(yaw) * i * 0.1
            qy, qw = math.sin(yaw / 2), math.cos(yaw / 2)
            fh.write(f"{t:.9f} {x:.9f} {0.01 * math.sin(i):.9f} {z:.9f} 0 {qy:.9f} 0 {qw:.9f}\n")
    print(f"wrote {len(stamps)} poses")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
