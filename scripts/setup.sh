#!/usr/bin/env bash
# One setup for the MKA cell: .venv (Python 3.11) from requirements.lock, then a colcon
# build of src/ into install/. Steps whose inputs did not change are skipped, so a
# re-run on a ready tree takes seconds. Any failing step stops with its name.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
STAMPS="$ROOT/.stamps"
mkdir -p "$STAMPS"

step() { echo "[setup] $*"; }
fail() { echo "[setup] FAILED at step: $1 (see output above)" >&2; exit 1; }

# Prints a digest of the named files' names and contents.
digest() { sha256sum "$@" 2>/dev/null | sha256sum | cut -d' ' -f1; }

# Runs "$@" only when digest $1 differs from the stamp named $2.
stamped() {
  local sum=$1 name=$2; shift 2
  if [[ -f "$STAMPS/$name" && "$(cat "$STAMPS/$name")" == "$sum" ]]; then
    step "$name: up to date"
    return 0
  fi
  step "$name: running"
  "$@" || fail "$name"
  echo "$sum" > "$STAMPS/$name"
}

PYTHON=${PYTHON:-python3.11}
if [[ ! -x .venv/bin/python ]] || ! .venv/bin/python -c 'import sys; assert sys.version_info[:2] == (3, 11)' 2>/dev/null; then
  command -v "$PYTHON" >/dev/null || fail "find Python 3.11 ($PYTHON not on PATH)"
  step "venv: creating .venv with $PYTHON"
  rm -rf .venv "$STAMPS"/*
  "$PYTHON" -m venv .venv || fail "venv"
  mkdir -p "$STAMPS"
fi

install_deps() {
  .venv/bin/python -m pip install -q "pip>=25,<26" &&
  .venv/bin/python -m pip install -q -r requirements.lock
}
stamped "$(digest requirements.lock)" deps install_deps

build_workspace() {
  # shellcheck disable=SC1091
  source .venv/bin/activate
  colcon build --symlink-install --base-paths src --event-handlers console_direct- console_start_end+
}
# symlink-install links sources, so only packaging files and the list of data files
# (anything that is not Python: config, launch, resource markers, sim assets) matter.
mapfile -t pkg_files < <(find src -maxdepth 2 \( -name setup.py -o -name setup.cfg -o -name package.xml \) | sort)
data_list=$(find config src -type f ! -name '*.py' ! -name '*.pyc' ! -name setup.cfg ! -name package.xml | sort)
stamped "$(printf '%s\n%s' "$(digest "${pkg_files[@]}")" "$data_list" | sha256sum | cut -d' ' -f1)" \
  workspace build_workspace

step "ready: source scripts/env.sh to use the workspace"
