"""The Python API: every call, its DataFrames' shapes and columns, its errors, and equality
with the CLI (same verdicts and CCTs, traces equal to the CSV's to the last digit)."""

import io
import json
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pgdsl

CASE39 = "data/networks/matpower/case39.m"
IEEE39_DYR = "data/networks/psse/ieee39/ieee39.dyr"
IEEE39_FULL_DYR = "data/networks/psse/ieee39/ieee39_full.dyr"


def read_cli_csv(path: Path) -> pd.DataFrame:
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(path, keep_default_na=False, na_values=["NaN"], **exact).set_index("t")


# --------------------------------------------------------------------------- networks


def test_a_network_s_power_flow_and_machines():
    net = pgdsl.read_network(CASE39, IEEE39_FULL_DYR)
    assert list(net.power_flow.columns) == ["bus", "kind", "vm", "va_deg", "p_pu", "q_pu"]
    assert len(net.power_flow) == 39
    assert list(net.machines.columns[:7]) == ["name", "bus", "id", "machine", "exciter", "stabilizer", "governor"]
    assert len(net.machines) == 10
    assert set(net.machines.machine) == {"GENROU"}
    assert set(net.machines.exciter) == {"IEEEX1"}
    assert set(net.machines.governor) == {"TGOV1"}
    assert net.max_mismatch_pu < 1e-8


def test_the_power_flow_is_the_cli_s(cli):
    ours = pgdsl.read_network(CASE39)
    theirs = json.loads(cli("powerflow", CASE39, "--json"))
    assert ours.machines.empty
    assert list(ours.power_flow.bus) == [b["id"] for b in theirs["buses"]]
    assert list(ours.power_flow.vm) == [b["vm"] for b in theirs["buses"]]
    assert list(ours.power_flow.va_deg) == [b["va_deg"] for b in theirs["buses"]]


# --------------------------------------------------------------------------- design


def test_a_design_s_bounds_gains_and_mu(tmp_path, cli):
    d = pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"])
    assert len(d.bounds) == 9 and "39_1" not in set(d.bounds.machine)
    assert list(d.bounds.columns) == ["machine", "e_q_prime0", "p_max", "q_max", "gamma1", "gamma2", "g_sin"]
    assert list(d.gains.index) == list(d.bounds.machine)
    assert {"phi_prime", "gain_delta", "gain_omega", "gain_p_e"} <= set(d.gains.columns)
    assert list(d.mu.columns[:2]) == ["paper", "l2"] and len(d.mu) == 1
    theirs = json.loads(cli("design", "--network", CASE39, "--dynamics", IEEE39_DYR, "--infinite", "39:1", "--json"))
    assert d.mu.l2[0] == theirs["design"]["mu"]["l2"]
    assert [s["phi_prime"] for s in theirs["design"]["subsystems"]] == list(d.gains.phi_prime)
    # The design file is the CLI's but for the line that says which command wrote it.
    written = d.write(tmp_path / "ours.toml")
    cli("design", "--network", CASE39, "--dynamics", IEEE39_DYR, "--infinite", "39:1", "--write", str(tmp_path / "cli.toml"))
    body = lambda p: [l for l in Path(p).read_text().splitlines() if not l.startswith("# Written by")]
    assert body(written) == body(tmp_path / "cli.toml")
    assert d.to_toml() == written.read_text()


def test_the_practical_method_is_the_cli_s(tmp_path, cli):
    d = pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"], method="practical")
    cli("design", "--network", CASE39, "--dynamics", IEEE39_DYR, "--infinite", "39:1", "--method", "practical",
        "--write", str(tmp_path / "cli.toml"))
    body = lambda text: [l for l in text.splitlines() if not l.startswith("# Written by")]
    assert body(d.to_toml()) == body((tmp_path / "cli.toml").read_text())
    assert 'method = "practical"' in d.to_toml()
    gains = d.gains[["gain_delta", "gain_omega", "gain_p_e"]].abs().to_numpy().max()
    assert gains < 1e3
    with pytest.raises(pgdsl.InputError, match="mu sets the L2 level"):
        pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"], mu=0.1)


