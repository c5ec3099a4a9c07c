"""The ``windftc`` command: run, sim, replay, report, record, bench, scenarios.

Every sub-command has ``--help``.  A bad scenario or parameter file prints
one line naming the file and key and exits with status 2.
"""
from __future__ import annotations

import argparse

import sys
import time
from pathlib import Path
from typing import Dict, List, Optional



from windftc_interfaces.config import EXIT_CONFIG_ERROR, ConfigError

from .study import params_snapshot, study_of_run, study_options

DEFAULT_BAGS = Path("bags")


class Progress:
    """One-line progress display on stderr (quiet when not a terminal, except every 10 %)."""

    def __init__(self, label: str, dt: float):
        self.label, self.dt = label, dt
        self.t0 = time.monotonic()
        self.tty = sys.stderr.isatty()
        self._last_decile = -1
        #: (monotonic time, sample) of the first and the latest call: the stepping span
        self.first = self.latest = None

    def stepping_rtf(self) -> float:
        """Real-time factor between the first and the latest progress report (start-up excluded)."""
        if self.first is None or self.latest is None or self.latest[0] <= self.first[0]:
            return float("nan")
        return (self.latest[1] - self.first[1]) * self.dt / (self.latest[0] - self.first[0])

    def __call__(self, k: int, n: int) -> None:
        now = time.monotonic()
        if self.first is None:
            self.first = (now, k)
        self.latest = (now, k)
        frac = k / n if n else 1.0
        el = time.monotonic() - self.t0
        rtf = k * self.dt / el if el > 0 else 0.0
        eta = el * (1 - frac) / frac if frac > 0 else float("nan")
        msg = (f"{self.label}: t={k * self.dt:7.1f}/{n * self.dt:.0f} s {100 * frac:5.1f}% "
               f"{rtf:6.3g}x real time, eta {eta:5.0f} s")
        if self.tty:
            sys.stderr.write("\r" + msg)
            if k >= n:
                sys.stderr.write("\n")
        elif int(frac * 10) != self._last_decile:
            self._last_decile = int(frac * 10)
            sys.stderr.write(msg + "\n")
        sys.stderr.flush()


#: Longest run accepted from the command line, in steps: the plant pre-computes its
#: tables per step (about 100 bytes a step: 1e7 steps ~ 1 GB; --duration 1e9 asked 9.46 TiB).
MAX_STEPS = 10_000_000
_CLI = "command line"


def _check_numbers(args) -> None:
    """Refuse bad numbers on the command line before anything starts (one line, status 2)."""
    import math

    duration = getattr(args, "duration", None)
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise ConfigError(_CLI, "--duration", f"must be a finite number of seconds > 0, got {duration!r}")
    timeout = getattr(args, "timeout", None)
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise ConfigError(_CLI, "--timeout", f"must be a finite number of seconds > 0, got {timeout!r}")
    seed = getattr(args, "seed", None)
    if seed is not None and not 0 <= seed < 2**32:
        raise ConfigError(_CLI, "--seed", f"must be an integer in [0, 2**32), got {seed}")
    for item in getattr(args, "set", None) or []:
        key, _, val = item.partition("=")
        try:
            x = float(val)
        except ValueError:
            continue  # not a number: apply_text_overrides judges it
        if not math.isfinite(x):
            raise ConfigError(_CLI, f"--set {key.strip()}", f"must be a finite number, got {val!r}")


