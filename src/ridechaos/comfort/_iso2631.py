"""ISO 2631-1:1997 frequency weightings and whole-body vibration measures.

The weightings are the products of the standard's Annex A transfer functions (also ISO 8041,
Table 3.1 there): band limiting (a 2nd-order Butterworth high pass at ``f1`` and low pass at
``f2``), the acceleration-velocity transition ``(1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)`` and
the upward step ``(1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) (w5/w6)^2``.

``Wf`` is the standard's weighting for motion sickness (clause 9, vertical): band limits 0.08 and
0.63 Hz, no acceleration-velocity numerator (``f3`` infinite), a resonance at 0.25 Hz (Q 0.86)
and the upward step from 0.0625 to 0.1 Hz (Q 0.80), Table A.2. Its factors at the one-third
octave frequencies 0.02-4 Hz are in the standard's Table 3; the tests check them.
"""

from __future__ import annotations

import numpy as np

# (f1, f2, f3, f4, Q4, f5, Q5, f6, Q6) in Hz, ISO 2631-1 Annex A, Table A.2
WEIGHTINGS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),  # vertical, seated/standing
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, np.inf, 1.0, np.inf, 1.0),  # horizontal
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, np.inf, 1.0, np.inf, 1.0),  # rotational
    "Wf": (0.08, 0.63, np.inf, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),  # motion sickness
}

# the response of Wf (band-limited at 0.08 Hz) has died away after this many seconds
MSDV_PAD_S = 60.0

# ISO 2631-1, clause 8.2 / Annex C: comfort reactions to the total vibration value (m/s^2)
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, np.inf, "extremely uncomfortable"),
)

# ISO 2631-1 Table 1, seat, comfort: multiplying factor of pitch (r_y) in m/rad
PITCH_FACTOR = 0.4


def weighting(f, name: str = "Wk") -> np.ndarray:
    """Complex frequency weighting ``W(j 2 pi f)`` of ISO 2631-1 Annex A at frequencies ``f``
    (Hz); ``|W|`` is the weighting factor of the standard's Table 3."""
    if name not in WEIGHTINGS:
        raise ValueError(f"weighting must be one of {', '.join(WEIGHTINGS)}, got {name!r}")
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = WEIGHTINGS[name]
    f = np.asarray(f, dtype=float)
    s = 2j * np.pi * f
    with np.errstate(divide="ignore", invalid="ignore"):
        w1, w2, w3, w4 = (2 * np.pi * x for x in (f1, f2, f3, f4))
        high = 1.0 / (1.0 + np.sqrt(2.0) * w1 / s + (w1 / s) ** 2)
        low = 1.0 / (1.0 + np.sqrt(2.0) * s / w2 + (s / w2) ** 2)
        trans = (1.0 + s / w3) / (1.0 + s / (q4 * w4) + (s / w4) ** 2)
        if np.isfinite(f5):
            w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
            step = (1.0 + s / (q5 * w5) + (s / w5) ** 2) / (1.0 + s / (q6 * w6) + (s / w6) ** 2)
            step = step * (w5 / w6) ** 2
        else:
            step = 1.0
        out = high * low * trans * step
    return np.where(f > 0, out, 0.0)


def weighted_signal(a, fs: float, name: str = "Wk", pad: bool = False) -> np.ndarray:
    """The frequency-weighted acceleration, by multiplying the signal's spectrum by ``W``.

    Exact for a periodic steady state recorded over a whole number of periods (the FFT of such
    a record has no leakage). For a record that starts and ends at rest (a pass over a road),
    ``pad`` appends as many zeros as the record is long, so the filtering is linear, not
    circular.
    """
    a = np.asarray(a, dtype=float)
    n = a.size * (2 if pad else 1)
    spec = np.fft.rfft(a - (0.0 if pad else a.mean()), n=n)
    f = np.fft.rfftfreq(n, d=1.0 / fs)
    return np.fft.irfft(spec * weighting(f, name), n=n)[: a.size]


def mtvv(aw, fs: float, tau: float = 1.0) -> float:
    """Maximum transient vibration value: the largest running r.m.s. of ``aw`` over ``tau``
    seconds (ISO 2631-1 clause 6.3.1, linear integration), m/s^2."""
    aw = np.asarray(aw, dtype=float)
    k = max(1, int(round(tau * fs)))
    if aw.size <= k:
        return rms(aw)
    c = np.concatenate([[0.0], np.cumsum(aw * aw)])
    return float(np.sqrt(np.max(c[k:] - c[:-k]) / k))


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def vdv(aw, fs: float) -> float:
    """Vibration dose value ``(integral aw^4 dt)^(1/4)`` (m/s^1.75), ISO 2631-1 clause 6.3.2."""
    aw = np.asarray(aw, dtype=float)
    return float((np.sum(aw**4) / fs) ** 0.25)


def comfort_band(a_v: float) -> list[str]:
    """The comfort reactions of ISO 2631-1 Annex C whose (overlapping) ranges hold ``a_v``."""
    return [label for lo, hi, label in COMFORT_BANDS if lo <= a_v < hi] or ["not uncomfortable"]


def vibration_measures(a, fs: float, name: str = "Wk", pad: bool = False) -> dict:
    """Weighted r.m.s. ``a_w``, peak, crest factor, VDV, MTVV, and whether the standard's
    additional method applies (crest factor above 9, clause 6.2.1, or
    ``VDV / (a_w T^(1/4)) > 1.75``, clause 6.3.3)."""
    aw = weighted_signal(a, fs, name, pad)
    a_w = rms(aw)
    peak = float(np.max(np.abs(aw))) if aw.size else 0.0
    crest = peak / a_w if a_w > 0 else 0.0
    dose = vdv(aw, fs)
    duration = aw.size / fs
    ratio = dose / (a_w * duration**0.25) if a_w > 0 else 0.0
    return {"a_w": a_w, "peak": peak, "crest_factor": crest, "vdv": dose, "vdv_ratio": ratio,
            "mtvv": mtvv(aw, fs), "use_vdv": bool(crest > 9.0 or ratio > 1.75)}  # fmt: skip


def msdv(a, fs: float, pad: bool = False) -> float:
    """Motion sickness dose value ``MSDV = (integral a_wf(t)^2 dt)^(1/2)`` (m/s^1.5), ISO 2631-1
    clause 9.2.2, of the acceleration ``a`` (m/s^2, sampled at ``fs`` Hz) weighted by ``Wf``.

    Without ``pad`` the record is taken as periodic (as :func:`weighted_signal`): a sinusoid of
    amplitude ``A`` over ``T`` s (a whole number of periods) gives ``|W_f(f)| A sqrt(T / 2)``.
    With ``pad`` (a record that starts and ends at rest) zeros are appended, as many as the
    record holds and at least :data:`MSDV_PAD_S` s, and the weighted signal's energy is counted
    over the whole padded length: what the 0.08-0.63 Hz band-pass rings on after the record
    ends is part of the dose."""
    a = np.asarray(a, dtype=float)
    if not pad:
        aw = weighted_signal(a, fs, "Wf")
    else:
        n = a.size + max(a.size, int(np.ceil(MSDV_PAD_S * fs)))
        f = np.fft.rfftfreq(n, d=1.0 / fs)
        aw = np.fft.irfft(np.fft.rfft(a, n=n) * weighting(f, "Wf"), n=n)
    return float(np.sqrt(np.sum(aw * aw) / fs))
