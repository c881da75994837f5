import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


@pytest.fixture
def loaded():
    from mooring_gym.vessel import KEMPENAAR_LOADED

    return KEMPENAAR_LOADED
