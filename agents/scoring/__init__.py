"""Scoring policies: ``evaluate`` (a saved agent loaded and evaluated), ``resolver`` (a policy by
name: a controller, a run, a shipped agent; its spellings in ``spellings``, light enough for the
CLI's parsers), ``side_by_side`` (``rn-gym evaluate --policy``),
``enjoy`` (videos) and ``model_error_comparison`` (``rn-gym model-error --compare``).
"""
