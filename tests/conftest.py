import pytest

from maglev_core.presets import load_preset


@pytest.fixture(scope="session")
def xu2017():
    """Parameter values of the xu2017 preset (a fresh dict per use is made by the tests)."""
    return dict(load_preset("xu2017").values)
