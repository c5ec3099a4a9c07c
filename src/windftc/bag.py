"""Run bags: rosbag2 layout (``metadata.yaml`` + MCAP), written and read without ROS.

A run directory ``bags/<run-id>/`` holds

* ``<run-id>.mcap`` — MCAP with profile ``ros2``, ``ros2msg`` schemas and CDR
  messages (exactly the bytes received on the wire when recorded from the
  graph; the in-process simulator produces the same bytes with
  :mod:`windftc_interfaces.cdr`);
* ``metadata.yaml`` — rosbag2 bag information, version 9, so ``ros2 bag info``
  / ``ros2 bag play`` and the ``rosbags`` library open the directory;
* ``scenario.yaml``, ``params.yaml``, ``run.yaml`` — the validated scenario,
  the parameters that produced the run and the software version.

Offline analysis (:func:`read_run`) reads only this directory.

Writing: :class:`BagWriter` writes the MCAP records itself (per the MCAP
spec) so that the in-process runner can hand over whole arrays
(:meth:`BagWriter.write_arrays`: ~2-3 M messages/s including CDR encoding,
zstd and CRCs, i.e. a 4400 s run in ~2 s) while the live recorder writes
message by message (:meth:`BagWriter.write`, ~0.8 M messages/s, far above what
rclpy delivers).  Both give the same records in log-time order.

Size of a 4400 s run (440 001 samples x 10 topics): ~193 MB, of which 70 MB
are the message indexes (16 bytes per message, uncompressed by the MCAP spec;
rosbags needs them to find a chunk's messages, Foxglove to seek) and ~123 MB
the zstd chunks: the float64 samples compress to ~4 bytes each (measured: no
zstd level or chunk layout does better than 8.4x on these records).

Reading: :func:`read_run` decodes only the requested topics, vectorised,
through the chunk and message indexes (the report reads 4 of 10 topics of a
4400 s run in ~1 s).
"""
from __future__ import annotations

import os
import struct
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import yaml
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import (Channel, ChunkIndex, DataEnd, Footer, Header, Metadata, MetadataIndex,
                          Schema, Statistics, SummaryOffset)

from windftc_interfaces import cdr
from windftc_interfaces.contract import TOPICS, TYPE_HASHES, QosSpec, Topic

MCAP0_MAGIC = b"\x89MCAP0\r\n"

ROSBAG2_VERSION = 9
ROS_DISTRO = "kilted"
SNAPSHOTS = ("scenario.yaml", "params.yaml", "run.yaml")


def _msgdef(msg_type: str) -> str:
    from rosbags.typesys import Stores, get_typestore

    text, _ = get_typestore(Stores.ROS2_KILTED).generate_msgdef(msg_type, ros_version=2)
    return text


def _qos_dict(q: QosSpec) -> dict:
    zero = {"sec": 0, "nsec": 0}
    inf = {"sec": 9223372036, "nsec": 854775807}
    return {
        "history": q.history,
        "depth": q.depth,
        "reliability": q.reliability,
        "durability": q.durability,
        "deadline": inf,
        "lifespan": inf,
        "liveliness": "automatic",
        "liveliness_lease_duration": inf,
        "avoid_ros_namespace_conventions": False,
    } if q else zero


#: MCAP chunk size (uncompressed bytes).  4 MiB: zstd compresses our CDR
#: records equally well at 4 and 16 MiB (measured on the chapter-4 run: 302 B
#: per step at both), a reader holds one 4 MiB chunk in memory at a time, the
#: killed-writer loss is at most one chunk (~1800 steps = 18 s of a run), and a
#: 4400 s run has ~265 chunks (short summary).  Compression is per chunk
#: inside the MCAP, transparent to rosbag2, so ``metadata.yaml`` keeps
#: ``compression_format``/``compression_mode`` empty (those mean file-level
#: compression in rosbag2, as ``ros2 bag record --storage mcap`` writes them).
CHUNK_SIZE = 4 * 1024 * 1024
#: zstd level 1: on our records it compresses as well as level 3 (mcap's
#: default) at ~1.4x the speed (1.1 GB/s vs 0.8 GB/s on one core).
ZSTD_LEVEL = 1

_OP_CHUNK, _OP_MESSAGE_INDEX = 0x06, 0x07
_MSG = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log, publish
_MSG_HDR = _MSG.size  # 31
_REC_DTYPE = [("op", "u1"), ("len", "<u8"), ("ch", "<u2"), ("seq", "<u4"),
              ("log", "<u8"), ("pub", "<u8")]


def _compressor(compression: str, level: Optional[int]):
    if compression == "zstd":
        import zstandard

        c = zstandard.ZstdCompressor(level=ZSTD_LEVEL if level is None else level)
        return c.compress
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.compress
    if compression in ("none", ""):
        return None
    raise ValueError(f"unknown compression '{compression}' (zstd, lz4 or none)")


class _PendingChunk:
    """Records of the chunk being filled by single-message writes."""

    def __init__(self):
        self.buf = bytearray()
        self.index: Dict[int, Tuple[List[int], List[int]]] = {}
        self.tmin: Optional[int] = None
        self.tmax = 0
        self.opened = time.monotonic()


