"""Service configuration: a TOML file (stdlib ``tomllib``) validated once, at start-up.

Every key is known; an unknown key or a bad value raises :class:`InputError` with one line
that names the file, the table and the key, e.g. ``svc.toml: [forecast] horizon_s: must be > 0``.
The command-line options of ``predictor-service serve`` override the file.

Layout (all tables optional; the defaults serve one ship ``demo`` in zenoh peer mode)::

    ships = ["demo"]            # or [[ships]] tables with id = "..."; "*" = any ship that appears
    max_ships = 64              # engines for ships that appear through "*", at most (the
                                # ships listed by name always have their slot)

    [service]
    id = "svc-a"                # liveliness token deckcast/service/{id}; default host-pid
    queue_size = 100000         # inbound items waiting for the worker before new ones are dropped
    queue_bytes = 67108864      # ... and payload bytes waiting (either limit full -> queue_full)
    status_cache_s = 2.0        # an engine's status is recomputed at most this often
    idle_evict_s = 600.0        # a '*' ship with no sample for this long is evicted (0 = never)
    watchdog_s = 10.0           # a worker stalled/lagging this long: unhealthy, token withdrawn

    [zenoh]
    mode = "peer"               # peer | client | router
    listen = ["tcp/127.0.0.1:7447"]
    connect = []
    multicast_scouting = true   # zenoh's default; turn off on loopback tests
    config_file = "zenoh.json5" # a native zenoh config (TLS, access control; also --zenoh-config):
                                # mode/multicast above override it, listen/connect ADD to its own

    [engine]                    # predictor bank and selector (predictor_service.engine.EngineConfig)
    predictors = ["kam", "vr", "burg", "mean", "persistence"]
    selector = "affine"         # or "mse"
    score_window_s = 1800.0
    issue_interval_s = 1.0
    max_gap_s = 10.0            # a longer gap restarts warm-up
    bridge_gaps = true          # a shorter dropout is filled with the bank's own forecast
    [engine.predictor_params.kam]
    order = 8

    [forecast]
    horizon_s = 20.0
    step_s = 0.5
    cadence_s = 1.0             # publish a forecast every cadence_s of SAMPLE time per ship

    [limits]                    # input validation (service/ingest.py)
    max_abs_heave_m = 20.0
    max_abs_pitch_deg = 30.0
    max_abs_roll_deg = 45.0
    clock_jump_s = 3600.0       # a step in time_s larger than this is a clock jump
    clock_jump_confirm = 20     # consecutive samples on the new time base before it is adopted
    max_abs_time_s = 1e10       # |time_s| beyond this (ms/us/ns epochs) -> implausible_time
    max_payload_bytes = 262144  # a larger motion payload is rejected unread (payload_too_large)
    max_samples_per_message = 1000  # more -> the whole message is rejected (too_many_samples)

    [record]
    dir = "rec"                 # MCAP recordings (also --record DIR); empty = off
    rotate_size_mb = 256.0
    rotate_time_s = 3600.0
    flush_interval_s = 1.0
    status_interval_s = 60.0

    [state]                     # warm restart (also --state DIR; service/state.py)
    dir = "state"               # per-ship recent samples, replayed after a restart; empty = off
    interval_s = 30.0           # written every interval_s and at shutdown
    window_s = 600.0            # seconds of samples kept per ship

    [shard]                     # which ships this instance owns (for several instances)
    ships = ["a", "b"]          # an explicit list, or:
    index = 0                   # this instance's slot of ...
    count = 2                   # ... count, by a stable hash (CRC-32) of the ship id

    [logging]
    format = "plain"            # or "json"
    level = "info"
    rate_limit_s = 5.0          # the same kind of warning at most once per this many seconds
"""

from __future__ import annotations

import math
import os
import socket
import tomllib
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields, is_dataclass, replace
from typing import Any, get_type_hints

from .. import defaults
from ..errors import InputError
from ..keys import check_ship_id
from ..messages import CHANNELS
from ..selection import SELECTORS


