"""Walk-forward evaluation of the predictor bank on a motion record.

The record is streamed sample by sample through the very same
:class:`~predictor_service.bank.ChannelBank` code the service uses.  Each bank issues a
forecast of every predictor every ``issue_interval_s`` (1 s) of record time -- every
sample if the record is slower -- and each forecast uses only the samples up to its issue
time (the bank is online: it has not been shown anything later).  At every issue the
published forecast is composed twice from the bank's matured scores, with the affine
selector (the paper's eqs. 4-8) and with plain MSE selection.

Only once the whole record has been streamed are the forecasts compared with what
happened (linear interpolation between finite samples no more than ``interp_gap_s``
apart; leads beyond the record or across a gap are left out).  Forecasts issued before
``warmup_s`` after the first sample are not counted.

Reported per channel (:class:`ChannelResult`): the channel's standard deviation over the
evaluated span, RMSE per lead of every predictor, of the affine-selected and of the
MSE-selected forecast, how often each method was chosen, and the 90 % interval coverage
of the affine-selected forecast.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .bank import ChannelBank, Composite, Issue, interp_actual
from .engine import EngineConfig
from .errors import InputError
from .motion import MotionRecord

#: Leads (s) at which RMSE is reported (the issue's table and JSON contract).
HORIZONS_S = (1.0, 2.0, 5.0, 10.0, 15.0, 20.0)


@dataclass
class Moment:
    """Everything about one issue time of one channel, for the Fig. 5 style plot
    (each method's forecast with its own empirical 90 % interval, and both selections)."""

    time_s: float
    issue: Issue
    selected: Composite
    selected_mse: Composite


@dataclass
class ChannelResult:
    """Walk-forward scores of one channel (RMSE arrays align with ``horizons_s``)."""

    channel: str
    std: float
    horizons_s: tuple[float, ...]
    methods: dict[str, np.ndarray]
    selected: np.ndarray
    selected_mse: np.ndarray
    coverage_90: float
    coverage_90_by_lead: np.ndarray
    choices: dict[str, int]
    choices_mse: dict[str, int]
    shrunk_fraction: np.ndarray
    n_forecasts: int
    n_restarts: int
    #: issue times of the counted forecasts (s), and the affine-selected published means
    #: on the bank's lead grid, shape (n_forecasts, n) -- for inspection, not in the JSON
    issue_times_s: np.ndarray = field(default_factory=lambda: np.empty(0))
    published_mean: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))

    def nrmse(self, name: str) -> np.ndarray:
        """RMSE / std of a method (or ``"selected"``, ``"selected_mse"``)."""
        arr = getattr(self, name) if name in ("selected", "selected_mse") else self.methods[name]
        return arr / self.std


