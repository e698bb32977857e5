"""Writing rosbag2 bags (``BagWriter``) with the ``rosbags`` library; no rclpy import.

A bag of the graph holds every topic of ``quad_common.topics`` under one namespace (``/quad``
by default) plus ``/clock``, with message definitions (so ``ros2 bag`` and other rosbag2
tools can open it), and custom-data entries written by the recorder:

* ``quad_eso_mpc.parameters``: JSON object, the resolved flat parameter dict of the run;
* ``quad_eso_mpc.run``: JSON object, wall_time, scenario, seed, parameter_hash, ...;
* ``quad_eso_mpc.recorder``: what the recorder itself measured;
* ``quad_eso_mpc.topics``: JSON object ``{namespace, topics: {key: name}}``, the names the
  recorder resolved (remaps included) for each topic key, set when it opens the bag.

The first two are also written at open (:meth:`BagWriter.write_run_metadata`), in an MCAP
Metadata record named ``quad_eso_mpc``, so the bag of a killed recorder still holds the run's
parameters.  The MCAP file itself is written by :mod:`quad_recording.mcap_storage`: chunk,
data-section and summary CRCs, chunks of at most 1 s of simulated time, flushed as they close.

Like rosbag2 Jazzy's bags, each topic carries the QoS its publishers offer
(``offered_qos_profiles``, in metadata.yaml and in the MCAP channel metadata, see
:func:`qos_profiles`), so ``ros2 bag play`` offers the same reliability, durability, deadline
and liveliness, and the bag says ``ros_distro: jazzy``.

Every problem with a bag is a :class:`BagError` with a one-line message.
"""
from __future__ import annotations

import contextlib
import functools
import json
import re
import threading
from pathlib import Path
from typing import Any, Mapping, Sequence

from quad_common.hashing import plain

PARAMETERS_KEY = 'quad_eso_mpc.parameters'
RUN_KEY = 'quad_eso_mpc.run'
RECORDER_KEY = 'quad_eso_mpc.recorder'
TOPICS_KEY = 'quad_eso_mpc.topics'
#: Name of the MCAP Metadata record written at open (custom data known at the start).
RUN_METADATA = 'quad_eso_mpc'


#: What rosbag2 writes as ``ros_distro`` (the rosbags library writes 'rosbags').
ROS_DISTRO = 'jazzy'


class BagError(Exception):
    """A bag that cannot be read (or written); ``str(exc)`` is one line."""

    def __init__(self, message: str) -> None:
        super().__init__(' '.join(str(message).split()))


class BagWriteError(BagError):
    """The bag's file could not be written (a full disk): ``cannot write FILE: REASON``.
    The writer refuses every later write with the same error; ``close`` keeps what was
    written (see :class:`BagWriter`)."""

    @classmethod
    def of(cls, err: OSError, path: Path) -> 'BagWriteError':
        return cls(f'cannot write {err.filename or path}: {err.strerror or err}')


# --- offered QoS profiles, as rosbag2 Jazzy writes them -----------------------------------------
#: rmw's "infinite" duration (RMW_DURATION_INFINITE, INT64_MAX ns), as rosbag2 Jazzy writes an
#: unset deadline, lifespan or liveliness lease duration: {sec: 9223372036, nsec: 854775807}.
INFINITE_NS = 2 ** 63 - 1
#: Policies left at SYSTEM_DEFAULT are written as the value the middleware gives them (rmw's
#: default profile; what discovery reports for such a publisher, and so what rosbag2 records).
_SYSTEM_DEFAULTS = {'history': 'keep_last', 'reliability': 'reliable',
                    'durability': 'volatile', 'liveliness': 'automatic'}
_POLICIES = {'history': ('keep_last', 'keep_all', 'unknown'),
             'reliability': ('reliable', 'best_effort', 'best_available', 'unknown'),
             'durability': ('transient_local', 'volatile', 'best_available', 'unknown'),
             'liveliness': ('automatic', 'manual_by_topic', 'best_available', 'unknown')}
QOS_KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
            'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions')


def _policy(key: str, value: Any) -> str:
    name = getattr(value, 'name', value)          # an rclpy policy enum, or its name
    if isinstance(name, str):
        name = name.lower()
        name = _SYSTEM_DEFAULTS.get(key, name) if name == 'system_default' else name
        if name in _POLICIES[key]:
            return name
    raise BagError(f'QoS {key} {value!r} is not one of {", ".join(_POLICIES[key])}')


