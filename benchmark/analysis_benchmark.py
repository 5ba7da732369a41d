"""The analysis of long recordings: `tactile-grasp analyze` as a user runs it against a plain
reading loop over Debian's rosbag (`rosbag.Bag.read_messages` on the topics the analysis
needs, nothing else done), each in its own process, timed, with the peak memory of its whole
process tree (the sum of the RSS of the process and its workers, sampled every 20 ms).

  python benchmark/analysis_benchmark.py [--robot-rates] [--minutes 60] [--folder out/bench]

--robot-rates: a robot's hour: /joint_states of TIAGo's 14 joints, the JTC state and the
grasp state at 1 kHz, the tactile forces at 100 Hz, a grasp every 20 s (a goal, its result
after 8 s). It also analyses a 10-minute and a 2-hour recording of the same shape, to show
that memory does not grow with the recording, and checks that the compiled reader and
rosbags give every measure identically on the 10-minute one. Without it: the earlier shape
(10 s grasps back to back, the grasp state at 1 kHz, forces and 2 joints at 100 Hz).
Recordings are written once and kept in --folder.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test" / "python"))
EPOCH = 1_000_000  # s
TARGET_SPEEDUP = 10.0
TARGET_MB = 500.0


# ---- recordings -----------------------------------------------------------------------------


def _cycle(robot_rates: bool):
    """One grasp's messages (topic, type, t, raw) serialised once, and the cycle's length."""
    import synthetic_bags as sb
    import tiago_bags as tb

    session = tb.Session()
    period = 20.0 if robot_rates else 10.0
    session.goal(0.0, "g000000")
    for k in range(int(period * 1000)):
        t = k * 0.001
        forces = [sb.force(t, s) for s in range(2)]
        left = sb.left_joint(t)
        if robot_rates or k % 10 == 0:
            names = tb.TIAGO_JOINTS if robot_rates else tb.GRIPPER
            session.joint_states(t, (left, 0.03), names=names)
        if k % 10 == 0:
            session.tactile(t, forces)
        if robot_rates:
            session.controller_state(t, (left - 0.002, 0.028))
        contact = [t >= sb.CONTACT[s] for s in range(2)]
        session.grasp_state(t, forces, contact, all(contact), sb.GOAL)
    session.result(8.0 if robot_rates else period - 0.05, "g000000", status=3)
    records = sorted(session.records, key=lambda r: r[4])
    start = records[0][4]
    return [(r[0], r[1], r[2], r[3], (r[4] - start) * 1e-9, r[5]) for r in records], period


def write_recording(path: Path, minutes: float, robot_rates: bool) -> None:
    """The cycle repeated with its stamps (the header opens every message here) and goal ids
    rewritten, by rosbags' writer."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    cycle, period = _cycle(robot_rates)
    grasps = round(minutes * 60 / period)
    partial = path.with_name(path.name + ".partial")
    partial.unlink(missing_ok=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    store = get_typestore(Stores.ROS1_NOETIC)
    with Writer(partial) as writer:
        connections = {}
        for topic, msgtype, md5, text, _, _ in cycle:
            if topic not in connections:
                package, name = msgtype.split("/")
                connections[topic] = writer.add_connection(
                    topic, f"{package}/msg/{name}", msgdef=text, md5sum=md5, typestore=store
                )
        ids = [raw.find(b"g000000") for *_, raw in cycle]
        for g in range(grasps):
            goal_id = f"g{g:06d}".encode()
            for (topic, _, _, _, t, raw), at in zip(cycle, ids, strict=True):
                ns = round((EPOCH + g * period + t) * 1e9)
                data = bytearray(raw)
                struct.pack_into("<II", data, 4, ns // 10**9, ns % 10**9)
                if at >= 0:
                    data[at : at + 7] = goal_id
                writer.write(connections[topic], ns, bytes(data))
            if g % 30 == 0:
                print(f"writing {path.name}: {g}/{grasps} grasps", file=sys.stderr, flush=True)
    partial.rename(path)


# ---- one reader in its own process ------------------------------------------------------------


def _tree_rss(pid: int) -> int:
    """kB: the RSS of `pid` and of every process below it."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stream:
                    fields = stream.read().rsplit(")", 1)[1].split()
                children.setdefault(int(fields[1]), []).append(int(entry))
            except OSError:
                continue
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        todo += children.get(p, [])
        try:
            with open(f"/proc/{p}/status") as stream:
                for line in stream:
                    if line.startswith("VmRSS:"):
                        total += int(line.split()[1])
        except OSError:
            continue
    return total


def measured_run(command: list[str], env: dict | None = None) -> dict:
    """Runs `command`; its wall time, the peak RSS of its process tree, its last stdout line."""
    start = time.perf_counter()
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    peak = 0
    done = threading.Event()

    def sample():
        nonlocal peak
        while not done.is_set():
            peak = max(peak, _tree_rss(process.pid))
            time.sleep(0.02)

    sampler = threading.Thread(target=sample)
    sampler.start()
    out, err = process.communicate()
    done.set()
    sampler.join()
    if process.returncode:
        raise RuntimeError(f"{command} failed: {err[-2000:]}")
    return {"seconds": time.perf_counter() - start, "peak_mb": peak / 1024, "stdout": out}


def rosbag_loop(path: Path) -> None:
    """The reference: every message of the analysis' topics read by Debian's rosbag."""
    import rosbag
    from tactile_grasp_controller.analysis import recording

    topics = recording.DEFAULT_TOPICS
    wanted = [*topics.columns().values(), *topics.others()]
    count = 0
    with rosbag.Bag(str(path)) as bag:
        for _ in bag.read_messages(topics=wanted):
            count += 1
    print(json.dumps({"messages": count}))


def analyze_command(path: Path, out: Path) -> list[str]:
    return [str(ROOT / ".venv" / "bin" / "tactile-grasp"), "analyze", str(path), "--out", str(out),
            "--no-grasp-figures"]  # fmt: skip


def analyse(path: Path, compiled: bool = True) -> dict:
    with tempfile.TemporaryDirectory() as out:
        command = analyze_command(path, Path(out))
        run = measured_run(command + ([] if compiled else ["--reader", "rosbags"]))
        with open(Path(out) / "grasps.csv") as stream:
            run["rows"] = list(csv.DictReader(stream))
    return run


def _recording(folder: Path, minutes: float, robot_rates: bool) -> Path:
    name = f"{'robot' if robot_rates else 'state'}_{minutes:g}min.bag"
    path = folder / name
    if not path.exists():
        write_recording(path, minutes, robot_rates)
    return path


def warm(path: Path) -> float:
    """Reads the file once (into the page cache, as for a bag just recorded or read before):
    every reader then starts from the same cache. The seconds it took."""
    start = time.perf_counter()
    with open(path, "rb", buffering=0) as stream:
        while stream.read(1 << 24):
            pass
    return time.perf_counter() - start


def _line(label: str, runs: list[dict]) -> str:
    seconds = "-".join(f"{r['seconds']:.1f}" for r in sorted(runs, key=lambda r: r["seconds"]))
    peak = "-".join(f"{r['peak_mb']:.0f}" for r in sorted(runs, key=lambda r: r["peak_mb"]))
    return f"| {label} | {seconds} s | {peak} MB |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot-rates", action="store_true")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--folder", type=Path, default=Path("out/bench"))
    parser.add_argument("--rosbag-loop", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.rosbag_loop:
        rosbag_loop(args.rosbag_loop)
        return
    from tactile_grasp_controller.analysis import column_batches

    if not column_batches.compiled_reader_available():
        print("the compiled reader (_bag_columns) was not built: nothing to measure")
        sys.exit(1)
    path = _recording(args.folder, args.minutes, args.robot_rates)
    size = path.stat().st_size / 1e9
    warm(path)
    runs = [analyse(path) for _ in range(2)]
    ours = min(runs, key=lambda r: r["seconds"])
    cached = warm(path)
    loop = measured_run([sys.executable, __file__, "--rosbag-loop", str(path)])
    messages = json.loads(loop["stdout"].strip().splitlines()[-1])["messages"]
    shape = "robot rates" if args.robot_rates else "grasp state at 1 kHz"
    print(f"\nanalysis of {path} ({args.minutes:g} min, {shape}: {size:.1f} GB, "
          f"{messages / 1e6:.1f} million messages read, {len(ours['rows'])} grasps):")  # fmt: skip
    print("| reader | wall | peak memory (process tree) |\n| --- | --- | --- |")
    print(_line("`tactile-grasp analyze --no-grasp-figures` (compiled reader, 2 runs)", runs))
    print(_line("a plain reading loop on Debian's rosbag", [loop]))
    print(f"(reading the file's bytes from the page cache alone: {cached:.1f} s)")
    speedup = loop["seconds"] / max(r["seconds"] for r in runs)
    print(f"speed-up {speedup:.1f}x, the slower run (target >= {TARGET_SPEEDUP:g}x), peak "
          f"{ours['peak_mb']:.0f} MB (target <= {TARGET_MB:g} MB)")  # fmt: skip
    if not args.robot_rates:
        return
    print("\npeak memory against the recording's length (the same shape):")
    print("| recording | grasps | wall | peak memory |\n| --- | --- | --- | --- |")
    for minutes in (10.0, 120.0):
        other = _recording(args.folder, minutes, True)
        if minutes != args.minutes:
            warm(other)
        run = ours if minutes == args.minutes else analyse(other)
        print(f"| {minutes:g} min | {len(run['rows'])} | {run['seconds']:.1f} s | "
              f"{run['peak_mb']:.0f} MB |")  # fmt: skip
        if minutes == 10.0:
            fallback = analyse(other, compiled=False)
            same = fallback["rows"] == run["rows"]
            print(f"  rosbags on the 10 min recording: {fallback['seconds']:.1f} s, "
                  f"{fallback['peak_mb']:.0f} MB; every measure identical: {same}")  # fmt: skip
            if not same:
                sys.exit(1)


if __name__ == "__main__":
    main()
