"""Fast CDR encoding/decoding of the contract's vector messages, without ROS.

The in-process simulator writes bags in exactly the bytes that rclpy puts on
the wire, and the offline report decodes hundreds of thousands of samples; a
generic (reflective) serializer costs tens of microseconds per message, so the
two layouts windftc uses are coded here by hand.  Byte identity with rclpy's
``serialize_message`` and with the ``rosbags`` serializer is tested.

Layout (XCDR1, little endian, 4-byte encapsulation header ``00 01 00 00``;
alignment is relative to the end of the header):

``sensor_msgs/msg/JointState``
    int32 sec, uint32 nanosec, string frame_id, string[] name,
    float64[] position, float64[] velocity, float64[] effort
``rosgraph_msgs/msg/Clock``
    int32 sec, uint32 nanosec
"""
from __future__ import annotations

import struct
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

_HDR = b"\x00\x01\x00\x00"
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")


def split_time(t: float) -> Tuple[int, int]:
    """Seconds (float) -> (sec, nanosec) as builtin_interfaces/Time, rounded to ns."""
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def time_ns(sec: int, nanosec: int) -> int:
    return sec * 1_000_000_000 + nanosec


def _pad(n: int, align: int) -> int:
    return (-n) % align


def _cdr_string(s: str, offset: int) -> bytes:
    raw = s.encode() + b"\x00"
    out = b"\x00" * _pad(offset, 4) + _U32.pack(len(raw)) + raw
    return out


