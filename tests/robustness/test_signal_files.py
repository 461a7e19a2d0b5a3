"""Damaged or nonsensical signal files (WAV, TDMS, CSV) end in one clean line naming the file or channel.

Found by fuzzing the readers of :mod:`geardiag.io.signals`: a WAV cut inside its header, a TDMS
channel of strings, samples near the float64 limit, a TDMS file cut inside its data, and the
``time_s`` column of the project's own speed-profile CSVs. Each refusal: exit 2, exactly one
stderr line starting with ``error:``, no traceback (:func:`.clirun.assert_refused`).
"""

from __future__ import annotations

import wave

import numpy as np
import pytest

from geardiag.errors import SignalError
from geardiag.io.signals import read_signal

from .clirun import assert_refused, cli


def _wav(path, samples=np.zeros(2000, dtype=np.int16), rate=8000):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(samples.tobytes())
    return path


def _tdms(path, data, name="c", increment=1e-3):
    from nptdms import ChannelObject, TdmsWriter

    with TdmsWriter(path) as writer:
        writer.write_segment([ChannelObject("g", name, data, properties={"wf_increment": increment})])
    return path


def _csv(path, header, values, dt=1e-3):
    path.write_text(f"{header}\n" + "".join(f"{i * dt!r},{float(v)!r}\n" for i, v in enumerate(values)))
    return path


# -- 1. a WAV cut inside its header ------------------------------------------------------

@pytest.mark.parametrize("keep", [30, 40], ids=["inside-fmt", "inside-data-header"])
def test_wav_cut_inside_its_header(tmp_path, keep):
    whole = _wav(tmp_path / "whole.wav").read_bytes()
    path = tmp_path / "cut.wav"
    path.write_bytes(whole[:keep])
    line = assert_refused(cli("spectrum", path, "--variable", "0"), str(path), "truncated")
    assert "struct" not in line and "unpack" not in line, line


# -- 2. a TDMS channel that is not numbers -----------------------------------------------

def test_tdms_channel_of_strings(tmp_path):
    path = _tdms(tmp_path / "s.tdms", ["a", "b", "c"], name="s")
    assert_refused(cli("spectrum", path, "--variable", "g/s"), "g/s", "is not numeric", "'a'")


def test_tdms_numeric_strings_are_refused_and_integers_read(tmp_path):
    path = _tdms(tmp_path / "s.tdms", ["1.5", "2", "3"], name="s")
    with pytest.raises(SignalError, match=r"g/s.data_type = 'String': is not numeric \(values such as '1.5'\)"):
        read_signal(path, "g/s")
    signal = read_signal(_tdms(tmp_path / "i.tdms", np.arange(100, dtype=np.int32)), "g/c")
    assert signal.samples[7] == 7.0 and signal.sample_rate == pytest.approx(1000.0)


# -- 3. samples beyond any physical quantity ----------------------------------------------

def test_csv_samples_near_the_float64_limit(tmp_path):
    values = np.sin(np.arange(2000) * 0.3) * 1e307
    path = _csv(tmp_path / "huge.csv", "time,a1", values)
    largest = int(np.argmax(np.abs(values)))
    assert_refused(cli("spectrum", path, "--variable", "a1"), f"a1[{largest}] = {float(values[largest])!r}:",
                   "at most 1e+30")


def test_diagnose_refuses_huge_samples_before_computing(tmp_path):
    values = np.sin(np.arange(20000) * 0.3) * 1e307
    path = _csv(tmp_path / "huge.csv", "time,a1", values, dt=1e-4)
    line = assert_refused(cli("diagnose", path, "--channel", "a1", "--quantity", "contact_force:sun-planet_1",
                              "--rotor-hz", "0.3"), "a1", "1e+30")
    assert "mesh_amplitude" not in line, line


def test_huge_float_wav_and_tdms_are_refused(tmp_path):
    import scipy.io.wavfile

    values = np.full(100, 3e38, dtype=np.float32)
    scipy.io.wavfile.write(tmp_path / "f.wav", 8000, values)
    with pytest.raises(SignalError, match=r"f:0\[0\] = 3.0000000\d*e\+38: \|samples\| must be at most 1e\+30"):
        read_signal(tmp_path / "f.wav", "0")
    path = _tdms(tmp_path / "h.tdms", np.full(100, -1e200))
    with pytest.raises(SignalError, match=r"g/c\[0\] = -1e\+200: \|samples\| must be at most 1e\+30"):
        read_signal(path, "g/c")


def test_the_bound_is_1e30(tmp_path):
    values = np.sin(np.arange(2000) * 0.3) * 1e19  # beyond any gearbox and int64 ADC counts, below the bound
    signal = read_signal(_csv(tmp_path / "big.csv", "time,a1", values), "a1")
    assert np.max(np.abs(signal.samples)) == np.max(np.abs(values))
    with pytest.raises(SignalError, match=r"a1\[3\] = 2e\+30: .* 1 of 2000 are larger"):
        read_signal(_csv(tmp_path / "over.csv", "time,a1", np.where(np.arange(2000) == 3, 2e30, 1.0)), "a1")


