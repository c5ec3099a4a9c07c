"""Reproduce the chapter-6 numbers of docs/ch6.md: ``python -P tests/ch6/measure_ch6.py``."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from sim import run, scenario  # noqa: E402
from test_current_loop import settling_time, step_response  # noqa: E402
from test_observers import open_loop  # noqa: E402

from windftc_control.current_observer import AlgebraicEstimator, SlidingModeObserver  # noqa: E402
from windftc_faults.current_faults import SEC64, SEC65  # noqa: E402
from windftc_plant.dfig import DFIG, load_dfig  # noqa: E402


def rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def main():
    print("## current-loop 650 A i_qr step (2 % settling [ms], |e| last 10 ms [A])")
    for kind in ("ftsmc", "fsmc"):
        for model in (0, 1):
            for d in (0.0, 0.5):
                o = step_response(kind, model, d)
                print(f"{kind:5s} model={model} d={d}: ts={1e3 * settling_time(o):.1f} ms, "
                      f"ss={np.abs(o[-50:, 2]).max():.2f} A, idr_dev={np.abs(o[:, 1]).max():.1f} A")
    p = DFIG(load_dfig())
    print("## open-loop estimation error after 10 ms (max, rms) [A]")
    for d in (0.0, 0.5):
        for name, cls in (("ASE", AlgebraicEstimator), ("SMO", SlidingModeObserver)):
            e = open_loop(cls(p.params, threshold=1e9, rs_scale=0.0), d)[50:]
            print(f"{name} d={d}: max={np.abs(e).max():.2f} rms={rms(e):.3f}")
    print("## closed loop (reduced model, d = 0.5, F3 windows)")
    for base, wins, tag in (("thesis_ch6_ase", SEC64, "sec6.4"), ("thesis_ch6_smo", SEC65, "sec6.5")):
        for obs in ("ase", "smo"):
            for ctl in ("ftsmc", "fsmc"):
                L = run(scenario(base, observer=obs, controller=ctl))
                t = L.t
                m = t > 0.5
                nf = m & (L["dfig_fault_state.f_i_dr"] == 0) & (L["dfig_fault_state.f_i_qr"] == 0)
                delays = []
                for s, e, c, _k, _v in wins:
                    fl = L["dfig_current_est.fault_" + c[2:]]
                    on = t[(t >= s) & (fl > 0)]
                    delays.append(float(on[0] - s) if len(on) else float("inf"))
                q = L["dfig_raw.q_s"][m]
                dw = (L["dfig_raw.omega_r"] - L["dfig_speed_ref.omega_ref"])[m]
                e_dr = (L["dfig_current_est.i_dr_hat"] - L["dfig_raw.i_dr"])[m]
                e_qr = (L["dfig_current_est.i_qr_hat"] - L["dfig_raw.i_qr"])[m]
                r_max = max(L["dfig_current_est.r_dr"][nf].max(), L["dfig_current_est.r_qr"][nf].max())
                print(f"{tag} {obs} {ctl}: Qs_rms={rms(q) / 1e3:.3f} kvar, "
                      f"Qs_max={np.abs(q).max() / 1e3:.2f} kvar, "
                      f"speed_err_rms={rms(dw):.4f} rad/s, "
                      f"est_err_rms(dr,qr)=({rms(e_dr):.3f}, {rms(e_qr):.3f}) A, "
                      f"fault-free max R={r_max:.1f} A, "
                      f"isolation delays={[round(1e3 * x, 2) for x in delays]} ms (log every 2 ms)")


if __name__ == "__main__":
    main()
