import os

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (DESIGN.md: seed all randomness).
settings.register_profile("rangefuse", derandomize=True, deadline=None)
settings.load_profile("rangefuse")


def require_or_skip(condition, reason):
    """Skip on a developer machine without the optional data; fail in CI, which installs it."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI installs it through scripts/bootstrap.sh dev)")
    pytest.skip(reason)