def _check_scenario(sc, label: str) -> None:
    """The overridden scenario as the nodes will load it: round trip through its schema, the
    plant block built from it (its turbine and wind) and the step limit, naming the key (before
    any node starts)."""
    import tempfile

    from windftc_faults.scenario import load_scenario

    if sc.n_steps > MAX_STEPS:
        raise ConfigError(label, "duration", f"{sc.duration:g} s at dt = {sc.dt:g} s is {sc.n_steps} "
                          f"steps; at most {MAX_STEPS} ({MAX_STEPS * sc.dt:g} s)")
    with tempfile.TemporaryDirectory() as tmp:
        try:
            load_scenario(sc.dump(Path(tmp) / "scenario.yaml"))
        except ConfigError as exc:
            raise ConfigError(label, exc.key, exc.problem) from None
        except ValueError as exc:
            raise ConfigError(label, "scenario", str(exc)) from None
    from windftc_interfaces.diagram import build_component, diagram

    plant = next(b for b in diagram(sc.diagram).blocks if b.update_inputs)
    try:
        build_component(plant, sc)
    except ConfigError as exc:
        if exc.file not in (str(sc.source), "<memory>"):
            raise  # another file (the turbine's): it names that file and key
        raise ConfigError(label, exc.key, exc.problem) from None
    except (TypeError, ValueError, KeyError) as exc:
        raise ConfigError(label, plant.name, str(exc)) from None


def _scenario(args):
    from windftc_interfaces.scenario import apply_text_overrides, load_scenario

    _check_numbers(args)
    sc = load_scenario(args.scenario)
    over = dict(name=None)
    if args.duration is not None:
        over["duration"] = args.duration
    if args.seed is not None:
        over["seed"] = args.seed
    try:
        sc = sc.with_overrides(**{k: v for k, v in over.items() if v is not None})
    except ValueError as exc:  # e.g. a duration that is not a whole number of steps
        raise ConfigError(_CLI, "--duration" if args.duration is not None else "override",
                          str(exc)) from None
    items = [i for o in study_options().values() if (i := o.item(getattr(args, o.dest, None)))]
    items += args.set or []
    if items:
        try:
            sc = apply_text_overrides(sc, items)
        except ValueError as exc:
            raise ConfigError("--set", "override", str(exc)) from None
    overridden = args.duration is not None or args.seed is not None or bool(items)
    _check_scenario(sc, f"{args.scenario}{' (with the command-line overrides)' if overridden else ''}")

    from windftc_interfaces.diagram import check_block_params

    check_block_params(sc, sc.source or "--set")
    return sc


def _bagdir(args, sc, mode: str) -> Path:
    from .bag import new_run_id

    run_id = args.run_id or new_run_id(f"{sc.name}-{mode}")
    return Path(args.bags) / run_id


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="shipped scenario name (see 'windftc scenarios') or a YAML path")
    p.add_argument("--duration", type=float, help="simulate only the first DURATION seconds")
    p.add_argument("--seed", type=int, help="override the scenario's random seed")
    for o in study_options().values():  # each study's shorthands (one --set item each)
        if o.choices:
            p.add_argument(o.flag, dest=o.dest, choices=o.choices, help=o.help)
        else:
            p.add_argument(o.flag, dest=o.dest, action="store_true", help=o.help)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="scenario override, e.g. F7.severity=1.0, drop=F4, F2.kind=sensor_gain")
    p.add_argument("--bags", default=str(DEFAULT_BAGS), help="folder for run directories (default: bags)")
    p.add_argument("--run-id", help="name of the run directory (default: <scenario>-<mode>-<time>)")
    p.add_argument("--report", action="store_true", help="write the report after the run")


def cmd_run(args) -> int:
    from windftc_interfaces.scenario import parse_value

    from .graph import run_graph

    sc = _scenario(args)
    bagdir = _bagdir(args, sc, "graph")
    node_args: Dict[str, List[str]] = {}
    node_params: Dict[str, Dict[str, object]] = {}
    for item in args.node_param or []:
        node, _, assignment = item.partition(":")
        name, sep, value = assignment.partition(":=")
        if not node or not sep or not name:
            raise ConfigError("--node-param", item, "expected NODE:NAME:=VALUE")
        node_args.setdefault(node, []).extend(["-p", assignment])
        node_params.setdefault(node, {})[name] = parse_value(value)
    fox = (args.foxglove_host, args.foxglove_port) if args.foxglove else None
    if fox:
        print(f"foxglove: ws://{fox[0]}:{fox[1]} (layout docs/foxglove/windftc.json)", file=sys.stderr)
    prog = Progress("graph", sc.dt)
    placement = args.placement
    run = run_graph(sc, bagdir, params_snapshot(sc, node_params), progress=prog, foxglove=fox,
                    node_args=node_args, timeout=args.timeout, clock=args.clock,
                    placement=placement)
    print(f"bag: {run.bag}")
    print(f"steps: {run.steps}  wall: {run.wall_time:.1f} s  "
          f"real-time factor: {run.steps * sc.dt / max(run.wall_time, 1e-9):.3g}x "
          f"({prog.stepping_rtf():.3g}x while stepping)")
    if run.interrupted:
        print("interrupted: the bag holds the samples up to the interruption", file=sys.stderr)
        return 130
    if run.incomplete:
        print("incomplete recording: " + "; ".join(run.incomplete), file=sys.stderr)
        return 1
    if args.report:
        _report(run.bag, None)
    return 0


