#!/usr/bin/env bash
# Re-resolve requirements.in into requirements.lock in a scratch venv.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3.11 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install -q "pip>=25,<26"
"$tmp/venv/bin/pip" install -q -r requirements.in
"$tmp/venv/bin/python" scripts/freeze_installed.py > requirements.lock
echo "wrote requirements.lock ($(grep -vc '^#' requirements.lock) pins)"