class BagWriter:
    """Write a rosbag2/MCAP run directory.

    The MCAP is written by this class (records per the MCAP spec, version 0,
    profile ``ros2``): schemas and channels at the start of the data section,
    messages in compressed chunks, each followed by its message indexes, and a
    summary (schemas, channels, statistics, chunk and metadata indexes,
    summary offsets).  Every message is indexed: rosbags and Foxglove locate
    messages through the message indexes (a 16-byte entry per message).

    Two ways to write messages, freely mixed:

    * :meth:`write` — one CDR message (the live recorder);
    * :meth:`write_steps` / :meth:`write_many` — whole arrays of fixed-size
      messages, vectorised (the in-process runner): ~10x fewer CPU seconds.

    Parameters
    ----------
    bagdir : path
        Directory to create (must not exist or be empty).
    topics : sequence of Topic
        Contract topics that may be written; more can be added with
        :meth:`add_topic` (e.g. foreign topics seen by the recorder).
    snapshots : mapping of file name -> data
        YAML documents written beside the bag (scenario, parameters, version).
    compression : 'zstd' (default), 'lz4' or 'none'
        MCAP chunk compression.
    chunk_size : uncompressed bytes per chunk (default :data:`CHUNK_SIZE`).
    level : zstd level (default :data:`ZSTD_LEVEL`).
    max_chunk_age : close a chunk once it is this many wall-clock seconds old
        (the live recorder: a SIGKILLed run then loses at most that much; a finished
        chunk is flushed to the OS at once).  None: by size only.
    """

    def __init__(self, bagdir: str | Path, topics: Iterable[Topic] = (),
                 snapshots: Optional[Mapping[str, object]] = None,
                 compression: str = "zstd", chunk_size: int = CHUNK_SIZE,
                 level: Optional[int] = None, crc: bool = True,
                 max_chunk_age: Optional[float] = None):
        self.dir = Path(bagdir)
        self.dir.mkdir(parents=True, exist_ok=True)
        if any(self.dir.glob("*.mcap")):
            raise FileExistsError(f"{self.dir} already holds a bag")
        self.run_id = self.dir.name
        self.path = self.dir / f"{self.run_id}.mcap"
        self._compress = _compressor(compression, level)
        self._compression = "" if self._compress is None else compression
        self.chunk_size = int(chunk_size)
        self.max_chunk_age = max_chunk_age
        self._crc = crc
        self._fh = open(self.path, "wb", buffering=1 << 20)
        self._pos = 0
        self._schema_recs: Dict[str, Schema] = {}
        self._channel_recs: Dict[str, Channel] = {}
        self._channels: Dict[str, int] = {}
        self._meta: Dict[str, dict] = {}
        self._counts: Dict[str, int] = {}
        self._seq: Dict[str, int] = {}
        self._tmin: Optional[int] = None
        self._tmax: Optional[int] = None
        self._chunk_indexes: List[ChunkIndex] = []
        self._metadata_indexes: List[MetadataIndex] = []
        self._pending = _PendingChunk()
        self.closed = False
        self._emit(MCAP0_MAGIC)
        self._record(Header(profile="ros2", library=f"windftc-{_version()}"))
        off = self._pos
        n = self._record(Metadata(name="rosbag2", metadata={"ROS_DISTRO": ROS_DISTRO}))
        self._metadata_indexes.append(MetadataIndex(offset=off, length=n, name="rosbag2"))
        for t in topics:
            self.add_topic(t.name, t.msg_type, t.qos)
        for name, data in (snapshots or {}).items():
            self.write_snapshot(name, data)

    # ------------------------------------------------------------------ low level
    def _emit(self, data) -> None:
        self._fh.write(data)
        self._pos += len(data)

    def _record(self, rec) -> int:
        b = RecordBuilder()
        rec.write(b)
        data = b.end()
        self._emit(data)
        return len(data)

    def write_snapshot(self, name: str, data: object) -> None:
        with open(self.dir / name, "w") as fh:
            yaml.safe_dump(data, fh, sort_keys=False)

    def add_topic(self, name: str, msg_type: str, qos: Optional[QosSpec] = None,
                  type_hash: Optional[str] = None) -> None:
        if name in self._channels:
            return
        if msg_type not in self._schema_recs:
            sch = Schema(id=len(self._schema_recs) + 1, name=msg_type, encoding="ros2msg",
                         data=_msgdef(msg_type).encode())
            self._schema_recs[msg_type] = sch
            self._record(sch)
        qos_list = [_qos_dict(qos)] if qos else []
        type_hash = type_hash or TYPE_HASHES.get(msg_type, "")
        ch = Channel(id=len(self._channel_recs) + 1, topic=name, message_encoding="cdr",
                     schema_id=self._schema_recs[msg_type].id,
                     metadata={"offered_qos_profiles": yaml.safe_dump(qos_list, sort_keys=False),
                               "topic_type_hash": type_hash})
        self._channel_recs[name] = ch
        self._record(ch)  # before any chunk that holds its messages
        self._channels[name] = ch.id
        self._meta[name] = {"name": name, "type": msg_type, "serialization_format": "cdr",
                            "offered_qos_profiles": qos_list, "type_description_hash": type_hash}
        self._counts[name] = 0
        self._seq[name] = 0

    def _span(self, lo: int, hi: int) -> None:
        if self._tmin is None or lo < self._tmin:
            self._tmin = lo
        if self._tmax is None or hi > self._tmax:
            self._tmax = hi

    def _write_chunk(self, records, tmin: int, tmax: int,
                     index: Mapping[int, Tuple[np.ndarray, np.ndarray]]) -> None:
        """One Chunk record + its Message Index records + a Chunk Index entry."""
        raw = memoryview(records).cast("B")
        usize = raw.nbytes
        crc = zlib.crc32(raw) if self._crc else 0
        data = self._compress(raw) if self._compress is not None else raw
        comp = self._compression.encode()
        body_len = 8 + 8 + 8 + 4 + 4 + len(comp) + 8 + len(data)
        start = self._pos
        self._emit(struct.pack("<BQQQQI", _OP_CHUNK, body_len, tmin, tmax, usize, crc)
                   + struct.pack("<I", len(comp)) + comp + struct.pack("<Q", len(data)))
        self._emit(data)
        chunk_len = self._pos - start
        offsets = {}
        for ch in sorted(index):
            times, offs = index[ch]
            n = len(times)
            offsets[ch] = self._pos
            ent = np.empty((n, 2), dtype="<u8")
            ent[:, 0] = times
            ent[:, 1] = offs
            self._emit(struct.pack("<BQHI", _OP_MESSAGE_INDEX, 2 + 4 + 16 * n, ch, 16 * n))
            self._emit(ent.tobytes())
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=tmin, message_end_time=tmax, chunk_start_offset=start,
            chunk_length=chunk_len, message_index_offsets=offsets,
            message_index_length=self._pos - start - chunk_len, compression=self._compression,
            compressed_size=len(data), uncompressed_size=usize))
        # a finished chunk reaches the OS at once: a killed writer loses only the pending one
        self._fh.flush()

    def _flush_pending(self) -> None:
        p = self._pending
        if not p.buf:
            return
        index = {ch: (np.asarray(ts, dtype=np.uint64), np.asarray(os_, dtype=np.uint64))
                 for ch, (ts, os_) in p.index.items()}
        self._write_chunk(p.buf, p.tmin, p.tmax, index)
        self._pending = _PendingChunk()

    # ------------------------------------------------------------------ messages
    def write(self, topic: str, t_ns: int, data: bytes, publish_ns: Optional[int] = None) -> None:
        """Write one CDR message; ``t_ns`` is the receive/log time (sim time in ns)."""
        ch = self._channels[topic]
        p = self._pending
        off = len(p.buf)
        seq = self._seq[topic]
        p.buf += _MSG.pack(5, 22 + len(data), ch, seq & 0xFFFFFFFF, t_ns,
                           t_ns if publish_ns is None else publish_ns)
        p.buf += data
        ix = p.index.get(ch)
        if ix is None:
            ix = p.index[ch] = ([], [])
        ix[0].append(t_ns)
        ix[1].append(off)
        if p.tmin is None or t_ns < p.tmin:
            p.tmin = t_ns
        if t_ns > p.tmax:
            p.tmax = t_ns
        self._seq[topic] = seq + 1
        self._counts[topic] += 1
        if self._tmin is None or t_ns < self._tmin:
            self._tmin = t_ns
        if self._tmax is None or t_ns > self._tmax:
            self._tmax = t_ns
        if len(p.buf) >= self.chunk_size or (
                self.max_chunk_age is not None and time.monotonic() - p.opened >= self.max_chunk_age):
            self._flush_pending()

    def write_steps(self, log_ns, messages: Sequence[Tuple[str, np.ndarray]],
                    publish_ns=None) -> None:
        """Write N steps at once: at step ``i`` one message on each topic, in the given order.

        Parameters
        ----------
        log_ns : (N,) int
            Log (= publish) time of step ``i`` in ns, non-decreasing.
        messages : sequence of ``(topic_name, rows)``
            ``rows`` a uint8 array (N, size_topic): row ``i`` is the CDR message
            of step ``i`` (e.g. from :func:`windftc_interfaces.cdr.encode_joint_state_many`).

        The file holds exactly what ``for i: for (name, rows): write(name,
        log_ns[i], rows[i].tobytes())`` would write (same records, order,
        sequence numbers, indexes), only chunk boundaries may differ.
        """
        specs = []
        for name, rows in messages:
            rows = np.asarray(rows, dtype=np.uint8)
            if rows.ndim != 2:
                raise ValueError(f"{name}: rows must be a 2-D uint8 array (N, size)")
            specs.append((name, rows.shape[1], rows.shape[0],
                          lambda a, b, out, rows=rows: out.__setitem__(Ellipsis, rows[a:b])))
        self._steps(log_ns, publish_ns, specs)

    def _steps(self, log_ns, publish_ns, specs) -> None:
        """Bulk engine: ``specs`` = [(topic, message_size, n, fill(a, b, out))]."""
        log = np.ascontiguousarray(log_ns, dtype=np.int64).reshape(-1)
        pub = log if publish_ns is None else np.ascontiguousarray(publish_ns, dtype=np.int64)
        n = log.size
        if n == 0 or not specs:
            return
        if n > 1 and np.any(np.diff(log) < 0):
            raise ValueError("write_steps: log times must be non-decreasing")
        if pub.shape != log.shape:
            raise ValueError("publish_ns must have the shape of log_ns")
        fields = []
        for j, (name, size, rows_n, _fill) in enumerate(specs):
            if rows_n != n:
                raise ValueError(f"{name}: {rows_n} messages for {n} steps")
            if name not in self._channels:
                raise KeyError(f"topic {name} was not added to the bag")
            fields.append((f"m{j}", _REC_DTYPE + [("data", "u1", (size,))]))
        self._flush_pending()
        step = np.dtype(fields)
        per_chunk = max(1, self.chunk_size // step.itemsize)
        field_off = [step.fields[f"m{j}"][1] for j in range(len(specs))]
        rec_all = np.empty(min(n, per_chunk), dtype=step)
        for a in range(0, n, per_chunk):
            b = min(n, a + per_chunk)
            m = b - a
            rec = rec_all[:m]
            index = {}
            local = np.arange(m, dtype=np.uint64) * np.uint64(step.itemsize)
            for j, (name, size, _n, fill) in enumerate(specs):
                ch = self._channels[name]
                r = rec[f"m{j}"]
                r["op"] = 5
                r["len"] = 22 + size
                r["ch"] = ch
                seq0 = self._seq[name] + a
                r["seq"] = np.arange(seq0, seq0 + m, dtype=np.int64) & 0xFFFFFFFF
                r["log"] = log[a:b]
                r["pub"] = pub[a:b]
                fill(a, b, r["data"])
                index[ch] = (log[a:b], local + np.uint64(field_off[j]))
            self._write_chunk(rec, int(log[a]), int(log[b - 1]), index)
        for name, _size, _n, _fill in specs:
            self._seq[name] += n
            self._counts[name] += n
        self._span(int(log[0]), int(log[-1]))

    def write_many(self, topic: str, log_ns, rows: np.ndarray, publish_ns=None) -> None:
        """Write N fixed-size messages of one topic: ``rows`` uint8 (N, size), ``log_ns`` (N,).

        Messages of different topics written this way are in separate chunks
        whose time ranges overlap; MCAP readers (rosbags, mcap, ros2 bag) merge
        them by log time.  Prefer :meth:`write_steps` when all topics share
        the stamps, which keeps the file in log-time order.
        """
        self.write_steps(log_ns, [(topic, rows)], publish_ns)

    def write_arrays(self, times, arrays: Mapping[str, np.ndarray], clock: bool = True) -> None:
        """Encode and write N steps of contract vector topics (what the in-process runner records).

        Parameters
        ----------
        times : (N,) float
            Sample times in s (quantised to ns as :func:`windftc_interfaces.cdr.split_time`).
        arrays : mapping contract key -> (N, n_channels) float array
            In the order the messages of one step are written (e.g. ``STEP_TOPICS``).
        clock : also write ``/clock`` first in every step (as the runner does).
        """
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        n = t.size
        specs = []
        if clock:
            specs.append((TOPICS["clock"].name, cdr.CLOCK_SIZE, n,
                          lambda a, b, out: cdr.encode_clock_many(t[a:b], out=out)))
        for key, vals in arrays.items():
            c = cdr.codec(TOPICS[key].channel_names)
            v = np.asarray(vals, dtype=np.float64).reshape(n, -1)
            specs.append((TOPICS[key].name, c.size, v.shape[0],
                          lambda a, b, out, c=c, v=v: c.encode_many(t[a:b], v[a:b], out=out)))
        self._steps(cdr.time_ns_many(t), None, specs)

    @property
    def message_count(self) -> int:
        return sum(self._counts.values())

    def close(self) -> Path:
        """Finish the MCAP (summary, index) and write ``metadata.yaml``. Idempotent."""
        if self.closed:
            return self.dir
        self.closed = True
        self._flush_pending()
        self._record(DataEnd(data_section_crc=0))
        summary_start = self._pos
        b = RecordBuilder()
        groups = []

        def group(opcode, recs):
            g0 = b.count
            for r in recs:
                r.write(b)
            groups.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + g0,
                                        group_length=b.count - g0))

        id_to_name = {ch.id: name for name, ch in self._channel_recs.items()}
        stats = Statistics(
            message_count=self.message_count, schema_count=len(self._schema_recs),
            channel_count=len(self._channel_recs), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._tmin or 0, message_end_time=self._tmax or 0,
            channel_message_counts={cid: self._counts[n] for cid, n in id_to_name.items()
                                    if self._counts[n]})
        group(Opcode.SCHEMA, self._schema_recs.values())
        group(Opcode.CHANNEL, self._channel_recs.values())
        group(Opcode.STATISTICS, [stats])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        offsets_start = summary_start + b.count
        for g in groups:
            g.write(b)
        summary = b.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start), crc)
        self._emit(summary)
        self._record(Footer(summary_start=summary_start, summary_offset_start=offsets_start,
                            summary_crc=crc))
        self._emit(MCAP0_MAGIC)
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self._fh.close()
        start = self._tmin or 0
        dur = (self._tmax or 0) - start
        count = self.message_count
        info = {
            "version": ROSBAG2_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": dur},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": self._meta[n], "message_count": self._counts[n]}
                for n in self._channels
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.path.name],
            "files": [{"path": self.path.name,
                       "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": dur}, "message_count": count}],
            "custom_data": {"windftc_version": _version()},
            "ros_distro": ROS_DISTRO,
        }
        tmp = self.dir / "metadata.yaml.tmp"
        with open(tmp, "w") as fh:
            yaml.safe_dump({"rosbag2_bagfile_information": info}, fh, sort_keys=False)
        tmp.replace(self.dir / "metadata.yaml")
        return self.dir

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _version() -> str:
    from windftc import __version__

    return __version__


