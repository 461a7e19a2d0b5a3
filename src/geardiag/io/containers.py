"""A WAV or TDMS file's structure, checked before a reader trusts the sizes it announces.

A recording cut short (a copy interrupted, a logger that crashed) announces more bytes than it
holds: scipy's WAV reader would allocate them all or fail in ``struct.unpack``, npTDMS reads the
part that is there with only a logged warning. :func:`check_wav_chunks` and
:func:`check_tdms_segments` walk the chunks or segments the format defines and refuse such a file
with a :class:`~geardiag.errors.SignalError` naming the byte where it breaks
(:mod:`geardiag.io.signals` reads it afterwards).
"""

from __future__ import annotations

import struct
from pathlib import Path

from geardiag.errors import SignalError

__all__ = ["check_wav_chunks", "check_tdms_segments"]


def check_wav_chunks(p: Path) -> None:
    """Refuse a RIFF WAVE file cut short: a chunk up to the data chunk announcing more bytes than the file holds
    (scipy would allocate them all, or fail in ``struct.unpack``), or the file ending before its data chunk.

    A chunk is a 4-byte id, a 4-byte size n and n bytes, padded to an even length (RIFF, Microsoft/IBM 1991);
    the chunks start after the 12-byte ``RIFF`` size ``WAVE`` header.
    """
    size = p.stat().st_size
    with p.open("rb") as fh:
        head = fh.read(12)
        if len(head) < 12 or head[:4] not in (b"RIFF", b"RIFX") or head[8:12] != b"WAVE":
            return  # not RIFF WAVE: scipy's reader says what it is
        endian = "<" if head[:4] == b"RIFF" else ">"
        pos = 12
        while True:
            if pos + 8 > size:
                where = "no data chunk (no samples)" if pos >= size else f"a chunk header cut at byte {size:,}"
                raise SignalError("path", str(p), f"has {where}: a truncated or damaged WAV file")
            fh.seek(pos)
            chunk, n = fh.read(4), struct.unpack(endian + "I", fh.read(4))[0]
            if pos + 8 + n > size:
                what = (f"its header announces {n:,} bytes of samples" if chunk == b"data"
                        else f"its {chunk.decode('latin-1')!r} chunk announces {n:,} bytes")
                raise SignalError("path", str(p), f"{what} from byte {pos + 8:,} and the file holds {size - pos - 8:,}"
                                  ": a truncated or damaged WAV file")
            if chunk == b"data":
                return
            pos += 8 + n + (n & 1)


_TDMS_LEAD_IN = 28
"""Bytes of a TDMS segment's lead-in: tag ``TDSm``, ToC mask, version, next-segment offset, raw-data offset."""
_TDMS_UNSET = 0xFFFFFFFFFFFFFFFF
"""The next-segment offset of a segment its writer never finished (NI: LabVIEW crashed while writing)."""


def check_tdms_segments(p: Path) -> None:
    """Refuse a TDMS file cut short: a segment announcing more bytes than the file holds, one whose length was
    never written, or a file ending inside a segment's lead-in.

    Each segment starts with a 28-byte lead-in whose next-segment offset is the length of the rest of the
    segment (metadata and raw data); the file ends where its last segment does (NI, "The NI TDMS File Format",
    lead-in). npTDMS reads such a file in part, with only a logged warning.
    """
    size = p.stat().st_size
    pos = 0
    with p.open("rb") as fh:
        while pos < size:
            fh.seek(pos)
            lead = fh.read(_TDMS_LEAD_IN)
            if not (lead.startswith(b"TDSm") or b"TDSm".startswith(lead)):  # the second: cut inside the tag
                return  # not a segment: npTDMS says what is wrong
            if len(lead) < _TDMS_LEAD_IN:
                raise SignalError("path", str(p), f"ends at byte {size:,}, inside the lead-in of the segment at "
                                  f"byte {pos:,}: a truncated or damaged TDMS file")
            endian = ">" if struct.unpack("<i", lead[4:8])[0] & (1 << 6) else "<"  # ToC bit 6: kTocBigEndian
            rest, raw_offset = struct.unpack(endian + "QQ", lead[12:28])
            if rest == _TDMS_UNSET:
                raise SignalError("path", str(p), f"its segment at byte {pos:,} was never finished (its length is "
                                  "unset, as a writer leaves it when it stops mid-write): a truncated TDMS file")
            if pos + _TDMS_LEAD_IN + rest > size:
                raise SignalError("path", str(p), f"its segment at byte {pos:,} announces {rest:,} bytes after its "
                                  f"lead-in and the file holds {size - pos - _TDMS_LEAD_IN:,}: a truncated or "
                                  "damaged TDMS file")
            if raw_offset > rest:
                raise SignalError("path", str(p), f"its segment at byte {pos:,} puts its data {raw_offset:,} bytes "
                                  f"after its lead-in, past its own end ({rest:,}): a damaged TDMS file")
            pos += _TDMS_LEAD_IN + rest
