"""Table I's "valid in D / valid in C", decided at probe states.

A CBF is valid at a state x when some input in the box ``U = [u_min, u_max]`` satisfies its row
``Lf h + dh/dt + Lg h u + gamma h >= 0`` (`definition: CBF definition`, with the supremum over
``u in U``). Over a box the supremum is exact: ``sup Lg h u = sum_i max(Lg h_i u_min_i, Lg h_i u_max_i)``,
so each probe is decided without a solver. A probe lies in C when ``h >= 0`` there.

Probe states, per robot (the robot at the origin heading +x; one circular obstacle of the
Table I static family's radius; distances are centre to apex, ``r`` the cone radius):

- ``rest abeam closing``: v = 0, the obstacle abeam at r + 0.3 m, closing at 0.5 m/s;
- ``rest ahead closing``: v = 0, the obstacle dead ahead at r + 0.3 m, closing at 0.5 m/s;
- ``moving abeam closing``: v = 1 m/s, the obstacle abeam at r + 0.3 m, closing at 0.5 m/s;
- ``head-on at the bound``: v at the robot's top speed, the obstacle dead ahead at r + 0.3 m,
  closing at 0.5 m/s (the state that needs the most of the bounds);
- ``head-on offset``: as above with the obstacle 0.1 m off the heading line;
- ``moving ahead static``, ``far ahead static``: v = 1 m/s, a static obstacle dead ahead at
  r + 0.3 m and at r + 3 m;
- ``moving past abeam``: v = 1 m/s, a static obstacle abeam at r + 0.3 m (h >= 0 for the cone);
- ``rest abeam passing``: v = 0, the obstacle abeam at r + 0.3 m moving along +x at 0.5 m/s.

Each probe is decided twice: with the bounds (the box above, the issue's criterion) and without
them (``U = R^m``, the paper's supremum when the inputs are unbounded: valid iff ``Lg h != 0`` or the
row already holds at u = 0).

The bicycle's paper HOCBF (:class:`~c3bf_mj.barriers.hocbf.SlipHOCBF`, beta inside h2) is probed
with the slip held at 0 and at its bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from c3bf_mj.barriers.barrier import ObstacleStates
from c3bf_mj.sums import dot, matmul
from c3bf_mj.table_measure import LG_ZERO
from c3bf_mj.verdicts import Domain, DomainVerdict

GAMMA = 1.0  # 1/s, the paper's class-K gain
CLOSING = 0.5  # m/s, the obstacle's speed towards the robot
GAP = 0.3  # m beyond the cone radius
TOL = 1e-12
STATIC_PROBES = ("moving ahead static", "far ahead static", "moving past abeam")
#: the CBFs probed, with their names in the tables
CBF_NAMES = {"ellipse": "Ellipse CBF", "hocbf": "HOCBF (drift-only h2, what the scenes run)",
             "hocbf_slip_beta0": "HOCBF, paper: beta inside h2, beta held at 0",
             "hocbf_slip_betamax": "HOCBF, paper: beta inside h2, beta held at beta_max",
             "c3bf": "C3BF"}


@dataclass(frozen=True)
class Probe:
    """One probe's verdict: h, the best row value over the input box, and the input that attains it."""

    cbf: str
    robot: str
    state: str
    h: float
    lg: tuple[float, ...]
    best: float  # sup over U of the row's left-hand side (>= 0: some input satisfies it)
    u_best: tuple[float, ...]

    @property
    def moving(self) -> bool:
        """The probe's obstacle moves (Table I's moving column; else the static one)."""
        return self.state not in STATIC_PROBES

    @property
    def in_c(self) -> bool:
        return self.h >= 0.0

    rest: float = 0.0  # Lf h + dh/dt + gamma h: the row's value at u = 0

    @property
    def valid(self) -> bool:
        """Some input inside the bounds satisfies the row."""
        return self.best >= -TOL

    @property
    def valid_unbounded(self) -> bool:
        """Some input of any size satisfies the row: ``Lg h != 0`` or it holds at u = 0."""
        return float(np.max(np.abs(self.lg))) > LG_ZERO or self.rest >= -TOL


def box_sup(lg: np.ndarray, rest: float, u_min: np.ndarray, u_max: np.ndarray) -> tuple[float, np.ndarray]:
    """``max over u in [u_min, u_max] of lg . u + rest`` and a maximiser (exact: separable over a box)."""
    u = np.where(lg >= 0.0, u_max, u_min)
    return dot(lg, u) + float(rest), u


def probe_states(robot: str, r: float, radius: float):
    """(name, robot state x, obstacle states) per probe."""
    from c3bf_mj.robots import load_robot

    spec = load_robot(robot)
    ref = spec.reference_offset
    top = spec.speed_range[1]
    d = r + GAP

    def x_of(v):  # at the origin, heading 0 (along +x), moving forward at v
        return spec.vehicle.state(0.0, 0.0, 0.0, v)

    def obs(c, cd):
        c = np.asarray(c, float) + ref  # relative to the apex
        return ObstacleStates(c[None], np.asarray(cd, float)[None], np.zeros((1, 2)), np.array([radius]),
                              np.array([[radius, radius]]), np.zeros(1))

    return [
        ("rest abeam closing", x_of(0.0), obs([0.0, d], [0.0, -CLOSING])),
        ("rest ahead closing", x_of(0.0), obs([d, 0.0], [-CLOSING, 0.0])),
        ("moving abeam closing", x_of(1.0), obs([0.0, d], [0.0, -CLOSING])),
        ("head-on at the bound", x_of(top), obs([d, 0.0], [-CLOSING, 0.0])),
        ("head-on offset", x_of(top), obs([d, 0.1], [-CLOSING, 0.0])),
        ("moving ahead static", x_of(1.0), obs([d, 0.0], [0.0, 0.0])),
        ("far ahead static", x_of(1.0), obs([d + 3.0 - GAP, 0.0], [0.0, 0.0])),
        ("moving past abeam", x_of(1.0), obs([0.0, d], [0.0, 0.0])),
        ("rest abeam passing", x_of(0.0), obs([0.0, d], [CLOSING, 0.0])),
    ]