# ---------------------------------------------------------------------------
# Reading


@dataclass
class Signal:
    """One vector topic of a run: stamps and values in contract order."""

    t: np.ndarray
    values: np.ndarray
    names: Tuple[str, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no channel '{name}' (have {', '.join(self.names)})") from None

    def __len__(self) -> int:
        return len(self.t)

    def held(self, t: np.ndarray) -> "Signal":
        """The signal at the times ``t`` by zero-order hold: each value until the next sample.

        A topic of a block slower than the base rate (the chapter-6 speed loop at
        100 Hz in a 5 kHz run) carries one message per own period; this is its
        per-sample array on another topic's time base (exactly what the fused
        loop's port held).  Times before the first sample get the first value.
        """
        t = np.asarray(t, dtype=np.float64)
        if len(self.t) == 0:
            return Signal(t, np.full((len(t), len(self.names)), np.nan), self.names)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1)
        return Signal(t, self.values[i], self.names)


@dataclass
class Run:
    """Everything offline analysis needs, read back from a run directory."""

    run_id: str
    path: Path
    signals: Dict[str, Signal]
    scenario: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    counts: Dict[str, int] = field(default_factory=dict)
    #: what was found damaged while reading (one line each; empty for an intact bag)
    damage: List[str] = field(default_factory=list)


