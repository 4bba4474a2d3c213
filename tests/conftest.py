import os
import tempfile
from importlib import metadata

import pytest

# the rotor's RC decisions are cached on disk (maglev_core/rotor/rc_guard.py): tests use a folder
# of their own, never the user's ~/.cache (a subprocess inherits it)
os.environ.setdefault("MAGLEV_CACHE_DIR", tempfile.mkdtemp(prefix="maglev-test-cache-"))

from maglev_core.presets import load_preset

#: the libraries whose versions decide what the suite computes (printed at the session's start,
#: so every CI log names what it tested; constraints.txt pins the set the suite last passed with)
KEY_PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "control", "viser", "websockets", "trimesh",
                "matplotlib", "xarray", "dask", "distributed", "scikit-fuzzy", "playwright", "pytest")


def versions() -> str:
    def one(name: str) -> str:
        try:
            return f"{name} {metadata.version(name)}"
        except metadata.PackageNotFoundError:
            return f"{name} (not installed)"
    return ", ".join(one(n) for n in KEY_PACKAGES)


#: fixtures that drive headless Chromium: a test using one is a browser test
BROWSER_FIXTURES = frozenset({"browser", "page", "page_720"})


def pytest_configure(config):
    config.addinivalue_line("markers", "browser: drives headless Chromium (tests/browsers.py); "
                                       "`pytest -m 'not browser'` runs the rest (README, Tests)")


def pytest_collection_modifyitems(config, items):
    """Mark browser tests: every test of a ``*_browser.py`` module, every test using a browser
    fixture, and those marked by hand (a browser test in another module)."""
    for item in items:
        module = getattr(item, "module", None)
        if (module is not None and module.__name__.endswith("_browser")) or BROWSER_FIXTURES & set(item.fixturenames):
            item.add_marker(pytest.mark.browser)


def pytest_sessionstart(session):
    """One line with the tested versions, shown even with ``-q``."""
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"tested with: {versions()}")


@pytest.fixture(scope="session")
def xu2017():
    """Parameter values of the xu2017 preset (a fresh dict per use is made by the tests)."""
    return dict(load_preset("xu2017").values)


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium per browser-test module (tests/browsers.py)."""
    from browsers import chromium

    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def live():
    """One started dashboard per browser-test module: ``(server, dash)`` (tests/browsers.py)."""
    from browsers import live_server

    with live_server() as server_dash:
        yield server_dash


@pytest.fixture(scope="module")
def page_720(live, browser):
    """One tab at 1280×720 (a projector's size, issue 22) on the module's dashboard, once it runs."""
    from browsers import VIEW_720, open_page

    server, dash = live
    pg = open_page(browser, server, VIEW_720)
    yield pg
    pg.close()