def cmd_sim(args) -> int:
    from .bag import BagWriter
    from .graph import run_info, write_snapshots
    from .sim import simulate
    from windftc_interfaces.contract import TOPICS

    sc = _scenario(args)
    writer = None
    if not args.no_record:
        bagdir = _bagdir(args, sc, "sim")
        write_snapshots(bagdir, sc, params_snapshot(sc), run_info(sc, "in-process"))
        from .sim import scenario_diagram

        writer = BagWriter(bagdir, [TOPICS[k] for k in scenario_diagram(sc).recorded_topics()])
    try:
        res = simulate(sc, writer=writer, keep=(), progress=Progress("sim", sc.dt))
    finally:
        if writer is not None:
            writer.close()
    print(f"steps: {res.steps}  wall: {res.wall_time:.1f} s  real-time factor: {res.realtime_factor:.3g}x")
    if writer is not None:
        print(f"bag: {writer.dir}")
        if args.report and not res.interrupted:
            _report(writer.dir, None)
    return 130 if res.interrupted else 0


def _report(bag: Path, out: Optional[Path]) -> dict:
    from .summary import report_bag

    res = report_bag(bag, out)
    for line in res.get("damage", ()):
        print(f"warning: {line}", file=sys.stderr)
    from .study import study_for

    print(f"report: {res['md']}")
    print("  " + study_for((res.get("scenario") or {}).get("diagram")).headline(res["metrics"]))
    return res


def cmd_report(args) -> int:
    if args.compare:
        from .bag import read_run
        from .summary import compare_runs

        bags = [Path(b) for b in args.bag]
        runs = [read_run(b) for b in bags]
        labels = args.labels or [(study_of_run(r).label or (lambda run: run.run_id))(r) for r in runs]
        out = Path(args.out or "reports/compare")
        res = compare_runs(runs, labels, out)
        print(f"comparison: {res['md']}")
        return 0
    for b in args.bag:
        _report(Path(b), Path(args.out) if args.out else None)
    return 0


def cmd_replay(args) -> int:
    from .replay import replay

    return replay(Path(args.bag), rate=args.rate, topics=args.topics, loop=args.loop,
                  start=args.start, clock=not args.no_clock, wait=args.wait)


def cmd_scenarios(args) -> int:
    from windftc_interfaces.scenario import load_scenario, scenario_names

    for name in scenario_names():
        sc = load_scenario(name)
        ids = ", ".join(sc.fault_ids()) or "no faults"
        print(f"{name:14s} {sc.duration:7.0f} s  {ids}")
    return 0


def cmd_bench(args) -> int:
    from .bench import main as bench_main

    return bench_main(args)