# --------------------------------------------------------------------------- scenarios


def test_simulate_gives_the_cli_s_traces_to_the_last_digit(tmp_path, cli):
    path = "data/scenarios/ieee39_full.toml"
    sim = pgdsl.Scenario.load(path).simulate()
    report = json.loads(cli("simulate", path, "--out", str(tmp_path), "--json"))
    assert list(sim.runs.controller) == ["standard", "open_loop"]
    for run in report["runs"]:
        ours = sim.traces[(run["reading"], run["controller"])]
        theirs = read_cli_csv(Path(run["csv"]))
        assert list(ours.columns) == list(theirs.columns)
        assert np.array_equal(ours.index.to_numpy(), theirs.index.to_numpy())
        for c in ours.columns:
            if c.startswith("limits_"):
                assert list(ours[c]) == list(theirs[c]), c
            else:
                assert np.array_equal(ours[c].to_numpy(), theirs[c].to_numpy(), equal_nan=True), c
        row = sim.runs[(sim.runs.reading == run["reading"]) & (sim.runs.controller == run["controller"])].iloc[0]
        assert bool(row.stable) == run["stable"] and bool(row.settled) == run["settled"]
        assert row.t_final_s == run["t_final_s"]
    assert sim.runs.verdict.tolist() == ["held, unsettled", "lost 33_1 7.446s"]
    assert len(sim.metrics) == 2 * 10
    assert {"machine", "delta0_deg", "max_abs_delta_dev_deg", "max_abs_omega"} <= set(sim.metrics.columns)


def test_a_paper_case_s_runs_and_certificate():
    sim = pgdsl.Scenario.load("data/cases/case2.toml").simulate(["derived", "open_loop"], certificate=True)
    assert list(sim.runs.reading) == ["single", "single", "double", "double"]
    assert list(sim.trace("derived", "double").columns[:3]) == ["delta_deg_1", "omega_1", "e_q_prime_1"]
    assert set(sim.certificate) == {("single", "derived"), ("double", "derived")}
    assert isinstance(sim.certificate[("single", "derived")], dict)


def test_a_scenario_from_a_dict_is_the_file_s():
    d = {
        "name": "ieee39",
        "title": "IEEE 39 from a dict",
        "control_loop": "excitation",
        "horizon": 10.0,
        "network": {"file": "../networks/matpower/case39.m", "dynamics": "../networks/psse/ieee39/ieee39.dyr", "frequency": 60.0},
        "fault": {"line": "16-17", "lambda": 0.0, "t_on": 0.1, "t_open": 0.2},
        "controller": {"run": ["open_loop"]},
    }
    ours = pgdsl.Scenario.from_dict(d, base_dir="data/scenarios").simulate()
    file = pgdsl.Scenario.load("data/scenarios/ieee39.toml").simulate()
    a, b = ours.trace("open_loop"), file.trace("open_loop")
    assert a.equals(b)
    assert ours.runs.verdict.tolist() == file.runs.verdict.tolist()


def test_cct_gives_the_cli_s(cli):
    path = "data/cases/case3.toml"
    ours = pgdsl.Scenario.load(path).cct(["derived", "open_loop"], progress=False)
    theirs = json.loads(cli("cct", path, "--controller", "derived", "--controller", "open_loop", "--json"))["rows"]
    assert list(ours.columns[:4]) == ["reading", "controller", "status", "cct"]
    assert len(ours) == len(theirs) == 4
    for (_, o), t in zip(ours.iterrows(), theirs):
        assert (o.reading, o.controller, o.status, o.cct) == (t["reading"], t["controller"], t["status"], t["cct"])


