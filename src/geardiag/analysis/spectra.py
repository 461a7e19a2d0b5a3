"""Spectra of sampled signals: windows, amplitude spectra, order tracking, synchronous averages.

One spectrum routine, :func:`amplitude_spectrum`, does every frequency analysis in
geardiag: a single windowed record or a Welch average of overlapping segments, over the
whole band (FFT) or zoomed into a band (chirp-z transform). The angle domain (order
spectra, synchronous averages) is in :mod:`geardiag.analysis.order`, which hands its
resampled signals to the same routine.

Amplitude scaling: a sinusoid of amplitude A (peak) reads A at its line. With a window
w_n the DFT of A cos(2 pi f0 n / fs) has magnitude A sum(w) / 2 at f0, so the one-sided
amplitude is 2 |X| / sum(w) = 2 |X| / (N CG), CG = sum(w) / N being the window's
coherent gain ([1]); at 0 Hz and at fs/2 the factor 2 is dropped. A tone
between two bins reads lower by the window's scalloping loss ([1]; 1.42 dB for Hann,
0.01 dB for the flat-top window, :func:`window_properties`); :func:`interpolate_peaks`
removes it.

Windows are the periodic ("DFT-even") cosine sums
w_n = sum_k (-1)^k a_k cos(2 pi k n / N), n = 0..N-1 ([1]); their properties
(coherent gain a_0, equivalent noise bandwidth, 6-dB bandwidth, main-lobe half width)
follow from the coefficients (:func:`window_properties`).

References
----------
[1] Harris FJ (1978) On the use of windows for harmonic analysis with the discrete
    Fourier transform. Proc IEEE 66(1):51-83.
[2] Welch PD (1967) The use of fast Fourier transform for the estimation of power
    spectra: a method based on time averaging over short, modified periodograms.
    IEEE Trans Audio Electroacoust 15(2):70-73.
[3] Rabiner LR, Schafer RW, Rader CM (1969) The chirp z-transform algorithm. IEEE Trans
    Audio Electroacoust 17(2):86-92 (scipy.signal.zoom_fft).
[4] Grandke T (1983) Interpolation algorithms for discrete Fourier transforms of
    weighted signals. IEEE Trans Instrum Meas 32(2):350-355.
[5] D'Antona G, Ferrero A (2006) Digital Signal Processing for Measurement Systems.
    Springer (flat-top window coefficients, as in scipy.signal.windows.flattop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.fft
import scipy.optimize
import scipy.signal

from geardiag.errors import SignalError

__all__ = [
    "WINDOWS",
    "checked_samples",
    "checked_positive",
    "WindowProperties",
    "window_properties",
    "window_samples",
    "window_response",
    "leakage_envelope",
    "frequency_resolution",
    "record_length",
    "Spectrum",
    "amplitude_spectrum",
    "interpolate_peaks",
    "interpolate_peak",
]


# Cosine-sum coefficients a_k of w_n = sum_k (-1)^k a_k cos(2 pi k n / N).
WINDOWS: dict[str, tuple[float, ...]] = {
    "rectangular": (1.0,),
    "hann": (0.5, 0.5),  # [1]
    "hamming": (0.54, 0.46),  # [1]
    "blackman-harris": (0.35875, 0.48829, 0.14128, 0.01168),  # [1], 4-term -92 dB
    "flattop": (0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368),  # [5]
}


def checked_samples(x, name: str = "x", min_length: int = 2) -> np.ndarray:
    """``x`` as a 1-D float64 array, or a :class:`SignalError` saying what is wrong.

    Rejects arrays that are not one-dimensional, shorter than ``min_length`` or that hold
    NaN or inf (the error names the first bad index and how many there are).
    """
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise SignalError(name, type(x).__name__, "must be a one-dimensional array of numbers") from None
    if arr.ndim != 1:
        raise SignalError(f"{name}.shape", arr.shape, "must be one-dimensional (one channel)")
    if arr.size < min_length:
        raise SignalError(f"{name}.size", arr.size, f"needs at least {min_length} samples")
    if math.isfinite(float(np.sum(arr))):  # a NaN or an inf makes the sum NaN or inf: no sample to look for
        return np.ascontiguousarray(arr)
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise SignalError(
            f"{name}[{bad[0]}]",
            float(arr[bad[0]]),
            f"samples must be finite; {bad.size} of {arr.size} samples are NaN or inf, the first at index {bad[0]}",
        )
    return np.ascontiguousarray(arr)


def _coefficients(window: str) -> tuple[float, ...]:
    if window not in WINDOWS:
        raise SignalError("window", window, f"must be one of {', '.join(WINDOWS)}")
    return WINDOWS[window]


def window_samples(window: str, n: int) -> np.ndarray:
    """The periodic window of length ``n``: w_n = sum_k (-1)^k a_k cos(2 pi k n / N) ([1])."""
    a = _coefficients(window)
    phase = 2 * np.pi * np.arange(n) / n
    w = np.full(n, a[0])  # cos(0 phase) = 1
    for k in range(1, len(a)):
        w += (-1) ** k * a[k] * np.cos(k * phase)
    return w


@lru_cache(maxsize=8)
def _window_of(window: str, n: int) -> np.ndarray:
    """:func:`window_samples`, kept for the last few lengths (a record's channels share their cuts), read-only."""
    w = window_samples(window, n)
    w.flags.writeable = False
    return w


def _periodic_sinc(x: np.ndarray, n: int | None) -> np.ndarray:
    """sin(pi x) / (N sin(pi x / N)), the normalised Dirichlet kernel; np.sinc for N -> inf."""
    if n is None:
        return np.sinc(x)
    den = n * np.sin(np.pi * x / n)
    small = np.abs(den) < 1e-12
    return np.where(small, 1.0, np.sin(np.pi * x) / np.where(small, 1.0, den))


def window_response(window: str, offset, n: int | None = None) -> np.ndarray:
    """Normalised amplitude response |W(delta)| / W(0) of the window at ``offset`` bins.

    The amplitude a tone reads at a bin ``offset`` bins away from it. For the periodic
    cosine-sum window of length ``n`` the DFT is a sum of shifted Dirichlet kernels,

    .. math::
        W(\\delta) \\propto a_0 D(\\delta) + \\sum_{k \\ge 1} \\frac{a_k}{2}
        \\left[e^{-i\\pi k/N} D(\\delta - k) + e^{i\\pi k/N} D(\\delta + k)\\right],
        \\quad D(x) = \\frac{\\sin \\pi x}{N \\sin(\\pi x / N)}

    ([1]); ``n=None`` gives the limit N -> infinity (D = sinc).
    """
    a = _coefficients(window)
    d = np.asarray(offset, dtype=float)
    total = a[0] * _periodic_sinc(d, n).astype(complex)
    for k in range(1, len(a)):
        twist = 1.0 if n is None else np.exp(1j * np.pi * k / n)
        total = total + 0.5 * a[k] * (_periodic_sinc(d - k, n) / twist + _periodic_sinc(d + k, n) * twist)
    return np.abs(total) / a[0]


@dataclass(frozen=True, slots=True)
class WindowProperties:
    """Figures of merit of a window, in DFT bins (1 bin = 1 / record length).

    ``coherent_gain`` sum(w)/N ([1]); ``enbw`` the equivalent noise bandwidth
    N sum(w^2) / sum(w)^2 ([1]); ``bandwidth_6db`` the full width at -6 dB, the
    spacing at which two equal tones just resolve ([1]); ``main_lobe`` the
    half width of the main lobe to its first null; ``scalloping_loss_db`` the loss of a
    tone half-way between bins ([1]). Values are the large-N limits.
    """

    name: str
    coherent_gain: float
    enbw: float
    bandwidth_6db: float
    main_lobe: float
    scalloping_loss_db: float


@lru_cache(maxsize=None)
def window_properties(window: str) -> WindowProperties:
    """:class:`WindowProperties` of a window in :data:`WINDOWS`, from its coefficients.

    .. math::
        CG = a_0, \\qquad ENBW = \\frac{a_0^2 + \\tfrac12 \\sum_{k\\ge1} a_k^2}{a_0^2}

    (Parseval on the cosine sum, [1]); the -6 dB point and the first null
    are found on :func:`window_response`.
    """
    a = _coefficients(window)
    cg = a[0]
    enbw = (a[0] ** 2 + 0.5 * sum(ak**2 for ak in a[1:])) / a[0] ** 2
    grid = np.linspace(0.0, len(a) + 1.0, 20001)
    r = window_response(window, grid)
    below_half = int(np.argmax(r < 0.5))  # past the (possibly rippled) top of the main lobe
    i = below_half + int(np.flatnonzero(np.diff(r[below_half:]) > 0)[0])  # first minimum: the first null
    null = scipy.optimize.minimize_scalar(
        lambda d: float(window_response(window, d)), bounds=(grid[max(i - 1, 0)], grid[i + 1]), method="bounded",
        options={"xatol": 1e-10},
    ).x
    null = round(null) if abs(null - round(null)) < 1e-6 else null  # a K-term cosine sum's null is at K bins
    half = 10 ** (-6.0 / 20)
    b6 = 2 * scipy.optimize.brentq(lambda d: float(window_response(window, d)) - half, 0.0, null)
    scallop = -20 * math.log10(float(window_response(window, 0.5)))
    return WindowProperties(window, cg, enbw, b6, float(null), scallop)


@lru_cache(maxsize=None)
def leakage_table(window: str) -> tuple[np.ndarray, np.ndarray]:
    """The table :func:`leakage_envelope` interpolates: offsets [bins] 0..512 by 1/32, envelope there."""
    d = np.linspace(0.0, 512.0, 512 * 32 + 1)
    r = window_response(window, d)
    return d, np.maximum.accumulate(r[::-1])[::-1]


def leakage_envelope(window: str, offset) -> np.ndarray:
    """Largest amplitude a tone leaks to ``offset`` bins or further away, relative to its own.

    max over |u| >= |offset| of :func:`window_response` (large-N limit), tabulated to 512
    bins and continued beyond as 1/offset (the slowest side-lobe decay of these windows,
    [1]), so it never under-states the leakage.
    """
    d, env = leakage_table(window)
    x = np.abs(np.asarray(offset, dtype=float))
    inside = np.interp(np.minimum(x, d[-1]), d, env)
    return np.where(x <= d[-1], inside, env[-1] * d[-1] / np.maximum(x, d[-1]))


def frequency_resolution(duration: float, window: str = "hann") -> float:
    """Smallest spacing [Hz] at which two equal lines show as two, for a record of ``duration`` [s].

    The window's 6-dB bandwidth over the record length, B_6dB / T ([1]: two
    equal-strength tones closer than the 6-dB bandwidth merge into one lobe). The bin
    spacing 1/T is finer than this; it is :attr:`Spectrum.bin_width`.
    """
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise SignalError("duration", duration, "must be a finite number of seconds > 0")
    return window_properties(window).bandwidth_6db / duration


def record_length(resolution: float, window: str = "hann") -> float:
    """Record length [s] needed to resolve lines ``resolution`` [Hz] apart: T = B_6dB / resolution."""
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution) and resolution > 0):
        raise SignalError("resolution", resolution, "must be a finite frequency > 0 Hz")
    return window_properties(window).bandwidth_6db / resolution


