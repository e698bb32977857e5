"""rosbag2 bags of a run: write them (:class:`BagWriter`), read them into a ``RunRecord``
(:func:`read_bag`).  Uses the ``rosbags`` library only; no rclpy import.

A bag of the graph holds every step topic of ``quad_common.topics`` under one namespace
(``/quad`` by default) plus ``/clock``, with message definitions (so ``ros2 bag`` and other
rosbag2 tools can open it), and two custom-data entries written by the recorder:

* ``quad_eso_mpc.parameters``: JSON object, the resolved flat parameter dict of the run;
* ``quad_eso_mpc.run``: JSON object, wall_time, scenario, seed, parameter_hash, ...

(and ``quad_eso_mpc.recorder``: what the recorder itself measured).  Every problem with a bag is
a :class:`BagError` with a one-line message.
"""
from __future__ import annotations

import json
import struct
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np

from quad_common import records, topics
from quad_common.layouts import MessageError

from .plain import plain

PARAMETERS_KEY = 'quad_eso_mpc.parameters'
RUN_KEY = 'quad_eso_mpc.run'
RECORDER_KEY = 'quad_eso_mpc.recorder'

_MCAP_MAGIC = b'\x89MCAP0\r\n'


class BagError(Exception):
    """A bag that cannot be read (or written); ``str(exc)`` is one line."""

    def __init__(self, message: str) -> None:
        super().__init__(' '.join(str(message).split()))


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------

def _storage_plugin(storage: Any):
    from rosbags.rosbag2 import StoragePlugin
    if isinstance(storage, StoragePlugin):
        return storage
    key = str(storage).lower()
    plugins = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3,
               'sqlite': StoragePlugin.SQLITE3, 'db3': StoragePlugin.SQLITE3}
    if key not in plugins:
        raise BagError(f"unknown bag storage {storage!r}: use 'mcap' or 'sqlite3'")
    return plugins[key]


