#!/usr/bin/env python3
"""Image -> Measurement latency from a bag of scripts/demo --sensor camera --bag.

A detector's measurement keeps its image's stamp (when world_node published
the frame), and rosbag records when the measurement arrived: the difference is
the latency through ROS and detector_node. Frames sent again (same robot and
sequence) count once.

usage: scripts/measurement_latency.py RUN.bag
"""
import statistics
import sys


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr if len(argv) != 2 else sys.stdout)
        return 0 if len(argv) == 2 else 2
    try:
        import rosbag
    except ImportError:
        print("measurement_latency.py: no rosbag module (run it with /usr/bin/python3 after "
              "source build/devel/setup.bash)", file=sys.stderr)
        return 1
    try:
        bag = rosbag.Bag(argv[1])
    except Exception as e:  # rosbag raises several types for unreadable files
        print(f"measurement_latency.py: cannot read {argv[1]}: {e}", file=sys.stderr)
        return 1
    seen = set()
    latency_ms = []
    for topic, msg, received in bag.read_messages():
        if not (topic.startswith("/robot_") and topic.endswith("/measurements")):
            continue
        key = (msg.robot_id, msg.boot_epoch, msg.sequence)
        if key in seen:
            continue
        seen.add(key)
        latency_ms.append((received - msg.header.stamp).to_sec() * 1000.0)
    if not latency_ms:
        print(f"measurement_latency.py: no robot_<i>/measurements in {argv[1]}", file=sys.stderr)
        return 1
    latency_ms.sort()
    p90 = latency_ms[min(len(latency_ms) - 1, int(0.9 * len(latency_ms)))]
    print(f"{len(latency_ms)} measurements: image -> Measurement median {statistics.median(latency_ms):.0f} ms, "
          f"90th percentile {p90:.0f} ms, min {latency_ms[0]:.0f} ms, max {latency_ms[-1]:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
