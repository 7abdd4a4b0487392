# Sourced by the other scripts: picks the interpreter as PYTHON and puts the
# tools pip installs beside it (cmake, ninja, clang-format) on PATH.
# An externally managed interpreter (PEP 668, e.g. Debian's /usr/bin/python3)
# outside a venv gets a project venv in .venv instead of a refused pip install.
PYTHON=${PYTHON:-python3}
if [[ -z ${VIRTUAL_ENV:-} ]] &&
  "$PYTHON" -c 'import os, sys, sysconfig; sys.exit(not os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")))'; then
  [[ -x .venv/bin/python ]] || "$PYTHON" -m venv .venv
  echo "note: $PYTHON is externally managed; using the project venv .venv (activate it to use rangefuse)"
  PYTHON=$PWD/.venv/bin/python
fi
PATH="$("$PYTHON" -c 'import sysconfig; print(sysconfig.get_path("scripts"))'):$PATH"
export PYTHON PATH
