"""The analysis of one long recording, by this project's reader (rosbags) and by a
straightforward one on Debian's rosbag Python API, in one run. Both feed the same grasp
segmentation and metrics (analysis.recording.segment, grasp_metrics.measure), so the figures
compare the readers: this tool as a user runs it (rosbags, its own decoders for this package's
high-rate messages, one worker per core over parts of the bag) and a single loop over
`rosbag.Bag.read_messages`. Each runs in its own process, which reports its time and its
peak RSS (the largest of the process and its workers).

  python benchmark/analysis_benchmark.py [--hours 1] [--bag out/bench/recording.bag]

The recording: 10 s grasps back to back (an action goal, the grasp state at 1 kHz, the
tactile forces and the joint states at 100 Hz, the result), written once and kept.
"""

from __future__ import annotations

import argparse
import json
import resource
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

GRASP = 10.0  # s per grasp
EPOCH = 1_000_000  # s


def write_recording(path: Path, hours: float) -> None:
    """One grasp's messages serialised once, then repeated with their stamps rewritten: the
    header (seq, stamp) opens every message written here."""
    from rosbags.rosbag1 import Writer

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "python"))
    import synthetic_bags as sb

    from tactile_grasp_controller import messages

    store = messages.typestore()
    builder_types = sb.BagBuilder.__new__(sb.BagBuilder)
    builder_types.store, builder_types.types = store, store.types
    cycle = []  # (topic, type, t, raw) of one grasp

    class Capture:
        def write(self, topic, kind, t, message):
            cycle.append((topic, kind, t, store.serialize_ros1(message, kind)))

    capture = Capture()
    builder_types.write = capture.write
    builder_types.goal(0.0, [0.0, 0.0])
    for k in range(int(GRASP * 1000)):
        t = k * 0.001
        forces = [sb.force(t, s) for s in range(2)]
        contact = [t >= sb.CONTACT[s] for s in range(2)]
        builder_types.grasp_state(t, forces, contact, all(contact))
        if k % 10 == 0:
            builder_types.tactile(t, forces)
            builder_types.joints(t, [sb.left_joint(t), 0.03])
    builder_types.result(GRASP - 0.05)
    cycle.sort(key=lambda item: item[2])

    grasps = round(hours * 3600 / GRASP)
    partial = path.with_name(path.name + ".partial")
    partial.unlink(missing_ok=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    with Writer(partial) as writer:
        connections = {}
        for topic, kind, _, _ in cycle:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, kind, typestore=store)
        for g in range(grasps):
            for topic, _kind, t, raw in cycle:
                ns = round((EPOCH + g * GRASP + t) * 1e9)
                data = bytearray(raw)
                struct.pack_into("<II", data, 4, ns // 10**9, ns % 10**9)
                writer.write(connections[topic], ns, bytes(data))
            if g % 36 == 0:
                print(f"writing the recording: {g}/{grasps} grasps", file=sys.stderr)
    partial.rename(path)


def run_reader(reader: str, path: Path) -> None:
    import tempfile

    from tactile_grasp_controller.analysis import analyze, grasp_metrics, recording

    topics = recording.DEFAULT_TOPICS
    start = time.perf_counter()
    if reader == "rosbags":
        # The tool itself: tables and the comparison figure, its worker processes.
        with tempfile.TemporaryDirectory() as out:
            result = analyze.analyze([path], Path(out), topics, grasp_figures=False)
        assert not result.errors, result.errors
        overshoot = [m.overshoot for m in result.metrics]
    else:
        import rosbag

        wanted = [
            topics.grasp_state,
            topics.joint_states,
            topics.tactile,
            topics.goal,
            topics.result,
            topics.command,
            topics.controller_state,
            topics.object,
        ]
        bag = rosbag.Bag(str(path))
        stream = (
            (topic, t.to_sec(), (lambda m=msg: m))
            for topic, msg, t in bag.read_messages(topics=wanted)
        )
        grasps = recording.segment(path, stream, topics)
        overshoot = [grasp_metrics.measure(g)[1].overshoot for g in grasps]
    elapsed = time.perf_counter() - start
    peak = max(
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss,
    )
    print(
        json.dumps(
            {
                "reader": reader,
                "seconds": elapsed,
                "grasps": len(overshoot),
                "overshoot": float(np.nanmean(overshoot)),
                "peak_mb": peak / 1024,
            }
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--bag", type=Path, default=Path("out/bench/recording.bag"))
    parser.add_argument("--reader", choices=("rosbags", "rosbag"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.reader:
        run_reader(args.reader, args.bag)
        return
    if not args.bag.exists():
        write_recording(args.bag, args.hours)
    size = args.bag.stat().st_size / 1e6
    results = {}
    for reader in ("rosbags", "rosbag"):
        out = subprocess.run(
            [sys.executable, __file__, "--reader", reader, "--bag", str(args.bag)],
            capture_output=True,
            text=True,
            check=True,
        )
        results[reader] = json.loads(out.stdout.strip().splitlines()[-1])
    ours, theirs = results["rosbags"], results["rosbag"]
    assert ours["grasps"] == theirs["grasps"] and ours["overshoot"] == theirs["overshoot"]
    print(f"analysis of {args.bag} ({size:.0f} MB, {ours['grasps']} grasps):")
    for r in (ours, theirs):
        print(
            f"  {r['reader']:8s} {r['seconds']:6.1f} s, peak RSS {r['peak_mb']:.0f} MB "
            "(per process)"
        )
    print(f"  rosbags is {theirs['seconds'] / ours['seconds']:.2f}x faster (target >= 2)")


if __name__ == "__main__":
    main()
