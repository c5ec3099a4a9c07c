"""The one declared diagram of the windftc graph: blocks and the topics joining them.

This is the single description of the graph.  Every block is a component
(:class:`~windftc_interfaces.component.Component`) and, in the ROS 2 graph,
one node: its ports are contract topic keys, and a connection is a topic
that one block writes and others read.  Derived from it, never written
again elsewhere:

* the evaluation order of the fused in-process loop (:func:`windftc.fused`),
* the launcher's start order and each publisher's expected reader count
  (:mod:`windftc.graph`), the recorder's topic list,
* the node list of ``launch/demo.launch.py``,
* the graph section of ``docs/interfaces.md``.

The plant is the only block with continuous state: its outputs at ``t_k``
depend on its state alone, and its ``update_inputs`` (the commands of
``t_k``) advance it to ``t_k+1``.  That breaks the loop, so the remaining
blocks are ordered by their direct-feedthrough dependencies.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Mapping, Sequence, Tuple

from .contract import TOPICS


#: Topics every graph carries besides the block outputs (recorded too).
SIDE_TOPICS: Tuple[str, ...] = ("fault_command", "run_status", "diagnostics")


@dataclass(frozen=True)
class Block:
    """One component / node of the diagram.

    Parameters
    ----------
    name : str
        Node name (and component name).
    package, executable : str
        ament package and console script (``ros2 run <package> <executable>``).
    module : str
        Python module with the node's ``main()``.
    component : str
        ``module:function`` building the block's component from a
        :class:`~windftc_faults.scenario.Scenario` (used by the node and the
        in-process loop alike).
    inputs, outputs : tuple of contract keys
        Ports of the output stage.
    update_inputs : tuple of contract keys
        Inputs of the continuous update (plants only).
    """

    name: str
    package: str
    executable: str
    module: str
    component: str
    inputs: Tuple[str, ...] = ()
    outputs: Tuple[str, ...] = ()
    update_inputs: Tuple[str, ...] = ()

    @property
    def reads(self) -> Tuple[str, ...]:
        return self.inputs + tuple(k for k in self.update_inputs if k not in self.inputs)


@dataclass(frozen=True)
class Diagram:
    """A set of blocks joined by topics (see the module docstring)."""

    name: str
    blocks: Tuple[Block, ...]
    #: The scenario a block of this diagram runs when its executable is started bare.
    default_scenario: str = "thesis_ch4"

    def __post_init__(self):
        seen: Dict[str, str] = {}
        for b in self.blocks:
            for k in (*b.reads, *b.outputs):
                if k not in TOPICS:
                    raise ValueError(f"block {b.name}: unknown contract key {k!r}")
            for k in b.outputs:
                if k in seen:
                    raise ValueError(f"topic {k!r} written by {seen[k]} and {b.name}")
                seen[k] = b.name
        for b in self.blocks:
            for k in b.reads:
                if k not in seen:
                    raise ValueError(f"block {b.name} reads {k!r}, which no block writes")
        self.order()  # raises on an algebraic loop

    # --------------------------------------------------------------- lookups
    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)

    @property
    def names(self) -> Tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def producer(self, key: str) -> Block:
        for b in self.blocks:
            if key in b.outputs:
                return b
        raise KeyError(key)

    def readers(self, key: str) -> Tuple[str, ...]:
        """Blocks that read topic ``key``."""
        return tuple(b.name for b in self.blocks if key in b.reads)

    @property
    def vector_topics(self) -> Tuple[str, ...]:
        """Every topic the blocks write, in evaluation order (plant outputs first)."""
        return tuple(k for b in self.order() for k in b.outputs)

    def recorded_topics(self) -> Tuple[str, ...]:
        """What a run records: ``/clock``, every block output, and the graph's side topics."""
        return ("clock", *self.vector_topics, *SIDE_TOPICS)

    def expected_readers(self, name: str, recorder: bool = True) -> List[int]:
        """Matched readers each output of block ``name`` has in the running graph."""
        return [len(self.readers(k)) + int(recorder) for k in self.block(name).outputs]

    # --------------------------------------------------------------- ordering
    def order(self) -> Tuple[Block, ...]:
        """Blocks in evaluation order for one sample (stable topological sort).

        Only output-stage inputs create dependencies (update inputs are read
        after every output of the sample exists).
        """
        done: List[Block] = []
        have = set()
        pending = list(self.blocks)
        while pending:
            for b in pending:
                if all(k in have for k in b.inputs):
                    done.append(b)
                    have.update(b.outputs)
                    pending.remove(b)
                    break
            else:
                raise ValueError("algebraic loop among " + ", ".join(b.name for b in pending))
        return tuple(done)

    def start_order(self) -> Tuple[Block, ...]:
        """Launcher start order: every reader before its writer, plants last."""
        return tuple(reversed(self.order()))

    def markdown(self) -> str:
        rows = ["| node | `ros2 run` | reads | writes | update reads |", "|---|---|---|---|---|"]
        for b in self.order():
            rd = ", ".join(f"`{TOPICS[k].name}`" for k in b.inputs) or "—"
            wr = ", ".join(f"`{TOPICS[k].name}`" for k in b.outputs) or "—"
            up = ", ".join(f"`{TOPICS[k].name}`" for k in b.update_inputs) or "—"
            rows.append(f"| `{b.name}` | `{b.package} {b.executable}` | {rd} | {wr} | {up} |")
        return "\n".join(rows)


