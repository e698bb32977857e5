"""Reading a bag of the graph back into a ``RunRecord`` (no rclpy import).

Messages are read raw, in the order they were written, and decoded with the same codecs the
lockstep nodes use (``quad_ros.codecs``), so a bag is read exactly as the graph carried it and
a message the nodes would reject is skipped here too.  Per step topic only the run's own step
sequence is kept (``quad_common.steps``): stale or repeated copies, copies a foreign publisher
sent ahead of the run, malformed messages and stamps off the step grid or after the run's last
step are skipped and counted per topic, and
``record.meta['completeness']`` says whether every step topic holds exactly steps ``0..N``
once (``check_complete`` turns an incomplete run into a one-line ``IncompleteRun``).  An
optional topic (``graph.optional_topics``: the observers' estimates, which only sinks read)
with no message at all is *absent* (``record.meta['absent_topics']``, no rows), not a gap.

Topic names: those the recorder resolved, remaps included (custom data
``quad_eso_mpc.topics``); in a bag without them (older recorders, a truncated file) the
default names under the detected namespace, and where one is missing the one topic of the
same type whose name ends in the topic's relative name.

Storage: complete MCAP files through the ``mcap`` library; sqlite3 bags through ``sqlite3``
(in insertion order); truncated MCAP files (a killed recorder) through ``mcap_salvage`` when
``recover`` is true.  A complete MCAP file's CRCs are checked first (``mcap_integrity``): a
corrupt chunk is a one-line ``BagError``, or with ``recover`` dropped and named.
"""
from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

from quad_common import graph, records, topics
from quad_common.layouts import MessageError
from quad_common.steps import (
    Completeness,
    StepSequence,
    absent_topics,
    completeness,
    step_count,
)
from quad_ros import codecs

from . import mcap_integrity, mcap_salvage
from .bag_writer import PARAMETERS_KEY, RECORDER_KEY, RUN_KEY, RUN_METADATA, TOPICS_KEY, BagError

Messages = Callable[[set[str]], Iterator[tuple[str, int, bytes]]]


class IncompleteRun(BagError):
    """The bag does not hold exactly one complete run; ``completeness`` says what is wrong."""

    def __init__(self, report: Completeness) -> None:
        super().__init__(report.reason())
        self.report = report


@dataclass
class _Source:
    """A bag opened for reading: topic types, raw messages in write order, custom data."""

    topics: dict[str, str]                # topic -> msgtype
    counts: dict[str, int]
    custom: dict[str, str]
    storage: str
    truncated: bool
    messages: Messages                    # wanted topics -> (topic, t_ns, raw) in write order
    close: Callable[[], None] = lambda: None
    warnings: list[str] = field(default_factory=list)
    bad_chunks: list[str] = field(default_factory=list)   # dropped by recover (one line each)


def _custom_from_metadata_text(text: str) -> dict[str, str]:
    """``custom_data`` of a rosbag2 metadata document (metadata.yaml or MCAP 'rosbag2')."""
    import yaml
    try:
        info = yaml.safe_load(text) or {}
        info = info.get('rosbag2_bagfile_information', info)
        return {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}
    except Exception:
        return {}


def _storage_files(path: Path) -> list[Path]:
    return sorted(list(path.glob('*.mcap')) + list(path.glob('*.db3')))


