"""The regression anchor: three metrics of the paper scenario with seed 1 (40 s), pinned.

Every mode (no-ROS loop, one process, one process per node) must give exactly these floats;
a change that moves them says why in its commit (README, "The regression anchor").  They are
a pure function of IEEE-754 arithmetic and of the C library's ``sin``/``cos``/``exp``: the
controllers' gains no longer go through BLAS/LAPACK (``quad_control.linalg``), so neither the
OpenBLAS kernel nor numpy's SIMD level can move them.  glibc on x86-64 picks FMA variants of
its elementary functions on CPUs that have FMA (x86-64-v3: every x86 server CPU since about
2013), and the non-FMA variants round a few results differently: with
GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA the record differs in 7 rows of the reference and
9 of the attitude set-point, by about an ulp, and these three metrics happen to come out the
same floats.  Another C library or architecture may move their last digits.

Moved on 2026-12-21 from 0.031156036136123715, 0.1294291160013314, 37.55937033602874, the
values of the gains made by OpenBLAS's SkylakeX kernel (an AVX-512 Intel machine), when an
AMD machine's Haswell kernel gave 0.031156036136123576, 0.12942911600133053 and
37.55937033602851 (the relative changes, about 1e-13, are rounding, not behaviour).
"""
from __future__ import annotations

#: scenario ``paper``, seed 1: rmse_3d_after_5s (m), max_error_wind (m), control_effort
PAPER_SEED_1 = {'rmse_3d_after_5s': 0.031156036136121095,
                'max_error_wind': 0.12942911600131804, 'control_effort': 37.559370336028465}