class BagWriter:
    """A rosbag2 bag being written (rosbags ``Writer``, format version 9).

    Opens the bag at construction (the folder must not exist).  Message definitions come from
    the ROS 2 Jazzy typestore, so the bag is self-describing.  ``close`` is idempotent and also
    runs on ``with`` exit; writes after ``close`` raise ``BagError``.  Thread-safe (one lock).
    """

    def __init__(self, path: str | Path, storage: Any = 'mcap', *, typestore: Any = None) -> None:
        from rosbags.rosbag2 import Writer, WriterError
        from rosbags.typesys import Stores, get_typestore

        self.path = Path(path)
        self._typestore = typestore or get_typestore(Stores.ROS2_JAZZY)
        self._lock = threading.Lock()
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self._closed = False
        try:
            self._writer = Writer(self.path, version=9, storage_plugin=_storage_plugin(storage))
            self._writer.open()
        except WriterError as err:
            raise BagError(f'cannot create bag {self.path}: {err}') from None
        except OSError as err:
            raise BagError(f'cannot create bag {self.path}: {err.strerror or err}') from None

    @property
    def closed(self) -> bool:
        return self._closed

    def add_topic(self, name: str, msgtype: str) -> Any:
        """Register ``name`` with ROS type ``msgtype`` (e.g. 'nav_msgs/msg/Odometry').

        Registering the same name and type again returns the existing connection.
        """
        with self._lock:
            self._check_open()
            conn = self._connections.get(name)
            if conn is not None:
                if conn.msgtype != msgtype:
                    raise BagError(f'topic {name} already added with type {conn.msgtype}, '
                                   f'not {msgtype}')
                return conn
            try:
                conn = self._writer.add_connection(name, msgtype, typestore=self._typestore)
            except Exception as err:  # unknown type, bad name, ...
                raise BagError(f'cannot add topic {name} ({msgtype}): {err}') from None
            self._connections[name] = conn
            self.counts[name] = 0
            return conn

    def connection(self, name: str) -> Any:
        """The rosbags connection of a registered topic (for :meth:`write_connection`)."""
        return self._connections[name]

    def write(self, name: str, t_ns: int, data: bytes | memoryview) -> None:
        """Write one CDR-serialized message of topic ``name`` with bag timestamp ``t_ns``."""
        conn = self._connections.get(name)
        if conn is None:
            raise BagError(f'topic {name} was not added to the bag')
        self.write_connection(conn, t_ns, data)

    def write_connection(self, conn: Any, t_ns: int, data: bytes | memoryview) -> None:
        """Like :meth:`write` with the connection looked up already (the recorder's fast path)."""
        with self._lock:
            if self._closed:
                raise BagError(f'bag {self.path} is closed')
            self._writer.write(conn, int(t_ns), data)
            self.counts[conn.topic] += 1

    def set_custom_data(self, key: str, value: str | Mapping[str, Any]) -> None:
        """Store a custom-data entry (a string; a mapping is stored as JSON)."""
        if not isinstance(value, str):
            value = json.dumps(plain(value), sort_keys=True)
        with self._lock:
            self._check_open()
            self._writer.set_custom_data(key, value)

    def close(self) -> None:
        """Flush and close (idempotent): writes the MCAP summary and metadata.yaml."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._writer.close()

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f'bag {self.path} is closed')

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:  # a forgotten writer still leaves a readable bag
        try:
            if not self._closed:
                self.close()
        except Exception:
            pass


# --------------------------------------------------------------------------------------------
# Raw MCAP scanning (salvage of truncated files, metadata of bare .mcap files)
# --------------------------------------------------------------------------------------------

@dataclass
class McapScan:
    """What a record-by-record scan of an MCAP file found."""

    schemas: dict[int, tuple[str, str, str]] = field(default_factory=dict)  # id: name, enc, text
    channels: dict[int, tuple[str, int]] = field(default_factory=dict)      # id: topic, schema
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)    # channel, t_ns, data
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    complete: bool = False      # the footer and closing magic are there
    stop_reason: str = ''       # why the scan stopped early (truncation, bad record)


class _Buf:
    __slots__ = ('b', 'p')

    def __init__(self, b: bytes) -> None:
        self.b, self.p = b, 0

    def need(self, n: int) -> None:
        if self.p + n > len(self.b):
            raise EOFError

    def u16(self) -> int:
        self.need(2)
        self.p += 2
        return struct.unpack_from('<H', self.b, self.p - 2)[0]

    def u32(self) -> int:
        self.need(4)
        self.p += 4
        return struct.unpack_from('<I', self.b, self.p - 4)[0]

    def u64(self) -> int:
        self.need(8)
        self.p += 8
        return struct.unpack_from('<Q', self.b, self.p - 8)[0]

    def raw(self, n: int) -> bytes:
        self.need(n)
        self.p += n
        return self.b[self.p - n:self.p]

    def string(self) -> str:
        return self.raw(self.u32()).decode('utf-8', 'replace')

    def str_map(self) -> dict[str, str]:
        end = self.u32() + self.p
        out = {}
        while self.p < end:
            k = self.string()
            out[k] = self.string()
        return out


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if not compression:
        return data
    if compression == 'zstd':
        try:
            from compression import zstd  # Python >= 3.14
        except ImportError:
            from backports import zstd
        return zstd.decompress(data)
    if compression == 'lz4':
        from lz4.frame import decompress
        return decompress(data)
    raise ValueError(f'unsupported chunk compression {compression!r}')


def _scan_records(buf: _Buf, scan: McapScan, top: bool) -> None:
    """Parse records from ``buf``; a record cut short ends the scan (partial chunk records of
    an uncompressed chunk are parsed as far as they go)."""
    while buf.p < len(buf.b):
        start = buf.p
        try:
            op = buf.raw(1)[0]
            length = buf.u64()
        except EOFError:
            scan.stop_reason = 'file ends inside a record header'
            return
        body_start = buf.p
        truncated = body_start + length > len(buf.b)
        if truncated and not (top and op == 0x06):
            scan.stop_reason = f'file ends inside a record (opcode 0x{op:02x} at byte {start})'
            return
        rec = _Buf(buf.b[body_start:body_start + length])
        buf.p = body_start + length
        try:
            if op == 0x03:
                sid = rec.u16()
                scan.schemas[sid] = (rec.string(), rec.string(), rec.string())
            elif op == 0x04:
                cid, sid = rec.u16(), rec.u16()
                scan.channels[cid] = (rec.string(), sid)
            elif op == 0x05:
                cid, _seq, log_time, _pub = rec.u16(), rec.u32(), rec.u64(), rec.u64()
                scan.messages.append((cid, log_time, rec.b[rec.p:]))
            elif op == 0x06 and top:
                rec.u64(), rec.u64()
                size, _crc = rec.u64(), rec.u32()
                compression = rec.string()
                n = rec.u64()
                payload = rec.b[rec.p:rec.p + n]
                if len(payload) < n:  # cut inside this chunk
                    if compression:
                        scan.stop_reason = f'file ends inside a {compression} chunk'
                        return
                    _scan_records(_Buf(payload), scan, top=False)
                    scan.stop_reason = f'file ends inside the chunk record at byte {start}'
                    return
                _scan_records(_Buf(_decompress(payload, compression, size)), scan, top=False)
            elif op == 0x0C:
                name = rec.string()
                scan.metadata[name] = rec.str_map()
            elif op == 0x02 and top:
                scan.complete = buf.b[buf.p:buf.p + 8] == _MCAP_MAGIC
                return
        except EOFError:
            if truncated:
                scan.stop_reason = f'file ends inside the chunk record at byte {start}'
                return
            scan.stop_reason = f'malformed record (opcode 0x{op:02x} at byte {start})'
            return
        except Exception as err:  # bad compression data etc.
            scan.stop_reason = f'unreadable record at byte {start}: {err}'
            return
        if truncated:
            return


def scan_mcap(path: str | Path) -> McapScan:
    """Scan an MCAP file record by record, keeping every complete message found."""
    data = Path(path).read_bytes()
    scan = McapScan()
    if not data.startswith(_MCAP_MAGIC):
        scan.stop_reason = 'not an MCAP file (bad magic)'
        return scan
    buf = _Buf(data)
    buf.p = len(_MCAP_MAGIC)
    _scan_records(buf, scan, top=True)
    if not scan.complete and not scan.stop_reason:
        scan.stop_reason = 'file ends without the MCAP footer'
    return scan


def _mcap_has_footer(path: Path) -> bool:
    size = path.stat().st_size
    if size < 2 * len(_MCAP_MAGIC) + 9:
        return False
    with path.open('rb') as f:
        head = f.read(8)
        f.seek(-8, 2)
        tail = f.read(8)
    return head == _MCAP_MAGIC and tail == _MCAP_MAGIC


# --------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------

@dataclass
class _Source:
    """A bag opened for reading: connections as (topic, msgtype), messages, custom data."""

    topics: dict[str, str]                # topic -> msgtype
    counts: dict[str, int]
    custom: dict[str, str]
    storage: str
    truncated: bool
    messages: Any                         # callable(topic set) -> iterator (topic, t_ns, msg)
    close: Any
    warnings: list[str] = field(default_factory=list)


def _load_yaml(path: Path) -> Any:
    from ruamel.yaml import YAML
    return YAML(typ='safe').load(path.read_text('utf-8'))


def _custom_from_yaml(meta_path: Path) -> dict[str, str]:
    try:
        info = _load_yaml(meta_path)['rosbag2_bagfile_information']
    except Exception:
        return {}
    return dict(info.get('custom_data') or {})


def _storage_files(path: Path) -> list[Path]:
    return sorted(list(path.glob('*.mcap')) + list(path.glob('*.db3')))


def _open_with_rosbags(path: Path) -> _Source:
    from rosbags.highlevel import AnyReader

    try:
        reader = AnyReader([path])
        reader.open()
    except Exception as err:  # AnyReaderError, ReaderError, yaml, sqlite, OSError, ...
        msg = str(err) or type(err).__name__
        if 'seems to be empty' in msg or 'no such table' in msg:
            raise BagError(f'empty bag: {path} holds no data ({msg})') from None
        if 'malformed' in msg or 'not a database' in msg:
            raise BagError(f'corrupt bag: {path}: {msg}') from None
        raise BagError(f'not a readable bag: {path}: {msg}') from None
    custom = {}
    meta_path = path / 'metadata.yaml' if path.is_dir() else None
    if meta_path is not None and meta_path.exists():
        custom = _custom_from_yaml(meta_path)
    elif path.suffix == '.mcap':
        custom = _custom_from_mcap_metadata(scan_mcap(path))
    conns = {c.topic: c for c in reader.connections}

    def messages(wanted: set[str]) -> Iterator[tuple[str, int, Any]]:
        sel = [c for c in reader.connections if c.topic in wanted]
        for conn, t_ns, raw in reader.messages(connections=sel):
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except Exception as err:
                raise BagError(f'corrupt message on {conn.topic} at bag time {t_ns} ns: '
                               f'{err}') from None
            yield conn.topic, t_ns, msg

    counts: dict[str, int] = {}
    for c in reader.connections:
        counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
    storage = 'sqlite3' if any(p.suffix == '.db3' for p in
                               ([path] if path.is_file() else _storage_files(path))) else 'mcap'
    return _Source({t: c.msgtype for t, c in conns.items()}, counts, custom, storage, False,
                   messages, reader.close)


def _custom_from_mcap_metadata(scan: McapScan) -> dict[str, str]:
    text = scan.metadata.get('rosbag2', {}).get('serialized_metadata')
    if not text:
        return {}
    try:
        from ruamel.yaml import YAML
        info = YAML(typ='safe').load(text)
        return dict(info.get('custom_data') or {})
    except Exception:
        return {}


def _open_salvaged(mcap_path: Path, scan: McapScan, custom: dict[str, str]) -> _Source:
    """A source over the complete messages of a truncated MCAP file."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    extra: dict[str, Any] = {}
    for name, encoding, text in scan.schemas.values():
        if encoding == 'ros2msg' and text and name not in store.fielddefs:
            try:
                extra.update(get_types_from_msg(text, name))
            except Exception:
                pass
    if extra:
        try:
            store.register(extra)
        except Exception:
            pass
    chan = {cid: (topic, scan.schemas.get(sid, ('', '', ''))[0])
            for cid, (topic, sid) in scan.channels.items()}
    counts: dict[str, int] = {}
    for cid, _t, _d in scan.messages:
        if cid in chan:
            counts[chan[cid][0]] = counts.get(chan[cid][0], 0) + 1

    def messages(wanted: set[str]) -> Iterator[tuple[str, int, Any]]:
        for cid, t_ns, raw in sorted(scan.messages, key=lambda m: m[1]):
            topic, msgtype = chan.get(cid, ('', ''))
            if topic not in wanted:
                continue
            try:
                msg = store.deserialize_cdr(raw, msgtype)
            except Exception:
                continue  # a message cut by the truncation
            yield topic, t_ns, msg

    return _Source({t: ty for t, ty in chan.values()}, counts, custom, 'mcap', True, messages,
                   lambda: None)


