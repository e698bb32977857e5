"""Salvage of truncated or corrupt MCAP files: a record-by-record scan that keeps every
complete message of every sound chunk.

A recorder that is killed leaves an MCAP file without its summary and footer, often cut inside
a chunk.  The ``mcap`` library reads complete files (``bag_reader`` uses it) and a stream
reader stops at the first cut chunk; this scanner also recovers the complete messages inside
a partly written uncompressed chunk, which is where the last seconds of a killed run are.
A chunk whose ``uncompressed_crc`` (when not 0) does not match its records is dropped whole
and named in ``McapScan.bad_chunks``; given the chunk ranges of a sound summary
(``mcap_integrity``), a corrupt record header does not end the scan: it resumes at the next
chunk.  Format: the MCAP specification (https://mcap.dev/spec), records = opcode u8,
length u64, body; little endian.
"""
from __future__ import annotations

import bisect
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

MAGIC = b'\x89MCAP0\r\n'


@dataclass
class McapScan:
    """What a record-by-record scan of an MCAP file found."""

    schemas: dict[int, tuple[str, str, str]] = field(default_factory=dict)  # id: name, enc, text
    channels: dict[int, tuple[str, int]] = field(default_factory=dict)      # id: topic, schema
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)    # channel, t_ns, data
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    channel_metadata: dict[int, dict[str, str]] = field(default_factory=dict)
    bad_chunks: list[str] = field(default_factory=list)  # one line each: bytes, times, why
    chunk_count: int = 0        # chunk records met at the top level, sound or not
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


def _bad_chunk(scan: McapScan, start: int, end: int, reason: str,
               times: tuple[int, int] | None = None) -> None:
    when = f', messages at t = {times[0] * 1e-9:.2f}-{times[1] * 1e-9:.2f} s' if times else ''
    scan.bad_chunks.append(f'chunk {scan.chunk_count} (bytes {start}-{end}{when}) {reason}: '
                           'dropped')


def _scan_records(buf: _Buf, scan: McapScan, top: bool,
                  chunks: dict[int, tuple[int, int, int]] | None = None) -> None:
    """Parse records from ``buf``; a record cut short ends the scan (partial chunk records of
    an uncompressed chunk are parsed as far as they go).  ``chunks`` (top level only): start
    byte -> (end byte, first and last log time) of every chunk a sound summary indexes."""
    starts = sorted(chunks) if chunks else []
    while buf.p < len(buf.b):
        start = buf.p
        try:
            op = buf.raw(1)[0]
            length = buf.u64()
        except EOFError:
            scan.stop_reason = 'file ends inside a record header'
            return
        body_start = buf.p
        if chunks:  # resynchronise on the summary's chunk boundaries
            if start in chunks:
                scan.chunk_count += 1
                end, first, last = chunks[start]
                if op != 0x06 or body_start + length != end:
                    _bad_chunk(scan, start, end, 'has a corrupt record header', (first, last))
                    buf.p = end
                    continue
            else:
                i = bisect.bisect_right(starts, start)
                if i < len(starts) and body_start + length > starts[i]:
                    scan.bad_chunks.append(f'bytes {start}-{starts[i]}: a corrupt record '
                                           f'(opcode 0x{op:02x}) before a chunk: skipped')
                    buf.p = starts[i]
                    continue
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
                rec.string()  # message encoding
                scan.channel_metadata[cid] = rec.str_map()
            elif op == 0x05:
                cid, _seq, log_time, _pub = rec.u16(), rec.u32(), rec.u64(), rec.u64()
                scan.messages.append((cid, log_time, rec.b[rec.p:]))
            elif op == 0x06 and top:
                if not chunks:
                    scan.chunk_count += 1
                times = (rec.u64(), rec.u64())
                size, crc = rec.u64(), rec.u32()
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
                records = _decompress(payload, compression, size)
                if crc and zlib.crc32(records) != crc:
                    _bad_chunk(scan, start, buf.p, f'fails its CRC (stored 0x{crc:08x}, '
                               f'computed 0x{zlib.crc32(records):08x})', times)
                    continue
                _scan_records(_Buf(records), scan, top=False)
            elif op == 0x0C:
                name = rec.string()
                scan.metadata[name] = rec.str_map()
            elif op == 0x02 and top:
                scan.complete = buf.b[buf.p:buf.p + 8] == MAGIC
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


def scan_mcap(path: str | Path,
              chunks: dict[int, tuple[int, int, int]] | None = None) -> McapScan:
    """Scan an MCAP file record by record, keeping every complete message of every sound
    chunk found (``chunks``: see ``_scan_records``)."""
    data = Path(path).read_bytes()
    scan = McapScan()
    if not data.startswith(MAGIC):
        scan.stop_reason = 'not an MCAP file (bad magic)'
        return scan
    buf = _Buf(data)
    buf.p = len(MAGIC)
    _scan_records(buf, scan, top=True, chunks=chunks)
    if not scan.complete and not scan.stop_reason:
        scan.stop_reason = 'file ends without the MCAP footer'
    return scan



def has_footer(path: Path) -> bool:
    """True if the file starts and ends with the MCAP magic (the writer closed it)."""
    size = path.stat().st_size
    if size < 2 * len(MAGIC) + 9:
        return False
    with path.open('rb') as f:
        head = f.read(8)
        f.seek(-8, 2)
        tail = f.read(8)
    return head == MAGIC and tail == MAGIC
