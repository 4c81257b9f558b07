"""Side-by-side timings of the Python bindings (docs/python.md, "What it costs").

    python python/bench/side_by_side.py [--repeat N] [--skip-dask]

1. A simulation from Python against the same run in the CLI: `Scenario.simulate()` (the run
   and its DataFrames; the file read once beforehand) against `pgdsl simulate` (a process:
   reading, the run, its CSV), medians of N, interleaved; and the run's own `wall_time_s`
   as each reports it.
2. The IEEE 39 screening on a Dask LocalCluster of 1 and of 2 worker processes (one thread
   each), against the single-process screening on 1 and 2 threads.

Run from the repository root, after `cargo build --release` and `pip install ./python`.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pgdsl

ROOT = Path(__file__).resolve().parents[2]
PGDSL = os.environ.get("PGDSL_BIN", str(ROOT / "target" / "release" / "pgdsl"))


def simulation(scenario: str, controller: str, repeat: int) -> None:
    sc = pgdsl.Scenario.load(scenario).with_controllers([controller])
    py_total, py_run, cli_total, cli_run = [], [], [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeat):
            t = time.perf_counter()
            sim = sc.simulate()
            py_total.append(time.perf_counter() - t)
            py_run.append(float(sim.runs.wall_time_s.sum()))
            t = time.perf_counter()
            done = subprocess.run(
                [PGDSL, "simulate", scenario, "--controller", controller, "--out", out, "--json"],
                capture_output=True, text=True, check=True,
            )
            cli_total.append(time.perf_counter() - t)
            cli_run.append(sum(r["wall_time_s"] for r in json.loads(done.stdout)["runs"]))
    m = statistics.median
    print(f"{scenario} ({controller}), median of {repeat}:")
    print(f"  Python simulate(), run + DataFrames  {m(py_total) * 1e3:8.2f} ms   (the run itself {m(py_run) * 1e3:.2f} ms)")
    print(f"  pgdsl simulate, whole process        {m(cli_total) * 1e3:8.2f} ms   (the run itself {m(cli_run) * 1e3:.2f} ms)")
    print(f"  ratio Python / CLI: whole call {m(py_total) / m(cli_total):.3f}, the run {m(py_run) / m(cli_run):.3f}")


def dask_screening(scenario: str) -> None:
    import distributed

    import pgdsl.dask

    path = os.path.abspath(scenario)
    times = {}
    for threads in (1, 2):
        t = time.perf_counter()
        alone = pgdsl.Scenario.load(path).screen(threads=threads, progress=False)
        times[f"single process, {threads} thread(s)"] = time.perf_counter() - t
    for workers in (1, 2):
        with distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, distributed.Client(cluster) as client:
            client.run(lambda: None)  # the workers are up before the clock starts
            t = time.perf_counter()
            on_dask = pgdsl.dask.screen(path, client)
            times[f"Dask LocalCluster, {workers} worker(s)"] = time.perf_counter() - t
            assert on_dask.attrs["csv"] == alone.attrs["csv"], "the cluster's screening differs"
    print(f"{scenario} screening ({len(alone)} contingencies), equal byte for byte on every setup:")
    for k, v in times.items():
        print(f"  {k:<36} {v:7.2f} s")
    one, two = times["Dask LocalCluster, 1 worker(s)"], times["Dask LocalCluster, 2 worker(s)"]
    print(f"  Dask speed-up, 2 workers against 1: {one / two:.2f}x")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=21)
    p.add_argument("--skip-dask", action="store_true")
    a = p.parse_args()
    os.chdir(ROOT)
    simulation("data/cases/case2.toml", "derived", a.repeat)
    simulation("data/scenarios/ieee39_full.toml", "standard", a.repeat)
    if not a.skip_dask:
        dask_screening("data/scenarios/ieee39.toml")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
