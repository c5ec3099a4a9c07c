"""The one declared diagram of the windftc graph: blocks and the topics joining them.

This is the single description of the graph.  Every block is a component
(:class:`~windftc_interfaces.component.Component`) and, in the ROS 2 graph,
one node: its ports are contract topic keys, and a connection is a topic
that one block writes and others read.  Derived from it, never written
again elsewhere:

* the evaluation order of the fused in-process loop (:func:`windftc_interfaces.fused`),
* the launcher's start order and each publisher's expected reader count
  (:mod:`windftc.graph`), the recorder's topic list,
* the node list of ``launch/demo.launch.py``,
* the graph section of ``docs/interfaces.md``.

The plant is the only block with continuous state: its outputs at ``t_k``
depend on its state alone, and its ``update_inputs`` (the commands of
``t_k``) advance it to ``t_k+1``.  That breaks the loop, so the remaining
blocks are ordered by their direct-feedthrough dependencies.

**Rates.**  Every block declares its period (:attr:`Block.period`): a whole
number of the scenario's base sample time ``dt`` (the plant's, the fastest
rate), or the name of a quantity in seconds its component states (the
chapter-6 speed controller's ``dt`` parameter, eq. 6-35ff; the aero block's
wind step), so that a fact is said once, where the block uses it.
:meth:`Diagram.schedule` turns them into whole ratios ``n`` (checked: a
period that is not a multiple of ``dt``, a plant slower than ``dt`` or two
connected blocks whose periods do not divide one another are refused) and
everything that runs the diagram derives its timing from that
:class:`Schedule`:

* a block of ratio ``n`` steps on the samples ``k`` with ``k % n == 0``
  only, and its outputs are held (zero-order hold) in between: the fused
  loop leaves its port buffers untouched, the graph publishes one message
  per own period;
* a reader waits, at its sample ``k``, only for the inputs whose producer
  stepped at ``k`` (:meth:`Schedule.required`) and uses the held (last
  received) value of the others;
* a held topic carries ``n_steps // n + 1`` samples in a bag
  (:meth:`Schedule.samples`); where a per-sample array is needed it is
  rebuilt by zero-order hold (:meth:`windftc.bag.Signal.held`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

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
        :class:`~windftc_interfaces.scenario.Scenario` (used by the node and the
        in-process loop alike).
    inputs, outputs : tuple of contract keys
        Ports of the output stage.
    update_inputs : tuple of contract keys
        Inputs of the continuous update (plants only).
    period : int or str
        How often the block steps: a whole number of the scenario's base
        ``dt`` (default 1: every sample), or the name of a quantity in seconds
        of the block's component, an effective parameter (``"dt"`` of the
        speed controller) or an attribute (``"wind_dt"`` of the aero block),
        resolved by :meth:`Diagram.schedule`.
    """

    name: str
    package: str
    executable: str
    module: str
    component: str
    inputs: Tuple[str, ...] = ()
    outputs: Tuple[str, ...] = ()
    update_inputs: Tuple[str, ...] = ()
    period: Union[int, str] = 1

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
    #: Named placements: each a tuple of containers (block-name tuples) sharing one process;
    #: every block in no container runs in its own process.  ``default`` is what
    #: ``windftc run`` uses; ``separate`` (every block its own process) always exists.
    placements: Mapping[str, Tuple[Tuple[str, ...], ...]] = ()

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
        for b in self.blocks:
            if isinstance(b.period, bool) or not isinstance(b.period, (int, str)) or \
                    (isinstance(b.period, int) and b.period < 1) or b.period == "":
                raise ValueError(f"block {b.name}: period must be a whole number >= 1 of the base dt "
                                 f"or the name of a component quantity in seconds, not {b.period!r}")
            if b.update_inputs and b.period != 1:
                raise ValueError(f"block {b.name}: a plant steps on every sample (period 1), "
                                 f"not {b.period!r}")
        if all(isinstance(b.period, int) for b in self.blocks):
            self._check_ratios({b.name: b.period for b in self.blocks})
        object.__setattr__(self, "placements", dict(self.placements or {}))
        for pname, groups in self.placements.items():
            self.processes(pname)  # raises on an unknown block or a block placed twice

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
        rows = ["| node | `ros2 run` | period | reads | writes | update reads |",
                "|---|---|---|---|---|---|"]
        for b in self.order():
            rd = ", ".join(f"`{TOPICS[k].name}`" for k in b.inputs) or "—"
            wr = ", ".join(f"`{TOPICS[k].name}`" for k in b.outputs) or "—"
            up = ", ".join(f"`{TOPICS[k].name}`" for k in b.update_inputs) or "—"
            per = "dt" if b.period == 1 else (f"{b.period} dt" if isinstance(b.period, int)
                                              else f"its `{b.period}`")
            rows.append(f"| `{b.name}` | `{b.package} {b.executable}` | {per} | {rd} | {wr} | {up} |")
        return "\n".join(rows)

    # --------------------------------------------------------------- placement
    def placement_names(self) -> Tuple[str, ...]:
        return ("separate", *(n for n in self.placements if n != "separate"),
                *(("default",) if "default" not in self.placements else ()))

    def processes(self, placement: str = "default") -> Tuple[Tuple[str, ...], ...]:
        """The processes of a placement, in start order (every reader before its writer,
        the process with the plant last): each a tuple of block names in evaluation order.

        ``separate``: one block per process; ``default`` without a declared one is
        ``separate``.
        """
        if placement == "separate" or (placement == "default" and "default" not in self.placements):
            groups: Tuple[Tuple[str, ...], ...] = ()
        elif placement in self.placements:
            groups = tuple(tuple(g) for g in self.placements[placement])
        else:
            raise KeyError(f"diagram {self.name} has no placement {placement!r} "
                           f"(its placements: {', '.join(self.placement_names())})")
        seen: Dict[str, int] = {}
        for i, g in enumerate(groups):
            for name in g:
                if name not in self.names:
                    raise ValueError(f"diagram {self.name}: placement {placement!r} names no block "
                                     f"{name!r} (its blocks: {', '.join(self.names)})")
                if name in seen:
                    raise ValueError(f"diagram {self.name}: block {name!r} placed twice in "
                                     f"{placement!r}")
                seen[name] = i
        order = [b.name for b in self.start_order()]
        out: List[Tuple[str, ...]] = []
        done = set()
        for name in order:
            if name in done:
                continue
            if name in seen:
                g = groups[seen[name]]
                out.append(tuple(b.name for b in self.order() if b.name in g))
                done.update(g)
            else:
                out.append((name,))
                done.add(name)
        plants = [p for p in out if any(self.block(n).update_inputs for n in p)]
        return tuple([p for p in out if p not in plants] + plants)

    # --------------------------------------------------------------- rates
    def _check_ratios(self, ratios: Mapping[str, int]) -> None:
        """Connected blocks must have periods that divide one another (a periodic schedule)."""
        for b in self.blocks:
            for key in b.reads:
                p = self.producer(key)
                m, n = ratios[p.name], ratios[b.name]
                if max(m, n) % min(m, n):
                    raise ValueError(
                        f"diagram {self.name}: {b.name} (every {n} samples) reads {key!r} of "
                        f"{p.name} (every {m} samples): one period must be a whole multiple "
                        "of the other")

    def schedule(self, dt: float, components: Optional[Mapping[str, object]] = None,
                 scenario=None) -> "Schedule":
        """The diagram's rates for base sample time ``dt`` (s): see the module docstring.

        A block whose period names a component quantity is resolved on
        ``components[name]`` if given, else on the component built from
        ``scenario`` (only those blocks are built).  Raises ``ValueError``
        naming the block if a period is not a whole multiple of ``dt``.
        """
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"diagram {self.name}: base dt must be > 0, not {dt!r}")
        ratios: Dict[str, int] = {}
        for b in self.blocks:
            if isinstance(b.period, int):
                ratios[b.name] = b.period
                continue
            comp = (components or {}).get(b.name)
            if comp is None:
                if scenario is None:
                    raise ValueError(f"block {b.name}: its period {b.period!r} needs its component "
                                     "(give components or a scenario)")
                comp = build_component(b, scenario)
            seconds = component_quantity(comp, b.period)
            if seconds is None:
                raise ValueError(f"block {b.name}: its component states no {b.period!r} "
                                 "(the block's declared period)")
            n = int(round(float(seconds) / dt))
            if n < 1 or abs(n * dt - float(seconds)) > 1e-9 * max(1.0, float(seconds)):
                raise ValueError(f"block {b.name}: period {b.period} = {float(seconds):g} s is not a "
                                 f"whole multiple of the base dt = {dt:g} s")
            ratios[b.name] = n
        self._check_ratios(ratios)
        return Schedule(self, dt, ratios)


