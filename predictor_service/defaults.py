"""Engine defaults that the CLI and the service configuration show before any model is
loaded -- one definition, importable without numpy (``--help`` stays fast).

Why these values: see :class:`predictor_service.engine.EngineConfig`.
"""

#: The default predictor bank (registry names).
PREDICTORS: tuple[str, ...] = ("kam", "vr", "burg", "harmonic", "mean", "persistence")
#: Window of matured scores the selector uses, s.
SCORE_WINDOW_S = 1800.0
#: Window of matured errors behind the shrink weights and the empirical intervals, s.
SKILL_WINDOW_S = 1800.0
