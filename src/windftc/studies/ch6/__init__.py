"""The chapter-6 study: the 1.5 MW DFIG rotor-side converter with F3 current-sensor faults (diagram ``ch6``).

Metrics, report and comparison in :mod:`.metrics`, figures in :mod:`.plots`,
DWPFA tuning in :mod:`.tune`.
"""
from __future__ import annotations

from windftc.study import Study, Tunable
from windftc.summary import fmt

from .bench import ch6_bench
from .metrics import COMPARE_KEYS, REPORT_TOPICS_CH6, compute_metrics_ch6, params_snapshot
from .report import compare_ch6, report_ch6
from .tune import CURRENT_BLOCK, DIVERGED, KEYS, RECORD, SPEED_BLOCK, run_objective, write_tuned

#: The rotor-current loop (FTSMC, FSMC baseline) and the FTSMC speed loop (C5), J of :mod:`.tune`.
TUNABLES = {
    "current": Tunable(CURRENT_BLOCK, "kind", ("ftsmc", "fsmc"),
                       {k: KEYS[("current", k)] for k in ("ftsmc", "fsmc")}, "controllers.current",
                       record=RECORD, penalty=DIVERGED, write=write_tuned),
    "speed": Tunable(SPEED_BLOCK, "", ("ftsmc",), {"ftsmc": KEYS[("speed", "ftsmc")]}, "controllers.speed",
                     record=RECORD, penalty=DIVERGED, write=write_tuned),
}

def headline(m) -> str:
    """The line ``windftc report`` prints."""
    return (f"Q_s RMS = {fmt(m.get('qs_rms'), '.4g')} var   speed error RMS = {fmt(m.get('speed_err_rms'), '.4g')} "
            f"rad/s   max detection delay = {fmt(m.get('detection_delay_ms_max'))} ms   false alarms = "
            f"{fmt(m.get('false_alarm_episodes'))}")


STUDY = Study(
    name="ch6", diagrams=("ch6",), report_topics=REPORT_TOPICS_CH6,
    metrics=compute_metrics_ch6, report=report_ch6, compare=compare_ch6,
    params_snapshot=params_snapshot, compare_keys=COMPARE_KEYS, headline=headline, bench=ch6_bench,
    tunables=TUNABLES, objective=run_objective,
)