def _duration(key: str, value: Any) -> dict[str, int]:
    if isinstance(value, Mapping):
        try:
            ns = int(value['sec']) * 1_000_000_000 + int(value['nsec'])
        except (KeyError, TypeError, ValueError):
            raise BagError(f'QoS {key} {value!r} is not {{sec, nsec}}') from None
    else:
        ns = getattr(value, 'nanoseconds', value)  # an rclpy Duration, or nanoseconds
        if isinstance(ns, bool) or not isinstance(ns, int):
            raise BagError(f'QoS {key} {value!r} is not a duration')
    if ns < 0:
        raise BagError(f'QoS {key} {value!r} is negative')
    ns = INFINITE_NS if ns in (0, INFINITE_NS) else ns   # 0: unset, i.e. infinite
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def qos_description(profile: Any) -> dict[str, Any]:
    """One offered profile as rosbag2 Jazzy (metadata version 9) writes it: history, depth,
    reliability, durability, deadline, lifespan, liveliness, liveliness_lease_duration,
    avoid_ros_namespace_conventions; policies by name ('keep_last', 'reliable', ...),
    durations as ``{sec, nsec}``.

    ``profile`` is an rclpy ``QoSProfile`` (read by attribute, so this module needs no rclpy)
    or a mapping with some of those keys (the others get rmw's defaults, durations infinite).
    A policy at SYSTEM_DEFAULT and an unset (zero) duration are written as the middleware
    resolves them.  Unlike rosbag2's recorder, which learns the offer from DDS discovery and
    so writes ``history: unknown, depth: 0`` (discovery carries neither), the publisher's own
    history and depth are kept; ``ros2 bag play`` ignores both (it offers its default history).
    """
    def get(key: str, default: Any) -> Any:
        if isinstance(profile, Mapping):
            return profile.get(key, default)
        return getattr(profile, key, default)

    if isinstance(profile, Mapping):
        unknown = sorted(set(profile) - set(QOS_KEYS))
        if unknown:
            raise BagError(f'unknown QoS keys {unknown} (allowed: {", ".join(QOS_KEYS)})')
    depth = get('depth', 10)
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise BagError(f'QoS depth {depth!r} is not a non-negative integer')
    avoid = get('avoid_ros_namespace_conventions', False)
    if not isinstance(avoid, bool):
        raise BagError(f'QoS avoid_ros_namespace_conventions {avoid!r} is not true or false')
    return {
        'history': _policy('history', get('history', 'keep_last')),
        'depth': depth,
        'reliability': _policy('reliability', get('reliability', 'reliable')),
        'durability': _policy('durability', get('durability', 'volatile')),
        'deadline': _duration('deadline', get('deadline', 0)),
        'lifespan': _duration('lifespan', get('lifespan', 0)),
        'liveliness': _policy('liveliness', get('liveliness', 'automatic')),
        'liveliness_lease_duration': _duration('liveliness_lease_duration',
                                               get('liveliness_lease_duration', 0)),
        'avoid_ros_namespace_conventions': avoid,
    }


def qos_profiles(qos: Any) -> list[Any]:
    """``offered_qos_profiles`` of a topic as rosbags ``Qos`` tuples (what its writer dumps
    in rosbag2's version-9 form): ``qos`` is None (none known), one profile or description
    (see :func:`qos_description`), or a sequence of them (one per publisher)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )
    if qos is None:
        return []
    items = (list(qos) if isinstance(qos, Sequence) and not isinstance(qos, (str, bytes))
             else [qos])
    out = []
    for item in items:
        d = qos_description(item)
        out.append(Qos(QosHistory[d['history'].upper()], d['depth'],
                       QosReliability[d['reliability'].upper()],
                       QosDurability[d['durability'].upper()],
                       QosTime(**d['deadline']), QosTime(**d['lifespan']),
                       QosLiveliness[d['liveliness'].upper()],
                       QosTime(**d['liveliness_lease_duration']),
                       d['avoid_ros_namespace_conventions']))
    return out


# --- ros_distro ---------------------------------------------------------------------------------
def _with_distro(text: str, indent: str) -> str:
    """rosbags' metadata YAML with ``ros_distro: jazzy`` (the key at ``indent``)."""
    import yaml
    pattern = re.compile(rf'^{indent}ros_distro: .*$', re.M)
    new, n = pattern.subn(f'{indent}ros_distro: {ROS_DISTRO}', text)
    before, after = yaml.safe_load(text), yaml.safe_load(new) if n == 1 else None
    info = (lambda d: d.get('rosbag2_bagfile_information', d)) if indent else (lambda d: d)
    if after is not None and isinstance(before, dict):
        expected = dict(info(before), ros_distro=ROS_DISTRO)
        if info(after) == expected:
            return new
    # not the layout rosbags writes: rewrite the whole document (same content)
    if not isinstance(before, dict):
        raise BagError('the bag metadata is not a YAML mapping')
    info(before)['ros_distro'] = ROS_DISTRO
    text = yaml.safe_dump(before, default_flow_style=False, sort_keys=False)
    return text if indent else text.strip()