def _open_mcap(path: Path) -> _Source:
    """A complete MCAP file, through the ``mcap`` library."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, make_reader

    handle = path.open('rb')
    try:
        reader = make_reader(handle)
        summary = reader.get_summary()
        if summary is None:
            raise BagError(f'corrupt bag: {path} has no MCAP summary')
        custom: dict[str, str] = {}
        for meta in reader.iter_metadata():
            if meta.name == 'rosbag2' and 'serialized_metadata' in meta.metadata:
                custom = {**custom, **_custom_from_metadata_text(
                    meta.metadata['serialized_metadata'])}
            elif meta.name == RUN_METADATA:   # written at open; the values at close win
                custom = {**meta.metadata, **custom}
    except BagError:
        handle.close()
        raise
    except (McapError, OSError, ValueError, EOFError) as err:
        handle.close()
        raise BagError(f'corrupt bag: {path}: {err}') from None
    schema_names = {sid: s.name for sid, s in summary.schemas.items()}
    chans = {cid: (c.topic, schema_names.get(c.schema_id, '')) for cid, c in
             summary.channels.items()}
    counts: dict[str, int] = {}
    stats = summary.statistics
    for cid, (topic, _) in chans.items():
        n = stats.channel_message_counts.get(cid, 0) if stats else 0
        counts[topic] = counts.get(topic, 0) + n

    def messages(wanted: set[str]) -> Iterator[tuple[str, int, bytes]]:
        # A stream over the file in write order, one chunk in memory at a time.  (The seeking
        # reader with log_time_order=False reads and splits every chunk before it yields the
        # first message, so it holds the whole bag: 6 KB per step of the paper scenario.)
        try:
            handle.seek(0)
            stream = NonSeekingReader(handle)
            for _schema, channel, msg in stream.iter_messages(topics=wanted,
                                                              log_time_order=False):
                yield channel.topic, msg.log_time, msg.data
        except (McapError, ValueError, EOFError, OSError) as err:
            raise BagError(f'corrupt bag: {path}: {err}') from None

    return _Source({t: ty for t, ty in chans.values()}, counts, custom, 'mcap', False, messages,
                   handle.close)


def _open_sqlite(db: Path) -> _Source:
    """A rosbag2 sqlite3 file, messages in insertion (write) order."""
    try:
        con = sqlite3.connect(f'file:{db}?mode=ro', uri=True)
        rows = con.execute('SELECT id, name, type FROM topics').fetchall()
        counts = dict(con.execute('SELECT t.name, COUNT(m.id) FROM topics t LEFT JOIN messages m '
                                  'ON m.topic_id = t.id GROUP BY t.id').fetchall())
    except sqlite3.Error as err:
        raise BagError(f'corrupt bag: {db}: {err}') from None
    names = {tid: name for tid, name, _ in rows}

    def messages(wanted: set[str]) -> Iterator[tuple[str, int, bytes]]:
        ids = [tid for tid, name in names.items() if name in wanted]
        if not ids:
            return
        marks = ','.join('?' * len(ids))
        try:
            for tid, t_ns, data in con.execute(
                    f'SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({marks}) '
                    'ORDER BY id', ids):
                yield names[tid], t_ns, bytes(data)
        except sqlite3.Error as err:
            raise BagError(f'corrupt bag: {db}: {err}') from None

    return _Source({name: ty for _, name, ty in rows}, counts, {}, 'sqlite3', False, messages,
                   con.close)


def _open_salvaged(mcap_path: Path, recover: bool, custom: dict[str, str],
                   integrity: mcap_integrity.Integrity | None = None) -> _Source:
    """The complete messages of a truncated MCAP file, or the sound chunks of a corrupt one
    (``integrity`` says what is wrong); only with ``recover``."""
    if integrity is not None and not recover:
        raise BagError(f'corrupt bag: {mcap_path.name}: {integrity.line()} (keep the sound '
                       'chunks with recover=True / quad-analyze --recover)')
    scan = mcap_salvage.scan_mcap(mcap_path, integrity.chunks if integrity else None)
    if scan.stop_reason.startswith('not an MCAP'):
        raise BagError(f'not a bag: {mcap_path} is not an MCAP file')
    n = len(scan.messages)
    what = (f'{mcap_path.name}: {scan.stop_reason or "file ends without the MCAP footer"}; '
            f'{n} complete message{"s" if n != 1 else ""} recoverable')
    if not recover or n == 0:
        hint = '' if n == 0 else ' (read it anyway with recover=True / quad-analyze --recover)'
        raise BagError(f'truncated bag (writer did not close it): {what}{hint}')
    chans = {cid: (topic, scan.schemas.get(sid, ('', '', ''))[0])
             for cid, (topic, sid) in scan.channels.items()}
    counts: dict[str, int] = {}
    for cid, _t, _d in scan.messages:
        if cid in chans:
            counts[chans[cid][0]] = counts.get(chans[cid][0], 0) + 1
    if not custom:
        text = scan.metadata.get('rosbag2', {}).get('serialized_metadata')
        custom = _custom_from_metadata_text(text) if text else {}
    custom = {**scan.metadata.get(RUN_METADATA, {}), **custom}  # written at open

    def messages(wanted: set[str]) -> Iterator[tuple[str, int, bytes]]:
        for cid, t_ns, raw in scan.messages:
            topic = chans.get(cid, ('', ''))[0]
            if topic in wanted:
                yield topic, t_ns, raw

    src = _Source({t: ty for t, ty in chans.values()}, counts, custom, 'mcap',
                  not scan.complete, messages, bad_chunks=list(scan.bad_chunks))
    src.warnings += [f'corrupt bag: {mcap_path.name}: {b}' for b in scan.bad_chunks]
    if not scan.complete:
        src.warnings.append(f'truncated bag (writer did not close it): {what}; analysing the '
                            'recovered messages only')
    return src


def _open_checked(path: Path, recover: bool, custom: dict[str, str]) -> _Source:
    """A complete MCAP file whose CRCs are checked first (``mcap_integrity``)."""
    integrity = mcap_integrity.check_mcap(path)
    if integrity.sound:
        return _open_mcap(path)
    return _open_salvaged(path, recover, custom, integrity)


def _open_source(path: Path, recover: bool) -> _Source:
    if not path.exists():
        raise BagError(f'no such bag: {path}')
    if path.is_dir():
        files = _storage_files(path)
        meta_path = path / 'metadata.yaml'
        if not files:
            raise BagError(f'not a bag: {path} has no .mcap or .db3 file')
        if len(files) > 1:
            raise BagError(f'bag {path} is split into {len(files)} files; this reader takes '
                           'one storage file')
        custom = {}
        if meta_path.exists():
            try:
                custom = _custom_from_metadata_text(meta_path.read_text('utf-8'))
            except (OSError, UnicodeDecodeError):
                custom = {}
        f = files[0]
        if f.stat().st_size == 0:
            raise BagError(f'empty bag: {f} is an empty file (writer never wrote to it)')
        if f.suffix == '.db3':
            src = _open_sqlite(f)
        elif not mcap_salvage.has_footer(f):
            return _open_salvaged(f, recover, custom)
        else:
            src = _open_checked(f, recover, custom)
        src.custom = {**src.custom, **custom}
        if not meta_path.exists():
            src.warnings.append(f'{path} has no metadata.yaml (the writer did not finish); '
                                'read from the storage file')
        return src
    if path.suffix == '.mcap':
        if path.stat().st_size == 0:
            raise BagError(f'empty bag: {path} is an empty file')
        if not mcap_salvage.has_footer(path):
            return _open_salvaged(path, recover, {})
        return _open_checked(path, recover, {})
    if path.suffix == '.db3':
        return _open_sqlite(path)
    raise BagError(f'not a bag: {path} (expected a rosbag2 folder, an .mcap or a .db3 file)')


def _detect_namespace(topic_types: Mapping[str, str], namespace: str | None) -> str:
    if namespace is not None:
        return namespace.strip('/')
    suffix = '/' + topics.ODOMETRY.name
    found = sorted(t[:-len(suffix)].strip('/') for t, ty in topic_types.items()
                   if t.endswith(suffix) and ty == topics.ODOMETRY.type
                   and not t.endswith('/' + topics.GROUND_TRUTH.name))
    if not found:
        shown = ', '.join(sorted(topic_types)) or 'none'
        raise BagError(f"required topic '{topics.ODOMETRY.name}' ({topics.ODOMETRY.type}) "
                       f'missing under any namespace (bag from another robot?); bag topics: '
                       f'{shown}')
    if len(found) > 1:
        raise BagError(f'several vehicles in the bag (namespaces {found}); choose one')
    return found[0]


def _json_object(custom: Mapping[str, str], key: str, warnings: list[str]) -> dict | None:
    if key not in custom:
        return None
    try:
        value = json.loads(custom[key])
    except ValueError as err:
        warnings.append(f'custom data {key} is not valid JSON ({err}); ignored')
        return None
    if not isinstance(value, dict):
        warnings.append(f'custom data {key} is not a JSON object; ignored')
        return None
    return value


def _stored_names(custom: Mapping[str, str], warnings: list[str]
                  ) -> tuple[str, dict[str, str]] | None:
    """(namespace, {key: name}) the recorder stored (``TOPICS_KEY``); None without them."""
    value = _json_object(custom, TOPICS_KEY, warnings)
    if value is None:
        return None
    ns, names = value.get('namespace'), value.get('topics')
    if not (isinstance(ns, str) and isinstance(names, dict)
            and all(isinstance(v, str) and v.startswith('/') for v in names.values())):
        warnings.append(f'custom data {TOPICS_KEY} is not {{namespace, topics: {{key: '
                        'name}}}; ignored')
        return None
    return ns.strip('/'), {str(k): v for k, v in names.items()}


def _by_suffix(topic: topics.Topic, bag_topics: Mapping[str, str], taken: set[str]
               ) -> str | None:
    """The one bag topic of ``topic``'s type named ``.../<its relative name>`` (not the name
    of a longer topic ending the same way, e.g. ground_truth/odometry for odometry, nor one
    ``taken`` by another topic); None if there is none or several."""
    suffix = '/' + topic.name.lstrip('/')
    longer = ['/' + t.name for t in topics.STEP_TOPICS
              if t is not topic and ('/' + t.name).endswith(suffix)]
    found = [n for n, ty in bag_topics.items() if ty == topic.type and n.endswith(suffix)
             and n not in taken and not any(n.endswith(x) for x in longer)]
    return found[0] if len(found) == 1 else None


def _topic_names(bag_topics: Mapping[str, str], custom: Mapping[str, str],
                 namespace: str | None, warnings: list[str]) -> tuple[str, dict[str, str]]:
    """(namespace, {step topic key: name in the bag}).

    The recorder's own names (remaps included) when it stored them and ``namespace`` is not
    another one; else the default names under ``namespace`` or the detected one, and, unless
    ``namespace`` was given, for a default name the bag lacks the one topic of the same type
    and name suffix (``_by_suffix``)."""
    stored = _stored_names(custom, warnings)
    if stored is not None and (namespace is None or namespace.strip('/') == stored[0]):
        ns, given = stored
        return ns, {t.key: given.get(t.key, topics.resolved(t, ns)) for t in topics.STEP_TOPICS}
    ns = _detect_namespace(bag_topics, namespace)
    names = {t.key: topics.resolved(t, ns) for t in topics.STEP_TOPICS}
    if namespace is None:
        taken = {n for n in names.values() if n in bag_topics}
        for t in topics.STEP_TOPICS:
            if names[t.key] in bag_topics:
                continue
            found = _by_suffix(t, bag_topics, taken)
            if found is not None:
                warnings.append(f'{names[t.key]} missing: {found} (the one {t.type} named '
                                f'.../{t.name}) read in its place')
                names[t.key] = found
                taken.add(found)
    return ns, names


def _run_grid(parameters: dict | None) -> tuple[float, int | None]:
    """(dt, last step) from the stored parameters; (0.01, None) without them."""
    p = parameters or {}
    dt = p.get('time_step')
    if not isinstance(dt, (int, float)) or isinstance(dt, bool) or not dt > 0:
        return 0.01, None
    duration = p.get('duration')
    if not isinstance(duration, (int, float)) or isinstance(duration, bool) or duration < 0:
        return float(dt), None
    return float(dt), step_count(duration, dt)


def read_bag(path: str | Path, *, namespace: str | None = None, recover: bool = False,
             time_step: float | None = None, last_step: int | None = None) -> records.RunRecord:
    """Read a bag of the graph into a ``RunRecord`` of the run's own step sequence.

    ``namespace`` defaults to the recorder's (stored with its topic names, see the module
    docstring) or to the one found in the bag (the prefix of its ``odometry`` topic).
    The step grid comes from the stored parameters (``time_step``, ``duration``) unless given;
    a bag without them is read on the 0.01 s grid up to its last step.  Stamps are ``k dt``,
    rows the topics' named step types.  ``record.meta`` holds ``parameters``, ``run`` and
    ``recorder`` (custom data, when present), ``path``, ``name``, ``namespace``, ``storage``,
    ``message_counts``, ``truncated``, ``warnings``, ``time_step``, ``last_step``,
    ``topics`` (step topic key -> the name read), ``absent_topics`` (the sorted names of the
    optional topics without any message: left out of the completeness check, their rows empty)
    and ``completeness`` (``Completeness.as_dict``).  A truncated MCAP file raises
    ``BagError`` unless ``recover`` is true.
    """
    path = Path(path)
    src = _open_source(path, recover)
    warnings = list(src.warnings)
    parameters = _json_object(src.custom, PARAMETERS_KEY, warnings)
    dt, stored_last = _run_grid(parameters)
    dt = time_step or dt
    last = last_step if last_step is not None else stored_last
    try:
        ns, names = _topic_names(src.topics, src.custom, namespace, warnings)
        optional = {names[t.key] for t in graph.optional_topics()}
        wanted: dict[str, topics.Topic] = {}
        stand_ins: dict[str, str] = {}
        for topic in topics.STEP_TOPICS:
            name = names[topic.key]
            if name not in src.topics and topic in topics.STAND_INS:
                stand = topics.STAND_INS[topic]
                stand_ins[topic.key] = stand.key
                warnings.append(f'{name} missing (a bag from before it existed): '
                                f'{names[stand.key]} stands in for it')
                continue
            if name not in src.topics and name in optional:
                continue                      # absent (below)
            if name not in src.topics:
                raise BagError(f'required topic {name} missing (bag from another robot?)')
            if src.topics[name] != topic.type:
                raise BagError(f'topic {name} has type {src.topics[name]}, expected {topic.type}')
            wanted[name] = topic
        builder = records.RecordBuilder(step=dt)
        decoders = {name: codecs.sink_decoder(t, dt) for name, t in wanted.items()}
        adders = {name: builder.step_appender(t.key) for name, t in wanted.items()}
        sequences = {name: StepSequence(last_step=last) for name in wanted}
        for name, _t_ns, raw in src.messages(set(wanted)):
            seq = sequences[name]
            try:
                k, value = decoders[name](raw)
            except (MessageError, ValueError, OverflowError):
                seq.reject('malformed')
                continue
            if seq.offer(k, raw, value):
                adders[name](k, value)
        for name, seq in sequences.items():   # messages after a gap, in step order
            for k, value in seq.finish():
                adders[name](k, value)
    finally:
        src.close()

    if not any(s.accepted for s in sequences.values()):
        raise BagError(f'empty bag: {path} holds no readable messages on the step topics')
    if last is None:
        last = max(s.next for s in sequences.values()) - 1
        warnings.append(f'no run parameters in the bag: assumed dt = {dt:g} s and the last '
                        f'step {last} seen')
    absent = absent_topics(sequences, optional)
    report = completeness({n: s for n, s in sequences.items() if n not in absent}, last)
    for name, counts in report.skipped.items():
        if counts:
            what = ', '.join(f'{n} {reason}' for reason, n in sorted(counts.items()))
            warnings.append(f'{name}: skipped {what} message(s) that are not part of the run')
    meta: dict[str, Any] = {
        'path': str(path), 'name': path.stem if path.is_file() else path.name,
        'namespace': ns, 'storage': src.storage, 'message_counts': dict(src.counts),
        'truncated': src.truncated, 'bad_chunks': src.bad_chunks, 'warnings': warnings,
        'time_step': dt, 'last_step': last,
        'topics': names, 'absent_topics': absent, 'completeness': report.as_dict(),
    }
    if parameters is not None:
        meta['parameters'] = parameters
    for key, target in ((RUN_KEY, 'run'), (RECORDER_KEY, 'recorder')):
        value = _json_object(src.custom, key, warnings)
        if value is not None:
            meta[target] = value
    record = builder.build(meta)
    for absent_key, stand_key in stand_ins.items():
        record.stamps[absent_key] = record.stamps[stand_key].copy()
        record.data[absent_key] = record.data[stand_key].copy()
    return record


def check_complete(record: records.RunRecord) -> None:
    """Raise ``IncompleteRun`` unless the record read back holds one complete run."""
    info = record.meta.get('completeness')
    if info is None or info.get('complete', False):
        return
    raise IncompleteRun(Completeness(info['last_step'], info['missing'], info['conflicts'],
                                     info['skipped']))


__all__ = ['BagError', 'IncompleteRun', 'check_complete', 'read_bag']
