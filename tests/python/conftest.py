import os

import pytest


def require_or_skip(condition, reason):
    """Skip on a developer machine without the optional data; fail in CI, which installs it."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI installs it through scripts/bootstrap.sh dev)")
    pytest.skip(reason)
