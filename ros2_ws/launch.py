#!/usr/bin/env python3
"""Start the quadrotor ESO-MPC graph (ros2 launch is not available): see --help.

A thin wrapper around ``quad_bringup.entry`` (installed as ``quad-run``; it catches an
interrupt during the start-up too) so that the workspace has its launch script:
``python ros2_ws/launch.py --scenario paper --seed 1 --out out/paper``.  Without the
packages installed it uses the sources beside it.
"""
import sys
from pathlib import Path

try:
    from quad_bringup.entry import main
except ImportError:  # a checkout without the packages installed: use the sources directly
    src = Path(__file__).resolve().parents[1] / 'src'
    sys.path[:0] = sorted(str(p) for p in src.iterdir() if (p / 'package.xml').exists())
    from quad_bringup.entry import main

if __name__ == '__main__':
    sys.exit(main())
