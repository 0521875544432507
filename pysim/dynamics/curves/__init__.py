"""Two-parameter continuation of bifurcation curves: period doubling, fold and grazing of period-``n``
orbits, on the stroboscopic map, with their codimension-two points.

Modules: problem (the defining systems and their corrector), codim2 (the test functions of codimension-two
points, the flip normal-form coefficient), follow (pseudo-arclength along a curve, locating the
codimension-two points, the Curve record), check (a curve against one-parameter continuation at a held
second parameter; a period doubling's criticality by the doubled branch's side), records (curves as CSV
rows and JSON records).
"""
