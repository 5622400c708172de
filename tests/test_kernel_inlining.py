"""The batched loops inline the kernels' functions, the Distributor's step kernels do
not: the decision, and the two compilations of the same functions against each other."""

from types import SimpleNamespace

import numpy as np
import pytest

import grfdist

CLOSED_FORMS = ["pseudo_inverse", "zielinska_trojnacki", "kajita_ratio", "rocker_lever"]


def _ir(name):
    return SimpleNamespace(func_id=SimpleNamespace(func_name=name))


def test_only_a_batched_kernel_inlines():
    from grfdist.kernels.inlining import in_batch
    assert in_batch(None, _ir("pseudo_inverse_batch"), _ir("finish"))
    assert not in_batch(None, _ir("pseudo_inverse_sample"), _ir("finish"))
    assert not in_batch(None, _ir("pseudo_inverse_split"), _ir("finish"))
    assert not in_batch(None, _ir("batched_helper"), _ir("finish"))


@pytest.mark.parametrize("name", CLOSED_FORMS)
def test_the_inlined_batched_loop_gives_the_steps_answers(name):
    """The batched kernel (every function inlined) against Distributor.step (the same
    functions, called) on the same random double-support samples: the same statuses,
    the forces, CoPs and free moments to 1e-12."""
    from grfdist.demo_problems import random_double_support
    from grfdist.kernels import solve_batched
    problem = random_double_support(60, seed=7)
    forces, cops, moments, status = solve_batched(grfdist.get_strategy(name), problem)
    dist = grfdist.Distributor(name, mass=problem.mass, half_length=0.11, half_width=0.05, friction=0.8,
                               n_contacts=2, ankle_offset=[[0.0, 0.0, 0.05]] * 2)
    assert dist.compiled
    for t in range(problem.n_samples):
        step = dist.step(problem.com[t], problem.com_acc[t], problem.contact_positions[t], problem.support[t],
                         problem.angmom_rate[t], problem.contact_rotation[t])
        assert step.status == status[t], t
        np.testing.assert_allclose(step.forces, forces[t], rtol=0, atol=1e-12)
        np.testing.assert_allclose(step.cops, cops[t], rtol=0, atol=1e-12)
        np.testing.assert_allclose(step.moments, moments[t], rtol=0, atol=1e-12)


def _full_factor(W, e):
    from grfdist.kernels.active_set import cholesky
    S = np.zeros((W.shape[1], W.shape[1]))
    for i in range(e):  # the Gram matrix summed in the kernel's order (BLAS sums otherwise)
        for j in range(i + 1):
            for v in range(W.shape[0]):
                S[i, j] += W[v, i] * W[v, j]
    ok = cholesky(S, e)
    return ok, np.tril(S[:e, :e])


def test_the_active_set_factor_kept_from_step_to_step_is_the_full_factor_to_the_bit():
    """The Gram factor of the active-set steps, updated a row per added column and
    refactored from a dropped column's place, against the full factorisation of the
    same columns; and a dependent column fails both."""
    from grfdist.kernels.active_set import _gram_factor
    rng = np.random.default_rng(3)
    nv = 12
    W = rng.normal(size=(nv, nv))
    M, diag, pivot = np.zeros((nv, nv)), np.zeros(nv), np.zeros(nv)
    done = 0
    for e in range(6, 11):  # six equality columns, then one added column a step
        assert _gram_factor(W, M, e, nv, done, diag, pivot)
        ok, full = _full_factor(W, e)
        assert ok
        np.testing.assert_array_equal(np.tril(M[:e, :e]), full)
        done = e
    W[:, 7] = W[:, 9]  # drop column 7: the last takes its place
    assert _gram_factor(W, M, 9, nv, 7, diag, pivot)
    np.testing.assert_array_equal(np.tril(M[:9, :9]), _full_factor(W, 9)[1])
    W[:, 9] = W[:, 2] + W[:, 4]  # a dependent added column
    assert not _gram_factor(W, M, 10, nv, 9, diag, pivot)
    assert not _full_factor(W, 10)[0]
