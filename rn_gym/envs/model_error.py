"""Per-episode model error: the simulated robot drawn around the nominal one.

With relative size ``e`` (``model_error``) and ``u`` uniform in [-1, 1], drawn independently:

- each link's mass *and* inertia are scaled by one factor ``1 + e u`` (a common factor keeps the
  inertia physically valid);
- each link's centre of mass moves by ``e u / 2`` times its box size along each link axis
  (up to ``e`` times half the link's extent);
- the base's mass is scaled by ``1 + e u`` and each of its principal moments by its own
  ``1 + e u``, redrawn until they satisfy the triangle inequality (the base cube's moments are
  close to each other, so above ``e`` of about 0.26 a draw can break it).

Every perturbed link is a :class:`~rn_gym.physics.params.LinkParams`, whose constructor asserts the
triangle inequality. The analytic model the baselines use stays nominal.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rn_gym.physics.params import LinkParams, RobotParams, Vec3, satisfies_triangle_inequality


def _vec3(values: np.ndarray) -> Vec3:
    """Three Python floats: the URDF writer prints them with repr()."""
    x, y, z = (float(v) for v in values)
    return x, y, z


def _scaled_link(link: LinkParams, factor: float, com_shift: np.ndarray) -> LinkParams:
    return replace(
        link,
        mass=float(link.mass * factor),
        inertia_diag=_vec3(np.multiply(link.inertia_diag, factor)),
        com_xyz=_vec3(np.add(link.com_xyz, com_shift)),
        box_xyz=link.box_centre,
    )


def _perturbed_base(base: LinkParams, model_error: float, rng: np.random.Generator) -> LinkParams:
    mass_factor = 1.0 + model_error * float(rng.uniform(-1.0, 1.0))
    while True:  # terminates: u = 0 is valid, and each draw is valid with positive probability
        inertia = _vec3(np.multiply(base.inertia_diag, 1.0 + model_error * rng.uniform(-1.0, 1.0, 3)))
        if satisfies_triangle_inequality(inertia):
            return replace(base, mass=base.mass * mass_factor, inertia_diag=inertia)


def perturbed_robot(params: RobotParams, model_error: float, rng: np.random.Generator) -> RobotParams:
    """A robot around ``params`` with relative error ``model_error`` in [0, 1), drawn from ``rng``."""
    if not 0.0 <= model_error < 1.0:
        raise ValueError(f"model_error must be in [0, 1), got {model_error}")
    factors = (1.0 + model_error * rng.uniform(-1.0, 1.0, len(params.links))).tolist()
    shifts = model_error * rng.uniform(-0.5, 0.5, (len(params.links), 3)) * [link.box_size for link in params.links]
    links = tuple(_scaled_link(link, f, s) for link, f, s in zip(params.links, factors, shifts, strict=True))
    return replace(params, links=links, base=_perturbed_base(params.base, model_error, rng))
