"""The plan report (DESIGN §2.5): ``report.json`` data, ``report.md`` and ``outcome.png``."""