def _open_source(path: Path, recover: bool) -> _Source:
    if not path.exists():
        raise BagError(f'no such bag: {path}')
    if path.is_dir():
        files = _storage_files(path)
        meta_path = path / 'metadata.yaml'
        if not files and not meta_path.exists():
            raise BagError(f'not a bag: {path} has no metadata.yaml and no .mcap/.db3 file')
        mcaps = [f for f in files if f.suffix == '.mcap']
        for f in mcaps:
            if f.stat().st_size == 0:
                raise BagError(f'empty bag: {f} is an empty file (writer never wrote to it)')
        broken = [f for f in mcaps if not _mcap_has_footer(f)]
        if broken or (files and not meta_path.exists()):
            if broken:
                custom = _custom_from_yaml(meta_path) if meta_path.exists() else {}
                return _truncated(broken[0], recover, custom)
            # every storage file is complete but metadata.yaml is missing: read the files
            if len(files) == 1 and files[0].suffix == '.mcap':
                return _open_with_rosbags(files[0])
            raise BagError(f'truncated bag (writer did not close it): {path} has no '
                           'metadata.yaml')
        return _open_with_rosbags(path)
    if path.suffix == '.mcap':
        if path.stat().st_size == 0:
            raise BagError(f'empty bag: {path} is an empty file')
        if not _mcap_has_footer(path):
            return _truncated(path, recover, {})
        return _open_with_rosbags(path)
    if path.suffix == '.db3':
        return _open_with_rosbags(path)
    raise BagError(f'not a bag: {path} (expected a rosbag2 folder, an .mcap or a .db3 file)')


