"""Two-parameter continuation of bifurcation curves: period doubling, fold and grazing of period-``n``
orbits, on the stroboscopic map, with their codimension-two points.

Modules: problem (the defining systems and their corrector), codim2 (the test functions of codimension-two
points, the flip normal-form coefficient), follow (pseudo-arclength along a curve, locating the
codimension-two points, the Curve record), records (curves as JSON and CSV rows).
"""
