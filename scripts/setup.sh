#!/usr/bin/env bash
# Installs what the build and the tests need and a fresh machine of this kind lacks:
# Debian's libclang-dev (bindgen in fmi-sys), the x86_64-pc-windows-gnu Rust target and the
# mingw-w64 cross compiler (the FMUs' win64 binaries); with --python a venv in .venv with fmpy,
# libcosimpy, dask and this repository's fatigue_sweep; with --wine Debian's wine64 (the test
# that runs the win64 binaries). Options combine: setup.sh --python --wine.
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

python=0
wine=0
for arg in "$@"; do
  case "$arg" in
    --python) python=1 ;;
    --wine) wine=1 ;;
    *) echo "setup: unknown option $arg (expected --python, --wine)" >&2; exit 2 ;;
  esac
done

missing=()
dpkg -s libclang-dev >/dev/null 2>&1 || missing+=(libclang-dev)
dpkg -s gcc-mingw-w64-x86-64 >/dev/null 2>&1 || missing+=(gcc-mingw-w64-x86-64)
if [ "$wine" -eq 1 ]; then
  dpkg -s wine64 >/dev/null 2>&1 || missing+=(wine64)
fi
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]} (bindgen for fmi-sys; the win64 cross compiler; wine for its test)"
  apt_wait update -qq
  apt_wait install -y -qq "${missing[@]}" >/dev/null
fi
if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx x86_64-pc-windows-gnu; then
  echo "setup: adding the Rust target x86_64-pc-windows-gnu (the FMUs' win64 binaries)"
  rustup target add x86_64-pc-windows-gnu
fi

if [ "$python" -eq 1 ]; then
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
