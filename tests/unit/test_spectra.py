"""Spectra, windows, order tracking and synchronous averages on signals with known answers."""

import math

import numpy as np
import pytest
import scipy.optimize
import scipy.signal

from geardiag.analysis import spectra as S
from geardiag.errors import SignalError

SCIPY_NAMES = {"rectangular": "boxcar", "hann": "hann", "hamming": "hamming", "blackman-harris": "blackmanharris",
               "flattop": "flattop"}


@pytest.mark.parametrize("window", list(S.WINDOWS))
def test_window_samples_match_scipy_periodic_windows(window):
    n = 1000
    np.testing.assert_allclose(S.window_samples(window, n), scipy.signal.get_window(SCIPY_NAMES[window], n),
                               atol=1e-14)


@pytest.mark.parametrize("window", list(S.WINDOWS))
@pytest.mark.parametrize("n", [64, 1000])
def test_window_response_matches_zero_padded_fft(window, n):
    pad = 32
    w = S.window_samples(window, n)
    direct = np.abs(np.fft.fft(w, n * pad))[: 12 * pad]
    direct /= direct[0]
    offset = np.arange(12 * pad) / pad
    np.testing.assert_allclose(S.window_response(window, offset, n), direct, atol=1e-12)


def test_window_properties_closed_forms():
    hann = S.window_properties("hann")
    assert hann.coherent_gain == 0.5 and hann.enbw == pytest.approx(1.5, abs=1e-15)
    # Hann response sinc(d) / (1 - d^2): at half a bin (2/pi) / 0.75
    assert hann.scalloping_loss_db == pytest.approx(-20 * math.log10((2 / math.pi) / 0.75), abs=1e-9)
    rect = S.window_properties("rectangular")
    half = scipy.optimize.brentq(lambda d: np.sinc(d) - 10 ** (-6 / 20), 0.1, 0.9)
    assert rect.bandwidth_6db == pytest.approx(2 * half, abs=1e-9)
    assert rect.scalloping_loss_db == pytest.approx(-20 * math.log10(2 / math.pi), abs=1e-9)
    for name, a in S.WINDOWS.items():
        p = S.window_properties(name)
        w = S.window_samples(name, 4096)
        assert p.enbw == pytest.approx(w.size * np.sum(w**2) / np.sum(w) ** 2, rel=1e-12), name
        assert p.main_lobe == pytest.approx(len(a), abs=1e-6), name  # a K-term cosine sum: first null at K bins
    assert S.window_properties("flattop").scalloping_loss_db < 0.02


def test_unknown_window_is_refused():
    with pytest.raises(SignalError, match="window = 'hanning': must be one of rectangular, hann"):
        S.window_properties("hanning")


@pytest.mark.parametrize("window", list(S.WINDOWS))
def test_pure_tone_on_bin_reads_its_amplitude(window):
    fs, n, amp = 1000.0, 10_000, 2.5
    t = np.arange(n) / fs
    spec = S.amplitude_spectrum(amp * np.cos(2 * np.pi * 123.4 * t + 0.7), fs, window=window)
    k = int(np.argmax(spec.amplitude))
    assert spec.frequency[k] == pytest.approx(123.4, abs=1e-9)
    assert spec.amplitude[k] == pytest.approx(amp, rel=1e-9)
    assert spec.bin_width == pytest.approx(0.1)


def test_off_bin_tone_flattop_reads_its_amplitude_and_others_scallop():
    fs, n, amp = 1000.0, 10_000, 2.5
    t = np.arange(n) / fs
    x = amp * np.cos(2 * np.pi * 123.45 * t)  # half-way between bins
    flat = S.amplitude_spectrum(x, fs, window="flattop")
    assert flat.amplitude.max() == pytest.approx(amp, rel=1.2e-3)  # 0.01 dB
    hann = S.amplitude_spectrum(x, fs, window="hann")
    assert hann.amplitude.max() == pytest.approx(amp * 10 ** (-S.window_properties("hann").scalloping_loss_db / 20),
                                                 rel=1e-3)


@pytest.mark.parametrize("window", list(S.WINDOWS))
@pytest.mark.parametrize("offset", [0.0, 0.13, 0.5, 0.81])
def test_interpolated_peak_recovers_off_bin_tone(window, offset):
    fs, n, amp = 1000.0, 10_000, 0.7
    f0 = 200.0 + offset * fs / n
    x = amp * np.sin(2 * np.pi * f0 * np.arange(n) / fs)
    spec = S.amplitude_spectrum(x, fs, window=window)
    f, a = S.interpolate_peak(spec, int(np.argmax(spec.amplitude)))
    assert f == pytest.approx(f0, abs=2e-4 * spec.bin_width)
    assert a == pytest.approx(amp, rel=1e-4)


def test_zero_and_nyquist_lines_are_not_doubled():
    fs, n = 100.0, 1000
    k = np.arange(n)
    x = 3.0 + 0.5 * np.cos(np.pi * k)
    spec = S.amplitude_spectrum(x, fs, window="rectangular", detrend=False)
    assert spec.amplitude[0] == pytest.approx(3.0) and spec.amplitude[-1] == pytest.approx(0.5)
    assert S.amplitude_spectrum(x, fs, window="rectangular").amplitude[0] == pytest.approx(0.0, abs=1e-12)


