"""Write speed of the bag's MCAP storage, side by side in one run (not a test).

Writes N messages (sizes of the graph's: odometry 725 B, wrench 340 B, arrays 110 B, clock
20 B; 12 a step, step times as stamps) through rosbags' ``Writer`` with its own MCAP storage
and with ``quad_recording.mcap_storage`` (what ``BagWriter`` uses), alternating which goes
first, and prints the median time per message of the writes (the close is timed apart).

    .venv/bin/python benchmarks/bag_write_speed.py [N] [ROUNDS]     (100000, 5)
"""
from __future__ import annotations

import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def _one(cls: Any, root: Path, n: int, store: Any) -> tuple[float, float]:
    from rosbags.rosbag2 import StoragePlugin
    shutil.rmtree(root, ignore_errors=True)
    w = cls(root, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    conns = [w.add_connection(f'/t{i}', 'std_msgs/msg/String', typestore=store)
             for i in range(4)]
    payload = [bytes(725), bytes(340), bytes(110), bytes(20)]
    t0 = time.perf_counter()
    for i in range(n):
        j = i % 4
        w.write(conns[j], (i // 12) * 10_000_000, payload[j])
    t1 = time.perf_counter()
    w.close()
    return t1 - t0, time.perf_counter() - t1


def main(argv: list[str]) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    from quad_recording.bag_writer import _writer_class

    n = int(argv[0]) if argv else 100_000
    rounds = int(argv[1]) if len(argv) > 1 else 5
    store = get_typestore(Stores.ROS2_JAZZY)
    kinds = {'rosbags MCAP storage': Writer, 'quad_recording.mcap_storage': _writer_class()}
    times: dict[str, list[tuple[float, float]]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            order = list(kinds) if r % 2 == 0 else list(reversed(kinds))
            for name in order:
                times[name].append(_one(kinds[name], Path(tmp) / 'bag', n, store))
    for name, values in times.items():
        write = statistics.median(v[0] for v in values)
        close = statistics.median(v[1] for v in values)
        print(f'{name}: {write / n * 1e6:.2f} us per message (median of {rounds} rounds of '
              f'{n}; min {min(v[0] for v in values) / n * 1e6:.2f}), close {close * 1e3:.0f} ms')


if __name__ == '__main__':
    main(sys.argv[1:])
