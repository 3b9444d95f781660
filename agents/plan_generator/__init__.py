"""A learned plan generator for point-to-point motion: a linear map from start and goal to the
loops an optimised path adds to the three-phase path (``generator``, with its clearance guard),
regressed on a pool of planned episodes (``pool``), refitted on the planner's own cost over
training episodes (``amortized``), tracked as every path tracker is (``tracker``), its variants
chosen on the validation episodes (``study``). A motion of near the planner's base rotation then
costs a matrix product and a three-phase path instead of an optimisation.
"""
