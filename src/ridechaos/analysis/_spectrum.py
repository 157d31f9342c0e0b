"""Power spectrum and the 0-1 test for chaos."""

from __future__ import annotations

import numpy as np


def power_spectrum(x, fs: float, *, nperseg: int | None = None):
    """One-sided power spectral density by Welch's method (Hann window, 50 % overlap).

    Parameters
    ----------
    x : array_like, shape (n,)
        Evenly sampled signal.
    fs : float
        Sampling frequency (Hz).
    nperseg : int, optional
        Segment length; default ``min(n, 4096)`` rounded down to a power of two.

    Returns
    -------
    f : ndarray (Hz), psd : ndarray (unit**2 / Hz)
    """
    x = np.asarray(x, dtype=float)
    if nperseg is None:
        nperseg = 2 ** int(np.floor(np.log2(max(8, min(len(x), 4096)))))
    from scipy.signal import welch  # 0.4 s of import: only where a spectrum is made

    return welch(x - x.mean(), fs=fs, nperseg=nperseg, scaling="density")


def zero_one_test(series, *, n_c: int = 100, seed: int = 0) -> float:
    """Gottwald-Melbourne 0-1 test for chaos, correlation method.

    Returns the median over ``n_c`` random frequencies ``c`` in ``(pi/5, 4 pi/5)`` of the
    correlation ``K_c`` of the mean square displacement with time: near 0 for regular motion,
    near 1 for chaos. Gottwald & Melbourne, SIAM J. Appl. Dyn. Syst. 8 (2009) 129-145. Use a
    series sampled well below the dominant frequency (e.g. a Poincaré section); oversampled
    series give false zeros.
    """
    phi = np.asarray(series, dtype=float)
    phi = phi[np.isfinite(phi)]
    n = phi.size
    if n < 100:
        raise ValueError("the 0-1 test needs at least 100 samples")
    if np.ptp(phi) == 0:
        return 0.0
    phi = (phi - phi.mean()) / phi.std()
    rng = np.random.default_rng(seed)
    ncut = n // 10
    jj = np.arange(1, n + 1)
    nn = np.arange(1, ncut + 1)
    ks = []
    for c in rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c):
        p = np.cumsum(phi * np.cos(jj * c))
        q = np.cumsum(phi * np.sin(jj * c))
        msd = np.array([np.mean((p[k:] - p[:-k]) ** 2 + (q[k:] - q[:-k]) ** 2) for k in nn])
        msd -= (phi.mean() ** 2) * (1 - np.cos(nn * c)) / (1 - np.cos(c))
        ks.append(np.corrcoef(nn, msd)[0, 1])
    return float(np.median(ks))


def harmonics(f0: float, f_max: float) -> np.ndarray:
    """Multiples of ``f0`` up to ``f_max``."""
    return f0 * np.arange(1, int(f_max // f0) + 1)