def cmd_record(argv: List[str]) -> int:
    from .record import main as record_main

    return record_main(argv)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="windftc", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)

    p = sub.add_parser("run", help="run a scenario through the ROS 2 node graph (lockstep), recorded")
    _add_scenario_args(p)
    p.add_argument("--node-param", action="append", metavar="NODE:NAME:=VALUE",
                   help="extra ROS parameter for one node, e.g. pitch_controller:kp:=5.0")
    p.add_argument("--timeout", type=float, help="wall-clock limit (s); the run is interrupted after it")
    p.add_argument("--clock", choices=("sim", "wall"), default="sim",
                   help="sim: lockstep sim-time (default, deterministic); wall: the plant on its own "
                        "timer in real time with the supervisor on (hardware-in-the-loop style)")
    p.add_argument("--placement", default="default",
                   help="which blocks share a process: 'separate' (every block its own process), "
                        "'default' (the diagram's default placement, e.g. the chapter-6 current loop "
                        "in one container) or another declared one")
    p.add_argument("--foxglove", action="store_true",
                   help="serve the topics live over the Foxglove WebSocket protocol")
    p.add_argument("--foxglove-host", default="127.0.0.1",
                   help="bind address of the live view (default localhost only)")
    p.add_argument("--foxglove-port", type=int, default=8765, help="port of the live view (default 8765)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("foxglove", help="serve a running graph's topics live to the Foxglove app",
                       add_help=False)

    p = sub.add_parser("sim", help="run the same components in-process (no ROS), recorded")
    _add_scenario_args(p)
    p.add_argument("--no-record", action="store_true", help="do not write a bag (fastest)")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("report", help="metrics, plots and summary from a bag alone")
    p.add_argument("bag", nargs="+", help="run directory (bags/<run-id>)")
    p.add_argument("--out", help="output folder (default: reports/<run-id>)")
    p.add_argument("--compare", action="store_true", help="one side-by-side comparison of the bags")
    p.add_argument("--labels", nargs="*", help="labels for --compare")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("replay", help="republish a bag's topics with /clock")
    p.add_argument("bag", help="run directory")
    p.add_argument("--rate", type=float, default=1.0, help="rate factor (1 = real time, 0 = as fast as possible)")
    p.add_argument("--topics", nargs="*", help="topic names to replay (default: all but /clock)")
    p.add_argument("--start", type=float, default=0.0, help="skip the first START seconds")
    p.add_argument("--loop", action="store_true", help="start again at the end")
    p.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    p.add_argument("--wait", type=float, default=15.0,
                   help="seconds to wait for subscribers before the first sample (default 15; replay starts as soon as every topic has one)")
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser("scenarios", help="list the shipped scenarios")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser("bench", help="real-time factors (in-process, graph) and recorder throughput")
    p.add_argument("--scenario", default="thesis_ch4")
    p.add_argument("--duration", type=float, help="seconds of the scenario for the in-process run (default: all)")
    p.add_argument("--graph-duration", type=float, default=60.0,
                   help="seconds of the scenario through the graph (default 60)")
    p.add_argument("--out", default=".bench", help="scratch folder for bench bags")
    p.add_argument("--tuning", type=int, default=4, metavar="N",
                   help="also time N closed-loop tuning evaluations serial and on Dask (0 = skip; default 4)")
    p.add_argument("--hil-window", type=float, default=600.0, metavar="S",
                   help="wall-clock (HIL) latency window of the graph in seconds (default 600; 0 = skip)")
    p.set_defaults(func=cmd_bench)

    from .tune import add_parser as _tune_parser

    _tune_parser(sub)
    from .campaign import add_parser as _campaign_parser

    _campaign_parser(sub)
    from .recover import add_parser as _recover_parser

    _recover_parser(sub)
    from .drill import add_parser as _drill_parser

    _drill_parser(sub)

    sub.add_parser("record", help="the recorder node (see 'windftc record --help')", add_help=False)
    sub.add_parser("rerun", help="re-run a pitch law open-loop on a bag's estimates "
                                 "(see 'windftc rerun --help')", add_help=False)
    return ap


def main(argv: Optional[List[str]] = None) -> int:
    from .graph import GraphFailure

    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "record":
        return cmd_record(argv[1:])
    if argv and argv[0] == "rerun":
        from .rerun import main as rerun_main

        try:
            return rerun_main(argv[1:])
        except ConfigError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
    if argv and argv[0] == "foxglove":
        from .foxglove_bridge import main as foxglove_main

        return foxglove_main(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    except GraphFailure as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
