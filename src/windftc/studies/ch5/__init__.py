"""The chapter-5 study: the 600 kW CART turbine in region II with the F2 torque loss (diagram ``ch5``).

Metrics, report and comparison in :mod:`.metrics`, figures in :mod:`.plots`,
DWPFA tuning in :mod:`.tune`.
"""
from __future__ import annotations

from windftc_control.region2 import ALGORITHMS

from windftc.study import Option, Study, Tunable
from windftc.summary import fmt

from .bench import ch5_bench
from .metrics import COMPARE_KEYS, REPORT_TOPICS_CH5, compute_metrics_ch5, params_snapshot
from .report import compare_ch5, report_ch5
from .tune import DIVERGED, KEYS, RECORD, WINDS, run_objective

#: The region-II torque laws (C4), J summed over the measured and the estimated wind (:mod:`.tune`).
TORQUE = Tunable("torque_controller", "algorithm", tuple(KEYS), dict(KEYS), "controllers.torque",
                 record=RECORD, variants=WINDS, penalty=DIVERGED)

def headline(m) -> str:
    """The line ``windftc report`` prints."""
    return (f"eta_aero = {fmt(m.get('eta_aero'), '.2f')} %   eta_elec = {fmt(m.get('eta_elec'), '.2f')} %   "
            f"max |e| after F2 = {fmt(m.get('e_max_after'))} rad/s")


STUDY = Study(
    name="ch5", diagrams=("ch5",), report_topics=REPORT_TOPICS_CH5,
    metrics=compute_metrics_ch5, report=report_ch5, compare=compare_ch5,
    params_snapshot=params_snapshot, compare_keys=COMPARE_KEYS, headline=headline, bench=ch5_bench,
    tunables={"torque": TORQUE}, objective=run_objective,
    options=(Option("--torque", f"{TORQUE.scenario_key}.{TORQUE.selection}", "region-II torque law "
                    f"of a chapter-5 scenario ({TORQUE.scenario_key}.{TORQUE.selection})",
                    ALGORITHMS),),
)
