"""Generate ``docs/interfaces.md`` from :mod:`windftc_interfaces.contract` (``make docs``)."""
from __future__ import annotations

import sys

from windftc_interfaces.contract import CONTROL_DT, PLANT_LOCKSTEP_INPUTS, TOPICS, QosSpec


def _qos(q: QosSpec) -> str:
    hist = "keep_all" if q.history == "keep_all" else f"keep_last({q.depth})"
    return f"{q.reliability}, {q.durability}, {hist}"


def render() -> str:
    out = ["# windftc topic contract", "",
           "Generated from `windftc_interfaces/windftc_interfaces/contract.py` by `make docs`;"
           " do not edit by hand (a test checks it is current).", "",
           "Vector signals are `sensor_msgs/msg/JointState` used as stamped, named float"
           " vectors: `header.stamp` = simulation time of the sample (the lockstep key),"
           " `name[i]` = channel, `position[i]` = value in the SI unit below;"
           " `velocity`/`effort` empty. Subscribers map channels by name, so a publisher may"
           " order them differently. Inputs that are NaN/Inf, miss a channel, or leave the"
           " plausibility range are rejected, counted and reported on `/diagnostics`; the last"
           " good sample is used instead.", "",
           f"Control sample time: {CONTROL_DT} s. The plant advances t_k -> t_k+1 once"
           f" {', '.join('`' + TOPICS[k].name + '`' for k in PLANT_LOCKSTEP_INPUTS)}"
           " stamped t_k have all arrived (lockstep).", "",
           "## Topics", "", "| topic | type | publisher | rate [Hz] | QoS | meaning |",
           "|---|---|---|---|---|---|"]
    for t in TOPICS.values():
        rate = f"{t.rate_hz:g}" if t.rate_hz else "on demand"
        out.append(f"| `{t.name}` | `{t.msg_type}` | {t.publisher} | {rate} | {_qos(t.qos)} | {t.description} |")
    for t in TOPICS.values():
        if not t.channels:
            continue
        out += ["", f"## `{t.name}` ({t.key})", "", "| index | name | unit | plausible range | meaning |",
                "|---|---|---|---|---|"]
        for i, c in enumerate(t.channels):
            rng = "" if c.low == float("-inf") and c.high == float("inf") else f"[{c.low:g}, {c.high:g}]"
            out.append(f"| {i} | `{c.name}` | {c.unit} | {rng} | {c.description} |")
    out += _diagram_and_parameters()
    return "\n".join(out) + "\n"


