#!/usr/bin/python3
"""A large Vicon Nexus text export, for measuring what reading one costs.

    tests/bench/datasets/make_nexus_export.py OUT.csv SECONDS

Laid out as a trial's full export is (datasets/nexus_export.hpp): a Devices
section at 1000 Hz (three force plates' force, moment and centre of
pressure, 16 EMG channels: 43 columns, ten sub-frames per frame), Model
Outputs at 100 Hz (RHipAngles, RKneeAngles, LHipAngles, LKneeAngles,
CentreOfMass and 95 other outputs, X/Y/Z each) and Trajectories at 100 Hz
(40 markers). The right hip and knee flex as a 1.1 s gait cycle does; the
other cells are seeded noise. SECONDS = 300 gives ~200 MB. Then, e.g.:

    /usr/bin/time -f "%e s, %M KB" bws estimate OUT.csv --side r --speed 1.0 --height 1.7 \
        --leg-length 0.9 --out /tmp/est.csv
"""
import math
import random
import sys


def main() -> None:
    out, seconds = sys.argv[1], int(sys.argv[2])
    rng = random.Random(1)
    frames = seconds * 100
    noise = lambda n: ",".join("%.4f" % rng.gauss(0, 1) for _ in range(n))
    device_rows = [noise(43) for _ in range(1000)]
    output_rows = [noise(285) for _ in range(100)]
    marker_rows = [noise(120) for _ in range(100)]
    with open(out, "w") as f:
        f.write("Devices\n1000\n")
        f.write(",," + "".join("Force Plate %d - %s,,," % (p, q) for p in (1, 2, 3) for q in ("Force", "Moment", "CoP")))
        f.write("EMG" + "," * 15 + "\n")
        f.write("Frame,Sub Frame," + ",".join(["Fx,Fy,Fz,Mx,My,Mz,Cx,Cy,Cz"] * 3) + ","
                + ",".join("EMG%d" % i for i in range(16)) + "\n")
        f.write(",," + ",".join(["N"] * 43) + "\n")
        for i in range(frames):
            for sub in range(10):
                f.write("%d,%d,%s\n" % (i + 1, sub, device_rows[(i * 10 + sub) % 1000]))
        names = ["RHipAngles", "RKneeAngles", "LHipAngles", "LKneeAngles", "CentreOfMass"] + \
                ["Output%02d" % i for i in range(95)]
        f.write("\nModel Outputs\n100\n,," + ",".join("Pat01:%s,," % n for n in names) + "\n")
        f.write("Frame,Sub Frame," + ",".join(["X,Y,Z"] * 100) + "\n")
        f.write(",," + ",".join(["deg,deg,deg"] * 4 + ["mm,mm,mm"] + ["deg,deg,deg"] * 95) + "\n")
        for i in range(frames):
            phase = 2 * math.pi * (i / 100.0) / 1.1
            hip = 10 + 25 * math.cos(phase)
            knee = 32 - 28 * math.cos(phase - 1.9) if math.sin(phase - 1.9) > -0.2 else 6 + 3 * math.sin(phase)
            com = 950 + 12 * math.sin(2 * phase)
            f.write("%d,0,%.4f,0.5,-1.5,%.4f,0.2,0.7,%.4f,0,0,%.4f,0,0,10,200,%.3f,%s\n"
                    % (i + 1, hip, knee, hip, knee, com, output_rows[i % 100]))
        f.write("\nTrajectories\n100\n,," + ",".join("Pat01:M%02d,," % m for m in range(40)) + "\n")
        f.write("Frame,Sub Frame," + ",".join(["X,Y,Z"] * 40) + "\n,," + ",".join(["mm"] * 120) + "\n")
        for i in range(frames):
            f.write("%d,0,%s\n" % (i + 1, marker_rows[i % 100]))


if __name__ == "__main__":
    main()