def _truncated(mcap_path: Path, recover: bool, custom: dict[str, str]) -> _Source:
    scan = scan_mcap(mcap_path)
    if not scan.schemas and not scan.channels and not scan.messages:
        if scan.stop_reason.startswith('not an MCAP'):
            raise BagError(f'not a bag: {mcap_path} is not an MCAP file')
    n = len(scan.messages)
    what = (f'{mcap_path.name}: {scan.stop_reason or "file ends without the MCAP footer"}; '
            f'{n} complete message{"s" if n != 1 else ""} recoverable')
    if not recover or n == 0:
        hint = '' if n == 0 else ' (read it anyway with recover=True / quad-analyze --recover)'
        raise BagError(f'truncated bag (writer did not close it): {what}{hint}')
    src = _open_salvaged(mcap_path, scan, custom)
    src.warnings.append(f'truncated bag (writer did not close it): {what}; analysing the '
                        'recovered messages only')
    return src


def _detect_namespace(topic_types: Mapping[str, str], namespace: str | None) -> str:
    if namespace is not None:
        return namespace.strip('/')
    suffix = '/' + topics.ODOMETRY.name
    found = sorted(t[:-len(suffix)].strip('/') for t, ty in topic_types.items()
                   if t.endswith(suffix) and ty == topics.ODOMETRY.type)
    if not found:
        shown = ', '.join(sorted(topic_types)) or 'none'
        raise BagError(f"required topic '{topics.ODOMETRY.name}' ({topics.ODOMETRY.type}) "
                       f'missing under any namespace (bag from another robot?); bag topics: '
                       f'{shown}')
    if len(found) > 1:
        raise BagError(f'several vehicles in the bag (namespaces {found}); choose one')
    return found[0]