@functools.lru_cache(maxsize=None)
def _writer_class() -> Any:
    """rosbags' ``Writer`` with :class:`quad_recording.mcap_storage.McapStorage` for MCAP."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from .mcap_storage import McapStorage

    class _Writer(Writer):
        STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: McapStorage}
    return _Writer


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

    A write the file system refuses (ENOSPC, EDQUOT, EFBIG) raises :class:`BagWriteError`, kept
    in ``error``; every later write raises it again.  ``close`` then ends the file with what
    it holds (the MCAP storage cuts the failed chunk off; the summary and metadata.yaml are
    written if they fit) and never raises for the full disk; ``sound`` says whether the bag
    was closed with its summary (else the reader salvages it: ``--recover``).
    """

    def __init__(self, path: str | Path, storage: Any = 'mcap', *, typestore: Any = None) -> None:
        from rosbags.rosbag2 import WriterError
        from rosbags.typesys import Stores, get_typestore

        self.path = Path(path)
        self._typestore = typestore or get_typestore(Stores.ROS2_JAZZY)
        self._lock = threading.Lock()
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self._closed = False
        #: the first write the file system refused (the writer writes nothing after it)
        self.error: BagWriteError | None = None
        #: after ``close``: True if the file was closed with its summary (a complete MCAP)
        self.sound = False
        try:
            self._writer = _writer_class()(self.path, version=9,
                                           storage_plugin=_storage_plugin(storage))
            self._writer.open()
        except WriterError as err:
            raise BagError(f'cannot create bag {self.path}: {err}') from None
        except OSError as err:
            raise BagError(f'cannot create bag {self.path}: {err.strerror or err}') from None

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def typestore(self) -> Any:
        """The rosbags type store the bag's message definitions come from (ROS 2 Jazzy)."""
        return self._typestore

    def add_topic(self, name: str, msgtype: str, qos: Any = None) -> Any:
        """Register ``name`` with ROS type ``msgtype`` (e.g. 'nav_msgs/msg/Odometry') and the
        QoS its publishers offer (``qos``: see :func:`qos_profiles`; None = not known).

        Registering the same name and type again returns the existing connection.
        """
        profiles = qos_profiles(qos)
        with self._lock:
            self._check_open()
            conn = self._connections.get(name)
            if conn is not None:
                if conn.msgtype != msgtype:
                    raise BagError(f'topic {name} already added with type {conn.msgtype}, '
                                   f'not {msgtype}')
                return conn
            try:
                conn = self._writer.add_connection(name, msgtype, typestore=self._typestore,
                                                   offered_qos_profiles=profiles)
            except Exception as err:  # unknown type, bad name, ...
                raise BagError(f'cannot add topic {name} ({msgtype}): {err}') from None
            self._connections[name] = conn
            self.counts[name] = 0
            return conn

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
            if self.error is not None:
                raise self.error
            try:
                self._writer.write(conn, int(t_ns), data)
            except OSError as err:
                self.error = BagWriteError.of(err, self.path)
                raise self.error from None
            self.counts[conn.topic] += 1

    def set_custom_data(self, key: str, value: str | Mapping[str, Any]) -> None:
        """Store a custom-data entry (a string; a mapping is stored as JSON)."""
        if not isinstance(value, str):
            value = json.dumps(plain(value), sort_keys=True)
        with self._lock:
            self._check_open()
            self._writer.set_custom_data(key, value)

    def write_run_metadata(self, custom: Mapping[str, str]) -> bool:
        """Write custom-data entries into the bag now, as the MCAP Metadata record
        ``quad_eso_mpc`` (flushed to the file): what a reader of a killed writer's bag takes
        when the closing custom data is missing.  False for sqlite3 (nothing written: its
        metadata table is written at close only)."""
        with self._lock:
            self._check_open()
            write = getattr(self._writer.storage, 'write_metadata', None)
            if write is None:
                return False
            try:
                write(RUN_METADATA, {str(k): str(v) for k, v in custom.items()})
            except OSError as err:
                self.error = BagWriteError.of(err, self.path)
                raise self.error from None
            return True

    def close(self) -> None:
        """Flush and close (idempotent): writes the MCAP summary and metadata.yaml, both (and
        sqlite3's metadata table) with ``ros_distro: jazzy``."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            storage = self._writer.storage
            if storage is not None:  # the metadata stored inside the bag file
                close_storage = storage.close
                storage.close = lambda version, text: close_storage(version,
                                                                    _with_distro(text, ''))
            meta = self.path / 'metadata.yaml'
            try:
                self._writer.close()
                if meta.exists():
                    tmp = meta.with_suffix('.yaml.tmp')
                    tmp.write_text(_with_distro(meta.read_text(), '  '), 'utf8')
                    tmp.replace(meta)
            except OSError as err:
                # a full disk: what the file holds stays; no partial metadata.yaml
                self.error = self.error or BagWriteError.of(err, self.path)
                with contextlib.suppress(OSError):
                    meta.with_suffix('.yaml.tmp').unlink()
            failed = getattr(storage, 'write_error', None)
            if failed is not None and self.error is None:
                self.error = BagWriteError.of(failed, self.path)
            self.sound = self._storage_sound(storage)

    @staticmethod
    def _storage_sound(storage: Any) -> bool:
        """The MCAP file ends with its footer (sqlite3: always, its table is its summary)."""
        path = getattr(storage, 'path', None)
        if path is None or Path(path).suffix != '.mcap':
            return True
        from .mcap_salvage import has_footer
        try:
            return has_footer(Path(path))
        except OSError:
            return False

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
