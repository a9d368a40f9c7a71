"""Engine and forecast defaults -- their one definition.  The engine, the channel bank, the
predictors' resampling, the service's configuration file and the commands' ``--help`` all take
them from here; importable without numpy (``--help`` stays fast).

Why these values: see :class:`predictor_service.engine.EngineConfig`.
"""

#: The default predictor bank (registry names).  ``harmonic``, ``wiener`` and ``esn`` stay
#: available by name: on the benchmark seas none was ever the best method at any lead
#: (harmonic 3.5-5 x the floor, wiener's picks cost selection accuracy) and harmonic alone
#: cost ~55 of the bank's ~210 µs per sample per channel (benchmarks/predictors.py).
PREDICTORS: tuple[str, ...] = ("kam", "vr", "burg", "mean", "persistence")
#: Window of matured scores the selector uses, s.
SCORE_WINDOW_S = 1800.0
#: Window of matured errors behind the shrink weights and the empirical intervals, s.
SKILL_WINDOW_S = 1800.0
#: Published forecast horizon and lead step, s (the paper's 20 s forecasts; 0.5 s leads).
HORIZON_S = 20.0
STEP_S = 0.5
#: Sample time between two forecasts kept for scoring, s.
ISSUE_INTERVAL_S = 1.0
#: The selector: the paper's waveform matching with an affine time transformation (eqs. 4-8).
SELECTOR = "affine"
#: A longer gap between finite samples of a channel restarts its warm-up, s.
MAX_GAP_S = 10.0
#: Fill a dropout shorter than MAX_GAP_S with the bank's own forecast (ChannelBank._bridge).
BRIDGE_GAPS = True
#: The service publishes at most one forecast per ship per this much sample time, s.
CADENCE_S = 1.0