def _key(default: Any = MISSING, *, minimum: float | None = None, choices: tuple[str, ...] | None = None,
         empty_is_none: bool = False, toml: str | None = None, custom: bool = False, **kw: Any) -> Any:
    """A configuration field with its TOML rule (read by :func:`_read_fields`): a number with
    a ``minimum`` may be 0 or more (else it must be > 0); an integer's minimum defaults to 0;
    ``choices`` for strings; ``empty_is_none`` turns "" into None; ``toml`` is the key's name
    in the file when it differs; ``custom`` = parsed by hand in :func:`parse_config`."""
    meta = {"minimum": minimum, "choices": choices, "empty_is_none": empty_is_none, "toml": toml,
            "custom": custom}
    return field(default=default, metadata=meta, **kw)


@dataclass(frozen=True)
class ZenohSettings:
    """How the service's zenoh session is opened (see :mod:`.session`)."""

    mode: str | None = _key(None, choices=("peer", "client", "router"))  # None: config_file's, else peer
    listen: tuple[str, ...] | None = None   # None: zenoh's default / config_file's
    connect: tuple[str, ...] | None = None
    multicast_scouting: bool | None = None  # None: zenoh's default (on) / config_file's
    config_file: str | None = None


@dataclass(frozen=True)
class EngineSettings:
    """Parameters handed to :class:`predictor_service.engine.EngineConfig`."""

    predictors: tuple[str, ...] | None = None       # None = the engine's default bank
    predictor_params: Mapping[str, Mapping[str, Any]] = _key(default_factory=dict, custom=True)
    selector: str = _key(defaults.SELECTOR, choices=SELECTORS)
    score_window_s: float = defaults.SCORE_WINDOW_S
    issue_interval_s: float = defaults.ISSUE_INTERVAL_S
    max_gap_s: float = defaults.MAX_GAP_S
    bridge_gaps: bool = defaults.BRIDGE_GAPS
    channels: tuple[str, ...] = _key(CHANNELS, custom=True)


@dataclass(frozen=True)
class ForecastSettings:
    horizon_s: float = defaults.HORIZON_S
    step_s: float = defaults.STEP_S
    cadence_s: float = defaults.CADENCE_S


@dataclass(frozen=True)
class Limits:
    """Input sanity limits; the defaults are far outside any carrier's motion (a Nimitz
    carrier in sea state 7 pitches and rolls about a degree rms: docs/pilot-and-deck-motion.md
    §B.3a)."""

    max_abs_heave_m: float = 20.0
    max_abs_pitch_deg: float = 30.0
    max_abs_roll_deg: float = 45.0
    clock_jump_s: float = 3600.0
    clock_jump_confirm: int = _key(20, minimum=1)
    #: |time_s| above this is not seconds: a UNIX time in ms is ~1.7e12, in us ~1.7e15, in ns
    #: ~1.7e18; 1e10 s is the year 2286.  Rejected as ``implausible_time``.
    max_abs_time_s: float = 1e10
    #: a motion payload larger than this is rejected whole (``payload_too_large``), unread
    max_payload_bytes: int = _key(262_144, minimum=64)
    #: a message with more samples is rejected whole (``too_many_samples``): at ~0.5 ms of
    #: engine work per sample, 1000 samples hold the worker (and every query) ~0.5 s
    max_samples_per_message: int = _key(1000, minimum=1)

    def max_abs(self) -> dict[str, float]:
        return {"heave_m": self.max_abs_heave_m, "pitch_deg": self.max_abs_pitch_deg,
                "roll_deg": self.max_abs_roll_deg}


@dataclass(frozen=True)
class RecordSettings:
    dir: str | None = _key(None, empty_is_none=True)
    rotate_size_mb: float = 256.0
    rotate_time_s: float = 3600.0
    flush_interval_s: float = 1.0
    status_interval_s: float = 60.0