#: The chapter-4 graph: plant -> injector -> observer -> pitch/torque -> plant.
CH4 = Diagram("ch4", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.factory:plant_component",
          inputs=(), outputs=("sensors_raw", "truth"),
          update_inputs=("cmd_pitch", "cmd_torque", "plant_params")),
    Block("fault_injector", "windftc_faults", "fault_injector", "windftc_faults.injector_node",
          "windftc_faults.injector:injector_component",
          inputs=("sensors_raw",), outputs=("sensors", "plant_params", "fault_state")),
    Block("sensor_observer", "windftc_control", "sensor_observer", "windftc_control.observer_node",
          "windftc_control.factory:observer_component",
          inputs=("sensors",), outputs=("estimates", "fdi_flags")),
    Block("pitch_controller", "windftc_control", "pitch_controller", "windftc_control.pitch_node",
          "windftc_control.factory:pitch_component",
          inputs=("estimates",), outputs=("cmd_pitch",)),
    Block("torque_controller", "windftc_control", "torque_controller", "windftc_control.torque_node",
          "windftc_control.factory:torque_component",
          inputs=("estimates",), outputs=("cmd_torque",)),
    Block("fault_diagnoser", "windftc_control", "fault_diagnoser", "windftc_control.diagnoser_node",
          "windftc_control.diagnoser:diagnoser_component",
          inputs=("sensors", "estimates", "cmd_pitch", "cmd_torque"),
          outputs=("fdi_actuator", "fdi_ident", "cmd_pitch_ftc", "cmd_torque_ftc")),
))

#: Diagrams by name (a scenario's ``diagram:`` key selects one).  Each further
#: diagram is declared below its own marker comment and registered with one line.
DIAGRAMS: Dict[str, Diagram] = {"ch4": CH4}


#: Diagrams declared in a package that depends on this one (so they cannot be
#: imported here): name -> module that registers it in :data:`DIAGRAMS` on import.
PROVIDERS: Dict[str, str] = {"ch4_ftc": "windftc_control.ftc"}


def diagram(name: str = "ch4") -> Diagram:
    if name not in DIAGRAMS and name in PROVIDERS:
        import importlib

        mod = importlib.import_module(PROVIDERS[name])
        getattr(mod, "register", lambda: None)()
    try:
        return DIAGRAMS[name]
    except KeyError:
        raise KeyError(f"unknown diagram {name!r} (known: {', '.join([*DIAGRAMS, *PROVIDERS])})") from None


def build_component(block: Block, scenario, **params):
    """Build a block's component from a scenario (same call in nodes and in-process).

    ``params``: the block's parameters by schema name (file units) and its
    selections, over the scenario's ``blocks: {<block>: {...}}`` values, over
    what the scenario's files give.
    """
    import importlib

    mod, _, fn = block.component.partition(":")
    given = {**dict((getattr(scenario, "blocks", None) or {}).get(block.name, {})), **params}
    return getattr(importlib.import_module(mod), fn)(scenario, **given)


