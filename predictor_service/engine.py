"""The forecasting engine of one ship: the API the prediction service calls.

A :class:`ShipEngine` owns one :class:`~predictor_service.bank.ChannelBank` per motion
channel.  ``update`` feeds one :class:`~predictor_service.messages.MotionSample` (a
missing channel is a gap for that channel); ``forecast`` returns the published
:class:`~predictor_service.messages.ForecastMessage` (chosen method per channel, mean,
90 % interval, shrunk leads; never NaN); ``status`` a JSON-ready summary.

Example
-------
>>> eng = ShipEngine("demo", EngineConfig(predictors=("mean", "persistence")))
>>> eng.update(MotionSample(0.0, heave_m=0.1, pitch_deg=0.2, roll_deg=-0.3))
>>> msg = eng.forecast(horizon_s=10.0, step_s=1.0)
>>> len(msg.channels["roll_deg"].mean)
10
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from . import defaults
from .bank import MEAN, BankConfig, ChannelBank
from .messages import CHANNELS, ChannelForecast, ForecastMessage, MotionSample
from .predictors.base import n_steps


def _frozen_params(params: Mapping[str, Mapping[str, Any]]) -> Mapping[str, Mapping[str, Any]]:
    return MappingProxyType({str(k): MappingProxyType(dict(v)) for k, v in dict(params).items()})


@dataclass(frozen=True)
class EngineConfig:
    """Parameters of a ship's engine (see :class:`~predictor_service.bank.BankConfig`).

    Attributes
    ----------
    horizon_s, step_s : float
        Configured forecast horizon and lead step (s); a query may ask for another step
        and a horizon up to ``horizon_s``.
    issue_interval_s : float
        Sample time between two forecasts kept for scoring (s).
    predictors : tuple of str
        Registry names (:func:`predictor_service.predictors.make_predictor`); ``"mean"``
        is always added (the shrink target).
    predictor_params : Mapping[str, Mapping[str, Any]]
        Keyword arguments per predictor name.
    selector : str
        ``"affine"`` (the paper's eqs. 4-8) or ``"mse"``.
    score_window_s : float
        Length of the recent window of matured scores used for selection (s).
    skill_window_s : float
        Longer window from which the shrink-to-mean weights and the empirical 90 %
        intervals are estimated (s).
    max_gap_s : float
        A longer gap between finite samples of a channel restarts its warm-up (s).
    channels : tuple of str
        Channels followed (a subset of :data:`~predictor_service.messages.CHANNELS`).
    bridge_gaps : bool
        Fill dropouts shorter than ``max_gap_s`` with the bank's forecast (``BankConfig``).
    """

    horizon_s: float = defaults.HORIZON_S
    step_s: float = defaults.STEP_S
    issue_interval_s: float = defaults.ISSUE_INTERVAL_S
    # the default bank and why: predictor_service/defaults.py
    predictors: tuple[str, ...] = defaults.PREDICTORS
    predictor_params: Mapping[str, Mapping[str, Any]] = field(
        default_factory=lambda: MappingProxyType({}))
    selector: str = defaults.SELECTOR
    # 1800 s (the usual stationary sea-state record, and the Burg window), measured with
    # benchmarks/predictors.py (SS4-7 x 2 headings x 3 channels): a 120 s window put 4/24
    # rows within 1.10 x the optimal floor at every lead, 600 s 13/24; with the two-order Burg
    # a 600 s window lost 1-2 % of RMSE to picks of weaker methods that 1800 s avoids.
    score_window_s: float = defaults.SCORE_WINDOW_S
    max_gap_s: float = defaults.MAX_GAP_S
    skill_window_s: float = defaults.SKILL_WINDOW_S
    channels: tuple[str, ...] = CHANNELS
    bridge_gaps: bool = defaults.BRIDGE_GAPS

    def __post_init__(self) -> None:
        object.__setattr__(self, "predictors", tuple(self.predictors))
        object.__setattr__(self, "channels", tuple(self.channels))
        object.__setattr__(self, "predictor_params", _frozen_params(self.predictor_params))
        unknown = set(self.channels) - set(CHANNELS)
        if unknown or not self.channels:
            raise ValueError(f"channels must be a non-empty subset of {CHANNELS}, got {self.channels}")
        if not self.predictors:
            raise ValueError("predictors must name at least one predictor")
        extra = set(self.predictor_params) - set(self.predictors) - {MEAN}
        if extra:
            raise ValueError(f"predictor_params for predictors not in the bank: {sorted(extra)}")
        self.bank_config()  # validates the rest

    def bank_config(self) -> BankConfig:
        """The per-channel :class:`BankConfig` these parameters describe."""
        return BankConfig(horizon_s=self.horizon_s, step_s=self.step_s,
                          issue_interval_s=self.issue_interval_s, selector=self.selector,
                          score_window_s=self.score_window_s, skill_window_s=self.skill_window_s,
                          max_gap_s=self.max_gap_s, bridge_gaps=self.bridge_gaps)


class ShipEngine:
    """Predictor banks for every channel of one ship (module docstring).

    ``update`` ignores a sample whose time is not after the last one (the service
    validates and counts those before they get here).
    """

    def __init__(self, ship: str, config: EngineConfig = EngineConfig()) -> None:
        self.ship = str(ship)
        self.config = config
        bc = config.bank_config()
        self.banks: dict[str, ChannelBank] = {
            ch: ChannelBank.from_names(ch, config.predictors, config.predictor_params, bc)
            for ch in config.channels}
        self._last_time_s: float | None = None
        self.n_updates = 0
        self.n_ignored = 0

    @property
    def last_time_s(self) -> float | None:
        """Time of the newest sample learnt (s), None before the first."""
        return self._last_time_s

    @property
    def warming_up(self) -> bool:
        """True while any channel with data is in warm-up, or no channel has data yet
        (the ``warming_up`` of the next :meth:`forecast`, without computing it)."""
        have = [b for b in self.banks.values() if b.has_data]
        return not have or any(not b.ready for b in have)

    def update(self, sample: MotionSample) -> None:
        """Learn one sample; a channel that is missing in it is a gap of that channel."""
        t = sample.time_s
        if self._last_time_s is not None and not t > self._last_time_s:
            self.n_ignored += 1
            return
        self._last_time_s = t
        self.n_updates += 1
        for ch, bank in self.banks.items():
            v = sample.get(ch)
            bank.update(t, float("nan") if v is None else v)

    def _has_data(self, ch: str) -> bool:
        return self.banks[ch].has_data

    def forecast(self, horizon_s: float | None = None, step_s: float | None = None,
                 channels: Sequence[str] | None = None) -> ForecastMessage:
        """The newest forecast (``ValueError`` naming the problem for a bad parameter).

        Channels that have had no finite sample yet are left out.  ``warming_up`` is True
        while any channel in the message is still in warm-up, or when none has data yet.
        """
        cfg = self.config
        horizon_s = cfg.horizon_s if horizon_s is None else float(horizon_s)
        step_s = cfg.step_s if step_s is None else float(step_s)
        if not (horizon_s > 0 and step_s > 0):
            raise ValueError(f"horizon_s and step_s must be > 0, got {horizon_s}, {step_s}")
        if horizon_s > cfg.horizon_s * (1 + 1e-9):
            raise ValueError(f"horizon_s={horizon_s:g} exceeds the configured {cfg.horizon_s:g} s")
        n_steps(horizon_s, step_s)
        if channels is None:
            channels = cfg.channels
        channels = tuple(channels)
        unknown = [c for c in channels if c not in self.banks]
        if unknown:
            raise ValueError(f"unknown channel(s) {unknown}; this engine follows {list(cfg.channels)}")
        out: dict[str, ChannelForecast] = {}
        warming = False
        for ch in channels:
            bank = self.banks[ch]
            if not self._has_data(ch):
                continue
            comp = bank.forecast(horizon_s, step_s)
            warming |= not bank.ready
            out[ch] = ChannelForecast(comp.method, tuple(map(float, comp.mean)),
                                      tuple(map(float, comp.lower_90)),
                                      tuple(map(float, comp.upper_90)),
                                      tuple(map(bool, comp.shrunk)))
        issued = self._last_time_s if self._last_time_s is not None else 0.0
        warming |= not out
        return ForecastMessage(self.ship, float(issued), step_s, horizon_s, out, bool(warming))

    def status(self) -> dict[str, Any]:
        """JSON-ready: per channel warm-up/ready, selected method, per-method recent
        scores at 5/10/20 s (e' and RMSE) and the number scored."""
        chans = {ch: bank.status() for ch, bank in self.banks.items()}
        return {"ship": self.ship, "last_time_s": self._last_time_s,
                "warming_up": not any(self._has_data(ch) for ch in self.banks) or any(
                    c["state"] != "ready" for ch, c in chans.items() if self._has_data(ch)),
                "n_updates": self.n_updates, "n_ignored": self.n_ignored,
                "selector": self.config.selector, "score_window_s": self.config.score_window_s,
                "channels": chans}
