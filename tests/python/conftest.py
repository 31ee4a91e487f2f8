"""Shared fixtures of the Python tests."""

from __future__ import annotations

import pytest

import abbsim


@pytest.fixture
def paper() -> abbsim.Params:
    """The paper's baseline at omega/omega0 = 1."""
    return abbsim.Params.paper()
