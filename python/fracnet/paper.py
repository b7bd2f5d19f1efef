"""The paper's numbers, in one place: what fracnet is calibrated and compared against.

Table 1 (Lac du Bonnet granite, Martin 1997) and the paper's PFC-GBM values, the fracture
toughness of its KGD section, and the results of the injection cases A, B, C (Sect.
4.2-4.3).  Values in SI units; bands are (mean, half-width).
"""

from __future__ import annotations

#: Experimental macro-properties of Lac du Bonnet granite (paper Table 1, Martin 1997) and
#: the fracture toughness of the paper's KGD section: (mean, half-width of the band).
#: ``brazilian``: Martin's 9.3 +- 1.3 MPa is a Brazilian (indirect) tensile strength
#: (docs/lab.md), so the Brazilian test is calibrated to it; ``ratio`` is UCS over it.
#: ``toughness``: the paper gives K_IC = 1.72 MPa m^0.5 without a spread; the band is the
#: relative spread of Table 1's tensile strength (1.3 / 9.3 = 14 %), the strength the same
#: grain-boundary bonds carry.
TARGETS = {
    "E": (69.0e9, 5.8e9),
    "nu": (0.26, 0.04),
    "ucs": (200.0e6, 22.0e6),
    "brazilian": (9.3e6, 1.3e6),
    "toughness": (1.72e6, 1.72e6 * 1.3 / 9.3),
    "ratio": (21.5, None),
}
#: Direct tension of crystalline rock is about 0.77 x Brazilian (Nicksiar & Martin 2013,
#: docs/lab.md): the direct-tension value derived from Martin's Brazilian strength, with
#: its band scaled alike.  Reported beside the calibrated Brazilian value, not calibrated.
DIRECT_OVER_BRAZILIAN = 0.77
DERIVED = {"tension": (DIRECT_OVER_BRAZILIAN * 9.3e6, DIRECT_OVER_BRAZILIAN * 1.3e6)}
#: The paper's PFC-GBM values of Table 1 (its sigma_t is a direct-tension value).
PAPER_PFC = {"E": 66.2e9, "nu": 0.24, "ucs": 203.6e6, "tension": 9.3e6, "ratio": 21.9}

#: K_IC of Lac du Bonnet granite (the paper's KGD section, Martin 1997), Pa m^0.5.
K_IC = TARGETS["toughness"][0]

#: Injection time of the cases (s): the paper's figures stop at 0.28 s.
CASE_T_END = 0.28
#: The cases' results (Sect. 4.2-4.3): global efficiency of the crack graph at 0.28 s,
#: vertices of the shortest flow path (Fig. 22), coalescence of case A at about 0.10 s.
CASES = {
    "A": {"efficiency": 0.363, "path_vertices": 36, "coalescence": 0.10},
    "B": {"efficiency": 0.235, "path_vertices": 36, "coalescence": None},
    "C": {"efficiency": 0.239, "path_vertices": 67, "coalescence": None},
}
#: Times the paper reports crack counts at (s).
REPORT_TIMES = (0.1, CASE_T_END)

#: Fig. 17 (crack number against time) as the text reads it (Sect. 4.2): case A grows
#: fastest; its cracks "start to coalesce at about 0.10 s", when those of B and C "merely
#: began to grow near the flaws".  The figure's counts are not printed in the text.
FIG17 = {"fastest": "A", "coalescence_A": CASES["A"]["coalescence"], "compare_time": 0.10}
#: Fig. 19 (crack orientation at 0.28 s, 15-degree bins over 0-360 degrees, Sect. 4.2): "the
#: orientation of most cracks falls in the area about 15-90 and 195-270 degrees" for A (the
#: two lobes of one axial range, 15-90 modulo 180); C's cracks "are concentrated on the
#: orientation of 120 and 310 degrees"; B and C "have a concentrated crack orientation".
FIG19_BIN_DEG = 15.0
FIG19_A_RANGE_DEG: tuple[float, float] = (15.0, 90.0)
FIG19_C_PEAKS_DEG: tuple[float, float] = (120.0, 310.0)
#: Fig. 22 (Dijkstra flow path between the flaw centres, Sect. 4.3): vertices 36 / 36 / 67
#: (:data:`CASES`); "the geometrical tortuosity for case C is conspicuously higher" (no
#: value printed).
FIG22 = {"highest_tortuosity": "C"}
#: Sect. 5 / Fig. 25: on specimens 1 and 2 "the scenario with two aligned initial flaws
#: still shows the fastest propagation rate of crack".
FIG25 = {"fastest": "A", "specimens": (1, 2)}
