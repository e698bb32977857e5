"""The MCAP file of a bag, written record by record (the rosbags ``Writer``'s storage plugin).

Format: the MCAP specification, https://mcap.dev/spec (records = opcode u8, length u64, body;
little endian; strings and byte arrays prefixed by a u32 length, maps by their u32 byte size).
What this writer adds to the rosbags MCAP storage it replaces, as rosbag2's MCAP storage does:

* CRC-32 everywhere the spec has one: each Chunk's ``uncompressed_crc`` (of its records),
  DataEnd's ``data_section_crc`` (of every byte from the leading magic up to DataEnd) and the
  Footer's ``summary_crc`` (from the summary's first byte up to ``summary_offset_start``);
  a zero CRC means "not available" in the spec, so a reader can check a bag of this writer
  and still read older bags;
* chunks bounded in simulated time: a chunk holds messages whose log times span less than
  ``chunk_span_ns`` (1 s: 100 steps at dt = 0.01 s), at most ``chunk_messages`` messages and
  about ``chunk_bytes`` of records; it is written and flushed to the file once the next
  message falls outside it, so a killed writer loses at most one chunk;
* Schema, Channel and Metadata records outside chunks, written and flushed when they are
  added (the spec allows both places), so a killed writer's file still names every topic and
  holds the metadata written at open (:meth:`McapStorage.write_metadata`);
* a write that fails (a full disk: ENOSPC, EDQUOT, EFBIG) is cut off: the file is truncated
  back to the end of the last whole record, so it ends after a complete chunk, and the
  storage is ``failed``; ``close`` then drops the chunk still in memory and writes the summary
  if it fits, else truncates the file to the end of its data again (no footer: the bag reader
  salvages it, ``quad-analyze --recover``).

Compression is not supported (``CompressionMode.NONE`` only): the recorder writes raw CDR.
"""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from typing import Any, Mapping

MAGIC = b'\x89MCAP0\r\n'
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE = 0x01, 0x02, 0x03, 0x04, 0x05
OP_CHUNK, OP_MESSAGE_INDEX, OP_CHUNK_INDEX = 0x06, 0x07, 0x08
OP_STATISTICS, OP_METADATA, OP_METADATA_INDEX, OP_SUMMARY_OFFSET, OP_DATA_END = \
    0x0B, 0x0C, 0x0D, 0x0E, 0x0F

#: Chunk bounds (see the module docstring).
CHUNK_SPAN_NS = 1_000_000_000
CHUNK_MESSAGES = 4096
CHUNK_BYTES = 1 << 20

_RECORD = struct.Struct('<BQ')                 # opcode, body length
_MESSAGE = struct.Struct('<BQHIQQ')            # record header + channel, sequence, log, publish
_MESSAGE_FIXED = _MESSAGE.size - _RECORD.size  # 22 bytes of a Message body before its data
_CHUNK_HEAD = struct.Struct('<QQQI')           # start, end, uncompressed size, CRC
_INDEX_ENTRY = struct.Struct('<QQ')            # log time, offset in the chunk's records
_U16, _U32, _U64 = struct.Struct('<H'), struct.Struct('<I'), struct.Struct('<Q')


def _string(text: str) -> bytes:
    raw = text.encode('utf-8')
    return _U32.pack(len(raw)) + raw


def _map(items: Mapping[str, str]) -> bytes:
    body = b''.join(_string(k) + _string(v) for k, v in items.items())
    return _U32.pack(len(body)) + body


def record(opcode: int, body: bytes) -> bytes:
    """One MCAP record: opcode, u64 length, body."""
    return _RECORD.pack(opcode, len(body)) + body


