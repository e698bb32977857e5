#!/usr/bin/env python3
"""Start the quadrotor ESO-MPC graph (ros2 launch is not available): see --help.

A thin wrapper around ``quad_bringup.launch`` so that the workspace has its launch script:
``python ros2_ws/launch.py --scenario paper --seed 1 --out out/paper``.
"""
import sys
from pathlib import Path

try:
    from quad_bringup.launch import main
except ImportError:  # a checkout without the packages installed: use the sources directly
    root = Path(__file__).resolve().parents[1] / 'src'
    sys.path[:0] = [str(root / p) for p in ('quad_common', 'quad_sim', 'quad_wind',
                                             'quad_control', 'quad_bringup')]
    from quad_bringup.launch import main

if __name__ == '__main__':
    sys.exit(main())
