"""Shared, session-scoped fixtures: expensive results are built once per test session."""
import pytest

from handcad.design.profile import load_profile
from handcad.optimize.run import optimize
from handcad.parts.buildable import refusal


def pytest_collection_modifyitems(config, items):
    """Tests marked ``long`` run first: under ``-n auto`` (make test) the other workers share the rest meanwhile,
    instead of one worker finishing alone on a three-minute test."""
    items.sort(key=lambda item: item.get_closest_marker("long") is None)


@pytest.fixture(scope="session")
def adult_design():
    """The adult profile optimized with seed 0 at the paper's budgets, buildable (as `make parts`)."""
    return optimize(load_profile("adult"), seed=0, accept=refusal)


@pytest.fixture(scope="session")
def child_optimized():
    """The child profile optimized with seed 0 at the paper's budgets (as `make parts USER=child`)."""
    return optimize(load_profile("child"), seed=0, accept=refusal)


@pytest.fixture(scope="session")
def quick_designs():
    """Every profile optimized with seed 0 at budget_scale 0.3: {name: design}."""
    from handcad.design.profile import known_profiles
    return {n: optimize(load_profile(n), seed=0, budget_scale=0.3) for n in known_profiles()}


@pytest.fixture(scope="session")
def profile_designs(adult_design, child_optimized):
    """Every profile optimized with seed 0 at the paper's budgets (what `make parts USER=<name>` builds)."""
    from handcad.design.profile import known_profiles
    done = {"adult": adult_design, "child": child_optimized}
    return {n: done.get(n) or optimize(load_profile(n), seed=0, accept=refusal) for n in known_profiles()}


def _export(tmp_path_factory, design, name):
    from handcad.export.folder import export_set
    from handcad.export.writers import DEFAULT_WRITERS
    out = tmp_path_factory.mktemp("sets") / name
    export_set(design, out, writers=DEFAULT_WRITERS)      # refuses a set whose checks fail
    return out


@pytest.fixture(scope="session")
def paper_set(tmp_path_factory):
    """The paper's design exported once: the full out/<name>/ folder (parts, BOM, calibration, pictures)."""
    from handcad.design import schema as D
    return _export(tmp_path_factory, D.paper_design(), "paper")


@pytest.fixture(scope="session")
def child_set(tmp_path_factory, child_optimized):
    """The child profile, optimized with seed 0 at the paper's budget (as `make parts USER=child`), exported once."""
    return _export(tmp_path_factory, child_optimized, "child")


@pytest.fixture(scope="session")
def assembly_set(tmp_path_factory):
    """The stand-in hand with an assembly record (tests/fixtures_assembly.py), exported once: (folder, manifest,
    its poses / record object)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import fixtures_assembly as FA
    out = tmp_path_factory.mktemp("assembly") / "set"
    manifest, asm = FA.export(out)
    return out, manifest, asm
