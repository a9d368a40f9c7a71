"""Walk-forward evaluation: no leakage, the JSON contract, the plot, user errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from predictor_service.cli import main
from predictor_service.engine import EngineConfig
from predictor_service.errors import InputError
from predictor_service.evaluate import HORIZONS_S, evaluate
from predictor_service.io import write_motion
from predictor_service.motion import MotionRecord


def sines(duration_s, rate_hz, seed=0, noise=0.05):
    """Three channels of incommensurate sinusoids plus white noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    ch = {"heave_m": 0.6 * np.sin(0.62 * t) + 0.3 * np.sin(0.95 * t + 1.0),
          "pitch_deg": 0.4 * np.sin(0.7 * t + 0.3) + 0.2 * np.sin(1.1 * t),
          "roll_deg": 1.2 * np.sin(0.35 * t + 2.0) + 0.3 * np.sin(0.8 * t)}
    ch = {k: v + noise * rng.standard_normal(t.size) for k, v in ch.items()}
    return MotionRecord(t, ch, source="test:sines")


@pytest.mark.slow
def test_white_noise_has_no_skill_at_any_lead_for_any_method():
    """White noise cannot be forecast: an RMSE/std below 1 beyond sampling noise would mean
    the evaluation (or the selection) saw the future.  ~1300 forecasts with independent
    errors: the RMSE/std estimate scatters by about 1/sqrt(2·1300) ≈ 2 %; bound at 0.95."""
    rng = np.random.default_rng(42)
    t = np.arange(0.0, 1500.0, 0.5)
    rec = MotionRecord(t, {"roll_deg": rng.standard_normal(t.size)}, source="test:white")
    res = evaluate(rec, EngineConfig(), warmup_s=180.0)
    r = res.channels["roll_deg"]
    assert r.n_forecasts > 1200
    assert set(r.methods) == set(EngineConfig().predictors)
    for name in list(r.methods) + ["selected", "selected_mse"]:
        assert np.all(r.nrmse(name) >= 0.95), (name, r.nrmse(name))
    assert np.all(r.nrmse("persistence") > 1.3)  # √2 in theory
    assert 0.85 <= r.coverage_90 <= 0.95


def test_a_forecast_never_sees_a_sample_after_its_issue_time():
    """Run the evaluation twice, on a record and on the same record with everything after
    T replaced: every forecast issued at or before T is bit-identical."""
    rec = sines(700.0, 2.0, seed=1)
    T = 450.0
    other = {k: np.where(rec.time_s > T, -2.0 * v + 0.7, v) for k, v in rec.channels.items()}
    rec2 = MotionRecord(rec.time_s, other, source="test:perturbed")
    cfg = EngineConfig(predictors=("burg", "kam", "mean", "persistence"))
    a = evaluate(rec, cfg, warmup_s=0.0, channels=["roll_deg"])
    b = evaluate(rec2, cfg, warmup_s=0.0, channels=["roll_deg"])
    ra, rb = a.channels["roll_deg"], b.channels["roll_deg"]
    np.testing.assert_array_equal(ra.issue_times_s, rb.issue_times_s)
    before = ra.issue_times_s <= T
    assert before.sum() > 400
    np.testing.assert_array_equal(ra.published_mean[before], rb.published_mean[before])
    after = ra.issue_times_s > T + 1.0
    assert not np.allclose(ra.published_mean[after], rb.published_mean[after])


def test_evaluate_survives_gaps_nan_and_a_rate_jump():
    r1 = sines(400.0, 10.0, seed=2)
    r2 = sines(400.0, 1.0, seed=3)
    t = np.concatenate([r1.time_s, 430.0 + r2.time_s])  # a 30 s gap, then 1 Hz
    ch = {k: np.concatenate([r1.channels[k], r2.channels[k]]) for k in r1.channels}
    ch["pitch_deg"][500:900] = np.nan  # 40 s of missing pitch at 10 Hz: a second restart
    ch["roll_deg"][1000:1050] = np.nan  # 5 s missing: bridged, no restart
    rec = MotionRecord(t, ch, source="test:gappy")
    res = evaluate(rec, EngineConfig(predictors=("burg", "mean", "persistence")), warmup_s=60.0)
    for name, r in res.channels.items():
        assert r.n_restarts == (2 if name == "pitch_deg" else 1)
        assert np.isfinite(r.published_mean).all()
        assert np.all(np.isfinite(r.selected))


def test_the_truth_record_is_the_yardstick_not_the_input():
    """A sensor with a constant bias b: scored against itself the bias cancels (the mean
    forecast carries it and so does the truth); scored against the unbiased truth the mean
    forecast's MSE grows by b^2 (its error e + b, E[e] ~ 0).  The same stream as its own truth
    changes nothing at all."""
    rec = sines(700.0, 2.0, seed=4)
    b = 0.5
    biased = MotionRecord(rec.time_s, {k: v + b for k, v in rec.channels.items()}, source="test:biased")
    cfg = EngineConfig(predictors=("mean", "persistence"))
    own = evaluate(biased, cfg, warmup_s=300.0, channels=["roll_deg"]).channels["roll_deg"]
    same = evaluate(biased, cfg, warmup_s=300.0, channels=["roll_deg"], truth=biased).channels["roll_deg"]
    true = evaluate(biased, cfg, warmup_s=300.0, channels=["roll_deg"], truth=rec).channels["roll_deg"]
    np.testing.assert_array_equal(same.methods["mean"], own.methods["mean"])
    np.testing.assert_allclose(true.methods["mean"] ** 2, own.methods["mean"] ** 2 + b * b, rtol=0.1)
    assert np.all(true.methods["mean"] > own.methods["mean"] + 0.1)


