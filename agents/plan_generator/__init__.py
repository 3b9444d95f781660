"""A learned plan generator for point-to-point motion: the optimised planner's plans fitted as a
map from start and goal (``generator``), on a pool of planned episodes read from the plan cache
(``pool``), and tracked as every path tracker is (``tracker``). A motion of about the planner's
base rotation then costs a matrix product instead of an optimisation.
"""