def test_welch_average_keeps_tone_and_predicted_noise_level():
    rng = np.random.default_rng(3)
    fs, n, sigma, seg = 1000.0, 2**17, 0.5, 4096
    t = np.arange(n) / fs
    x = 1.0 * np.cos(2 * np.pi * 125.0 * t) + sigma * rng.normal(size=n)
    spec = S.amplitude_spectrum(x, fs, window="hann", segment=seg, overlap=0.5)
    assert spec.segments == (n - seg) // (seg // 2) + 1
    k = int(np.argmin(np.abs(spec.frequency - 125.0)))
    assert spec.amplitude[k] == pytest.approx(1.0, rel=0.02)
    noise = spec.amplitude[(spec.frequency > 200) & (spec.frequency < 450)]
    # E[A^2] = 4 sigma^2 sum(w^2) / sum(w)^2 = 4 sigma^2 ENBW / segment
    assert np.mean(noise**2) == pytest.approx(4 * sigma**2 * 1.5 / seg, rel=0.03)


def test_welch_average_shrinks_noise_fluctuation():
    rng = np.random.default_rng(4)
    x = rng.normal(size=16 * 2048)
    single = S.amplitude_spectrum(x, 1.0, window="rectangular").amplitude[10:-10]
    welch = S.amplitude_spectrum(x, 1.0, window="rectangular", segment=2048, overlap=0.0).amplitude[10:-10]
    assert np.std(single) / np.mean(single) == pytest.approx(math.sqrt(4 / math.pi - 1), rel=0.05)  # Rayleigh
    assert np.std(welch) / np.mean(welch) == pytest.approx(1 / (2 * math.sqrt(16)), rel=0.1)  # 16 averages


def test_zoom_equals_full_band_on_the_bins_and_refines_the_grid():
    rng = np.random.default_rng(5)
    fs, n = 1000.0, 20_000
    t = np.arange(n) / fs
    x = np.cos(2 * np.pi * 100.025 * t) + 0.1 * rng.normal(size=n)
    full = S.amplitude_spectrum(x, fs)
    zoom = S.amplitude_spectrum(x, fs, band=(90.0, 110.0))
    sel = (full.frequency >= 90.0 - 1e-9) & (full.frequency <= 110.0 + 1e-9)
    np.testing.assert_allclose(zoom.frequency, full.frequency[sel], atol=1e-9)
    np.testing.assert_allclose(zoom.amplitude, full.amplitude[sel], rtol=1e-8, atol=1e-12)
    fine = S.amplitude_spectrum(x, fs, band=(99.0, 101.0), points=2001)
    assert fine.spacing == pytest.approx(full.bin_width / 50)
    assert abs(fine.amplitude.max() - 1.0) < abs(full.amplitude.max() - 1.0)
    with pytest.raises(SignalError, match="coarser than the bin width"):
        S.amplitude_spectrum(x, fs, band=(90.0, 110.0), points=100)
    with pytest.raises(SignalError, match="fs/2 = 500 Hz"):
        S.amplitude_spectrum(x, fs, band=(90.0, 600.0))


def test_resolution_and_record_length_are_inverse_and_separate_two_tones():
    assert S.record_length(S.frequency_resolution(12.5, "hann"), "hann") == pytest.approx(12.5)
    fs, duration = 200.0, 20.0
    t = np.arange(int(fs * duration)) / fs
    res = S.frequency_resolution(duration, "hann")

    def peaks_between(gap):
        centred = t - duration / 2  # in phase at the record's centre: the case the 6-dB criterion describes
        x = np.cos(2 * np.pi * 40.0 * centred) + np.cos(2 * np.pi * (40.0 + gap) * centred)
        spec = S.amplitude_spectrum(x, fs, band=(39.0, 42.0), points=3001)
        return len(scipy.signal.find_peaks(spec.amplitude, height=0.3)[0])

    assert peaks_between(1.3 * res) == 2
    assert peaks_between(0.8 * res) == 1


def test_bad_signals_and_settings_are_refused():
    x = np.ones(100)
    x[37] = np.nan
    with pytest.raises(SignalError, match=r"x\[37\] = nan: samples must be finite; 1 of 100"):
        S.amplitude_spectrum(x, 100.0)
    with pytest.raises(SignalError, match="segment = 500"):
        S.amplitude_spectrum(np.ones(100), 100.0, segment=500)
    with pytest.raises(SignalError, match="samples = 3: is too short for a hann spectrum: it needs at least 5"):
        S.amplitude_spectrum(np.ones(3), 100.0)  # said of the record, not of a segment the caller never gave
    with pytest.raises(SignalError, match="fs = -1"):
        S.amplitude_spectrum(np.ones(100), -1)
    with pytest.raises(SignalError, match="one-dimensional"):
        S.amplitude_spectrum(np.ones((10, 10)), 1.0)