@dataclass(frozen=True)
class StateSettings:
    """Warm restart (:mod:`.state`): per-ship recent samples in ``dir``."""

    dir: str | None = _key(None, empty_is_none=True)
    interval_s: float = 30.0
    window_s: float = 600.0


@dataclass(frozen=True)
class ShardSettings:
    """Ownership of ships across instances: an explicit list, or hash slot index of count."""

    ships: tuple[str, ...] | None = None
    index: int = 0
    count: int = _key(1, minimum=1)


@dataclass(frozen=True)
class LogSettings:
    format: str = _key("plain", choices=("plain", "json"))
    level: str = _key("info", choices=("debug", "info", "warning", "error"))
    rate_limit_s: float = _key(5.0, minimum=0.0)


def default_service_id() -> str:
    return f"{socket.gethostname()}-{os.getpid()}"


@dataclass(frozen=True)
class ServiceConfig:
    """The whole validated configuration of one service instance.

    Its fields are the file's: ``ships`` and ``max_ships`` at the top level, the scalars from
    ``service_id`` to ``watchdog_s`` in ``[service]`` (:data:`SERVICE_TABLE`), each nested
    settings object in the table of its field's name (``[zenoh]``, ``[engine]``, ...).
    """

    ships: tuple[str, ...] = _key(("demo",), custom=True)
    max_ships: int = _key(64, minimum=1)
    # the [service] table
    service_id: str = _key(default_factory=default_service_id, toml="id", custom=True)
    queue_size: int = _key(100_000, minimum=1)
    #: payload bytes waiting in the inbound queue before new messages are dropped (queue_full)
    queue_bytes: int = _key(64 * 2**20, minimum=1024)
    status_cache_s: float = _key(2.0, minimum=0.0)
    idle_evict_s: float = _key(600.0, minimum=0.0)
    watchdog_s: float = 10.0
    zenoh: ZenohSettings = ZenohSettings()
    engine: EngineSettings = EngineSettings()
    forecast: ForecastSettings = ForecastSettings()
    limits: Limits = Limits()
    record: RecordSettings = RecordSettings()
    state: StateSettings = StateSettings()
    shard: ShardSettings = ShardSettings()
    logging: LogSettings = LogSettings()

    @property
    def any_ship(self) -> bool:
        """True when ships that appear on ``deckcast/ship/*/motion`` are taken on."""
        return "*" in self.ships

    def engine_config(self):
        """The :class:`predictor_service.engine.EngineConfig` for every ship's engine."""
        from ..engine import EngineConfig

        e = self.engine
        kw: dict[str, Any] = dict(horizon_s=self.forecast.horizon_s, step_s=self.forecast.step_s,
                                  issue_interval_s=e.issue_interval_s, selector=e.selector,
                                  predictor_params={k: dict(v) for k, v in e.predictor_params.items()},
                                  score_window_s=e.score_window_s, max_gap_s=e.max_gap_s,
                                  bridge_gaps=e.bridge_gaps, channels=e.channels)
        if e.predictors is not None:
            kw["predictors"] = e.predictors
        return EngineConfig(**kw)

    def with_overrides(self, **kw: Any) -> ServiceConfig:
        return replace(self, **kw)


#: the ServiceConfig fields read from the [service] table (the rest of its scalars are top-level)
SERVICE_TABLE = ("service_id", "queue_size", "queue_bytes", "status_cache_s", "idle_evict_s",
                 "watchdog_s")


# --------------------------------------------------------------------------- parsing

