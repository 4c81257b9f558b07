"""IEEE 39 from Python: design, simulate the bus-16 fault, plot the angles, screen every line.
Run from the repository root: python examples/python/ieee39.py [OUT_DIR]"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pgdsl

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)
net, dyr = "data/networks/matpower/case39.m", "data/networks/psse/ieee39/ieee39.dyr"
design = pgdsl.design(net, dyr, infinite=["39:1"])  # every machine but the infinite bus
print(design, design.gains[["gain_delta", "gain_omega", "gain_p_e"]].abs().max(), sep="\n")
scenario = pgdsl.Scenario.from_dict({
    "name": "ieee39_python", "title": "IEEE 39: a 3-cycle fault at bus 16 cleared by tripping 16-17",
    "control_loop": "excitation", "horizon": 10.0,
    "network": {"file": str(Path(net).resolve()), "dynamics": str(Path(dyr).resolve()), "infinite": [{"bus": 39, "id": "1"}]},
    "limits": {"e_f": [-3.0, 6.0]},
    "fault": {"line": "16-17", "lambda": 0.0, "t_on": 0.1, "t_open": 0.15},
    "controller": {"run": ["derived", "open_loop"], "design": str(design.write(out / "ieee39_design.toml").resolve()),
                   "evaluation": "sampled", "period": 0.001},
})
sim = scenario.simulate()
print(sim.runs[["controller", "verdict", "t_final_s"]])
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
for ax, controller in zip(axes, scenario.controllers):
    trace = sim.trace(controller)
    for name in scenario.machines:
        ax.plot(trace.index, trace[f"delta_deg_{name}"], label=name, lw=1)
    ax.set(title=f"{controller}: {sim.runs.set_index('controller').verdict[controller]}", xlabel="t (s)")
axes[0].set_ylabel("rotor angle δ (deg, against bus 39)")
axes[1].legend(ncol=3, fontsize=8)
fig.savefig(out / "ieee39_angles.png", dpi=120, bbox_inches="tight")
# Every line end, the open loop (a derived-law screening of IEEE 39 takes minutes: pgdsl.dask).
screen = scenario.with_controllers(["open_loop"]).screen()
print(screen.nsmallest(10, "open_loop_cct_s")[["line", "end", "bus", "open_loop_cct_s"]].to_string(index=False))
