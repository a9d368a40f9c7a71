"""Every key of the service configuration's [engine] and [forecast] tables reaches the object it
configures -- the engine, every channel bank, every predictor and its resampler -- and every
default comes from one place (predictor_service/defaults.py).  (This would have caught a
max_gap_s that stopped at the bank while the predictors kept 10 s.)"""

from __future__ import annotations

import dataclasses

from predictor_service import defaults
from predictor_service.bank import BankConfig
from predictor_service.engine import EngineConfig, ShipEngine
from predictor_service.service.config import EngineSettings, ForecastSettings, parse_config

#: a value for every key, none of them a default
ENGINE = {"selector": "mse", "score_window_s": 777.0, "issue_interval_s": 2.0, "max_gap_s": 33.0,
          "bridge_gaps": False,
          "channels": ["heave_m", "roll_deg"], "predictors": ["kam", "burg", "mean"],
          "predictor_params": {"burg": {"memory_s": 90.0}}}
FORECAST = {"horizon_s": 15.0, "step_s": 1.5, "cadence_s": 2.5}


def test_every_engine_and_forecast_key_reaches_its_object():
    cfg = parse_config({"engine": ENGINE, "forecast": FORECAST})
    assert cfg.forecast.cadence_s == 2.5                  # read by the service's publish gate
    eng = ShipEngine("reach", cfg.engine_config())
    assert set(eng.banks) == {"heave_m", "roll_deg"}
    for bank in eng.banks.values():
        bc = bank.config
        assert (bc.selector, bc.score_window_s, bc.issue_interval_s, bc.max_gap_s) == ("mse", 777.0, 2.0, 33.0)
        assert bc.bridge_gaps is False
        assert (bc.horizon_s, bc.step_s) == (15.0, 1.5)
        assert set(bank.predictors) == {"kam", "burg", "mean"}
        for name, p in bank.predictors.items():
            if hasattr(p, "max_gap_s"):
                assert p.max_gap_s == 33.0, name
                assert p._rs.max_gap_s == 33.0, name         # the resampler that restarts it
        assert bank.predictors["burg"].memory_s == 90.0


def test_the_defaults_agree_everywhere_and_come_from_one_place():
    eng, bank = EngineConfig(), BankConfig()
    es, fs = EngineSettings(), ForecastSettings()
    via_config = parse_config({}).engine_config()
    for obj in (eng, bank, via_config):
        assert (obj.horizon_s, obj.step_s) == (defaults.HORIZON_S, defaults.STEP_S)
        assert obj.issue_interval_s == defaults.ISSUE_INTERVAL_S
        assert obj.selector == defaults.SELECTOR and obj.max_gap_s == defaults.MAX_GAP_S
        assert obj.score_window_s == defaults.SCORE_WINDOW_S
        assert obj.skill_window_s == defaults.SKILL_WINDOW_S
    assert (es.selector, es.score_window_s, es.issue_interval_s, es.max_gap_s) == (
        defaults.SELECTOR, defaults.SCORE_WINDOW_S, defaults.ISSUE_INTERVAL_S, defaults.MAX_GAP_S)
    assert es.bridge_gaps == eng.bridge_gaps == bank.bridge_gaps == via_config.bridge_gaps == defaults.BRIDGE_GAPS
    assert (fs.horizon_s, fs.step_s, fs.cadence_s) == (defaults.HORIZON_S, defaults.STEP_S,
                                                        defaults.CADENCE_S)
    assert via_config.predictors == eng.predictors == defaults.PREDICTORS
    # the bank the engine builds by default is the bank's own default configuration
    assert dataclasses.asdict(eng.bank_config()) == dataclasses.asdict(bank)


