"""Shared fixtures: FMUs built once per session into a private cache, free ports, the twin CLI; the slow tests
handed out first."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# As the twin command does for every process of a run (twin_cli.main.set_threads): one torch thread here and
# in every process a test starts, so actions computed in the test process match those of a twin it runs.
os.environ["OMP_NUM_THREADS"] = "1"


def pytest_collection_modifyitems(config, items):
    """The slow tests first (in their own order): pytest-xdist hands tests out in this order, so the longest
    start at once on both workers instead of one of them running a five-minute test at the end alone."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(scope="session", autouse=True)
def twin_cache(tmp_path_factory) -> Path:
    """Every test builds and finds FMUs in a fresh cache, never in the user's; SB3 logs in a fresh folder too."""
    cache = tmp_path_factory.mktemp("twin-cache")
    os.environ["TWIN_CACHE_DIR"] = str(cache)
    # A model a test builds by hand logs here, not in a fresh /tmp/SB3-<date> (SB3's default without a logger).
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3"))
    return cache


@pytest.fixture(scope="session")
def user_fmu(twin_cache) -> Path:
    from twin.fmu.build import built_fmu

    return built_fmu("UserBehaviour")


@pytest.fixture(scope="session")
def oscillator_fmu(twin_cache) -> Path:
    from twin.fmu.build import built_fmu

    return built_fmu("Oscillator")


@pytest.fixture(scope="session")
def user_fmu3(twin_cache) -> Path:
    """UserBehaviour built as an FMI 3.0 FMU from the same C code."""
    from twin.fmu.build import built_fmu

    return built_fmu("UserBehaviour/fmi3")


@pytest.fixture(scope="session")
def types2_fmu(twin_cache) -> Path:
    from twin.fmu.build import built_fmu

    return built_fmu("Types2")


@pytest.fixture(scope="session")
def types3_fmu(twin_cache) -> Path:
    from twin.fmu.build import built_fmu

    return built_fmu("Types3")


@pytest.fixture
def port() -> int:
    from twin.transport.session import free_port

    return free_port()
