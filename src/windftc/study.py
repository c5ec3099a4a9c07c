"""Studies: what is specific to one diagram (chapter), looked up by the generic commands.

A :class:`Study` declares, for the diagrams it serves, the topics a report
decodes, the metrics, the report and comparison writers, the parameter
snapshot of a run, the tunable blocks and the objective, and its bench rows.
Studies are registered by entry point (group ``windftc.studies``, one per
chapter module in :mod:`windftc.studies`), so ``windftc report / tune /
campaign / bench`` and :func:`windftc.open_run` never branch on a chapter:
they call :func:`study_for` and use what it returns.  A new chapter is a new
study module and one entry-point line.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

#: The entry-point group studies register under.
GROUP = "windftc.studies"


@dataclass(frozen=True)
class Tunable:
    """A block whose law a study can tune.

    Parameters
    ----------
    block : str
        Block name in the diagram.
    selection : str
        Name of the block's selection that picks the law (``algorithm``, ``kind``).
    laws : tuple of str
        The laws that can be tuned.
    params : mapping law -> tuple of names
        The parameters searched for each law (their ``Param.tune`` bounds).
    scenario_key : str
        Where a law's gains go in the scenario (``controllers.pitch``, ...).
    """

    block: str
    selection: str
    laws: Tuple[str, ...]
    params: Mapping[str, Tuple[str, ...]]
    scenario_key: str
    #: ``objective(run) -> J`` or ``(J, details)`` for this block (None: the study's)
    objective: Optional[Callable[[Any], Any]] = None
    #: topics the objective reads (empty: every vector topic of the diagram)
    record: Tuple[str, ...] = ()
    #: named factory-argument sets of the block; J is summed over one run of each
    #: (e.g. chapter 5's measured and estimated wind); empty: one run
    variants: Tuple[Tuple[str, Mapping[str, Any]], ...] = ()
    #: J of a candidate whose run cannot be built or is not finite
    penalty: float = 1e12
    #: named narrowings of the ``Param.tune`` bounds (``--ranges``); the first is the default
    ranges: Mapping[str, Mapping[str, Tuple[float, float]]] = field(default_factory=dict)
    #: ``write(result, path) -> [paths]``: the block's own parameter-file format
    #: (None: the result record as YAML, which scenarios can name as a gain file)
    write: Optional[Callable[..., Any]] = None


@dataclass(frozen=True)
class Option:
    """A command-line shorthand a study offers ``windftc sim/run``: one ``--set`` item.

    Parameters
    ----------
    flag : str
        The option (``--pitch``).
    sets : str
        The override it stands for: a key that takes the option's value
        (``controllers.pitch.algorithm``); with no ``choices`` the option is a switch
        and ``sets`` is the whole item (``controllers.observer.enabled=false``).
    help : str
        Shown by ``--help``.
    choices : tuple of str
        The values the option takes (empty: a switch).
    """

    flag: str
    sets: str
    help: str
    choices: Tuple[str, ...] = ()

    @property
    def dest(self) -> str:
        return "opt_" + self.flag.lstrip("-").replace("-", "_")

    def item(self, value: Any) -> Optional[str]:
        """The ``--set`` item for the parsed ``value`` (None: the option was not given)."""
        if not value:
            return None
        return self.sets if not self.choices else f"{self.sets}={value}"


@dataclass(frozen=True)
class Study:
    """What one chapter adds to the generic commands (see the module docstring)."""

    name: str
    diagrams: Tuple[str, ...]
    report_topics: Tuple[str, ...]
    metrics: Callable[[Any], Dict[str, Any]]
    report: Callable[..., Dict[str, Any]]
    compare: Callable[..., Dict[str, Any]]
    params_snapshot: Callable[[Any, Mapping[str, Mapping[str, Any]]], Dict[str, Any]]
    compare_keys: Tuple[str, ...] = ()
    #: tunable blocks by name (``windftc tune --block``); the first is the default
    tunables: Mapping[str, Tunable] = field(default_factory=dict)
    #: ``objective(run) -> J`` or ``(J, details)`` minimised by ``windftc tune`` (lower is
    #: better); ``run`` is a :class:`windftc.bag.Run` of one finished in-process run with the
    #: tunable's recorded topics, the scenario and the parameter snapshot; its ``meta`` names
    #: the tuned ``block``, ``law`` and ``variant``.  A tunable's own ``objective`` wins.
    objective: Optional[Callable[[Any], Any]] = None
    #: ``headline(metrics) -> str``: the one line ``windftc report`` prints
    headline: Callable[[Mapping[str, Any]], str] = lambda m: ""
    #: ``bench(out_dir, graph_seconds) -> dict`` rows printed by ``windftc bench``
    bench: Optional[Callable[..., Dict[str, Any]]] = None
    #: command-line shorthands of ``windftc sim/run`` (each one ``--set`` item)
    options: Tuple[Option, ...] = ()
    #: ``label(run) -> str``: a run's label in ``windftc report --compare`` (None: its id)
    label: Optional[Callable[[Any], str]] = None


def study_options() -> Dict[str, Option]:
    """Every registered study's command-line shorthands by flag (first study wins a clash)."""
    out: Dict[str, Option] = {}
    for st in studies().values():
        for o in st.options:
            out.setdefault(o.flag, o)
    return out