from windftc_interfaces.config import ConfigError  # noqa: E402


class BagError(ConfigError):
    """A run directory with nothing readable: one line naming what is missing or damaged."""

    def __init__(self, path: str | Path, problem: str):
        super().__init__(path, "bag", problem)
        self.args = (f"{path}: {problem}",)

    def __str__(self) -> str:
        return self.args[0]


#: What reading a damaged MCAP can raise (mcap's own errors, zstd/lz4, short buffers).
def _damage_errors():
    from mcap.exceptions import McapError

    errs = [McapError, EOFError, ValueError, KeyError, OSError, struct.error, MemoryError]
    try:
        import zstandard

        errs.append(zstandard.ZstdError)
    except ImportError:  # pragma: no cover - zstd is a dependency
        pass
    return tuple(errs)


class LayoutMismatch(ValueError):
    """A topic whose channels are not the contract's: refused, never taken for damage."""


def _describe(exc: BaseException) -> str:
    text = str(exc).splitlines()[0][:120] if str(exc) else ""
    return f"{type(exc).__name__}{': ' + text if text else ''}"


def find_mcap(bagdir: str | Path) -> Path:
    """The run's MCAP file; :class:`BagError` if the folder, the file or its bytes are missing."""
    p = Path(bagdir)
    if p.is_file() and p.suffix == ".mcap":
        files = [p]
    elif not p.is_dir():
        raise BagError(p, "no such run directory")
    else:
        files = sorted(p.glob("*.mcap"))
    if not files:
        raise BagError(p, "no .mcap file in the run directory")
    if files[0].stat().st_size == 0:
        raise BagError(files[0], "empty file (0 bytes): nothing recorded")
    return files[0]


