"""Autoregressive-model arithmetic shared by the AR predictors (KAM, Burg, VR's linear part).

Convention: x_t = sum_{i=1..p} a_i x_{t-i} + e_t (deviations from the mean), i.e. the
characteristic polynomial 1 - a_1 z^-1 - ... - a_p z^-p.  Box, Jenkins, Reinsel & Ljung,
*Time Series Analysis*, 5th ed. (2015), section 5.2 (minimum-MSE forecasts) and 5.1.1
(the psi-weights).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter


def ar_iterate(a: np.ndarray, hist: np.ndarray, n: int) -> np.ndarray:
    """Iterated (minimum-MSE) AR forecast of the next ``n`` values.

    Parameters
    ----------
    a : (p,) AR coefficients a_1..a_p.
    hist : (>= p,) past deviations from the mean, oldest first (only the last p are used).
    n : number of steps ahead.

    Returns
    -------
    (n,) forecasts x_hat(t+1) .. x_hat(t+n), eq. x_hat(t+k) = sum_i a_i x_hat(t+k-i) with
    x_hat = x for past values (Box et al. eq. 5.2.4).

    The recursion runs inside ``scipy.signal.lfilter`` (all-pole filter, zero input); its
    initial state for the transposed direct form II is zi[k] = sum_{j>=0} a_{j+k+1} x_{t-j}.
    """
    p = a.size
    if p == 0:
        return np.zeros(n)
    r = hist[-1 : -p - 1 : -1]  # x_t, x_{t-1}, ..., x_{t-p+1}
    zi = np.correlate(a, r, mode="full")[p - 1 :]
    den = np.empty(p + 1)
    den[0] = 1.0
    den[1:] = -a
    return lfilter(_ONE, den, np.zeros(n), zi=zi)[0]


def psi_weights(a: np.ndarray, n: int) -> np.ndarray:
    """psi_0 .. psi_{n-1} of the MA(infinity) form x_t = sum_j psi_j e_{t-j} (psi_0 = 1).

    psi_j = sum_{i=1..min(j,p)} a_i psi_{j-i}  (Box et al. eq. 5.1.6): the impulse response
    of the all-pole filter 1 / (1 - sum a_i z^-i).
    """
    imp = np.zeros(n)
    imp[0] = 1.0
    den = np.empty(a.size + 1)
    den[0] = 1.0
    den[1:] = -a
    return lfilter(_ONE, den, imp)


def ar_forecast_std(a: np.ndarray, sigma2: float, n: int) -> np.ndarray:
    """Standard deviation of the k-step forecast error, k = 1..n.

    Var e_t(k) = sigma_a^2 * sum_{j=0..k-1} psi_j^2  (Box et al. eq. 5.1.16).
    """
    psi = psi_weights(a, n)
    return np.sqrt(max(sigma2, 0.0) * np.cumsum(psi * psi))


def ar_forecast_matrix(a: np.ndarray, n: int) -> np.ndarray:
    """(n, p) matrix M with forecasts = M @ hist[-p:] (companion-matrix powers).

    Row k-1 is the first row of C^k, C the companion matrix of ``a`` (expressed on the
    history oldest-first).  Precomputed once per model refit, it makes every iterated
    forecast one matrix-vector product.

    Row recursion (Box et al. eq. 5.2.4 applied to the forecast's coefficients):
    x_hat(t+k) = sum_{i<k} a_i x_hat(t+k-i) + sum_{i>=k} a_i x_{t+k-i}; the second sum puts
    a_k..a_p on the newest history columns directly, the first reuses the k-1 rows already
    computed -- O(n^2 p) work instead of the O(n p^2) of multiplying companion powers, which
    matters for the long models (p = 240 > n = 63).
    """
    p = a.size
    M = np.zeros((n, p))
    for k in range(1, n + 1):
        m = max(p - k + 1, 0)  # history terms a_k..a_p
        row = M[k - 1]
        if m > 0:
            row[p - m :] = a[k - 1 :][::-1]  # a_{k+j} on column p-1-j (x_{t-j})
        q = min(k - 1, p)  # earlier forecasts x_hat(t+k-i), i = 1..q
        if q:
            row += a[:q] @ M[k - 2 :: -1][:q]
    return M


_ONE = np.ones(1)
