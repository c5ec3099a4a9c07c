"""``windftc rerun BAG --pitch fopid``: a controller re-run open-loop on a recorded bag.

How a user tries a new pitch law on field data: the recorded
``/windftc/observer/estimates`` stream (a turbine's, or a windftc run's) is fed,
sample by sample at its own stamps, to the compiled pitch component of the
chosen law (the same component the ``pitch_controller`` node runs); the new
commands are written to a new bag (same layout: ``/clock``, the estimates and
the new ``/windftc/cmd/pitch``) and compared with the recorded ones
(``rerun.yaml`` beside the bag, and printed).  Open loop: the plant does not see
the new commands, so the comparison is of the commands, not of the closed loop.
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Optional

import numpy as np
import yaml


def rerun(bag: Path, out: Path, pitch: str, gains: Optional[dict] = None) -> dict:
    from windftc_control.factory import pitch_component
    from windftc_interfaces.scenario import load_scenario
    from windftc_interfaces.contract import TOPICS

    from .bag import BagWriter, read_run
    from .graph import run_info, write_snapshots

    bag, out = Path(bag), Path(out)
    if not bag.is_dir() or not list(bag.glob("*.mcap")):
        from windftc_interfaces.config import ConfigError

        raise ConfigError(str(bag), "bag", "not a run directory with an .mcap file")
    run = read_run(bag)
    if "estimates" not in run.signals:
        from windftc_interfaces.config import ConfigError

        raise ConfigError(str(bag), TOPICS["estimates"].name, "the bag has no estimates to re-run on")
    sc = load_scenario(bag / "scenario.yaml") if (bag / "scenario.yaml").is_file() \
        else load_scenario("thesis_ch4")
    comp = pitch_component(sc, algorithm=pitch, gains=gains)
    est = run.signals["estimates"]
    cmds = np.empty((len(est), 3))
    for i, (t, row) in enumerate(zip(est.t, est.values)):
        cmds[i] = comp.step(float(t), np.ascontiguousarray(row))[0]
    write_snapshots(out, sc, {"rerun_of": str(bag), "pitch": comp.effective_params()},
                    run_info(sc, "rerun-open-loop", {"source_bag": str(bag), "pitch": pitch}))
    w = BagWriter(out, [TOPICS[k] for k in ("clock", "estimates", "cmd_pitch")])
    w.write_arrays(est.t, {"estimates": est.values, "cmd_pitch": cmds})
    w.close()
    res = {"source": str(bag), "bag": str(out), "pitch": pitch, "samples": int(len(est))}
    if "cmd_pitch" in run.signals and len(run.signals["cmd_pitch"]) == len(est):
        d = cmds - run.signals["cmd_pitch"].values
        res.update({"recorded_algorithm": run.meta.get("controllers", {}).get("pitch", {})
                    .get("algorithm", "?"),
                    "rms_diff_deg": float(np.degrees(np.sqrt(np.mean(d ** 2)))),
                    "max_abs_diff_deg": float(np.degrees(np.abs(d).max())),
                    "identical": bool(np.array_equal(cmds, run.signals["cmd_pitch"].values))})
    (out / "rerun.yaml").write_text(yaml.safe_dump(res, sort_keys=False))
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="windftc rerun", description=__doc__.splitlines()[0])
    ap.add_argument("bag", type=Path, help="recorded run directory (with /windftc/observer/estimates)")
    ap.add_argument("--pitch", choices=("pi", "fopid", "em_fopid"), required=True,
                    help="pitch law to re-run")
    ap.add_argument("--out", type=Path, help="new run directory (default: <bag>-rerun-<law>)")
    args = ap.parse_args(argv)
    out = args.out or args.bag.with_name(f"{args.bag.name}-rerun-{args.pitch}")
    res = rerun(args.bag, out, args.pitch)
    print(f"bag: {res['bag']}")
    if "rms_diff_deg" in res:
        print(f"{res['pitch']} vs recorded {res['recorded_algorithm']}: {res['samples']} samples, "
              f"RMS difference {res['rms_diff_deg']:.4f} deg, max {res['max_abs_diff_deg']:.4f} deg"
              + (" (identical)" if res["identical"] else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
