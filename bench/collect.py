"""Run benchmark scripts one after another and merge the JSON objects they print.

Each script prints one or more JSON objects (one-line or pretty-printed) on stdout. A script that fails or
prints no JSON is recorded with its exit code and the tail of its output, so one broken
benchmark never hides the others.
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from pathlib import Path


def json_objects(text: str) -> list[dict]:
    """Every top-level JSON object in ``text`` (one-line or pretty-printed), in order."""
    decoder, objects, index = json.JSONDecoder(), [], 0
    while (index := text.find("{", index)) != -1:
        try:
            value, end = decoder.raw_decode(text, index)
        except json.JSONDecodeError:
            index += 1
            continue
        if isinstance(value, dict):
            objects.append(value)
        index = end
    return objects


def run_script(path: Path, timeout_s: float) -> dict:
    started = time.monotonic()
    try:
        done = subprocess.run([sys.executable, str(path)], capture_output=True, text=True,
                              timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"script": path.name, "ok": False, "error": f"timed out after {timeout_s} s"}
    results = json_objects(done.stdout)
    entry = {"script": path.name, "ok": done.returncode == 0 and bool(results),
             "wall_s": round(time.monotonic() - started, 2), "results": results}
    if not entry["ok"]:
        entry["error"] = f"exit {done.returncode}: {(done.stderr or done.stdout)[-2000:]}"
    return entry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("scripts", nargs="+", type=Path)
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per script")
    args = parser.parse_args()
    entries = []
    for script in args.scripts:
        print(f"[bench] {script.name} ...", file=sys.stderr, flush=True)
        entries.append(run_script(script, args.timeout))
    report = {"machine": {"python": platform.python_version(), "platform": platform.platform(),
                          "processor": platform.processor()},
              "benchmarks": entries}
    args.output.write_text(json.dumps(report, indent=2))
    print(json.dumps(report))
    failed = [entry["script"] for entry in entries if not entry["ok"]]
    if failed:
        print(f"[bench] failed: {failed}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
