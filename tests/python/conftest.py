import importlib
import os

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (DESIGN.md: seed all randomness).
settings.register_profile("rangefuse", derandomize=True, deadline=None)
settings.load_profile("rangefuse")


def everything_installed() -> bool:
    """Whether every optional dependency and dataset must be there: in CI (CI=true) and under `make test`
    (scripts/test.sh sets RANGEFUSE_REQUIRE_ALL_TESTS=1 after scripts/bootstrap.sh dev installed them all)."""
    flags = (os.environ.get(name, "").lower() for name in ("CI", "RANGEFUSE_REQUIRE_ALL_TESTS"))
    return any(flag not in ("", "0", "false") for flag in flags)


def require_or_skip(condition, reason):
    """Skip on a developer machine without the optional data; fail where everything is installed."""
    if condition:
        return
    if everything_installed():
        pytest.fail(f"{reason} (scripts/bootstrap.sh dev installs it)")
    pytest.skip(reason)


def require_module(name):
    """The optional dependency `name`: skipped without it on a developer machine, a failure where
    everything is installed (CI, `make test`): a missing module there is a broken install, never a
    reason to skip silently.
    """
    if everything_installed():
        try:
            return importlib.import_module(name)
        except ImportError as error:
            pytest.fail(f"{name} is missing ({error}); scripts/bootstrap.sh dev installs it")
    return pytest.importorskip(name)


# Values that are no real number (nor an array of them), for the input-contract tests of each area: a
# TypeError naming the argument. A ragged list (rows of different lengths) is of the wrong shape: a ValueError.
NOT_NUMBERS = ["abc", b"12", None, [1, "a"], {"a": 1}, 1 + 2j]
RAGGED = [[1, 2], [3]]
