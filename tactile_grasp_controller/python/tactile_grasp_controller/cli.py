"""`tactile-grasp`: the project's command line. Each subcommand only parses and forwards."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from tqdm import tqdm

from tactile_grasp_controller import resources
from tactile_grasp_controller.analysis import (
    analyze,
    column_batches,
    figures,
    grasp_metrics,
    inputs,
)
from tactile_grasp_controller.analysis.recording import JointMap, TopicNames
from tactile_grasp_controller.simulation import campaign, experiments, report, single_grasp
from tactile_grasp_controller.simulation.objects import OBJECTS
from tactile_grasp_controller.simulation.world import load_world


def _simulate_experiments(args, names: list[str]) -> Path:
    world = load_world(args.world)
    plants = ("mujoco", "line") if args.plant == "both" else (args.plant,)
    counts = {
        (n, p): experiments.count_trials(n, args.trials, p, world) for p in plants for n in names
    }
    work = [key for key, count in counts.items() if count]
    if not work:
        raise ValueError(f"{', '.join(names)}: nothing to run on the {args.plant} plant")
    total = sum(counts.values())
    results = {}
    # The report is measured from the bags, as a robot's recordings would be; without
    # --no-bags they stay in out/bags for `tactile-grasp analyze`.
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.out / "bags" if not args.no_bags else Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        with tqdm(total=total, desc="simulated grasps", unit="grasp", file=sys.stderr) as bar:
            for name, plant in work:
                bar.set_postfix_str(f"{name} ({plant})")
                results[(name, plant)] = experiments.run_experiment(
                    name, args.trials, lambda _: bar.update(1), plant, world, args.jobs, folder
                )
        paths = {t.name: t.bag for r in results.values() for t in r.trials}
        return report.write_report(results, paths, args.out, world, not args.no_pictures, args.jobs)


def _simulate_grasp(args) -> Path:
    setup = single_grasp.grasp_setup(
        load_world(args.world),
        args.object,
        args.controller,
        args.plant,
        args.seed,
        None if args.placed else args.offset,
        offset_across=args.offset_across,
        yaw=args.yaw,
        goal_force=args.goal,
        mode=args.mode,
        kp=args.kp,
        ki=args.ki,
        stiffness=args.stiffness,
        duration=args.duration,
        lift_start=args.lift,
    )
    plant = "" if args.plant == "line" else f"_{args.plant}"  # the 1-D plant's names as before
    name = f"grasp_{args.object}_{args.controller}{plant}_seed{args.seed}"
    done = single_grasp.simulate(setup, args.out, name, args.pictures)
    run = done.run
    print(
        f"object moved {run.displacement * 1e3:+.1f} mm; held diameter "
        f"{run.gap_at_end * 1e3:.1f} mm; final forces {run.force[-1, 0]:.2f} / "
        f"{run.force[-1, 1]:.2f} N"
    )
    if run.lift is not None:
        print(f"lift: {'held' if run.held else 'not held'} (slip {run.slip * 1e3:.1f} mm)")
    print(f"bag: {done.bag}\nfigure: {done.figure}")
    if done.pictures_skipped:
        print(f"pictures skipped: {done.pictures_skipped}")
    elif done.pictures:
        print(f"storyboard: {done.pictures[0]}\nanimation: {done.pictures[1]}")
    return done.figure


def _window(text: str) -> tuple[float | None, float | None]:
    """'A:B', 'A:' or ':B' in s since the goal."""
    try:
        lo, hi = (float(x) if x.strip() else None for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: use START:END in s, e.g. 0:14") from None
    if lo is not None and hi is not None and hi <= lo:
        raise argparse.ArgumentTypeError(f"{text!r}: the end must come after the start")
    return lo, hi


def _analysis_settings(args) -> analyze.Settings:
    topics = TopicNames(**{f: getattr(args, f"topic_{f}") for f in TopicNames.__dataclass_fields__})
    joints = JointMap()
    if args.controller_config:
        joints = JointMap.from_controller_yaml(args.controller_config)
    if args.joints:
        given = JointMap.parse(args.joints)
        joints = JointMap(given.joints or joints.joints, given.sensor_joint)
    # TIAGo's finger joints are in the package's URDF: a gripper's figures in mm by default.
    kinds = figures.joint_kinds_from_urdf(resources.gripper_urdf())
    if args.urdf:
        try:
            kinds = figures.joint_kinds_from_urdf(args.urdf)
        except (OSError, ElementTree.ParseError) as error:
            raise ValueError(f"--urdf {args.urdf}: {error}") from error
    return analyze.Settings(
        topics,
        args.threshold,
        args.goal,
        args.format,
        not args.no_grasp_figures,
        args.window,
        joints,
        kinds,
        args.export == "csv",
        {"auto": None, "compiled": True, "rosbags": False}[args.reader],
    )


def _analyze(args) -> int:
    try:
        settings = _analysis_settings(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    if settings.compiled and not column_batches.compiled_reader_available():
        print(
            "error: --reader compiled: the compiled bag reader was not built "
            "(librosbag-storage-dev missing when the package was built)",
            file=sys.stderr,
        )
        return 1
    bags, errors = inputs.expand_inputs(args.bags)
    try:
        with tqdm(total=len(bags), desc="bags", unit="bag", file=sys.stderr) as bar:
            result = analyze.analyze(
                bags, args.out, settings, args.group, lambda _: bar.update(1), errors=errors
            )
    except analyze.AnalysisError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    for line in result.errors:
        print(line, file=sys.stderr)
    for line in result.warnings:
        print(f"warning: {line}", file=sys.stderr)
    analysed = len({m.bag for m in result.metrics})
    print(f"{len(result.metrics)} grasps from {analysed} bags; report: {result.report}")
    if not result.metrics and not result.errors:
        print("error: nothing analysed", file=sys.stderr)
    return 1 if result.errors or not result.metrics else 0


def _campaign(args) -> int:
    plants = ("mujoco", "line") if args.plant == "both" else (args.plant,)
    bags = args.out / "violations"
    if args.replay is not None:
        found = False
        for plant in plants:
            trial = campaign.run_trial(args.seed, args.replay, plant, bags, always=True)
            print(f"{campaign.trial_name(trial.draw)}: {trial.outcome}, bag {trial.bag}")
            for v in trial.violations:
                print(f"  {v.kind} at {v.time:.3f} s: {v.detail}")
            found = found or bool(trial.violations)
        return 1 if found else 0
    results = []
    for plant in plants:
        with tqdm(
            total=args.trials, desc=f"campaign ({plant})", unit="trial", file=sys.stderr
        ) as bar:
            results.append(
                campaign.run_campaign(
                    args.trials, args.seed, plant, args.jobs, bags, lambda _: bar.update(1)
                )
            )
    path = campaign.write_report(results, args.out)
    violations = sum(len(t.violations) for r in results for t in r.trials)
    print(f"report: {path}: {violations} invariant violations")
    return 1 if violations else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tactile-grasp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    simulate = commands.add_parser("simulate", help="grasps on the simulated TIAGo gripper")
    what = simulate.add_subparsers(dest="what", required=True)
    helps = {
        "all": "every experiment on both plants, and the report",
        "calibration": "experiments 1 and 2: the fit of the paper's Table II",
    }
    for name in (*experiments.EXPERIMENTS, *helps):
        p = what.add_parser(name, help=helps.get(name, f"run {name} and write its report"))
        p.add_argument("--out", type=Path, default=Path("out") / name, help="output folder")
        p.add_argument("--trials", type=int, default=3, help="trials per condition")
        p.add_argument(
            "--plant",
            choices=("both", "mujoco", "line"),
            default="both",
            help="the MuJoCo scene, the 1-D plant, or both side by side",
        )
        p.add_argument(
            "--world",
            type=Path,
            default=None,
            help="the simulated world's parameters (default config/simulation_calibration.yaml)",
        )
        p.add_argument(
            "--jobs",
            type=int,
            default=experiments.default_jobs(),
            help="processes running trials (the results do not depend on it)",
        )
        p.add_argument("--no-bags", action="store_true", help="do not write a bag per run")
        p.add_argument("--no-pictures", action="store_true", help="no rendered pictures")
    g = what.add_parser("grasp", help="one grasp, its bag and its figure")
    g.add_argument("--object", choices=sorted(OBJECTS), default="tape_roll")
    g.add_argument(
        "--controller",
        choices=("tactile", "paper", "baseline", "authors"),
        default="tactile",
        help="this package's core (paper: in the paper's configuration), the trajectory alone, "
        "or the paper's own logic",
    )
    g.add_argument("--offset", type=float, default=0.0, help="m, towards the left finger")
    g.add_argument(
        "--placed",
        action="store_true",
        help="place the object as experiment 2 does (instead of --offset)",
    )
    g.add_argument(
        "--world",
        type=Path,
        default=None,
        help="the simulated world's parameters (default config/simulation_calibration.yaml)",
    )
    g.add_argument(
        "--offset-across", type=float, default=0.0, help="m, across the closing axis (MuJoCo)"
    )
    g.add_argument("--yaw", type=float, default=0.0, help="rad, the object turned (MuJoCo)")
    g.add_argument("--goal", type=float, default=experiments.GOAL_FORCE, help="N per finger")
    g.add_argument("--mode", choices=("finish", "hold"), default="finish")
    g.add_argument("--kp", type=float, default=None)
    g.add_argument("--ki", type=float, default=None, help="1/s")
    g.add_argument("--stiffness", type=float, default=None, help="N/m; default: the object's")
    g.add_argument("--duration", type=float, default=experiments.GRASP_DURATION, help="s")
    g.add_argument("--seed", type=int, default=1)
    g.add_argument(
        "--plant",
        choices=("line", "mujoco"),
        default="line",
        help="the core's 1-D plant, or the MuJoCo scene (3-D object, same servo and load cells)",
    )
    g.add_argument(
        "--lift", type=float, default=None, help="s: lift 0.10 m from then (MuJoCo plant)"
    )
    g.add_argument(
        "--pictures", action="store_true", help="storyboard and GIF (MuJoCo plant, off-screen)"
    )
    g.add_argument("--out", type=Path, default=Path("out") / "grasp")

    c = commands.add_parser(
        "campaign", help="randomised grasps with injected faults, invariants checked every cycle"
    )
    c.add_argument("--trials", type=int, default=1000, help="trials per plant")
    c.add_argument("--seed", type=int, default=1, help="the campaign's seed")
    c.add_argument("--plant", choices=("both", "mujoco", "line"), default="both")
    c.add_argument("--jobs", type=int, default=experiments.default_jobs())
    c.add_argument("--out", type=Path, default=Path("out") / "campaign")
    c.add_argument(
        "--replay", type=int, default=None, metavar="K", help="rerun trial K only, with its bag"
    )

    a = commands.add_parser("analyze", help="bags (robot or simulation) into metrics and figures")
    a.add_argument("bags", nargs="+", type=Path, help="bag files, or folders of them")
    a.add_argument("--out", type=Path, default=Path("out") / "analysis")
    a.add_argument(
        "--threshold",
        type=float,
        default=grasp_metrics.NOISE_THRESHOLD,
        help="N, f_theta for contact when no grasp state was recorded",
    )
    a.add_argument(
        "--goal",
        type=float,
        default=None,
        help="N, the goal force when no grasp state was recorded (the stock JTC)",
    )
    a.add_argument("--format", choices=("png", "pdf", "svg"), default="png")
    a.add_argument("--group", help="regex on the bag name whose first group names the group")
    a.add_argument("--no-grasp-figures", action="store_true", help="only the comparison")
    a.add_argument(
        "--window",
        type=_window,
        metavar="START:END",
        help="s since each goal: measure only within it (e.g. 0:14, a goal step before pushes)",
    )
    a.add_argument(
        "--joints",
        help="the controlled joints (j1,j2), or which joint carries each sensor "
        "(left=j1,right=j2), where the recording has no grasp state",
    )
    a.add_argument(
        "--controller-config",
        type=Path,
        help="the controller's YAML (its `joints`), e.g. config/tiago_gripper_controllers.yaml",
    )
    a.add_argument(
        "--reader",
        choices=("auto", "compiled", "rosbags"),
        default="auto",
        help="the bag reader (auto: the compiled one where it was built)",
    )
    a.add_argument(
        "--urdf",
        type=Path,
        help="the robot's URDF: its joints plotted in mm or deg (default: the package's "
        "gripper URDF, TIAGo's finger joints)",
    )
    a.add_argument(
        "--export", choices=("csv",), help="also write each grasp's time series to series/"
    )
    for f, default in TopicNames().__dict__.items():
        a.add_argument(f"--topic-{f.replace('_', '-')}", dest=f"topic_{f}", default=default)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    start = time.monotonic()
    try:
        if args.command == "analyze":
            return _analyze(args)
        if args.command == "campaign":
            return _campaign(args)
        if args.what == "grasp":
            _simulate_grasp(args)
        else:
            names = {
                "all": list(experiments.EXPERIMENTS),
                "calibration": ["experiment1", "experiment2"],
            }.get(args.what, [args.what])
            path = _simulate_experiments(args, names)
            print(f"report: {path} ({time.monotonic() - start:.0f} s)")
    except ValueError as error:  # invalid parameters, plant settings or options
        print(f"tactile-grasp: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