@dataclass
class EvaluationResult:
    """The result of :func:`evaluate`: per channel scores plus the run's parameters."""

    source: str
    horizons_s: tuple[float, ...]
    warmup_s: float
    config: EngineConfig
    channels: dict[str, ChannelResult]
    moments: dict[str, Moment] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract of ``predictor-service evaluate --json`` (plus extra keys)."""

        def lst(a):
            return [None if not np.isfinite(x) else float(x) for x in np.asarray(a, float)]

        chans = {}
        for name, c in self.channels.items():
            chans[name] = {
                "std": float(c.std),
                "methods": {m: {"rmse": lst(r), "nrmse": lst(r / c.std)} for m, r in c.methods.items()},
                "selected": {"rmse": lst(c.selected), "nrmse": lst(c.selected / c.std),
                             "coverage_90": float(c.coverage_90),
                             "coverage_90_by_lead": lst(c.coverage_90_by_lead),
                             "choices": dict(c.choices), "shrunk_fraction": lst(c.shrunk_fraction)},
                "selected_mse": {"rmse": lst(c.selected_mse), "nrmse": lst(c.selected_mse / c.std),
                                 "choices": dict(c.choices_mse)},
                "n_forecasts": int(c.n_forecasts), "n_restarts": int(c.n_restarts)}
        cfg = self.config
        return {"horizons_s": [float(h) for h in self.horizons_s], "source": self.source,
                "warmup_s": float(self.warmup_s),
                "config": {"horizon_s": cfg.horizon_s, "step_s": cfg.step_s,
                           "issue_interval_s": cfg.issue_interval_s,
                           "predictors": list(cfg.predictors), "score_window_s": cfg.score_window_s,
                           "skill_window_s": cfg.skill_window_s,
                           "max_gap_s": cfg.max_gap_s},
                "channels": chans}


class _Log:
    """Per-channel store of the forecasts issued after warm-up (bank lead grid)."""

    def __init__(self, names: Sequence[str], n: int):
        self.names = list(names)
        self.t: list[float] = []
        self.fc: list[np.ndarray] = []  # (P, n) per issue
        self.sel: list[np.ndarray] = []  # (3, n): mean, lower, upper of the affine selection
        self.mse: list[np.ndarray] = []  # (n,)
        self.shrunk: list[np.ndarray] = []
        self.choice: list[str] = []
        self.choice_mse: list[str] = []


def evaluate(record: MotionRecord, config: EngineConfig = EngineConfig(), warmup_s: float = 300.0,
             horizons_s: Sequence[float] = HORIZONS_S, progress: bool = False,
             moment_at_s: float | None = None, channels: Sequence[str] | None = None,
             interp_gap_s: float = 2.5, truth: MotionRecord | None = None) -> EvaluationResult:
    """Walk-forward evaluation of ``record`` (module docstring).

    Parameters
    ----------
    record : MotionRecord
    config : EngineConfig
        The bank (predictors, selector parameters, horizon, step, cadence).
    warmup_s : float
        Forecasts issued earlier than this after the first sample are not counted (s).
    horizons_s : sequence of float
        Leads to report (s); those beyond ``config.horizon_s`` are dropped.  Each must be a
        multiple of ``config.step_s``.
    progress : bool
        Show a tqdm progress bar on stderr (long records).
    moment_at_s : float, optional
        Keep the full forecasts of the issue nearest this record time for a plot
        (default: the last issue whose horizon lies inside the record).
    channels : sequence of str, optional
        Channels to evaluate (default: every channel of the record).
    interp_gap_s : float
        Largest spacing of the two samples the truth is interpolated between (s).
    truth : MotionRecord, optional
        Score against this record instead of ``record`` itself: the same motion as it really
        was (e.g. before a benchmark took samples away or disturbed their time stamps), so
        that a defect of the input stream is not also a defect of the yardstick.  It must
        hold every evaluated channel.

    Raises
    ------
    InputError
        The record is too short for one counted forecast, or a channel has no data.
    """
    bc = config.bank_config()
    hz = tuple(float(h) for h in horizons_s if h <= config.horizon_s + 1e-9)
    if not hz:
        raise InputError(f"no reporting lead within the horizon of {config.horizon_s:g} s")
    idx = np.array([int(round(h / config.step_s)) - 1 for h in hz])
    if np.any(np.abs((idx + 1) * config.step_s - np.array(hz)) > 1e-9):
        raise InputError(f"leads {hz} are not multiples of step_s={config.step_s:g}")
    chans = list(record.channels) if channels is None else list(channels)
    missing = [c for c in chans if c not in record.channels]
    if missing or not chans:
        raise InputError(f"{record.source or 'record'}: no channel(s) {missing or chans} to evaluate")
    if truth is not None and any(c not in truth.channels for c in chans):
        raise InputError(f"truth {truth.source or 'record'}: no channel(s) "
                         f"{[c for c in chans if c not in truth.channels]} to score against")
    if len(record) < 2:
        raise InputError(f"{record.source or 'record'}: fewer than 2 samples")
    t = record.time_s
    t_start = float(t[0])
    t_count = t_start + float(warmup_s)
    if t_count + config.horizon_s > t[-1]:
        raise InputError(f"{record.source or 'record'}: {record.duration_s:.0f} s is too short for "
                         f"--warmup-s {warmup_s:g} plus a {config.horizon_s:g} s horizon")
    banks = {c: ChannelBank.from_names(c, config.predictors, config.predictor_params, bc)
             for c in chans}
    logs = {c: _Log(banks[c].names, banks[c].n_lead) for c in chans}
    # the moment to keep: nearest issue to moment_at_s, default the last that fits
    want = float(t[-1] - config.horizon_s) if moment_at_s is None else float(moment_at_s)
    moments: dict[str, Moment] = {}
    best_dt = {c: np.inf for c in chans}
    cols = [record.channels[c] for c in chans]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(t), file=sys.stderr, unit="sample", desc="evaluate",
                   mininterval=0.5, leave=False, disable=None)   # None: off when not a TTY
    tl = t.tolist()
    vals = [col.tolist() for col in cols]
    for k, tk in enumerate(tl):
        if bar is not None and k % 500 == 0 and k:
            bar.update(500)
        for c, col in zip(chans, vals):
            issue = banks[c].update(tk, col[k])
            if issue is None:
                continue
            bank = banks[c]
            counted = issue.time_s >= t_count
            near = abs(issue.time_s - want)
            keep = near < best_dt[c] and issue.time_s + config.horizon_s <= t[-1]
            if not (counted or keep):
                continue
            sel = bank.compose(issue.forecasts, issue.time_s, "affine")
            mse = bank.compose(issue.forecasts, issue.time_s, "mse")
            if keep:
                best_dt[c] = near
                own = Issue(issue.time_s, {n: bank.own_interval(p)
                                           for n, p in issue.forecasts.items()})
                moments[c] = Moment(issue.time_s, own, sel, mse)
            if counted:
                lg = logs[c]
                lg.t.append(issue.time_s)
                lg.fc.append(np.stack([issue.forecasts[n].mean for n in lg.names]))
                lg.sel.append(np.stack([sel.mean, sel.lower_90, sel.upper_90]))
                lg.mse.append(mse.mean)
                lg.shrunk.append(sel.shrunk)
                lg.choice.append(sel.method)
                lg.choice_mse.append(mse.method)
    if bar is not None:
        bar.close()
    ref = record if truth is None else truth
    results = {c: _score_channel(c, logs[c], ref, banks[c], idx, hz, t_count, interp_gap_s)
               for c in chans}
    return EvaluationResult(record.source, hz, float(warmup_s), config, results, moments)


def _score_channel(c: str, lg: _Log, record: MotionRecord, bank: ChannelBank, idx: np.ndarray,
                   hz: tuple[float, ...], t_count: float, interp_gap_s: float) -> ChannelResult:
    x = record.channels[c]
    ok = np.isfinite(x)
    ts, xs = record.time_s[ok], x[ok]
    if xs.size < 2:
        raise InputError(f"{record.source or 'record'}: channel {c} has no data")
    lead = bank.lead_s
    ti = np.array(lg.t)
    if ti.size == 0:
        raise InputError(f"{record.source or 'record'}: no forecast of {c} after the warm-up")
    truth = interp_actual(ts, xs, (ti[:, None] + lead[None, :]).ravel(), interp_gap_s)
    truth = truth.reshape(ti.size, lead.size)
    fc = np.stack(lg.fc)  # (N, P, n)
    sel = np.stack(lg.sel)  # (N, 3, n)
    mse = np.stack(lg.mse)

    def rmse(pred: np.ndarray) -> np.ndarray:
        e = pred - truth
        good = np.isfinite(e)
        n = good.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            r = np.sqrt(np.where(good, e * e, 0.0).sum(axis=0) / n)
        return r[idx]

    methods = {name: rmse(fc[:, i, :]) for i, name in enumerate(lg.names)}
    good = np.isfinite(truth)
    inside = (sel[:, 1, :] <= truth) & (truth <= sel[:, 2, :]) & good
    with np.errstate(invalid="ignore", divide="ignore"):
        cov_lead = inside.sum(axis=0) / good.sum(axis=0)
    coverage = float(inside.sum() / max(good.sum(), 1))
    std = float(np.std(xs[ts >= t_count])) if np.sum(ts >= t_count) > 1 else float(np.std(xs))

    def count(names: list[str]) -> dict[str, int]:
        out: dict[str, int] = {}
        for n in names:
            out[n] = out.get(n, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: -kv[1]))

    return ChannelResult(c, std, hz, methods, rmse(sel[:, 0, :]), rmse(mse), coverage,
                         cov_lead[idx], count(lg.choice), count(lg.choice_mse),
                         np.mean(np.stack(lg.shrunk), axis=0)[idx], int(ti.size), bank.n_restarts,
                         ti, sel[:, 0, :])


def format_table(result: EvaluationResult) -> str:
    """The printed report: RMSE/std per lead for every method and both selections."""
    lines = [f"walk-forward evaluation of {result.source or 'record'}: forecasts issued every "
             f"{result.config.issue_interval_s:g} s after a {result.warmup_s:g} s warm-up; "
             f"RMSE/std at each lead"]
    head = "  ".join(f"{h:>6g}s" for h in result.horizons_s)
    for c, r in result.channels.items():
        lines.append("")
        lines.append(f"{c}  (std {r.std:.4g}, {r.n_forecasts} forecasts"
                     + (f", {r.n_restarts} warm-up restart(s)" if r.n_restarts else "") + ")")
        lines.append(f"  {'method':<16}{head}")
        rows = [(m, r.methods[m]) for m in r.methods] + [("selected(affine)", r.selected),
                                                         ("selected(mse)", r.selected_mse)]
        for name, arr in rows:
            vals = "  ".join(f"{v / r.std:7.3f}" if np.isfinite(v) else "     --" for v in arr)
            lines.append(f"  {name:<16}{vals}")
        cov = "  ".join(f"{v:7.3f}" for v in r.coverage_90_by_lead)
        lines.append(f"  {'90% coverage':<16}{cov}   (all leads {r.coverage_90:.3f})")
        shr = "  ".join(f"{v:7.2f}" for v in r.shrunk_fraction)
        lines.append(f"  {'shrunk fraction':<16}{shr}")
        lines.append("  chosen (affine): " + ", ".join(f"{k} {v}" for k, v in r.choices.items()))
        lines.append("  chosen (mse):    " + ", ".join(f"{k} {v}" for k, v in r.choices_mse.items()))
    return "\n".join(lines)
