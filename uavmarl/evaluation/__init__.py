"""Evaluation: the one evaluation of runs on the test worlds (``records``), the results table's
views, tables, statistics and claims, the observability map, the learners side by side at equal
budgets, the report, the figures of the docs and the findings docs/results.md opens with."""