def test_modes_give_the_cli_s(cli):
    path = "data/scenarios/ieee39_practical_detailed.toml"
    df = pgdsl.Scenario.load(path).modes(["derived", "standard"], count=3)
    args = ("--controller", "derived", "--controller", "standard", "--count", "3", "--json")
    theirs = json.loads(cli("modes", path, *args))
    columns = ["controller", "real", "imag", "frequency_hz", "damping_ratio", "unstable", "participation"]
    assert list(df.columns) == columns
    rows = [m for a in theirs["analyses"] for m in a["modes"]]
    assert len(df) == len(rows)
    assert df["real"].tolist() == [m["real"] for m in rows]
    # The practical law is unstable on GENROU, the standard controls are not.
    assert df[df.controller == "derived"].unstable.any()
    assert not df[df.controller == "standard"].unstable.any()
    first = df.iloc[0]
    assert {p["state"] for p in first.participation[:2]} == {"machine.e_q_prime", "machine.psi_kd"}
    assert [a["controller"] for a in df.attrs["analyses"]] == ["derived", "standard"]


def test_screen_gives_the_cli_s_csv_byte_for_byte(tmp_path, cli):
    path = "data/scenarios/ieee39.toml"
    lines = "16-17,2-3,15-16"
    df = pgdsl.Scenario.load(path).screen(lines=lines, progress=False)
    cli("screen", path, "--lines", lines, "--out", str(tmp_path))
    assert df.attrs["csv"] == (tmp_path / "screen.csv").read_text()
    assert list(df.columns[:5]) == ["index", "line", "end", "bus", "outcome"]
    assert len(df) == 6 and "open_loop_cct_s" in df.columns
    assert {"open_loop_settled", "open_loop_settling_s"} <= set(df.columns)
    # Shards merge into the same screening, as `pgdsl merge` makes it.
    sc = pgdsl.Scenario.load(path)
    shards = [sc.screen(lines=lines, shard=(k, 3), progress=False) for k in (3, 1, 2)]
    assert sum(len(s) for s in shards) == 6
    merged = pgdsl.merge(shards)
    assert merged.attrs["csv"] == df.attrs["csv"]
    assert merged.attrs["warnings"] == []
    with pytest.raises(pgdsl.InputError, match="shard"):
        pgdsl.merge(shards[:2])


def test_sweep_runs_a_sweep_file(tmp_path):
    sweep = tmp_path / "small.toml"
    scenario = (Path("data/scenarios/smib_classical.toml")).resolve()
    sweep.write_text(
        f'name = "small"\nscenario = "{scenario}"\nmetric = "stable"\n'
        '[x]\nparameter = "duration"\nrange = [0.0, 0.4]\npoints = 3\n'
        '[y]\nparameter = "p_m_scale"\nrange = [0.5, 1.0]\npoints = 2\n'
    )
    df = pgdsl.sweep(sweep, progress=False)
    assert len(df) == 6 and {"reading", "controller", "duration", "p_m_scale"} <= set(df.columns)


def test_progress_is_reported_on_the_caller_s_thread():
    calls = []
    caller = threading.get_ident()
    pgdsl.Scenario.load("data/scenarios/ieee39.toml").screen(
        lines="16-17,2-3", progress=lambda done, total: calls.append((done, total, threading.get_ident()))
    )
    assert calls and calls[-1][:2] == (4, 4)
    assert all(t == 4 and ident == caller for _, t, ident in calls)


def test_ctrl_c_stops_a_screening():
    sc = pgdsl.Scenario.load("data/scenarios/ieee39_full.toml")
    # A process started in the background of a non-interactive shell inherits SIGINT ignored,
    # and Python then leaves it so: Ctrl-C must mean KeyboardInterrupt here whatever started us.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sc.screen(threads=1, progress=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # What was under way finished; nothing more started (the whole list takes minutes).
    assert time.monotonic() - started < 30


# --------------------------------------------------------------------------- errors


def test_errors_are_a_small_hierarchy():
    for e in (pgdsl.InputError, pgdsl.DesignError, pgdsl.SimulationError):
        assert issubclass(e, pgdsl.PgdslError) and issubclass(e, Exception)


def test_a_missing_file_is_an_input_error():
    with pytest.raises(pgdsl.InputError, match="no_such.toml"):
        pgdsl.Scenario.load("data/scenarios/no_such.toml")
    with pytest.raises(pgdsl.InputError, match="no_such.m"):
        pgdsl.read_network("no_such.m")