def test_a_truth_without_the_channel_is_an_input_error():
    rec = sines(700.0, 2.0)
    only_heave = MotionRecord(rec.time_s, {"heave_m": rec.channels["heave_m"]})
    with pytest.raises(InputError, match="no channel.*roll_deg.*to score against"):
        evaluate(rec, EngineConfig(predictors=("mean",)), warmup_s=300.0, truth=only_heave)


def test_record_too_short_is_an_input_error():
    with pytest.raises(InputError, match="too short"):
        evaluate(sines(200.0, 2.0), EngineConfig(predictors=("mean",)), warmup_s=300.0)


@pytest.mark.slow
def test_cli_writes_the_contract_json_and_a_png(tmp_path, capsys):
    src = tmp_path / "rec.csv"
    write_motion(src, sines(600.0, 2.0, seed=4))
    out, png = tmp_path / "out.json", tmp_path / "fig5.png"
    rc = main(["evaluate", "--input", str(src), "--warmup-s", "120", "--json", str(out),
               "--plot", str(png), "--predictors", "burg,kam,mean,persistence", "--no-progress"])
    assert rc == 0
    captured = capsys.readouterr()
    text = captured.out
    assert "selected(affine)" in text and "roll_deg" in text
    d = json.loads(out.read_text())
    assert d["horizons_s"] == list(HORIZONS_S)
    assert set(d["channels"]) == {"heave_m", "pitch_deg", "roll_deg"}
    for c in d["channels"].values():
        assert isinstance(c["std"], float) and c["std"] > 0
        assert set(c["methods"]) == {"burg", "kam", "mean", "persistence"}
        for m in c["methods"].values():
            assert len(m["rmse"]) == 6 and all(isinstance(x, float) for x in m["rmse"])
        sel = c["selected"]
        assert len(sel["rmse"]) == 6 and 0.0 <= sel["coverage_90"] <= 1.0
        assert all(isinstance(v, int) for v in sel["choices"].values())
        assert sum(sel["choices"].values()) == c["n_forecasts"]
        assert len(c["selected_mse"]["rmse"]) == 6
        # sinusoids are predictable: the selected forecast beats the mean at 1 s by far
        assert sel["rmse"][0] < 0.3 * c["methods"]["mean"]["rmse"][0]
    skill = tmp_path / "fig5_skill.png"
    for f in (png, skill):  # Fig. 5 (all channels) and the skill-vs-lead figure beside it
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 10_000
    assert f"wrote {out}, {png}, {skill}" in captured.err


def test_cli_horizon_limits_the_reported_leads(tmp_path):
    src = tmp_path / "rec.csv"
    write_motion(src, sines(400.0, 1.0, seed=5))
    out = tmp_path / "o.json"
    assert main(["evaluate", "--input", str(src), "--horizon-s", "10", "--warmup-s", "60",
                 "--predictors", "mean,persistence", "--json", str(out), "--no-progress"]) == 0
    d = json.loads(out.read_text())
    assert d["horizons_s"] == [1.0, 2.0, 5.0, 10.0]
    assert all(len(c["selected"]["rmse"]) == 4 for c in d["channels"].values())


@pytest.mark.parametrize("argv_tail, needle", [
    (["--input", "/nonexistent/rec.csv"], "rec.csv"),
    (["--input", "{bad}", "--predictors", "mean,oracle"], "unknown"),
    (["--input", "{bad}", "--horizon-s", "-5"], "--horizon-s"),
    (["--input", "{bad}"], "bad.csv"),
    (["--input", "{short}"], "too short"),
])
def test_cli_bad_input_is_one_line_and_exit_1(tmp_path, capsys, argv_tail, needle):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,roll_deg\n0,1\n1,abc\n")
    short = tmp_path / "short.csv"
    write_motion(short, sines(100.0, 1.0))
    argv = [a.replace("{bad}", str(bad)).replace("{short}", str(short)) for a in argv_tail]
    rc = main(["evaluate", *argv, "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 1
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and needle in err


def test_skill_table_is_what_the_json_reports_over_sigma():
    """The skill figure draws RMSE/sigma of exactly the numbers the evaluation reports."""
    from predictor_service.plots import skill_table

    result = evaluate(sines(600.0, 2.0, seed=5), EngineConfig(predictors=("burg", "mean")),
                      warmup_s=120.0)
    table = skill_table(result)
    d = result.to_dict()["channels"]
    for c, row in table.items():
        std = d[c]["std"]
        np.testing.assert_allclose(row["published"], np.array(d[c]["selected"]["rmse"]) / std)
        np.testing.assert_allclose(row["mean"], np.array(d[c]["methods"]["mean"]["rmse"]) / std)
        np.testing.assert_array_equal(row["lead_s"], result.horizons_s)
        # the mean has no skill by construction: its RMSE/sigma is about one at every lead
        assert np.all(np.abs(row["mean"] - 1.0) < 0.15)
