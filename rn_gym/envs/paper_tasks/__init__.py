"""The paper's three tasks as envs: what each task observes, rewards and ends on (``task``: the
part every task shares), hand-camera inspection (``inspect``), deployment from the stowed pose
(``deploy``) and point-to-point motion (``ptp``)."""