def component_quantity(component, name: str) -> Optional[float]:
    """A quantity ``name`` in seconds of ``component``: an effective parameter, else an attribute."""
    eff = component.effective_params() if hasattr(component, "effective_params") else {}
    if name in eff and not isinstance(eff[name], Mapping):
        return float(eff[name])
    value = getattr(component, name, None)
    return None if value is None or callable(value) else float(value)


@dataclass(frozen=True)
class Schedule:
    """The resolved rates of a diagram (:meth:`Diagram.schedule`): ``ratios[block]`` samples
    of the base ``dt`` per step of the block."""

    diagram: Diagram
    dt: float
    ratios: Mapping[str, int]

    def ratio(self, block: str) -> int:
        return int(self.ratios[block])

    def period(self, block: str) -> float:
        """The block's period in seconds."""
        return self.ratio(block) * self.dt

    def topic_ratio(self, key: str) -> int:
        """Samples per message of topic ``key`` (its producer's ratio)."""
        return self.ratio(self.diagram.producer(key).name)

    def steps_at(self, block: str, k: int) -> bool:
        """Does ``block`` step at sample ``k`` (``k % n == 0``)?"""
        return k % self.ratio(block) == 0

    def required(self, block: str, k: int, keys: Optional[Sequence[str]] = None) -> Tuple[str, ...]:
        """Inputs (default: every input the block reads) whose message of sample ``k`` the
        block waits for: those whose producer steps at ``k``; the others are held."""
        keys = self.diagram.block(block).reads if keys is None else keys
        return tuple(key for key in keys if k % self.topic_ratio(key) == 0)

    def samples(self, key: str, n_steps: int) -> int:
        """Messages topic ``key`` carries in a run of samples ``0..n_steps``."""
        return int(n_steps) // self.topic_ratio(key) + 1

    @property
    def multirate(self) -> bool:
        return any(n != 1 for n in self.ratios.values())

    def held_topics(self) -> Tuple[str, ...]:
        """Topics published slower than every sample (one message per own period)."""
        return tuple(k for k in self.diagram.vector_topics if self.topic_ratio(k) > 1)


#: Group of the entry points that declare diagrams (``name = module:DIAGRAM``): each
#: diagram is declared by the package whose blocks it wires (``windftc_control.diagrams``),
#: never named here.
GROUP = "windftc.diagrams"
def diagrams() -> Dict[str, Diagram]:
    """Every registered diagram by name (the ``windftc.diagrams`` entry points)."""
    from .registry import registered

    return registered(GROUP, Diagram)


def diagram(name: str = "ch4") -> Diagram:
    """The registered diagram ``name`` (a scenario's ``diagram:`` key)."""
    try:
        return diagrams()[name]
    except KeyError:
        raise KeyError(f"unknown diagram {name!r} (registered: {', '.join(diagrams()) or 'none'}; "
                       "is windftc_control installed?)") from None


def __getattr__(name: str):
    # ``DIAGRAMS`` and ``CH4``/``CH5``/``CH6`` resolve through the registry (PEP 562)
    if name == "DIAGRAMS":
        return diagrams()
    if name in ("CH4", "CH5", "CH6"):
        return diagram(name.lower())
    raise AttributeError(name)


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


__all__: Sequence[str] = ("Block", "Diagram", "Schedule", "component_quantity", "diagrams", "diagram", "build_component",
                          "check_block_params", "GROUP")