def barriers(robot: str, margin: float):
    """(name, barrier) per CBF of Table I for ``robot`` (the paper's pure forms)."""
    from c3bf_mj.barriers import CollisionCone
    from c3bf_mj.barriers.baselines import ellipse_robot_radius
    from c3bf_mj.barriers.ellipse import EllipseCBF
    from c3bf_mj.barriers.hocbf import HOCBF, SlipHOCBF
    from c3bf_mj.robots import load_robot

    spec = load_robot(robot)
    er = ellipse_robot_radius(spec)
    out = [("ellipse", EllipseCBF(er, margin, GAMMA)),
           ("hocbf", HOCBF(er, margin, GAMMA, 1.0))]
    if spec.control_model().slip_input:
        beta_max = float(spec.u_max[1])
        out += [("hocbf_slip_beta0", SlipHOCBF(er, margin, GAMMA, 1.0, 0.0)),
                ("hocbf_slip_betamax", SlipHOCBF(er, margin, GAMMA, 1.0, beta_max))]
    out.append(("c3bf", CollisionCone(spec.robot_radius, margin, GAMMA)))
    return out


def run_probes(robot: str, radius: float, margin: float) -> list[Probe]:
    """Every CBF of Table I at every probe state of ``robot`` (obstacle ``radius``, ``margin``, m)."""
    from c3bf_mj.robots import load_robot

    spec = load_robot(robot)
    model = spec.control_model()
    r = radius + spec.robot_radius + margin
    out = []
    for name, barrier in barriers(robot, margin):
        for state, x, obs in probe_states(robot, r, radius):
            h, dh_dx, dh_dt, _ = barrier.value_and_gradient(model, x, 0.0, obs)
            lg = matmul(dh_dx[0], model.g(x))
            rest = float(dot(dh_dx[0], model.f(x)) + dh_dt[0] + barrier.gamma * h[0])
            best, u = box_sup(lg, rest, model.u_min, model.u_max)
            out.append(Probe(name, robot, state, float(h[0]), tuple(float(v) for v in lg), best,
                             tuple(float(v) for v in u), rest))
    return out


def domain_verdict(probes: list[Probe], bounded: bool = True) -> DomainVerdict:
    """Where the CBF is valid over ``probes``: in D (every probe), in C only (every probe with
    h >= 0, not every one), or invalid in C (a probe with h >= 0 where no input satisfies the row);
    ``bounded``: inputs in the box (else any input)."""
    ok = [p.valid if bounded else p.valid_unbounded for p in probes]
    in_c = sum(p.in_c for p in probes)
    if all(ok):
        return DomainVerdict(Domain.VALID_IN_D, len(probes), in_c, ())
    if all(o for o, p in zip(ok, probes) if p.in_c):
        return DomainVerdict(Domain.VALID_IN_C_ONLY, len(probes), in_c, tuple(p.state for o, p in zip(ok, probes) if not o))
    return DomainVerdict(Domain.INVALID_IN_C, len(probes), in_c,
                         tuple(p.state for o, p in zip(ok, probes) if not o and p.in_c))


def cell_verdicts(probes: list[Probe]) -> dict[tuple[str, str], tuple[DomainVerdict, DomainVerdict]]:
    """(cbf, static | moving) -> (bounded verdict, unbounded verdict) over that column's probes."""
    out = {}
    for cbf in dict.fromkeys(p.cbf for p in probes):
        for col, moving in (("static", False), ("moving", True)):
            sub = [p for p in probes if p.cbf == cbf and p.moving == moving]
            out[(cbf, col)] = (domain_verdict(sub), domain_verdict(sub, bounded=False))
    return out


def probes_markdown(probes: list[Probe]) -> list[str]:
    """A markdown table of every probe: h, Lg h, the best row value in the box and its verdicts."""
    lines = [
        "| robot | CBF | probe | obstacle | h | in C | Lg h | sup over the box | input attaining it | bounded | unbounded |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for p in probes:
        lines.append(
            f"| {p.robot} | {CBF_NAMES[p.cbf]} | {p.state} | {'moving' if p.moving else 'static'} | {p.h:+.3f} "
            f"| {'yes' if p.in_c else 'no'} | ({', '.join(f'{v:.3g}' for v in p.lg)}) | {p.best:+.3f} "
            f"| ({', '.join(f'{v:.3g}' for v in p.u_best)}) | {'valid' if p.valid else '**no input**'} "
            f"| {'valid' if p.valid_unbounded else '**Lg h = 0, violated**'} |")
    return lines
