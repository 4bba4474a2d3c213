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


@pytest.fixture(scope="module")
def page_720(live, browser):
    """One tab at 1280×720 (a projector's size, issue 22) on the module's dashboard, once it runs."""
    from browsers import VIEW_720, open_page

    server, dash = live
    pg = open_page(browser, server, VIEW_720)
    yield pg
    pg.close()
