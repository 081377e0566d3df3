"""The condition numbers kinacc prints (JSON ``condition_number``, the table's ``cond(J)``) and
the singularity judgement they feed, against an independent route: numpy's SVD of the weighted
Jacobian built here from the reported pair screws.

kinacc computes cond₂ from the eigenvalues of AᵀA (SVD above cond 1e4) and decides regularity
first by the bound ‖A‖_F ‖A⁻¹‖_F; the SVD gives σ_max/σ_min directly.
"""

import numpy as np
import pytest

from kinacc.analysis import analyse
from kinacc.input.catalog import resolve
from kinacc.input.loader import load
from kinacc.solve.equations import EXACT_CONDITION, condition_numbers


def _svd_condition(result):
    problem = result.problem
    linkage = problem.linkage
    u = list(problem.unknown)
    L = linkage.length_scale
    columns = np.swapaxes(result.screws, -1, -2)
    J = np.concatenate([columns * c.signs(len(linkage.pairs)) for c in problem.constraints], axis=-2)
    rows = np.tile([1, 1, 1, 1 / L, 1 / L, 1 / L], len(problem.constraints))
    cols = np.array([1.0 if linkage.pairs[j].kind != "P" else L for j in u])
    S = np.linalg.svd(J[:, :, u] * rows[:, None] * cols, compute_uv=False)
    return S[:, 0] / S[:, -1]


@pytest.mark.parametrize("name", ["fanuc", "puma560", "planar-four-bar", "spherical-four-bar",
                                  "slider-crank", "six-bar", "bennett"])
def test_condition_numbers_are_the_svds(name):
    """Square systems (6R arms): eig(AᵀA) route, ≤ n ε cond²/2 ≈ 1e-11 relative at cond ~ 100;
    least-squares loops: the SVD itself. 1e-9 relative covers both with margin."""
    result = analyse(*load(resolve(name)), intervals=60)
    np.testing.assert_allclose(result.condition, _svd_condition(result), rtol=1e-9)


def test_ill_conditioned_stacks_are_exact():
    """Above EXACT_CONDITION the SVD decides: matrices of cond 1e3 … 1e9, around the
    singularity limit 1e8 (random orthogonal factors around chosen singular values), to 1e-6
    relative — the matrices themselves are exact only to ~ε cond ≤ 2e-7 relative in σ_min."""
    rng = np.random.default_rng(7)
    wanted = np.logspace(3, 9, 7)
    A = []
    for c in wanted:
        U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        A.append(U @ np.diag(np.geomspace(1.0, 1.0 / c, 6)) @ V.T)
    got = condition_numbers(np.array(A))
    np.testing.assert_allclose(got, wanted, rtol=1e-6)
    assert EXACT_CONDITION < 1e5


def test_singular_arm_configuration_is_judged_on_the_exact_condition(tmp_path):
    """A wrist singularity (θ5 = 0 on the whole motion: axes 4 and 6 aligned) is singular by
    the exact cond₂, so the analysis stops with the condition it found, above the limit."""
    from kinacc.core.errors import AnalysisError
    from kinacc.solve.equations import Problem, RateSystem
    from kinacc.solve.kinematics import configuration, pair_screws

    linkage, motion = load(resolve("fanuc"))
    problem = Problem.build(linkage, (), True)
    q = np.zeros((3, 6))
    q[1, 4] = 1e-3         # near-singular: regular, by the bound or the exact route
    screws = pair_screws(linkage, configuration(linkage, q)[1])
    system = RateSystem(problem, problem.jacobian(screws))
    assert list(system.singular) == [0, 2]
    exact = _svd_condition(type("R", (), {"problem": problem, "screws": screws})())
    np.testing.assert_allclose(system.condition[1], exact[1], rtol=1e-6)
    with pytest.raises(AnalysisError, match="singular configuration"):
        system.solve(np.zeros((3, 6)), what="velocity", times=np.arange(3.0))
