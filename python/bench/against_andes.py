"""pgdsl against ANDES 2.0 on the same machine, in one process, minutes apart at most
(docs/performance.md, "Against ANDES, side by side").

    /work/venv-andes/bin/pip install ./python      # the pgdsl wheel beside ANDES
    /work/venv-andes/bin/python python/bench/against_andes.py [--repeat N]

The event is the reference traces' (data/reference/andes/): a bolted fault (x = 1e-4 p.u.) at
one bus from t = 1 s, removed after five cycles, 10 s in all, on NPCC and IEEE 39 with their
full .dyr models and controls, read as ANDES reads them. ANDES: `TDS.init()` + `TDS.run()`
(load, setup and power flow excluded) at its default step 1/30 s and at 1/600 s, Newton
tolerance 1e-4 (its default). pgdsl: the run itself (`wall_time_s`; reading, power flow and
initialization excluded) at the shipped network scenarios' settings (rtol 1e-8, 10 ms cap).
Best of N for each.
"""

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "data" / "reference" / "andes"))

import make_reference as ref  # noqa: E402  (ANDES's loading, as the reference traces used it)

import pgdsl  # noqa: E402

SYSTEMS = {
    "npcc_full": ("../networks/psse/npcc/npcc.raw", "../networks/psse/npcc/npcc_full.dyr", 52),
    "ieee39_full": ("../networks/matpower/case39.m", "../networks/psse/ieee39/ieee39_full.dyr", 22),
}


def pgdsl_scenario(name: str) -> "pgdsl.Scenario":
    network, dynamics, bus = SYSTEMS[name]
    text = (
        f'name = "{name}_busfault"\ncontrol_loop = "excitation"\nhorizon = 10.0\n'
        f'[network]\nfile = "{network}"\ndynamics = "{dynamics}"\nmachines = "detailed"\nreading = "andes"\n'
        f'[fault]\nbus = "{bus}"\nt_on = 1.0\nt_open = {1.0 + 5 / 60!r}\nclear_by = "remove_fault"\nx = 1e-4\n'
        '[controller]\nrun = ["standard"]\n'
        "[solver]\nmax_step = 0.01\n"
    )
    return pgdsl.Scenario.from_toml(text, ROOT / "data" / "scenarios" / f"{name}_busfault.toml")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    os.chdir(ROOT)
    for name in SYSTEMS:
        sc = pgdsl_scenario(name)
        ours = min(float(sc.simulate().runs.wall_time_s[0]) for _ in range(max(a.repeat, 5)))
        print(f"{name}: pgdsl, rtol 1e-8, steps <= 10 ms     {ours * 1e3:9.1f} ms", flush=True)
        for hinv in (30, 600):
            best = float("inf")
            for _ in range(a.repeat):
                ss, _ = ref.load_system(name, "busfault")
                ok, t_init, t_run = ref.run_tds(ss, ref.TF["busfault"], 1 / hinv, tol=1e-4)
                assert ok, f"ANDES failed on {name}"
                best = min(best, t_init + t_run)
                del ss
            print(f"{name}: ANDES, h = 1/{hinv} s, tol 1e-4       {best * 1e3:9.1f} ms   ({best / ours:.0f}x pgdsl's time)", flush=True)


if __name__ == "__main__":
    main()
