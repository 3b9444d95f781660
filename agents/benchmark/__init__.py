"""``rn-gym benchmark``: ``grid`` (the runs of a grid file), ``run`` (one run trained and evaluated),
``driver`` (the grid on Ray, what is finished kept), ``store`` (the runs' summaries and the
invocations' records), ``results`` (the rliable aggregates) and ``ray_cluster`` (the connection).
"""

from rn_gym.util.deprecated import moved_names

__getattr__ = moved_names(
    __name__,
    {
        "CANCEL_WAIT_S": "rn_gym.agents.benchmark.driver",
        "INVOCATIONS": "rn_gym.agents.benchmark.store",
        "Outcome": "rn_gym.agents.benchmark.driver",
        "benchmark": "rn_gym.agents.benchmark.driver",
        "damaged_summaries": "rn_gym.agents.benchmark.store",
        "list_runs": "rn_gym.agents.benchmark.driver",
        "read_summaries": "rn_gym.agents.benchmark.store",
        "run_grid": "rn_gym.agents.benchmark.driver",
        "runs_to_do": "rn_gym.agents.benchmark.driver",
        "summary_path": "rn_gym.agents.benchmark.store",
    },
)
"""The names of the old flat module, served from where they are now, with a warning."""