class McapStorage:
    """rosbags ``StorageWriter`` for ``<bag>/<bag>.mcap``; see the module docstring.

    ``chunk_span_ns``, ``chunk_messages`` and ``chunk_bytes`` are class attributes, so a test
    or a caller can set them per instance before writing.
    """

    chunk_span_ns = CHUNK_SPAN_NS
    chunk_messages = CHUNK_MESSAGES
    chunk_bytes = CHUNK_BYTES

    def __init__(self, path: Path, compression: Any) -> None:
        if getattr(compression, 'name', 'NONE') != 'NONE':
            raise ValueError(f'MCAP compression {compression!r} is not supported')
        self.path = Path(path) / f'{Path(path).name}.mcap'
        # unbuffered: every record reaches the kernel as it is emitted, so a failed write
        # leaves nothing pending in a buffer and the file can be cut at a record's end
        self._file = self.path.open('xb', buffering=0)
        self._pos = 0
        #: the OSError of a write that failed (None while every write succeeded)
        self.failed: OSError | None = None
        #: the first write that failed, kept after ``close`` (which never raises for it)
        self.write_error: OSError | None = None
        self._crc = 0
        self._schemas: dict[str, int] = {}        # msgtype -> schema id
        self._schema_records: list[bytes] = []
        self._channel_records: list[bytes] = []
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._counts: dict[int, int] = {}
        self._first = 2 ** 64 - 1
        self._last = 0
        self._new_chunk()
        try:
            from importlib.metadata import version
            library = f'quad_recording (rosbags {version("rosbags")})'
        except Exception:  # noqa: BLE001 - the library string is informative only
            library = 'quad_recording'
        self._emit(MAGIC + record(OP_HEADER, _string('ros2') + _string(library)))
        self._file.flush()

    # ---- the file ----------------------------------------------------------------------------
    def _emit(self, data: bytes) -> None:
        if self.failed is not None:
            raise self.failed
        view = memoryview(data)
        try:
            while view:
                view = view[self._file.write(view):]   # a short write: the rest again
        except OSError as err:
            if err.filename is None:
                err.filename = str(self.path)
            self.failed = err
            self.write_error = self.write_error or err
            self._cut(self._pos)
            raise
        self._crc = zlib.crc32(data, self._crc)
        self._pos += len(data)

    def _cut(self, size: int) -> None:
        """Truncate the file to ``size`` bytes (what the bytes of a failed write took is free
        again)."""
        try:
            os.ftruncate(self._file.fileno(), size)
            self._file.seek(size)
        except OSError:
            pass

    def _new_chunk(self) -> None:
        self._records = bytearray()
        self._index: dict[int, list[tuple[int, int]]] = {}
        self._n = 0
        self._start = 2 ** 64 - 1
        self._end = 0

    # ---- the StorageWriter protocol ------------------------------------------------------------
    def add_msgtype(self, connection: Any) -> None:
        """A Schema record for the connection's message type (once per type)."""
        if connection.msgtype in self._schemas:
            return
        sid = len(self._schemas) + 1
        self._schemas[connection.msgtype] = sid
        fmt = getattr(connection.msgdef.format, 'name', 'MSG')
        body = (_U16.pack(sid) + _string(connection.msgtype)
                + _string('ros2msg' if fmt == 'MSG' else 'ros2idl')
                + _string(connection.msgdef.data))
        rec = record(OP_SCHEMA, body)
        self._schema_records.append(rec)
        self._emit(rec)
        self._file.flush()

    def add_connection(self, connection: Any, offered_qos_profiles: str) -> None:
        """A Channel record (schema first, if the writer has not added it)."""
        self.add_msgtype(connection)
        body = (_U16.pack(connection.id) + _U16.pack(self._schemas[connection.msgtype])
                + _string(connection.topic) + _string(connection.ext.serialization_format)
                + _map({'offered_qos_profiles': offered_qos_profiles}))
        rec = record(OP_CHANNEL, body)
        self._channel_records.append(rec)
        self._counts[connection.id] = 0
        self._emit(rec)
        self._file.flush()

    def write(self, connection: Any, timestamp: int, data: bytes | memoryview) -> None:
        """Append one Message record to the open chunk (first closing it if this message would
        take it past one of its bounds)."""
        t = timestamp
        if self._n and (self._n >= self.chunk_messages
                        or len(self._records) >= self.chunk_bytes
                        or max(t, self._end) - min(t, self._start) >= self.chunk_span_ns):
            self.flush_chunk()
        records = self._records
        cid = connection.id
        entries = self._index.get(cid)
        if entries is None:
            entries = self._index[cid] = []
        entries.append((t, len(records)))
        records += _MESSAGE.pack(OP_MESSAGE, _MESSAGE_FIXED + len(data), cid, 0, t, t)
        records += data
        self._n += 1
        if t < self._start:
            self._start = t
        if t > self._end:
            self._end = t
        self._counts[cid] += 1

    def write_metadata(self, name: str, items: Mapping[str, str]) -> None:
        """A Metadata record, written to the file and flushed now (between chunks)."""
        rec = record(OP_METADATA, _string(name) + _map(items))
        self._metadata_indexes.append(record(
            OP_METADATA_INDEX, _U64.pack(self._pos) + _U64.pack(len(rec)) + _string(name)))
        self._emit(rec)
        self._file.flush()

    def flush_chunk(self) -> None:
        """Write the open chunk (Chunk and its MessageIndex records) and flush the file."""
        if not self._n:
            return
        records = bytes(self._records)
        start, end = self._start, self._end
        chunk = record(OP_CHUNK, _CHUNK_HEAD.pack(start, end, len(records), zlib.crc32(records))
                       + _string('') + _U64.pack(len(records)) + records)
        chunk_start = self._pos
        index_start = chunk_start + len(chunk)
        offsets = bytearray()
        indexes = bytearray()
        for cid, entries in self._index.items():
            offsets += _U16.pack(cid) + _U64.pack(index_start + len(indexes))
            body = b''.join(_INDEX_ENTRY.pack(t, off) for t, off in entries)
            indexes += record(OP_MESSAGE_INDEX, _U16.pack(cid) + _U32.pack(len(body)) + body)
        self._emit(chunk + indexes)
        self._file.flush()
        self._chunk_indexes.append(record(
            OP_CHUNK_INDEX,
            _U64.pack(start) + _U64.pack(end) + _U64.pack(chunk_start) + _U64.pack(len(chunk))
            + _U32.pack(len(offsets)) + bytes(offsets) + _U64.pack(len(indexes))
            + _string('') + _U64.pack(len(records)) + _U64.pack(len(records))))
        self._first = min(self._first, start)
        self._last = max(self._last, end)
        self._new_chunk()

    def close(self, version: int, metadata: str) -> None:
        """Last chunk, rosbag2's metadata record, DataEnd, the summary and the footer."""
        del version  # the rosbag2 metadata document carries it
        if self.failed is None:
            try:
                self.flush_chunk()
            except OSError:
                pass                   # ``failed`` is set and the chunk cut off
        if self.failed is not None:
            self.write_error = self.write_error or self.failed
            self._new_chunk()          # its messages could not be written: dropped
            self.failed = None         # the summary may fit in the space the cut freed
        data_end = self._pos
        try:
            self._close_summary(metadata)
        except OSError as err:
            self.write_error = self.write_error or err
            self._cut(data_end)        # no footer: the reader salvages the chunks
            self._file.close()

    def _close_summary(self, metadata: str) -> None:
        self.write_metadata('rosbag2', {'serialized_metadata': metadata})
        self._emit(record(OP_DATA_END, _U32.pack(self._crc)))
        summary_start = self._pos
        self._crc = 0                      # from here: the summary CRC
        groups: list[tuple[int, bytes]] = [
            (OP_SCHEMA, b''.join(self._schema_records)),
            (OP_CHANNEL, b''.join(self._channel_records)),
            (OP_CHUNK_INDEX, b''.join(self._chunk_indexes)),
            (OP_METADATA_INDEX, b''.join(self._metadata_indexes))]
        first = self._first if self._chunk_indexes else 0
        counts = b''.join(_U16.pack(cid) + _U64.pack(n) for cid, n in sorted(self._counts.items()))
        stats = (_U64.pack(sum(self._counts.values())) + _U16.pack(len(self._schema_records))
                 + _U32.pack(len(self._channel_records)) + _U32.pack(0)
                 + _U32.pack(len(self._metadata_indexes)) + _U32.pack(len(self._chunk_indexes))
                 + _U64.pack(first) + _U64.pack(self._last)
                 + _U32.pack(len(counts)) + counts)
        groups.append((OP_STATISTICS, record(OP_STATISTICS, stats)))
        offsets = bytearray()
        for opcode, data in groups:
            if data:
                offsets += record(OP_SUMMARY_OFFSET, bytes([opcode]) + _U64.pack(self._pos)
                                  + _U64.pack(len(data)))
                self._emit(data)
        summary_offset_start = self._pos
        self._emit(bytes(offsets))
        footer = _RECORD.pack(OP_FOOTER, 20) + _U64.pack(summary_start) + _U64.pack(
            summary_offset_start)
        self._emit(footer)
        self._emit(_U32.pack(self._crc) + MAGIC)
        self._file.close()

    def abort(self) -> None:
        """Close without the summary (what is flushed stays readable by salvage)."""
        self._file.close()