def check_block_params(scenario, file="--set") -> None:
    """Every ``blocks:`` value of ``scenario`` must be taken by its block (else ConfigError).

    Builds each listed block once: an unknown name, an out-of-range value or a
    value the factory cannot take names the block and key.
    """
    from .component import block_values
    from .config import ConfigError

    dia = diagram(getattr(scenario, "diagram", None) or "ch4")
    for name, values in (getattr(scenario, "blocks", None) or {}).items():
        if name not in dia.names:
            raise ConfigError(file, f"blocks.{name}", f"diagram {dia.name} has no block {name!r} "
                              f"(its blocks: {', '.join(dia.names)})")
        try:
            comp = build_component(dia.block(name), scenario)
        except (ConfigError, TypeError, ValueError, KeyError) as exc:
            raise ConfigError(file, f"{name}.{', '.join(values)}", str(exc)) from None
        have = block_values(comp)
        for k, v in values.items():
            if k not in have:
                raise ConfigError(file, f"{name}.{k}", f"not a parameter of block {name} "
                                  f"(its parameters: {', '.join(sorted(have))})")
            if have[k] != v and not (isinstance(v, (int, float)) and not isinstance(v, bool)
                                     and abs(float(have[k]) - float(v)) <= 1e-12 * max(1.0, abs(float(v)))):
                raise ConfigError(file, f"{name}.{k}", f"value {v!r} not taken (the block runs with "
                                  f"{have[k]!r})")


__all__: Sequence[str] = ("Block", "Diagram", "CH4", "DIAGRAMS", "diagram", "build_component")


# ---- chapter 5 (issue 8) ----
#: The chapter-5 graph: CART plant -> wind estimator -> region-II torque law ->
#: F2 torque loss -> plant (docs/ch5.md).
CH5 = Diagram("ch5", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.cart_plant:cart_plant_component",
          inputs=(), outputs=("cart_sensors", "cart_truth"),
          update_inputs=("cmd_torque_applied",)),
    Block("wind_estimator", "windftc_control", "wind_estimator", "windftc_control.wind_estimator_node",
          "windftc_control.region2:wind_estimator_component",
          inputs=("cart_sensors",), outputs=("wind_estimate",)),
    Block("torque_controller", "windftc_control", "region2_torque_controller",
          "windftc_control.region2_node", "windftc_control.region2:region2_component",
          inputs=("cart_sensors", "wind_estimate"), outputs=("cmd_torque", "torque_law")),
    Block("torque_loss", "windftc_faults", "torque_loss", "windftc_faults.torque_loss_node",
          "windftc_faults.torque_loss_block:torque_loss_component",
          inputs=("cmd_torque",), outputs=("cmd_torque_applied", "fault_state")),
), default_scenario="thesis_ch5")
DIAGRAMS["ch5"] = CH5

# ---- chapter 6 (issue 9) ----
#: The chapter-6 graph (docs/ch6.md): DFIG -> aero/MPPT, F3 -> current observer ->
#: speed (100 Hz, held) -> current controller (5 kHz) -> DFIG.  The whole diagram
#: runs at the current-loop rate (dt = 2e-4 s); the speed controller updates on
#: every 50th sample and holds its output in between, inside its kernel.
CH6 = Diagram("ch6", (
    Block("plant", "windftc_plant", "plant_node", "windftc_plant.plant_node",
          "windftc_plant.dfig_plant:plant_component",
          inputs=(), outputs=("dfig_raw",),
          update_inputs=("dfig_rotor_voltage", "dfig_load")),
    Block("dfig_aero", "windftc_plant", "dfig_aero", "windftc_plant.dfig_aero_node",
          "windftc_plant.dfig_plant:aero_component",
          inputs=("dfig_raw",), outputs=("dfig_load", "dfig_speed_ref")),
    Block("dfig_fault_injector", "windftc_plant", "dfig_fault_injector",
          "windftc_plant.current_fault_node", "windftc_plant.dfig_plant:current_fault_component",
          inputs=("dfig_raw",), outputs=("dfig_sensors", "dfig_fault_state")),
    Block("dfig_current_observer", "windftc_control", "dfig_current_observer",
          "windftc_control.current_observer_node", "windftc_control.dfig_blocks:observer_component",
          inputs=("dfig_sensors",), outputs=("dfig_current_est",)),
    Block("dfig_speed_controller", "windftc_control", "dfig_speed_controller",
          "windftc_control.speed_controller_node", "windftc_control.dfig_blocks:speed_component",
          inputs=("dfig_speed_ref", "dfig_sensors"), outputs=("dfig_current_ref",)),
    Block("dfig_current_controller", "windftc_control", "dfig_current_controller",
          "windftc_control.current_controller_node", "windftc_control.dfig_blocks:current_component",
          inputs=("dfig_current_ref", "dfig_current_est", "dfig_sensors"),
          outputs=("dfig_rotor_voltage",)),
), default_scenario="thesis_ch6_ase")
DIAGRAMS["ch6"] = CH6