@dataclass(frozen=True, slots=True, eq=False)
class Spectrum:
    """One-sided amplitude spectrum: a sinusoid of amplitude A [unit] reads A at its line.

    ``frequency`` is in Hz (``axis="Hz"``) or in orders of a shaft (``axis="order"``,
    cycles per revolution); ``sample_rate`` is then in samples per second or per
    revolution. ``segment_length`` samples were analysed per segment, ``segments`` of
    them averaged.
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    sample_rate: float
    segment_length: int
    segments: int
    window: str
    unit: str = ""
    axis: str = "Hz"

    @property
    def bin_width(self) -> float:
        """DFT bin spacing 1 / T_segment [axis units]: the scale of every line width."""
        return self.sample_rate / self.segment_length

    @property
    def spacing(self) -> float:
        """Spacing of the frequency grid [axis units]: the bin width, or finer when zoomed."""
        return float(self.frequency[1] - self.frequency[0])


def checked_positive(value, name: str, unit: str) -> float:
    if not (isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0):
        raise SignalError(name, value, f"must be a finite number > 0{unit}")
    return float(value)


def amplitude_spectrum(
    x,
    fs: float,
    *,
    window: str = "hann",
    segment: int | None = None,
    overlap: float = 0.5,
    band: tuple[float, float] | None = None,
    points: int | None = None,
    detrend: bool = True,
    unit: str = "",
) -> Spectrum:
    """Amplitude spectrum of ``x`` sampled at ``fs`` [Hz], scaled so a sine of amplitude A reads A.

    Parameters
    ----------
    x : array_like
        Samples [unit].
    fs : float
        Sample rate [Hz] (or samples per revolution; the axis then is in orders).
    window : str
        One of :data:`WINDOWS`. "flattop" reads off-bin tones within 0.01 dB; "hann"
        resolves closer lines.
    segment : int, optional
        Samples per segment. Omitted, the whole record is one segment (finest
        resolution). Shorter segments are averaged as in Welch's method ([2]): the
        squared magnitudes of the windowed segments are averaged and the square root
        taken, so a stationary tone still reads its amplitude while the noise
        fluctuation shrinks.
    overlap : float
        Fraction of a segment shared by neighbours, in [0, 1).
    band : (float, float), optional
        Zoom: evaluate only [lo, hi] [Hz] with the chirp-z transform ([3]); the same
        DTFT as the FFT, on any grid.
    points : int, optional
        Grid points in ``band``; by default the bin spacing fs / segment. A denser grid
        interpolates the same resolution; a coarser one is refused.
    detrend : bool
        Remove each segment's mean first (the 0 Hz line then reads ~0 and the mean's
        window leakage does not cover the lowest lines).

    Returns
    -------
    Spectrum

    Notes
    -----
    .. math::
        A(f) = \\frac{c(f)}{\\sum_n w_n}
        \\sqrt{\\frac1K \\sum_{j=1}^{K} \\Big|\\sum_n w_n x_{j,n} e^{-2\\pi i f n / f_s}\\Big|^2},
        \\qquad c = 2 \\text{ except } c(0) = c(f_s/2) = 1

    ([1], [2]).
    """
    x = checked_samples(x, "x")
    fs = checked_positive(fs, "fs", " Hz")
    coefficients = _coefficients(window)
    n = x.size
    seg = n if segment is None else segment
    if segment is None and n <= 2 * len(coefficients):
        raise SignalError("samples", n, f"is too short for a {window} spectrum: it needs at least "
                          f"{2 * len(coefficients) + 1} samples")
    if not (isinstance(seg, (int, np.integer)) and not isinstance(seg, bool) and 2 * len(coefficients) < seg <= n):
        raise SignalError("segment", segment, f"must be an integer number of samples from {2 * len(coefficients) + 1} "
                          f"to the record length {n}")
    if not (isinstance(overlap, (int, float)) and 0.0 <= overlap < 1.0):
        raise SignalError("overlap", overlap, "must be a fraction in [0, 1)")
    step = max(1, seg - int(round(overlap * seg)))
    frames = np.lib.stride_tricks.sliding_window_view(x, seg)[::step]
    if detrend:
        frames = frames - frames.mean(axis=1, keepdims=True)
    w = _window_of(window, int(seg))
    frames = frames * w
    bin_width = fs / seg
    if band is None:
        if points is not None:
            raise SignalError("points", points, "only applies with a band; omit it for the full band")
        freq = np.fft.rfftfreq(seg, 1.0 / fs)
        spectrum = scipy.fft.rfft(frames, axis=-1)  # numpy's pocketfft, but keeping the plan of the length
    else:
        try:
            lo, hi = (float(v) for v in band)
        except (TypeError, ValueError):
            raise SignalError("band", band, "must be two frequencies (lo, hi) in Hz") from None
        if not (0.0 <= lo < hi <= fs / 2):
            raise SignalError("band", band, f"needs 0 <= lo < hi <= fs/2 = {fs / 2:g} Hz")
        natural = int(math.ceil((hi - lo) / bin_width - 1e-9)) + 1  # grid no coarser than a bin
        m = max(natural, 2) if points is None else points
        if not (isinstance(m, (int, np.integer)) and not isinstance(m, bool) and m >= 2):
            raise SignalError("points", points, "must be an integer >= 2")
        if (hi - lo) / (m - 1) > bin_width * (1 + 1e-9):
            raise SignalError("points", points, f"gives a grid coarser than the bin width {bin_width:g} Hz; "
                              f"use at least {natural} points for this band")
        freq = np.linspace(lo, hi, m)
        spectrum = scipy.signal.zoom_fft(frames, [lo, hi], m=m, fs=fs, endpoint=True, axis=-1)  # [3]
    power = np.mean(np.abs(spectrum) ** 2, axis=0)  # [2] average of the segments' periodograms
    edge = np.isclose(freq, 0.0, atol=1e-12 * fs) | np.isclose(freq, fs / 2, atol=1e-12 * fs, rtol=0)
    amplitude = np.sqrt(power) * np.where(edge, 1.0, 2.0) / w.sum()  # [1]: 2|X| / (N CG)
    return Spectrum(freq, amplitude, fs, int(seg), frames.shape[0], window, unit)


@lru_cache(maxsize=32)
def _ratio_table(window: str, spacing: float, n: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Offsets [bins] in [0, spacing / 2] and the neighbour-to-peak amplitude ratio at each (:func:`interpolate_peaks`).

    Kept for the last few (window, grid, length): a search reads thousands of peaks of one spectrum.
    """
    grid = np.linspace(0.0, spacing / 2, 4097)
    table = np.maximum.accumulate(window_response(window, spacing - grid, n) / window_response(window, grid, n))
    grid.flags.writeable = table.flags.writeable = False
    return grid, table


