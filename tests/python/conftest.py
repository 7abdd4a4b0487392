import importlib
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


def require_module(name):
    """The optional dependency `name`: skipped without it on a developer machine, a failure in CI.

    CI (CI=true) installs every extra through scripts/bootstrap.sh dev, so a missing
    module there is a broken install, never a reason to skip silently.
    """
    if os.environ.get("CI"):
        try:
            return importlib.import_module(name)
        except ImportError as error:
            pytest.fail(f"{name} is missing in CI ({error}); scripts/bootstrap.sh dev installs it")
    return pytest.importorskip(name)
