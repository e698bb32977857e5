"""A repaired copy of a truncated or corrupt MCAP bag (``quad-analyze --recover --out DIR``).

The copy is a new rosbag2 folder written by :class:`BagWriter` (so it has metadata.yaml, a
footer, a summary and every CRC) holding the messages the salvage scan keeps: every complete
message of every sound chunk, in the order they were written, with their topics, types,
offered QoS and the run's custom data (from the metadata record written at open, the closing
rosbag2 metadata or metadata.yaml, whichever the bag still has).  Any MCAP or rosbag2 reader
opens it; the chunks that were dropped are listed by :func:`repair_bag`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from . import mcap_integrity, mcap_salvage
from .bag_writer import PARAMETERS_KEY, RUN_KEY, RUN_METADATA, BagError, BagWriter


@dataclass
class Repair:
    """What :func:`repair_bag` wrote: the new bag, its message count, the chunks dropped."""

    path: Path
    messages: int
    dropped: list[str] = field(default_factory=list)
    truncated: bool = False


def _mcap_file(bag: Path) -> Path:
    if bag.is_dir():
        files = sorted(bag.glob('*.mcap'))
        if len(files) != 1:
            raise BagError(f'cannot repair {bag}: it has {len(files)} .mcap files, not one')
        return files[0]
    if bag.suffix != '.mcap':
        raise BagError(f'cannot repair {bag}: only MCAP bags are repaired')
    return bag


def _custom_data(bag: Path, scan: mcap_salvage.McapScan) -> dict[str, str]:
    from .bag_reader import _custom_from_metadata_text
    custom = dict(scan.metadata.get(RUN_METADATA, {}))
    text = scan.metadata.get('rosbag2', {}).get('serialized_metadata')
    if text:
        custom.update(_custom_from_metadata_text(text))
    meta = bag / 'metadata.yaml' if bag.is_dir() else None
    if meta is not None and meta.exists():
        custom.update(_custom_from_metadata_text(meta.read_text('utf-8', 'replace')))
    return custom


def repair_bag(bag: str | Path, dest: str | Path) -> Repair:
    """Write the sound messages of the MCAP bag ``bag`` (a folder or .mcap file) into the new
    bag folder ``dest``; ``BagError`` (one line) if nothing can be recovered."""
    import yaml

    bag, dest = Path(bag), Path(dest)
    path = _mcap_file(bag)
    chunks = None
    if mcap_salvage.has_footer(path):
        chunks = mcap_integrity.check_mcap(path).chunks or None
    scan = mcap_salvage.scan_mcap(path, chunks)
    if scan.stop_reason.startswith('not an MCAP'):
        raise BagError(f'cannot repair {bag}: not an MCAP file')
    if not scan.messages:
        raise BagError(f'cannot repair {bag}: no complete message in it')
    custom = _custom_data(bag, scan)
    with BagWriter(dest) as writer:
        writer.write_run_metadata({k: custom[k] for k in (PARAMETERS_KEY, RUN_KEY)
                                   if k in custom})
        conns = {}
        for cid, (topic, sid) in scan.channels.items():
            schema = scan.schemas.get(sid)
            if schema is None:
                continue
            text = scan.channel_metadata.get(cid, {}).get('offered_qos_profiles', '')
            try:
                qos = yaml.safe_load(text) if text else None
            except yaml.YAMLError:
                qos = None
            try:
                conns[cid] = writer.add_topic(topic, schema[0], qos=qos or None)
            except BagError:   # QoS in a form this writer does not take: keep the topic
                conns[cid] = writer.add_topic(topic, schema[0])
        n = 0
        for cid, t_ns, data in scan.messages:
            conn = conns.get(cid)
            if conn is not None:
                writer.write_connection(conn, t_ns, data)
                n += 1
        for key, value in custom.items():
            writer.set_custom_data(key, value)
    return Repair(dest, n, list(scan.bad_chunks), not scan.complete)