def interpolate_peaks(spectrum: Spectrum, indices) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and amplitudes of the lines whose peaks are at the grid points ``indices``.

    Uses the larger neighbour of each peak: for an isolated tone at offset delta (bins)
    from the peak point, the peak point and its neighbour at distance s read A R(delta)
    and A R(s - delta), R = :func:`window_response` for the analysed segment length;
    their ratio fixes delta (inverted on a table of 4097 points in [0, s/2]) and then A
    ([4], the interpolated FFT generalised to any cosine window and grid). Exact for an
    isolated tone without noise, up to the leakage of other lines (including the
    tone's own image at negative frequency: a few 1e-5 bin for a rectangular window
    2000 bins from 0 Hz, 1e-9 for Hann); removes the scalloping loss. The flat-top
    window's top ripples (its response exceeds 1 by 0.03 % off centre), so on grids
    finer than a bin its frequency is only good to ~0.3 bin and its amplitude to 3e-4.
    A point at the grid's edge, or one that is not a local maximum, is returned as it is.
    """
    a, f = spectrum.amplitude, spectrum.frequency
    k = np.atleast_1d(np.asarray(indices, dtype=int))
    freq, amp = f[k].astype(float), a[k].astype(float)
    inner = np.flatnonzero((k > 0) & (k < a.size - 1))
    kk = k[inner]
    local = (a[kk] > 0) & (a[kk] >= a[kk - 1]) & (a[kk] >= a[kk + 1])
    inner, kk = inner[local], kk[local]
    if kk.size == 0:
        return freq, amp
    side = np.where(a[kk + 1] >= a[kk - 1], 1, -1)
    ratio = a[kk + side] / a[kk]
    n = spectrum.segment_length
    grid, table = _ratio_table(spectrum.window, spectrum.spacing / spectrum.bin_width, n)
    delta = np.interp(ratio, table, grid)
    freq[inner] = f[kk] + side * delta * spectrum.bin_width
    amp[inner] = a[kk] / window_response(spectrum.window, delta, n)
    return freq, amp


def interpolate_peak(spectrum: Spectrum, index: int) -> tuple[float, float]:
    """Frequency and amplitude of the line whose peak is at grid point ``index`` (:func:`interpolate_peaks`)."""
    freq, amp = interpolate_peaks(spectrum, [index])
    return float(freq[0]), float(amp[0])