def read_summary(path: Path):
    """``(summary, problem)``: the MCAP summary, or None and why it could not be read."""
    try:
        with open(path, "rb") as fh:
            summary = make_reader(fh).get_summary()
    except _damage_errors() as exc:
        return None, f"no readable summary ({_describe(exc)}): truncated or overwritten"
    if summary is None:
        return None, "no summary (the writer never closed the file)"
    return summary, ""


def _stream_records(path: Path):
    """``(schemas, channels, messages, damage)`` read record by record up to the first damaged
    one (``damage``: where and what, empty if none)."""
    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    schemas, channels, msgs = {}, {}, []
    with open(path, "rb") as fh:
        try:
            for rec in StreamReader(fh, skip_magic=False).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    msgs.append((rec.log_time, rec.channel_id, rec.publish_time, rec.data))
        except _damage_errors() as exc:
            where = f"damaged after {len(msgs)} messages, at byte {fh.tell()} ({_describe(exc)})"
        else:
            where = ""
    msgs.sort(key=lambda m: m[0])
    return schemas, channels, msgs, where


def _chunk_records(mm, ci, decompress) -> Iterator[Tuple[int, int, int, bytes]]:
    """``(log_time, channel, publish_time, data)`` of every message of one chunk."""
    start = ci.chunk_start_offset + ci.chunk_length - ci.compressed_size
    if mm[ci.chunk_start_offset] != Opcode.CHUNK:
        raise ValueError("no chunk record where the index points")
    (crc,) = struct.unpack_from("<I", mm, ci.chunk_start_offset + 33)  # after op, length, 3 u64
    raw = bytes(decompress(memoryview(mm)[start:start + ci.compressed_size], ci.uncompressed_size))
    if len(raw) != ci.uncompressed_size:
        raise ValueError(f"chunk decompresses to {len(raw)} bytes, not {ci.uncompressed_size}")
    if crc and zlib.crc32(raw) != crc:
        raise ValueError("chunk CRC mismatch")
    o, n = 0, len(raw)
    while o < n:
        op = raw[o]
        (ln,) = struct.unpack_from("<Q", raw, o + 1)
        if o + 9 + ln > n:
            raise ValueError(f"record of {ln} bytes runs past the chunk's end")
        if op == 5:
            ch, _seq, lt, pt = struct.unpack_from("<HIQQ", raw, o + 9)
            yield lt, ch, pt, raw[o + _MSG_HDR:o + 9 + ln]
        o += 9 + ln


