"""Hand bus benchmark: transactions per second against the in-process virtual hand.

Prints one JSON object: for each wire (serial over a pty, Modbus TCP on loopback) the
read and write rates, the latency percentiles of a 6-value read, and the duration of a
simulated close_to. Usage: python bench/bench_hand.py [--seconds 2]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from mka_ur5_inspire.hand.factory import HandConfig, open_hand


def rate(call, seconds: float) -> tuple[float, list[float]]:
    """Calls per second of ``call`` over ``seconds``, with every call's latency (s)."""
    latencies = []
    end = time.perf_counter() + seconds
    while (start := time.perf_counter()) < end:
        call()
        latencies.append(time.perf_counter() - start)
    return len(latencies) / sum(latencies), latencies


def bench_wire(protocol: str, seconds: float) -> dict:
    with open_hand(HandConfig(transport="sim", sim_protocol=protocol,
                              sim_object_positions=(-1, -1, -1, 400, -1, -1))) as hand:
        reads_per_s, latencies = rate(hand.read_angles, seconds)
        writes_per_s, _ = rate(lambda: hand.set_force([500] * 6), seconds)
        quantiles = statistics.quantiles(latencies, n=100)
        grasp = hand.close_to([200] * 6, force_limit=300, timeout_s=5.0)
        opened = hand.open()
        return {
            "read_angles_per_s": round(reads_per_s, 1),
            "write_force_per_s": round(writes_per_s, 1),
            "read_latency_ms_p50": round(quantiles[49] * 1e3, 3),
            "read_latency_ms_p99": round(quantiles[98] * 1e3, 3),
            "close_to_outcome": grasp.outcome,
            "close_to_s": round(grasp.elapsed_s, 3),
            "open_s": round(opened.elapsed_s, 3),
            "failed_attempts": hand.transport.failed_attempts,
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="measuring time per rate, s")
    args = parser.parse_args()
    print(json.dumps({"benchmark": "hand_bus", "seconds": args.seconds,
                      "serial_pty": bench_wire("serial", args.seconds),
                      "modbus_loopback": bench_wire("modbus", args.seconds)}, indent=2))


if __name__ == "__main__":
    main()