class _Table:
    """One TOML table being read: pops known keys, then complains about leftovers."""

    def __init__(self, data: Mapping[str, Any], name: str, path: str):
        if not isinstance(data, Mapping):
            raise InputError(f"{name}: must be a table, got {type(data).__name__}", path=path)
        self.data = dict(data)
        self.name = name
        self.path = path

    def _err(self, key: str, msg: str) -> InputError:
        return InputError(f"{self.name} {key}: {msg}", path=self.path)

    def number(self, key: str, default: float, *, positive: bool = True,
               minimum: float | None = None) -> float:
        if key not in self.data:
            return default
        v = self.data.pop(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self._err(key, f"must be a finite number, got {v!r}")
        if positive and v <= 0:
            raise self._err(key, f"must be > 0, got {v!r}")
        if minimum is not None and v < minimum:
            raise self._err(key, f"must be >= {minimum}, got {v!r}")
        return float(v)

    def integer(self, key: str, default: int, *, minimum: int = 0) -> int:
        if key not in self.data:
            return default
        v = self.data.pop(key)
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise self._err(key, f"must be an integer >= {minimum}, got {v!r}")
        return v

    def boolean(self, key: str, default: bool) -> bool:
        if key not in self.data:
            return default
        v = self.data.pop(key)
        if not isinstance(v, bool):
            raise self._err(key, f"must be true or false, got {v!r}")
        return v

    def string(self, key: str, default: str | None, *, choices: tuple[str, ...] | None = None
               ) -> str | None:
        if key not in self.data:
            return default
        v = self.data.pop(key)
        if not isinstance(v, str):
            raise self._err(key, f"must be a string, got {v!r}")
        if choices is not None and v not in choices:
            raise self._err(key, f"must be one of {', '.join(choices)}; got {v!r}")
        return v

    def strings(self, key: str, default: tuple[str, ...] | None) -> tuple[str, ...] | None:
        if key not in self.data:
            return default
        v = self.data.pop(key)
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self._err(key, f"must be a list of strings, got {v!r}")
        return tuple(v)

    def table(self, key: str) -> _Table:
        sub = self.data.pop(key, {})
        return _Table(sub, f"[{key}]" if not self.name else f"{self.name[:-1]}.{key}]", self.path)

    def done(self) -> None:
        if self.data:
            keys = ", ".join(sorted(self.data))
            where = self.name or "top level"
            raise InputError(f"{where}: unknown key(s): {keys}", path=self.path)


def _read_fields(t: _Table, cls: type, names: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Read the fields of dataclass ``cls`` (or only ``names``) from table ``t`` by their type
    and :func:`_key` rule, defaults from the dataclass; ``custom`` fields are left out.  The
    one-line errors are those of :class:`_Table`."""
    hints = get_type_hints(cls)
    out: dict[str, Any] = {}
    for f in fields(cls):
        m = f.metadata
        if m.get("custom") or (names is not None and f.name not in names) or is_dataclass(hints[f.name]):
            continue
        key = m.get("toml") or f.name
        default: Any = None if f.default is MISSING else f.default
        kind = hints[f.name]
        if kind is float:
            lo = m.get("minimum")
            v: Any = t.number(key, default, positive=lo is None, minimum=lo)
        elif kind is int:
            v = t.integer(key, default, minimum=m.get("minimum") or 0)
        elif kind in (bool, bool | None):
            v = t.boolean(key, default)
        elif kind in (str, str | None):
            v = t.string(key, default, choices=m.get("choices"))
            if m.get("empty_is_none"):
                v = v or None
        elif kind in (tuple[str, ...], tuple[str, ...] | None):
            v = t.strings(key, default)
        else:  # a new kind of field needs a reader (or custom=True and code in parse_config)
            raise TypeError(f"no TOML reader for {cls.__name__}.{f.name}: {kind}")
        out[f.name] = v
    return out


def parse_config(data: Mapping[str, Any], path: str = "<config>") -> ServiceConfig:
    """Validate a decoded TOML document into a :class:`ServiceConfig` (InputError on any problem)."""
    top = _Table(data, "", path)
    name_top = "top level"
    # ships: a list of ids or [[ships]] tables with id
    ships: tuple[str, ...] | None = None
    if "ships" in top.data:
        raw = top.data.pop("ships")
        if not isinstance(raw, list) or not raw:
            raise InputError(f"{name_top} ships: must be a non-empty list of ids or [[ships]] "
                             f"tables, got {raw!r}", path=path)
        ids = []
        for i, item in enumerate(raw):
            if isinstance(item, Mapping):
                t = _Table(item, f"[[ships]] #{i + 1}", path)
                sid = t.string("id", None)
                if sid is None:
                    raise InputError(f"[[ships]] #{i + 1}: missing 'id'", path=path)
                t.done()
                item = sid
            if item != "*":
                check_ship_id(item, f"{path}: ships")
            ids.append(item)
        if len(set(ids)) != len(ids):
            raise InputError(f"{name_top} ships: duplicate id in {ids}", path=path)
        ships = tuple(ids)
    top_kw = _read_fields(top, ServiceConfig, ("max_ships",))

    svc = top.table("service")
    service_kw = _read_fields(svc, ServiceConfig, SERVICE_TABLE)
    service_id = svc.string("id", None) or default_service_id()
    check_ship_id(service_id, f"{path}: [service] id")  # same chunk rules
    svc.done()

    z = top.table("zenoh")
    zen = ZenohSettings(**_read_fields(z, ZenohSettings))
    z.done()
    if zen.config_file is not None:
        cf = zen.config_file
        if not os.path.isabs(cf) and path not in ("<config>",):
            cf = os.path.join(os.path.dirname(os.path.abspath(path)), cf)
        if not os.path.isfile(cf):
            raise InputError(f"[zenoh] config_file: no such file: {zen.config_file}", path=path)
        zen = replace(zen, config_file=cf)

    e = top.table("engine")
    pp_raw = e.data.pop("predictor_params", {})
    if not isinstance(pp_raw, Mapping) or not all(isinstance(v, Mapping) for v in pp_raw.values()):
        raise InputError("[engine] predictor_params: must be a table of tables "
                         "([engine.predictor_params.NAME])", path=path)
    channels: tuple[str, ...] = e.strings("channels", CHANNELS) or ()
    bad = [c for c in channels if c not in CHANNELS]
    if bad or not channels:
        raise InputError(f"[engine] channels: must be a non-empty subset of {list(CHANNELS)}, "
                         f"got {list(channels)}", path=path)
    eng = EngineSettings(predictor_params={k: dict(v) for k, v in pp_raw.items()}, channels=channels,
                         **_read_fields(e, EngineSettings))
    e.done()
    if eng.predictors is not None and not eng.predictors:
        raise InputError("[engine] predictors: must not be empty", path=path)

    f = top.table("forecast")
    fc = ForecastSettings(**_read_fields(f, ForecastSettings))
    f.done()
    n = round(fc.horizon_s / fc.step_s)
    if n < 1 or abs(n * fc.step_s - fc.horizon_s) > 1e-6 * fc.horizon_s:
        raise InputError(f"[forecast] horizon_s={fc.horizon_s} is not a whole number of "
                         f"step_s={fc.step_s}", path=path)

    sections: dict[str, Any] = {}
    for name, cls in (("limits", Limits), ("record", RecordSettings), ("state", StateSettings),
                      ("shard", ShardSettings), ("logging", LogSettings)):
        t = top.table(name)
        sections[name] = cls(**_read_fields(t, cls))
        t.done()
    shard = sections["shard"]
    for sid in shard.ships or ():
        check_ship_id(sid, f"{path}: [shard] ships")
    if shard.index >= shard.count:
        raise InputError(f"[shard] index: must be < count ({shard.count}), got {shard.index}", path=path)
    top.done()

    if ships is None:
        # a shard definition alone means "take the ships of my shard as they appear"
        sharded = shard.ships is not None or shard.count > 1
        ships = ("*",) if sharded else ("demo",)
    service_kw["service_id"] = service_id
    return ServiceConfig(ships=ships, **top_kw, **service_kw, zenoh=zen, engine=eng, forecast=fc,
                         **sections)


def load_config(path: str | None) -> ServiceConfig:
    """Read and validate a TOML file (None -> all defaults)."""
    if path is None:
        return parse_config({})
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError("no such config file", path=path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", path=path) from None
    return parse_config(data, path)
