"""The paper's reproduction: its scenarios run on the simulator (``rn-gym reproduce``), their figures
and table, and the reaction analysis of its Figs. 3 and 4 (``rn-gym analyze``)."""