def iter_records(bagdir: str | Path, damage: Optional[List[str]] = None):
    """``(channels, schemas, messages)`` of a run, reading around damage.

    ``messages`` yields ``(log_time, channel_id, publish_time, data)`` in log-time
    order.  With an intact summary every chunk is read on its own: a chunk that
    does not decompress or parse is skipped (and named in ``damage``), the others
    are used.  Without one (a truncated file) the records are read up to the first
    damaged one.  Raises :class:`BagError` only if nothing is readable.
    """
    import heapq
    import mmap

    damage = [] if damage is None else damage
    path = find_mcap(bagdir)
    summary, problem = read_summary(path)
    if summary is None or not summary.chunk_indexes:
        schemas, channels, msgs, where = _stream_records(path)
        if not msgs:
            raise BagError(path, f"no readable message ({'; '.join(x for x in (problem, where) if x)})")
        if problem or where:
            damage.append(f"{path}: {'; '.join(x for x in (problem, where) if x)}; using the "
                          f"{len(msgs)} messages before the damage")
        return channels, schemas, iter(msgs)

    def messages():
        chunks = sorted(summary.chunk_indexes, key=lambda c: (c.message_start_time, c.chunk_start_offset))
        bad = []
        decs: Dict[str, object] = {}
        with open(path, "rb") as fh:
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        try:
            heap: List[Tuple[int, int, int, int, bytes]] = []
            seq = 0
            for i, ci in enumerate(chunks):
                try:
                    dec = decs.get(ci.compression) or decs.setdefault(ci.compression,
                                                                      _decompressor(ci.compression))
                    got = list(_chunk_records(mm, ci, dec))
                except _damage_errors() as exc:
                    bad.append((ci.chunk_start_offset, _describe(exc)))
                    continue
                for lt, ch, pt, data in got:
                    heapq.heappush(heap, (lt, seq, ch, pt, data))
                    seq += 1
                # later chunks start no earlier than the next one's start time: what is
                # older than it is final (a merge in log-time order over the chunks)
                upto = chunks[i + 1].message_start_time if i + 1 < len(chunks) else None
                while heap and (upto is None or heap[0][0] < upto):
                    lt, _s, ch, pt, data = heapq.heappop(heap)
                    yield lt, ch, pt, data
            while heap:
                lt, _s, ch, pt, data = heapq.heappop(heap)
                yield lt, ch, pt, data
        finally:
            if bad:
                damage.append(f"{path}: {len(bad)} of {len(chunks)} chunks damaged and skipped "
                              f"(first at byte {bad[0][0]}: {bad[0][1]}); using the other "
                              f"{len(chunks) - len(bad)}")
            try:
                mm.close()
            except BufferError:
                pass
    return summary.channels, summary.schemas, messages()


def iter_raw(bagdir: str | Path, damage: Optional[List[str]] = None
             ) -> Iterator[Tuple[str, str, int, bytes]]:
    """Yield ``(topic, msg_type, log_time_ns, cdr_bytes)`` in log-time order.

    A damaged bag yields what is intact (see :func:`iter_records`); what was
    skipped is appended to ``damage``.
    """
    channels, schemas, msgs = iter_records(bagdir, damage)
    for lt, cid, _pt, data in msgs:
        ch = channels.get(cid)
        if ch is None:
            continue
        sc = schemas.get(ch.schema_id)
        yield ch.topic, sc.name if sc else "", lt, data


def topics_of(bagdir: str | Path) -> Dict[str, str]:
    """Topic name -> message type (from the summary, else from the readable records)."""
    channels, schemas, _msgs = iter_records(bagdir, [])
    return {c.topic: (schemas[c.schema_id].name if c.schema_id in schemas else "")
            for c in channels.values()}


def _decompressor(compression: str):
    if compression == "zstd":
        import zstandard

        d = zstandard.ZstdDecompressor()
        return lambda data, size: d.decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame

        return lambda data, size: lz4.frame.decompress(data)
    if compression == "":
        return lambda data, size: bytes(data)
    raise ValueError(f"unsupported MCAP chunk compression '{compression}'")