def _every_key():
    """(table, key, kind, default, choices) of every key parse_config reads, found by watching
    it read an empty document (so a key added to the parser is covered without listing it)."""
    from predictor_service.service import config as cm

    seen = []
    kinds = ("number", "integer", "boolean", "string", "strings")
    orig = {k: getattr(cm._Table, k) for k in kinds}

    def watch(kind):
        def read(self, key, default, *a, **kw):
            seen.append((self.name, key, kind, default, kw.get("choices")))
            return orig[kind](self, key, default, *a, **kw)
        return read

    try:
        for k in kinds:
            setattr(cm._Table, k, watch(k))
        parse_config({})
    finally:
        for k in kinds:
            setattr(cm._Table, k, orig[k])
    return seen


def _candidates(key, kind, default, choices, tmp_path):
    if kind == "number":
        d = 1.0 if default is None else float(default)
        return [d * 2.0, d * 3.0, d + 1.0, 2.0, 1.0]
    if kind == "integer":
        d = 1 if default is None else int(default)
        return [d * 2 + 1, d + 1, 5]
    if kind == "boolean":
        return [not default] if default is not None else [True, False]
    if kind == "string":
        if choices:
            return [c for c in choices if c != default]
        if key == "config_file":
            return [str(ROOT_DEPLOY / "zenoh" / "service.json5")]
        return ["zz-1", str(tmp_path / "d")]
    return [["heave_m"], ["kam", "mean"], ["tcp/127.0.0.1:7447"], ["cvn68"], ["zz-1"]]


ROOT_DEPLOY = __import__("pathlib").Path(__file__).resolve().parents[1] / "deploy"
#: keys valid only together with another one: what goes with them
COMPANIONS = {("[shard]", "index"): {"count": 4}}


def test_every_configuration_key_changes_the_parsed_configuration(tmp_path):
    """A non-default value of any key the parser reads shows up in the parsed ServiceConfig:
    no key is read and then dropped."""
    from predictor_service.errors import InputError

    base = dataclasses.asdict(parse_config({}))
    keys = _every_key()
    assert len(keys) >= 30
    dropped = []
    for table, key, kind, default, choices in keys:
        if "ships]]" in table:          # [[ships]] entries: covered by the ships list itself
            continue
        for value in _candidates(key, kind, default, choices, tmp_path):
            entry = {key: value, **COMPANIONS.get((table, key), {})}
            doc = entry if not table else {table.strip("[]"): entry}
            try:
                got = dataclasses.asdict(parse_config(doc))
            except InputError:
                continue
            ref = base                           # the change must come from the key itself
            if (table, key) in COMPANIONS:
                ref = dataclasses.asdict(parse_config({table.strip("[]"): COMPANIONS[(table, key)]}))
            if got != ref:
                break
        else:
            dropped.append(f"{table or 'top'} {key}")
    assert not dropped, f"read but without effect: {dropped}"


def test_every_field_of_the_configuration_tree_has_a_key_in_the_file():
    """The parser is driven by the dataclass fields (service/config.py ``_read_fields``): every
    field of ServiceConfig and of each settings object under it is read from its table, under
    its own name or its declared TOML name -- a field added to a settings class is in the file
    format at once, with a one-line error for a bad value."""
    from predictor_service.service import config as cm

    read = {(t, k) for t, k, *_ in _every_key()}
    missing = []
    for f in dataclasses.fields(cm.ServiceConfig):
        sub = f.default if dataclasses.is_dataclass(f.default) else None
        if sub is not None:
            for g in dataclasses.fields(sub):
                key = g.metadata.get("toml") or g.name
                if (f"[{f.name}]", key) not in read and not g.metadata.get("custom"):
                    missing.append(f"[{f.name}] {key}")
            continue
        key = f.metadata.get("toml") or f.name
        table = "[service]" if f.name in cm.SERVICE_TABLE else ""
        if (table, key) not in read and not f.metadata.get("custom"):
            missing.append(f"{table or 'top'} {key}")
    assert not missing, missing
    # two of the hand-parsed ones go through the same readers (``ships`` has its own)
    assert {("[service]", "id"), ("[engine]", "channels")} <= read