def _stamp_and_row(topic: topics.Topic, msg: Any) -> tuple[float, tuple[float, ...]]:
    if topic.type == 'nav_msgs/msg/Odometry':
        return records.stamp_seconds(msg.header.stamp), records.odometry_row(msg)
    if topic.type == 'geometry_msgs/msg/WrenchStamped':
        return records.stamp_seconds(msg.header.stamp), records.wrench_row(msg)
    layout = topic.layout
    assert layout is not None
    values = layout.check([d.label for d in msg.layout.dim], [float(v) for v in msg.data])
    return values[0], records.array_row(msg)


def read_bag(path: str | Path, *, namespace: str | None = None,
             recover: bool = False) -> records.RunRecord:
    """Read a bag of the graph into a ``RunRecord``.

    ``namespace`` defaults to the one found in the bag (the prefix of its ``odometry`` topic).
    Stamps are the messages' step times (header stamps, element 0 of arrays), rows come from
    ``quad_common.records``; arrays are checked against their layouts.  ``record.meta`` holds
    ``parameters`` and ``run`` (parsed custom data, when present), ``recorder``, ``path``,
    ``name``, ``namespace``, ``storage``, ``message_counts``, ``truncated`` and ``warnings``.

    A truncated MCAP file (a writer that was killed) raises ``BagError`` unless ``recover`` is
    true, in which case the complete messages found are returned (``meta['truncated']``).
    """
    path = Path(path)
    src = _open_source(path, recover)
    try:
        ns = _detect_namespace(src.topics, namespace)
        wanted: dict[str, topics.Topic] = {}
        for topic in topics.STEP_TOPICS:
            name = topics.resolved(topic, ns)
            if name not in src.topics:
                raise BagError(f'required topic {name} missing (bag from another robot?)')
            if src.topics[name] != topic.type:
                raise BagError(f'topic {name} has type {src.topics[name]}, expected {topic.type}')
            wanted[name] = topic
        builder = records.RecordBuilder()
        counts = {name: 0 for name in wanted}
        for name, t_ns, msg in src.messages(set(wanted)):
            topic = wanted[name]
            try:
                t, row = _stamp_and_row(topic, msg)
            except MessageError as err:
                raise BagError(f'bad message {counts[name]} on {name} (bag time {t_ns} ns): '
                               f'{err}') from None
            counts[name] += 1
            builder.add(topic.name, t, row)
    finally:
        src.close()

    if not any(counts.values()):
        raise BagError(f'empty bag: {path} holds no messages on the step topics')
    for name, n in counts.items():
        if n == 0:
            raise BagError(f'required topic {name} has no messages')

    warnings = list(src.warnings)
    meta: dict[str, Any] = {
        'path': str(path), 'name': _bag_name(path), 'namespace': ns, 'storage': src.storage,
        'message_counts': dict(src.counts), 'truncated': src.truncated, 'warnings': warnings,
    }
    for key, target in ((PARAMETERS_KEY, 'parameters'), (RUN_KEY, 'run'),
                        (RECORDER_KEY, 'recorder')):
        if key in src.custom:
            try:
                value = json.loads(src.custom[key])
            except ValueError as err:
                warnings.append(f'custom data {key} is not valid JSON ({err}); ignored')
                continue
            if not isinstance(value, dict):
                warnings.append(f'custom data {key} is not a JSON object; ignored')
                continue
            meta[target] = value
    record = builder.build(meta)
    _sort_by_stamp(record, warnings)
    return record


def _bag_name(path: Path) -> str:
    return path.stem if path.is_file() else path.name


def _sort_by_stamp(record: records.RunRecord, warnings: list[str]) -> None:
    for topic, stamps in record.stamps.items():
        if len(stamps) > 1 and np.any(np.diff(stamps) < 0):
            order = np.argsort(stamps, kind='stable')
            record.stamps[topic] = stamps[order]
            record.data[topic] = record.data[topic][order]
        keys = np.round(record.stamps[topic] * 1e6)
        dup = len(keys) - len(np.unique(keys))
        if dup:
            warnings.append(f'{topic}: {dup} duplicate step stamps (two publishers?)')


__all__ = ['BagError', 'BagWriter', 'McapScan', 'PARAMETERS_KEY', 'RECORDER_KEY', 'RUN_KEY',
           'read_bag', 'scan_mcap']
