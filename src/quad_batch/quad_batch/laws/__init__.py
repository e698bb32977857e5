"""Batched position and attitude laws by scalar registry name (filled by the laws' modules).

Empty here: the engine flies every law through the per-case scalar adapter
(``quad_batch.adapter``) until a batched class is registered.
"""
from __future__ import annotations

from typing import Any

BATCHED_POSITION_LAWS: dict[str, Any] = {}
BATCHED_ATTITUDE_LAWS: dict[str, Any] = {}
