"""The paper's two-flaw injection cases A, B, C (Sect. 4): set-up, run, summary.

* :mod:`fracnet.cases.setup` -- specimen, coefficients and deck variables of one case run
  (what ``inputs/case_common.in`` calls through ``fracnet case setup``);
* :mod:`fracnet.cases.summary` -- coalescence time and the table of ``make cases``;
* :mod:`fracnet.cases.ensemble` -- measures of every run over time, selections (the paper's
  times, matched volume, matched crack count), ensemble statistics, the paper's claims;
* :mod:`fracnet.cases.figures`, :mod:`fracnet.cases.report` -- ``fracnet case report``: the
  figures and the generated section of docs/cases.md;
* :mod:`fracnet.cases.cli` -- ``fracnet case setup|run|summary|report``.
"""
