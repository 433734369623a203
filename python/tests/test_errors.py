"""Bad arguments raise with the library's message; non-convergence is a
ConvergenceError; Ctrl-C and exceptions in a progress callback end a call."""

import signal

import numpy as np
import pytest

import squeal


def lumped():
    m = squeal.Model.example("hoffmann")
    return m.matrix("M", sparse=False), m.matrix("K", sparse=False), m.contacts, m.load


def test_wrong_shapes():
    M, K, contacts, load = lumped()
    with pytest.raises(ValueError, match=r"K: 3 × 3, but M is 2 × 2"):
        squeal.Model.from_matrices(M, np.eye(3), contacts=contacts, load=load)
    with pytest.raises(ValueError, match="M: give a square matrix"):
        squeal.Model.from_matrices(np.ones((2, 3)), K, contacts=contacts, load=load)
    with pytest.raises(ValueError, match="load: 5 values for 2 dofs"):
        squeal.Model.from_matrices(M, K, contacts=contacts, load=np.ones(5))


def test_nan_entries():
    M, K, contacts, load = lumped()
    K = K.copy()
    K[0, 1] = np.nan
    with pytest.raises(ValueError, match=r"K: entry \(0, 1\) is NaN, not a finite number"):
        squeal.Model.from_matrices(M, K, contacts=contacts, load=load)
    with pytest.raises(ValueError, match="nh=nan: give a finite number"):
        squeal.Model.example("hoffmann").solve(0.3, nh=float("nan"))


def test_non_symmetric_mass():
    M, K, contacts, load = lumped()
    M = M.copy()
    M[0, 1] = 0.3 * M[0, 0]
    with pytest.raises(ValueError, match="mass"):
        squeal.Model.from_matrices(M, K, contacts=contacts, load=load)


def test_contact_outside_the_model():
    M, K, contacts, load = lumped()
    bad = [dict(contacts[0], pad_normal=7)]
    with pytest.raises(ValueError, match=r"contacts\[0\]: dof 7 is outside the model's 2 dofs"):
        squeal.Model.from_matrices(M, K, contacts=bad, load=load)
    with pytest.raises(ValueError, match="unknown field `stiffness`"):
        squeal.Model.from_matrices(M, K, contacts=[dict(contacts[0], stiffness=1.0)], load=load)


def test_unknown_mode_choice_and_setting():
    model = squeal.Model.example("hoffmann")
    with pytest.raises(ValueError, match="modes='most': give 'auto', a number of modes, or a list of frequencies in Hz"):
        model.solve(0.3, modes="most")
    with pytest.raises(ValueError, match="unknown setting `harmonics`: the settings are"):
        model.solve(0.3, harmonics=5)
    with pytest.raises(ValueError, match="settings: unknown variant `exact`"):
        model.solve(0.3, condense="exact")


def test_bad_files_and_examples(tmp_path):
    with pytest.raises(ValueError, match="nope.toml"):
        squeal.Model.from_file(tmp_path / "nope.toml")
    with pytest.raises(ValueError, match="unknown example `drum`: the built-in examples are hoffmann, two-mode, brake"):
        squeal.Model.example("drum")
    with pytest.raises(ValueError, match="pad.thicknes"):
        squeal.Model.brake(pad__thicknes=0.006)


def test_stable_equilibrium_and_non_convergence():
    model = squeal.Model.example("hoffmann")
    with pytest.raises(squeal.StableEquilibriumError):
        model.solve(0.01)
    with pytest.raises(squeal.ConvergenceError) as e:
        model.solve(0.3, nh=5, max_iterations=1, amplitude_control=False)
    assert e.value.result.converged is False
    assert issubclass(squeal.ConvergenceError, squeal.SquealError)


def test_an_exception_in_the_progress_callback_ends_the_call():
    lines = []

    def progress(line):
        lines.append(line)
        if len(lines) == 3:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        squeal.Model.example("hoffmann").sweep(np.arange(0.25, 0.5, 0.01), nh=5, progress=progress)
    assert len(lines) == 3


def test_ctrl_c_interrupts_a_long_call():
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.5)
    try:
        with pytest.raises(KeyboardInterrupt):
            # A sweep of many points: far longer than the half second.
            squeal.Model.example("two-mode").sweep(np.arange(0.2, 0.6, 0.01), nh=5)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
