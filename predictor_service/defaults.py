"""Engine defaults that the CLI and the service configuration show before any model is
loaded -- one definition, importable without numpy (``--help`` stays fast).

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
