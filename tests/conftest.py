import pytest

from maglev_core.presets import load_preset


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