def studies() -> Dict[str, Study]:
    """Every registered study by name (the ``windftc.studies`` entry points)."""
    from windftc_interfaces.registry import registered

    return registered(GROUP, Study)


def study_for(diagram: Optional[str]) -> Study:
    """The study serving ``diagram`` (``None``: ``ch4``)."""
    name = diagram or "ch4"
    for st in studies().values():
        if name in st.diagrams:
            return st
    raise KeyError(f"no study serves diagram {name!r} (registered: "
                   f"{', '.join(d for s in studies().values() for d in s.diagrams) or 'none'}); "
                   f"is the windftc package installed (pip install -e .)?")


def tunable_of(study: Study, block: Optional[str]) -> Tuple[str, Tunable]:
    """``(name, tunable)`` of ``block`` (tunable name or block name; None: the study's first)."""
    if not study.tunables:
        raise KeyError(f"study {study.name} declares no tunable block")
    if block is None:
        name = next(iter(study.tunables))
        return name, study.tunables[name]
    for name, t in study.tunables.items():
        if block in (name, t.block):
            return name, t
    raise KeyError(f"study {study.name} has no tunable block {block!r} "
                   f"(have {', '.join(study.tunables)})")


def scenario_section(t: Tunable) -> str:
    head, _, sec = t.scenario_key.partition(".")
    if head != "controllers" or not sec:
        raise ValueError(f"tunable {t.block}: scenario_key must be controllers.<section>")
    return sec


def study_of_run(run) -> Study:
    """The study of a recorded run (from its ``scenario.yaml``)."""
    return study_for((getattr(run, "scenario", None) or {}).get("diagram"))


def study_of_scenario(sc) -> Study:
    return study_for(getattr(sc, "diagram", None))


def params_snapshot(sc, node_params: Optional[Mapping[str, Mapping[str, Any]]] = None) -> Dict[str, Any]:
    """``params.yaml`` of a run: the study's snapshot with the nodes' start-up values applied."""
    return study_of_scenario(sc).params_snapshot(sc, block_overrides(sc, node_params))


def block_overrides(sc, node_params: Optional[Mapping[str, Mapping[str, Any]]]) -> Dict[str, dict]:
    """ROS parameters given per node (``--node-param``) -> component factory arguments.

    A node passes its start-up values that are block parameters (schema entries
    and selections) to the block's factory under the same names; the launcher
    builds each component the same way, so ``params.yaml`` records what ran.
    Node-level parameters (``lockstep``, ``diagnostics_period``, ...) reach no factory.
    """
    from windftc_interfaces.component import block_values
    from windftc_interfaces.diagram import build_component, diagram

    out: Dict[str, dict] = {}
    dia = diagram(getattr(sc, "diagram", None) or "ch4")
    for node, values in (node_params or {}).items():
        if node not in dia.names or dia.block(node).update_inputs:
            continue  # the plant's ROS parameters steer the run, not the model
        known = block_values(build_component(dia.block(node), sc))
        out[node] = {k: v for k, v in values.items() if k in known}
    return out


def effective_params(sc, overrides: Optional[Mapping[str, Mapping[str, Any]]] = None,
                     skip: Sequence[str] = ()) -> Dict[str, Any]:
    """Effective parameters of every block (file units), built as the nodes build them."""
    from windftc_interfaces.diagram import build_component, diagram

    over = overrides or {}
    return {b.name: plain(build_component(b, sc, **dict(over.get(b.name, {}))).effective_params())
            for b in diagram(getattr(sc, "diagram", None) or "ch4").blocks if b.name not in skip}


def plain(x):
    """YAML/JSON-safe copy of nested parameters (NumPy scalars to Python numbers)."""
    if isinstance(x, Mapping):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, (int, float, str, bool)) or x is None:
        return x
    try:
        return x.item()  # NumPy scalar
    except AttributeError:
        return str(x)


__all__ = ["Study", "Tunable", "Option", "study_options", "studies", "study_for", "tunable_of", "scenario_section", "study_of_run", "study_of_scenario",
           "params_snapshot", "block_overrides", "effective_params", "plain", "GROUP"]