class JointStateCodec:
    """Encoder/decoder for one topic's JointState layout (fixed channel names).

    Parameters
    ----------
    names : sequence of str
        Channel names in contract order.
    frame_id : str
        ``header.frame_id`` written on every message.
    """

    def __init__(self, names: Sequence[str], frame_id: str = ""):
        self.names = tuple(names)
        self.n = len(self.names)
        # Body after the 8-byte stamp: frame_id, name[], then position[] count.
        off = 8
        body = _cdr_string(frame_id, off)
        off += len(body)
        seq = b"\x00" * _pad(off, 4) + _U32.pack(self.n)
        off += len(seq)
        for name in self.names:
            s = _cdr_string(name, off)
            seq += s
            off += len(s)
        body += seq
        body += b"\x00" * _pad(off, 4)
        off += _pad(off, 4)
        self._count_offset = 4 + off  # byte offset of the position[] length
        body += _U32.pack(self.n)
        off += 4
        pad8 = _pad(off, 8) if self.n else 0
        body += b"\x00" * pad8
        off += pad8
        self._prefix = body
        self.data_offset = 4 + off  # byte offset of position[0] in the message
        tail_off = off + 8 * self.n
        # velocity[] and effort[] empty: two uint32 zeros, 4-aligned (already).
        self._tail = b"\x00" * _pad(tail_off, 4) + _U32.pack(0) + _U32.pack(0)
        self._values = struct.Struct(f"<{self.n}d")
        self.size = 4 + tail_off + len(self._tail)

    def encode(self, t: float, values: Sequence[float]) -> bytes:
        sec, nsec = split_time(t)
        return b"".join((_HDR, _STAMP.pack(sec, nsec), self._prefix,
                         self._values.pack(*values), self._tail))

    def decode(self, data: bytes) -> Tuple[float, Tuple[float, ...]]:
        """Decode one message of this layout -> (t [s], values).

        Checks the channel names (CDR padding bytes are don't-care and rclpy
        leaves them uninitialised, so the names are compared, not the bytes).
        """
        t, names, values = decode_joint_state(data)
        if names != self.names:
            raise ValueError(f"channel names {names} differ from layout {self.names}")
        return t, values

    def decode_many(self, blobs: Sequence[bytes]) -> Tuple[np.ndarray, np.ndarray]:
        """Vectorised decode of many messages of this layout -> (t (N,), values (N, n)).

        The first message's names are checked in full; every message's length
        and position[] count are checked, so a foreign layout cannot slip by.
        """
        if not blobs:
            return np.zeros(0), np.zeros((0, self.n))
        self.decode(blobs[0])
        if any(len(b) < self.size for b in blobs):
            raise ValueError("message shorter than the channel layout")
        buf = np.frombuffer(b"".join(b[: self.size] for b in blobs), dtype=np.uint8)
        buf = buf.reshape(len(blobs), self.size)
        counts = buf[:, self._count_offset:self._count_offset + 4].copy().view("<u4")[:, 0]
        if np.any(counts != self.n):
            raise ValueError("message with a different number of channels")
        sec = buf[:, 4:8].copy().view("<i4")[:, 0].astype(np.int64)
        nsec = buf[:, 8:12].copy().view("<u4")[:, 0].astype(np.int64)
        vals = buf[:, self.data_offset:self.data_offset + 8 * self.n].copy().view("<f8")
        return (sec * 1_000_000_000 + nsec) * 1e-9, vals

    def encode_many(self, times, values, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Vectorised :meth:`encode` of N samples -> uint8 array (N, size).

        Row ``i`` is exactly ``encode(times[i], values[i])`` (tested byte for byte).
        ``out``: optional uint8 (N, size) array (may be a strided view, e.g. a
        field of a record array) to encode into.
        """
        v = np.ascontiguousarray(values, dtype="<f8")
        if v.ndim == 1 and self.n == 1:
            v = v.reshape(-1, 1)
        if v.ndim != 2 or v.shape[1] != self.n:
            raise ValueError(f"values has shape {v.shape}, expected (N, {self.n})")
        n = v.shape[0]
        if out is None:
            out = np.empty((n, self.size), dtype=np.uint8)
        elif out.shape != (n, self.size):
            raise ValueError(f"out has shape {out.shape}, expected ({n}, {self.size})")
        out[:, 0:4] = np.frombuffer(_HDR, np.uint8)
        out[:, 4:12] = _stamp_bytes(times, n)
        out[:, 12:self.data_offset] = np.frombuffer(self._prefix, np.uint8)
        end = self.data_offset + 8 * self.n
        out[:, self.data_offset:end] = v.view(np.uint8).reshape(n, 8 * self.n)
        out[:, end:] = np.frombuffer(self._tail, np.uint8)
        return out

    def decode_rows(self, rows: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Decode a uint8 array (N, >= size) of messages of this layout -> (t (N,), values (N, n)).

        Checks every message's position[] count; the caller checks names (see decode_many).
        """
        rows = np.asarray(rows, dtype=np.uint8)
        counts = rows[:, self._count_offset:self._count_offset + 4].copy().view("<u4")[:, 0]
        if np.any(counts != self.n):
            raise ValueError("message with a different number of channels")
        st = rows[:, 4:12].copy().view([("sec", "<i4"), ("nsec", "<u4")])[:, 0]
        ns = st["sec"].astype(np.int64) * 1_000_000_000 + st["nsec"].astype(np.int64)
        vals = rows[:, self.data_offset:self.data_offset + 8 * self.n].copy().view("<f8")
        return ns * 1e-9, vals


def decode_joint_state(data: bytes) -> Tuple[float, Tuple[str, ...], Tuple[float, ...]]:
    """General JointState decoder -> (t, names, position)."""
    if data[:4] != _HDR:
        raise ValueError("not little-endian XCDR1 data")
    b = memoryview(data)[4:]
    sec, nsec = _STAMP.unpack_from(b, 0)
    off = 8

    def string(o):
        o += _pad(o, 4)
        (n,) = _U32.unpack_from(b, o)
        return bytes(b[o + 4:o + 4 + n - 1]).decode(), o + 4 + n

    _, off = string(off)
    off += _pad(off, 4)
    (count,) = _U32.unpack_from(b, off)
    off += 4
    names = []
    for _ in range(count):
        s, off = string(off)
        names.append(s)
    off += _pad(off, 4)
    (npos,) = _U32.unpack_from(b, off)
    off += 4
    if npos:
        off += _pad(off, 8)
    pos = struct.unpack_from(f"<{npos}d", b, off)
    return time_ns(sec, nsec) * 1e-9, tuple(names), pos


def encode_clock(t: float) -> bytes:
    sec, nsec = split_time(t)
    return _HDR + _STAMP.pack(sec, nsec)


def decode_clock(data: bytes) -> float:
    sec, nsec = _STAMP.unpack_from(data, 4)
    return time_ns(sec, nsec) * 1e-9


_CODECS: Dict[Tuple[str, ...], JointStateCodec] = {}


def codec(names: Sequence[str]) -> JointStateCodec:
    """Shared codec instance for a channel layout."""
    key = tuple(names)
    c = _CODECS.get(key)
    if c is None:
        c = _CODECS[key] = JointStateCodec(key)
    return c


# --------------------------------------------------------------------------- bulk (vectorised)
def split_time_many(times) -> Tuple[np.ndarray, np.ndarray]:
    """Vectorised :func:`split_time`: seconds (N,) -> (sec (N,) int64, nanosec (N,) int64).

    Same quantisation as the scalar form (``round(t * 1e9)``, ties to even).
    """
    ns = time_ns_many(times)
    return ns // 1_000_000_000, ns % 1_000_000_000


def time_ns_many(times) -> np.ndarray:
    """Seconds (N,) -> integer nanoseconds (N,) int64, exactly as ``time_ns(*split_time(t))``."""
    return np.rint(np.asarray(times, dtype=np.float64) * 1e9).astype(np.int64)


def _stamp_bytes(times, n: int) -> np.ndarray:
    sec, nsec = split_time_many(times)
    if sec.shape != (n,):
        raise ValueError(f"times has shape {sec.shape}, expected ({n},)")
    if n and (sec.min() < -2 ** 31 or sec.max() >= 2 ** 31):
        raise ValueError("time outside the int32 seconds range of builtin_interfaces/Time")
    st = np.empty(n, dtype=[("sec", "<i4"), ("nsec", "<u4")])
    st["sec"] = sec
    st["nsec"] = nsec
    return st.view(np.uint8).reshape(n, 8)


def encode_joint_state_many(names: Sequence[str], times, values) -> np.ndarray:
    """Bulk JointState encoding: N samples -> uint8 array (N, size), one message per row.

    ``rows[i].tobytes() == codec(names).encode(times[i], values[i])``; all rows
    have the same length (fixed channel layout), so message ``i`` occupies bytes
    ``i * size .. (i + 1) * size`` of ``rows.tobytes()``.
    """
    return codec(names).encode_many(times, values)


CLOCK_SIZE = 12


def encode_clock_many(times, out: Optional[np.ndarray] = None) -> np.ndarray:
    """Bulk :func:`encode_clock`: N times -> uint8 array (N, 12), one message per row."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if out is None:
        out = np.empty((t.size, CLOCK_SIZE), dtype=np.uint8)
    out[:, 0:4] = np.frombuffer(_HDR, np.uint8)
    out[:, 4:12] = _stamp_bytes(t, t.size)
    return out


# ------------------------------------------------------------------ frames
# ``std_msgs/msg/Float64MultiArray``: MultiArrayLayout layout (MultiArrayDimension[] dim
# = {string label, uint32 size, uint32 stride}, uint32 data_offset), float64[] data.
#: Labels of the two dimensions of a frame (docs/interfaces.md, "Frames").
FRAME_LABELS = ("sample", "t+channels")


def encode_frame(rows: np.ndarray) -> bytes:
    """One frame message: ``rows`` (n, 1 + c) = [t (s), c channel values] per sample.

    Row-major ``data``; ``dim[0]`` = (``sample``, n, n (1 + c)), ``dim[1]`` =
    (``t+channels``, 1 + c, 1 + c), ``data_offset`` 0.
    """
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    n, w = rows.shape
    out = bytearray(_HDR)
    body = bytearray(_U32.pack(2))
    for label, size, stride in ((FRAME_LABELS[0], n, n * w), (FRAME_LABELS[1], w, w)):
        body += _cdr_string(label, len(body))
        body += b"\x00" * _pad(len(body), 4) + struct.pack("<II", size, stride)
    body += _U32.pack(0)  # data_offset
    body += _U32.pack(n * w)
    body += b"\x00" * _pad(len(body), 8)
    body += rows.tobytes()
    out += body
    return bytes(out)


def decode_frame(data: bytes) -> np.ndarray:
    """The rows (n, 1 + c) of a frame message (see :func:`encode_frame`)."""
    off = 4
    (ndim,) = _U32.unpack_from(data, off)
    off += 4
    dims = []
    for _ in range(ndim):
        off += _pad(off - 4, 4)
        (slen,) = _U32.unpack_from(data, off)
        off += 4 + slen
        off += _pad(off - 4, 4)
        dims.append(struct.unpack_from("<II", data, off))
        off += 8
    off += _pad(off - 4, 4) + 4  # data_offset
    (count,) = _U32.unpack_from(data, off)
    off += 4
    off += _pad(off - 4, 8)
    vals = np.frombuffer(data, dtype="<f8", count=count, offset=off)
    if ndim != 2 or dims[0][0] * dims[1][0] != count:
        raise ValueError(f"not a windftc frame: dims {dims}, {count} values")
    return vals.reshape(dims[0][0], dims[1][0]).copy()