# -- 4. a TDMS file cut inside its data ----------------------------------------------------

@pytest.mark.parametrize("fraction", [0.5, 0.99], ids=["half", "last-bytes"])
def test_tdms_cut_inside_its_data(tmp_path, fraction):
    whole = _tdms(tmp_path / "whole.tdms", np.sin(np.arange(20000) * 0.1)).read_bytes()
    path = tmp_path / "cut.tdms"
    path.write_bytes(whole[:int(len(whole) * fraction)])
    assert_refused(cli("spectrum", path, "--variable", "g/c"), str(path), "truncated", f"{len(whole) - 28:,}")


def test_tdms_segment_its_writer_never_finished(tmp_path):
    whole = _tdms(tmp_path / "whole.tdms", np.sin(np.arange(20000) * 0.1)).read_bytes()
    path = tmp_path / "unfinished.tdms"
    path.write_bytes(whole[:12] + b"\xff" * 8 + whole[20:])  # next-segment offset unset, as after a crash
    assert_refused(cli("spectrum", path, "--variable", "g/c"), str(path), "never finished")


def test_tdms_cut_inside_a_later_segment(tmp_path):
    from nptdms import ChannelObject, TdmsWriter

    whole_path = tmp_path / "whole.tdms"
    with TdmsWriter(whole_path) as writer:
        for k in range(3):
            writer.write_segment([ChannelObject("g", "c", np.sin(np.arange(4000) * 0.1 + k),
                                                properties={"wf_increment": 1e-3})])
    whole = whole_path.read_bytes()
    path = tmp_path / "cut.tdms"
    path.write_bytes(whole[:-100])
    with pytest.raises(SignalError, match=r"cut.tdms.*truncated"):
        read_signal(path, "g/c")
    assert read_signal(whole_path, "g/c").samples.size == 12000


# -- 5. the time column of a CSV ----------------------------------------------------------

def test_csv_time_s_column_is_the_time(tmp_path):
    path = _csv(tmp_path / "p.csv", "time_s,a", np.arange(2000) % 7, dt=1 / 512)
    signal = read_signal(path)
    assert signal.name == "a" and signal.sample_rate == pytest.approx(512.0)


def test_csv_without_time_column_lists_every_accepted_name(tmp_path):
    path = tmp_path / "bare.csv"
    path.write_text("seconds,a\n" + "".join(f"{i},{i % 7}\n" for i in range(100)))
    line = assert_refused(cli("spectrum", path, "--variable", "a"), "has no time column")
    for name in ("'time'", "'t'", "'time_s'"):
        assert name in line, (name, line)


# -- 6. a CSV's size ------------------------------------------------------------------------

def test_a_csv_is_read_in_about_its_table_of_floats(tmp_path):
    """200,000 rows of time and three channels (8.5 MiB of text, 6.1 MiB of floats): the reader once held every
    cell as a Python string (peak 114 MiB, 13 times the file); now the peak is about two tables of floats (12 MiB)."""
    import tracemalloc

    t = np.arange(200_000) / 1e4
    x = np.column_stack([t, np.sin(t), np.cos(t), np.sin(3 * t)])
    path = tmp_path / "big.csv"
    np.savetxt(path, x, delimiter=",", header="time,a,b,c", comments="", fmt="%.9g")
    tracemalloc.start()
    try:
        signal = read_signal(path, "b")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    np.testing.assert_allclose(signal.samples, np.cos(t), atol=1e-8)
    assert signal.sample_rate == pytest.approx(1e4)
    assert peak < 4 * x.nbytes, f"peak {peak / 2**20:.1f} MiB for a table of {x.nbytes / 2**20:.1f} MiB"


@pytest.mark.parametrize("body", ["1,2\n,3\n2,4\n", '1,2\n"2",3\n3,4\n'], ids=["empty-cell", "quoted"])
def test_a_csv_the_fast_reader_refuses_is_read_row_by_row(tmp_path, body):
    """An empty cell is NaN (refused by name and index), a quoted number a number: as before the fast reader."""
    path = tmp_path / "odd.csv"
    path.write_text("# a comment\ntime,a\n" + body)
    if body.startswith("1,2\n,"):
        with pytest.raises(SignalError, match=r"time\[1\] = nan"):
            read_signal(path, "a")
    else:
        assert read_signal(path, "a").samples.tolist() == [2.0, 3.0, 4.0]


def test_a_csv_too_large_to_hold_is_refused_before_its_body_is_read(tmp_path, monkeypatch):
    from geardiag.io import signals

    path = _csv(tmp_path / "wide.csv", "time,a1", np.zeros(5000))
    monkeypatch.setattr(signals, "MAX_CSV_TABLE_BYTES", 10_000)  # 80 kB of floats would be read: 8 times the limit
    monkeypatch.setattr(signals, "_csv_body", lambda *a: pytest.fail("the body was read"))
    with pytest.raises(SignalError, match=r"holds about 1e\+04 numbers \(7\.45e-05 GiB as floats\), "
                                          r"above the 9\.31323e-06 GiB"):
        read_signal(path, "a1")
