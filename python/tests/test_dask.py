"""Screening on Dask: a LocalCluster of two worker processes gives the single-process
screening byte for byte (screen.csv and the JSON)."""

import os

import pytest

import pgdsl

distributed = pytest.importorskip("distributed")

import pgdsl.dask  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_a_cluster_screening_equals_the_single_process_one(client):
    path = os.path.abspath("data/scenarios/ieee39.toml")
    alone = pgdsl.Scenario.load(path).screen(progress=False)
    on_dask = pgdsl.dask.screen(path, client, chunks=5)
    assert on_dask.attrs["csv"] == alone.attrs["csv"]
    assert on_dask.attrs["json"] == alone.attrs["json"]
    assert on_dask.attrs["warnings"] == []
    assert len(on_dask) == 92


def test_a_scenario_object_and_a_selection_of_lines(client):
    sc = pgdsl.Scenario.load(os.path.abspath("data/scenarios/ieee39.toml"))
    alone = sc.screen(lines="16-*", progress=False)
    on_dask = pgdsl.dask.screen(sc, client, lines="16-*")
    assert on_dask.attrs["csv"] == alone.attrs["csv"]