def test_a_nan_in_a_matpower_file_names_its_line(tmp_path):
    text = Path("data/networks/matpower/case9.m").read_text().splitlines()
    k = next(i for i, l in enumerate(text) if l.strip().startswith("mpc.bus = ["))
    fields = text[k + 2].split("\t")
    fields[3] = "NaN"  # the load Pd of bus 2
    text[k + 2] = "\t".join(fields)
    bad = tmp_path / "case9_nan.m"
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(pgdsl.InputError, match=rf"case9_nan.m:{k + 3}: field Pd"):
        pgdsl.read_network(bad)


def test_an_unknown_machine_is_named():
    with pytest.raises(pgdsl.InputError, match="99_9"):
        pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"], machines=["99_9"])


def test_bad_options_are_input_errors():
    sc = pgdsl.Scenario.load("data/cases/case2.toml")
    with pytest.raises(pgdsl.InputError, match="tol"):
        sc.cct(tol=-1.0)
    with pytest.raises(pgdsl.InputError, match="nope"):
        sc.simulate(["nope"])
    with pytest.raises(pgdsl.InputError, match="loop"):
        pgdsl.design(CASE39, IEEE39_DYR, loop="turbo")


def test_the_valve_loop_in_accelerating_power_needs_its_valve_lag(tmp_path, cli):
    npcc, npcc_dyr = "data/networks/psse/npcc/npcc.raw", "data/networks/psse/npcc/npcc_full.dyr"
    with pytest.raises(pgdsl.InputError, match="valve-lag"):
        pgdsl.design(npcc, npcc_dyr, loop="steam_valve_accel")
    with pytest.raises(pgdsl.InputError, match="only the steam_valve_accel loop"):
        pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"], valve_lag=0.035)
    d = pgdsl.design(npcc, npcc_dyr, loop="steam_valve_accel", method="practical", mu=0.253, valve_lag=0.035)
    assert len(d.gains) == 29 and {"gain_p_a", "dPc_domega", "dPc_dp_e"} <= set(d.gains.columns)
    # The shipped design file is this design, but for the line that says which command wrote it.
    body = lambda text: [l for l in text.splitlines() if not l.startswith("# Written by")]
    assert body(d.to_toml()) == body(Path("data/design/npcc_practical_valve.toml").read_text())


def test_an_impossible_design_is_a_design_error():
    # An E'_q bound below the operating point cannot hold at the operating point itself.
    with pytest.raises(pgdsl.DesignError):
        pgdsl.design(CASE39, IEEE39_DYR, infinite=["39:1"], e_q_max_factor=0.5)


def test_a_failing_run_is_a_simulation_error():
    text = Path("data/scenarios/ieee39.toml").read_text() + "\n[solver]\nmax_steps_per_segment = 5\n"
    sc = pgdsl.Scenario.from_toml(text, "data/scenarios/ieee39_tight.toml")
    with pytest.raises(pgdsl.SimulationError, match="max_steps_per_segment"):
        sc.simulate()


def test_sampled_modes_and_the_sampling_bound_give_the_cli_s(cli):
    path = "data/scenarios/npcc_practical.toml"
    scenario = pgdsl.Scenario.load(path)
    df = scenario.modes(["derived"], count=3, period=0.01)
    theirs = json.loads(cli("modes", path, "--controller", "derived", "--count", "3", "--period", "0.01", "--json"))
    rows = [m for a in theirs["analyses"] for m in a["modes"]]
    assert df["real"].tolist() == [m["real"] for m in rows]
    # At 100 Hz the fields chatter from sample to sample: period-two modes at 50 Hz.
    assert df[df.unstable].frequency_hz.round(9).eq(50.0).all() and df.unstable.sum() == 3
    assert df.attrs["analyses"][0]["spectral_radius"] > 1.0
    bound = scenario.sampling_bound(["derived", "open_loop"])
    theirs = json.loads(cli("modes", path, "--controller", "derived", "--controller", "open_loop", "--sampling-bound", "--json"))
    assert bound["stable_up_to"].tolist()[0] == theirs["analyses"][0]["stable_up_to"]
    assert 0.005 < bound.stable_up_to[0] < 0.01
    assert bound.inputs[1] == [] and pd.isna(bound.stable_up_to[1])