def _diagram_and_parameters() -> list:
    """The declared diagram and every component's parameter schema (one entry each)."""
    from windftc_control.schemas import (EM_FOPID_PARAMS, FOPID_PARAMS, OBSERVER_PARAMS,
                                         PI_PARAMS, PITCH_ENVELOPE, TORQUE_PARAMS)
    from windftc_faults.injector import SCHEMA as INJECTOR_PARAMS
    from windftc_interfaces.diagram import diagram, diagrams
    from windftc_plant.kernel import PLANT_SCHEMA

    out = []
    names = list(diagrams())  # every registered diagram
    for d in (diagram(n) for n in names):
        out += ["", f"## Diagram `{d.name}`", "",
                "Generated from `windftc_control/windftc_control/diagrams.py`: the in-process"
                f" fused loop, the launcher, `windftc_control/launch/{d.name}.launch.py` and this"
                " table all come from it. Started bare, each executable runs the scenario"
                f" `{d.default_scenario}`."
                " Rows are in evaluation order; the plant's update inputs close the loop."
                " *period*: how often the block steps (a multiple of the scenario's `dt`, or a"
                " quantity of its component in seconds); a slower block's topics carry one"
                " message per its period, readers hold the last value in between.", "",
                d.markdown()]
        for pname in d.placement_names():
            procs = d.processes(pname)
            shown = "; ".join("(" + ", ".join(f"`{b}`" for b in g) + ")" for g in procs if len(g) > 1)
            out += ["", f"Placement `{pname}`: " + (f"containers {shown}, every other block in its"
                                                   " own process." if shown else
                                                   "every block in its own process.")]
    from windftc_interfaces.contract import FRAME_ABOVE_HZ, FRAME_MSG

    out += ["", "## Frames", "",
            "A composed container (`windftc run --placement default`, `windftc_interfaces.container`) hosts"
            " several blocks in one process; each stays a node with its own name, parameters,"
            " `/diagnostics` and topics. Its ports faster than"
            f" {FRAME_ABOVE_HZ:g} Hz are published as *frames* on `<topic>/frames`"
            f" (`{FRAME_MSG}`), one frame per run of samples between two samples where the"
            " container waits for an outside input (every 10 ms in chapter 6):",
            "", "| field | value |", "|---|---|",
            "| `layout.dim[0]` | label `sample`, size = rows *n*, stride = *n* (1 + *c*) |",
            "| `layout.dim[1]` | label `t+channels`, size = stride = 1 + *c* |",
            "| `layout.data_offset` | 0 |",
            "| `data` | row-major, one row per sample: `t` (the sample's `header.stamp` in s, exact"
            " to the ns), then the topic's *c* channels in the contract order above |", "",
            "The recorder writes every row as the sample's own `sensor_msgs/msg/JointState` on the"
            " contract topic (and, for the plant's first output, the sample's `/clock`), so a bag"
            " of a container run holds the same messages as one of a separate-process run. The"
            " contract topic itself carries the samples that a block outside the container steps"
            " at (the 100 Hz readers of chapter 6).", "", "## The block node", "",
            "Every executable above but the plant is the one generic node"
            " `windftc_interfaces.blocknode.BlockNode` (`main = block_main(\"<diagram>\", \"<block>\")`);"
            " the plant node, which steps the run and owns `/clock`, builds its block through the"
            " same parameter path (`windftc_interfaces.blockparams.BlockParameters`). Its ROS parameters are the block's"
            " schema (below), each under one name, plus the block's *selections* (the law,"
            " `algorithm`; an observer or controller `kind`) as read-only strings, and the node"
            " parameters `scenario`, `expect_subscribers`, `max_catch_up`, `exit_on_done`,"
            " `diagnostics_period`, `max_stamp_jump`. A start-up value (`-p`, a parameter file)"
            " is passed to the block's factory and must arrive in the kernel's packed parameters,"
            " else the node exits with one line naming it (status 2); `ros2 param set` on a live"
            " parameter applies on the next sample, a read-only one is refused with its reason."
            " `--set <block>.<param>=value` / the scenario's `blocks:` mapping take the same path.",
            "", "## Parameters", "",
            "One schema entry per parameter (`windftc_interfaces.schema.Param`): the same"
            " entry validates YAML files and scenario overrides, declares the ROS parameter"
            " (range in its descriptor; `live` = applies on the next step via `ros2 param"
            " set`), and bounds `windftc tune`. Units are those of files and ROS parameters;"
            " degrees are converted to radians once, at load."]
    for title, schema in (("plant (turbine file)", PLANT_SCHEMA), ("fault_injector", INJECTOR_PARAMS),
                          ("pitch_controller envelope", PITCH_ENVELOPE), ("pitch law `pi`", PI_PARAMS),
                          ("pitch law `fopid`", FOPID_PARAMS), ("pitch law `em_fopid`", EM_FOPID_PARAMS),
                          ("torque_controller", TORQUE_PARAMS), ("sensor_observer", OBSERVER_PARAMS)):
        out += ["", f"### {title}", "", schema.markdown()]
    from windftc_interfaces.config import fields_markdown
    from windftc_interfaces.scenario import _CURRENT_FAULT_SCHEMA, _FAULT_SCHEMA, _TOP_SCHEMA
    from windftc_plant.wind import WIND_SCHEMA

    out += ["", "## Scenario file", "",
            "Generated from the scenario schema (`windftc_interfaces.scenario`): what a scenario"
            " YAML may say, with the unit of each number. `blocks: {<block>: {<param>: value}}`"
            " sets any block parameter above by name (file units); `controllers:` is validated by"
            " the diagram's controller factories.", "", fields_markdown(_TOP_SCHEMA),
            "", "### `wind:` (chapter 4 turbine)", "", fields_markdown(WIND_SCHEMA, "wind."),
            "", "### `faults:` entries", "", fields_markdown(_FAULT_SCHEMA),
            "", "### `current_faults:` entries (chapter 6, F3)", "", fields_markdown(_CURRENT_FAULT_SCHEMA)]
    return out


if __name__ == "__main__":
    sys.stdout.write(render())
