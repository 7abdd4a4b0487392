# Sourced by the other scripts: picks the interpreter as PYTHON and puts the
# tools pip installs beside it (cmake, ninja, clang-format) on PATH.
# An externally managed interpreter (PEP 668, e.g. Debian's /usr/bin/python3)
# outside a venv gets a project venv in .venv instead of a refused pip install;
# Debian's python3-venv and python3-dev (the headers the build needs) are
# installed first when missing, with sudo when not root.
PYTHON=${PYTHON:-python3}

# True when $PYTHON is a venv's interpreter (its prefix differs from its base's).
rangefuse_in_venv() {
  "$PYTHON" -c 'import sys; sys.exit(sys.prefix == sys.base_prefix)'
}

rangefuse_externally_managed() {
  "$PYTHON" -c 'import os, sys, sysconfig
sys.exit(not os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")))'
}

# Debian packages a Debian python needs to make a venv and build an extension.
rangefuse_debian_python_packages() {
  local missing=()
  "$PYTHON" -c 'import ensurepip, venv' 2>/dev/null || missing+=(python3-venv)
  "$PYTHON" -c 'import os, sys, sysconfig
sys.exit(not os.path.exists(os.path.join(sysconfig.get_config_var("INCLUDEPY") or "", "Python.h")))' || missing+=(python3-dev)
  if ((${#missing[@]})) && command -v apt-get >/dev/null; then
    local sudo=()
    [[ $(id -u) -eq 0 ]] || sudo=(sudo)
    echo "python.sh: installing Debian packages for $PYTHON: ${missing[*]}"
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

rangefuse_debian_python_packages
if ! rangefuse_in_venv && rangefuse_externally_managed; then
  [[ -x .venv/bin/python ]] || "$PYTHON" -m venv .venv
  echo "note: $PYTHON is externally managed; using the project venv .venv (activate it to use rangefuse)"
  PYTHON=$PWD/.venv/bin/python
fi
PATH="$("$PYTHON" -c 'import sysconfig; print(sysconfig.get_path("scripts"))'):$PATH"
export PYTHON PATH