def _walk_chunk(buf: np.ndarray, channels) -> Dict[int, Tuple[List[int], List[int]]]:
    """Message offsets of a chunk without message indexes (record by record)."""
    out: Dict[int, Tuple[List[int], List[int]]] = {}
    raw = buf.tobytes()
    o, n = 0, len(raw)
    while o < n:
        op = raw[o]
        (ln,) = struct.unpack_from("<Q", raw, o + 1)
        if op == 5:
            ch, _seq, lt = struct.unpack_from("<HIQ", raw, o + 9)
            if ch in channels:
                e = out.setdefault(ch, ([], []))
                e[0].append(lt)
                e[1].append(o)
        o += 9 + ln
    return out


def _chunk_messages(mm, ci, channels, decompress):
    """(channel -> (log_times, record offsets), uncompressed records) of one chunk."""
    mi = {}
    for ch in channels:
        off = ci.message_index_offsets.get(ch)
        if off is None:
            continue
        (ln,) = struct.unpack_from("<Q", mm, off + 1)
        (nbytes,) = struct.unpack_from("<I", mm, off + 11)
        ent = np.frombuffer(mm, dtype="<u8", count=nbytes // 8, offset=off + 15).reshape(-1, 2)
        mi[ch] = (ent[:, 0], ent[:, 1])
    if not mi and ci.message_index_offsets:
        return {}, None
    data_start = ci.chunk_start_offset + ci.chunk_length - ci.compressed_size
    raw = decompress(memoryview(mm)[data_start:data_start + ci.compressed_size],
                     ci.uncompressed_size)
    buf = np.frombuffer(raw, dtype=np.uint8)
    if not ci.message_index_offsets:  # a writer without message indexes
        mi = {ch: (np.asarray(a, np.uint64), np.asarray(b, np.uint64))
              for ch, (a, b) in _walk_chunk(buf, set(channels)).items()}
    return mi, buf


def _gather(buf: np.ndarray, offs: np.ndarray, start: int, width: int) -> np.ndarray:
    """Bytes ``[o + start, o + start + width)`` of every record offset ``o`` -> (N, width)."""
    offs = offs.astype(np.int64)
    if offs.size and (offs.min() < 0 or offs.max() + start + width > buf.size):
        raise ValueError("message index points outside its chunk")
    if offs.size > 1:
        d = np.diff(offs)
        if np.all(d == d[0]) and d[0] > 0:  # regular stride (our bulk writer): a view
            view = np.lib.stride_tricks.as_strided(buf[offs[0] + start:], shape=(offs.size, width),
                                                   strides=(int(d[0]), 1), writeable=False)
            return view
    return buf[(offs + start)[:, None] + np.arange(width)]


def _decode_records(buf, offs, codec) -> Tuple[np.ndarray, np.ndarray]:
    """Decode JointState messages at record offsets ``offs`` of a chunk with ``codec``'s layout.

    Fast path: every record has the layout's length; the first message's names
    are checked in full and every message's position[] count.  Otherwise each
    message is decoded generally (names checked for each).
    """
    lens = _gather(buf, offs, 1, 8).copy().view("<u8")[:, 0]
    if offs.size and np.all(lens == 22 + codec.size):
        first = int(offs[0])
        try:
            codec.decode(buf[first + _MSG_HDR:first + 9 + int(lens[0])].tobytes())
        except ValueError as exc:  # names of another layout (checked on the first message)
            raise LayoutMismatch(str(exc)) from None
        return codec.decode_rows(_gather(buf, offs, _MSG_HDR, codec.size))
    ts, vs = [], []
    for o, ln in zip(offs.tolist(), lens.tolist()):
        t, names, pos = cdr.decode_joint_state(buf[o + _MSG_HDR:o + 9 + ln].tobytes())
        if names != codec.names:
            raise LayoutMismatch(f"channel names {names} differ from layout {codec.names}")
        ts.append(t)
        vs.append(pos)
    return np.asarray(ts, dtype=float), np.asarray(vs, dtype=float).reshape(len(ts), codec.n)


def _read_signals(path: Path, keys, damage: Optional[List[str]] = None
                  ) -> Optional[Tuple[Dict[str, Signal], Dict[str, int]]]:
    """Indexed, vectorised reading of contract vector topics; None if the MCAP has no chunk index.

    A chunk that does not decompress or decode is skipped and named in ``damage``.
    """
    damage = [] if damage is None else damage
    summary, _problem = read_summary(path)
    if summary is None or not summary.chunk_indexes:
        return None
    import mmap

    with open(path, "rb") as fh:
        mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
    try:
        by_topic = {c.topic: cid for cid, c in summary.channels.items()}
        want: Dict[int, str] = {}
        for key in keys:
            cid = by_topic.get(TOPICS[key].name)
            sch = summary.schemas.get(summary.channels[cid].schema_id) if cid is not None else None
            if cid is not None and sch is not None and sch.name == TOPICS[key].msg_type:
                want[cid] = key
        parts: Dict[int, List[Tuple[np.ndarray, np.ndarray, np.ndarray]]] = {c: [] for c in want}
        decs: Dict[str, object] = {}
        bad: List[Tuple[int, str]] = []
        chunks = sorted(summary.chunk_indexes, key=lambda c: (c.message_start_time, c.chunk_start_offset))
        for ci in chunks:
            if ci.message_index_offsets and not any(c in ci.message_index_offsets for c in want):
                continue
            try:
                dec = decs.get(ci.compression) or decs.setdefault(ci.compression,
                                                                  _decompressor(ci.compression))
                mi, buf = _chunk_messages(mm, ci, want, dec)
                got = []
                for ch, (lt, offs) in mi.items():
                    if offs.size:
                        t, v = _decode_records(buf, offs, cdr.codec(TOPICS[want[ch]].channel_names))
                        got.append((ch, (lt.astype(np.int64), t, v)))
            except _damage_errors() as exc:  # use the other chunks
                if isinstance(exc, LayoutMismatch):
                    raise
                bad.append((ci.chunk_start_offset, _describe(exc)))
                continue
            for ch, part in got:
                parts[ch].append(part)
        if bad:
            damage.append(f"{path}: {len(bad)} of {len(chunks)} chunks damaged and skipped (first at "
                          f"byte {bad[0][0]}: {bad[0][1]}); using the other {len(chunks) - len(bad)}")
        signals = {}
        for ch, key in want.items():
            names = TOPICS[key].channel_names
            ps = parts[ch]
            if not ps:
                continue
            lt = np.concatenate([p[0] for p in ps])
            t = np.concatenate([p[1] for p in ps])
            v = np.concatenate([p[2] for p in ps])
            if lt.size > 1 and np.any(np.diff(lt) < 0):  # log-time order, as the MCAP readers give
                order = np.argsort(lt, kind="stable")
                t, v = t[order], v[order]
            signals[key] = Signal(t, np.ascontiguousarray(v), names)
        counts: Dict[str, int] = {}
        st = summary.statistics
        if st is not None and st.channel_message_counts:
            for cid, n in st.channel_message_counts.items():
                if cid in summary.channels and n:
                    top = summary.channels[cid].topic
                    counts[top] = counts.get(top, 0) + n
        else:
            for ci in summary.chunk_indexes:
                for cid, off in ci.message_index_offsets.items():
                    (nbytes,) = struct.unpack_from("<I", mm, off + 11)
                    top = summary.channels[cid].topic
                    counts[top] = counts.get(top, 0) + nbytes // 16
        return signals, counts
    finally:
        try:
            mm.close()
        except BufferError:  # a message-index view still alive: closed when collected
            pass


def read_run(bagdir: str | Path, keys: Optional[Sequence[str]] = None) -> Run:
    """Read a run directory into :class:`Run` (vector topics of the contract).

    Only the topics asked for are decoded, with numpy, through the MCAP's
    chunk and message indexes (chunks holding none of them are not even
    decompressed); a bag without indexes is read message by message.

    Parameters
    ----------
    keys : contract topic keys to decode (default: every vector topic present).
    """
    bagdir = Path(bagdir)
    vector = [t.key for t in TOPICS.values() if t.channels]
    wanted = vector if keys is None else [k for k in keys if k in vector]
    damage: List[str] = []
    fast = _read_signals(find_mcap(bagdir), wanted, damage)
    if fast is not None:
        signals, counts = fast
    else:
        signals, counts = _read_signals_linear(bagdir, wanted, damage)
    snaps = {name: read_snapshot(bagdir / name, damage)
             for name in ("scenario.yaml", "params.yaml", "run.yaml", "metadata.yaml")}
    return Run(bagdir.name, bagdir, signals, snaps["scenario.yaml"], snaps["params.yaml"],
               snaps["run.yaml"], counts, damage)


def read_snapshot(path: Path, damage: Optional[List[str]] = None) -> dict:
    """A YAML file beside the bag as a mapping; ``{}`` (and a line in ``damage``) if it is
    missing-but-optional, unreadable or not a mapping."""
    if not path.is_file():
        return {}
    try:
        data = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError, OSError) as exc:
        problem = f"unreadable ({type(exc).__name__})"
    else:
        if isinstance(data, dict):
            return data
        problem = f"not a mapping ({type(data).__name__})"
    if damage is not None:
        damage.append(f"{path}: {problem}; ignored")
    return {}


def _read_signals_linear(bagdir: Path, keys, damage: Optional[List[str]] = None
                         ) -> Tuple[Dict[str, Signal], Dict[str, int]]:
    """Message-by-message reading (MCAP without a summary, e.g. an unfinished bag)."""
    damage = [] if damage is None else damage
    by_name = {TOPICS[k].name: k for k in keys}
    blobs: Dict[str, List[bytes]] = {}
    counts: Dict[str, int] = {}
    for topic, _type, _t, data in iter_raw(bagdir, damage):
        counts[topic] = counts.get(topic, 0) + 1
        key = by_name.get(topic)
        if key is not None:
            blobs.setdefault(key, []).append(data)
    signals = {}
    for key, msgs in blobs.items():
        names = TOPICS[key].channel_names
        try:
            t, v = cdr.codec(names).decode_many(msgs)
        except _damage_errors() as exc:
            damage.append(f"{bagdir}: {TOPICS[key].name}: undecodable ({_describe(exc)}); skipped")
            continue
        signals[key] = Signal(t, v, names)
    return signals, counts


def new_run_id(prefix: str) -> str:
    return f"{prefix}-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid() % 100000:05d}"
