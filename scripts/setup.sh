#!/usr/bin/env bash
# Installs what the build and the tests need and a fresh machine of this kind lacks:
# Debian's libclang-dev (bindgen in fmi-sys) and, with --python, a venv in .venv with fmpy.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi

# apt, waiting (up to 10 minutes) while another apt or dpkg process holds its locks.
apt_wait() {
  local tries=0
  until $SUDO env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 "$@"; do
    tries=$((tries + 1))
    if [ "$tries" -ge 60 ]; then
      echo "setup: apt-get $* kept failing (is another package manager still running?)" >&2
      return 1
    fi
    echo "setup: apt-get $1 failed; waiting for the package manager's lock ($tries/60)" >&2
    sleep 10
  done
}

if ! dpkg -s libclang-dev >/dev/null 2>&1; then
  echo "setup: installing libclang-dev (needed by the fmi-sys crate's bindgen)"
  apt_wait update -qq
  apt_wait install -y -qq libclang-dev >/dev/null
fi

if [ "${1:-}" = "--python" ]; then
  if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    python3 -m venv .venv
  fi
  .venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
  # The Dask entry point (python -m fatigue_sweep), installed from the repository's python/.
  if ! .venv/bin/python -c 'import fatigue_sweep' 2>/dev/null; then
    .venv/bin/pip install -q --disable-pip-version-check -e python
  fi
fi
