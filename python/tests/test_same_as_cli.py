"""The Python module's results are the command line's, to the last bit."""

import json

import numpy as np
import pytest

import squeal
from conftest import read_json, without_timings


def same(py_text, cli_path):
    assert without_timings(json.loads(py_text)) == without_timings(read_json(cli_path))


@pytest.mark.parametrize("name", ["hoffmann", "two-mode"])
def test_stability_of_the_lumped_models(cli, tmp_path, name):
    cli("stability", "--example", name, "--mu", "0:0.6:0.01", "--json", tmp_path / "s.json", "-q")
    cli_file = read_json(tmp_path / "s.json")
    st = squeal.Model.example(name).stability(cli_file["mu"])
    same(st.to_json(), tmp_path / "s.json")
    # The arrays are the file's.
    assert st.frequencies_hz.shape == (len(cli_file["modes"]), len(cli_file["mu"]))
    assert np.array_equal(st.hopf_mu, [h["mu"] for h in cli_file["hopf"]])


@pytest.mark.parametrize("name,mu", [("hoffmann", 0.3), ("two-mode", 0.3)])
def test_steady_state_of_the_lumped_models(cli, tmp_path, name, mu):
    cli("solve", "--example", name, "--mu", mu, "--nh", 5, "--json", tmp_path / "s.json", "-q")
    ss = squeal.Model.example(name).solve(mu, nh=5)
    same(ss.to_json(), tmp_path / "s.json")
    assert ss.cos.shape == (len(ss.harmonics), ss.dofs)


def test_settings_reach_the_solver_as_on_the_command_line(cli, tmp_path):
    cli("solve", "--example", "two-mode", "--mu", 0.3, "--nh", 4, "--modes", 1, "--condense", "gaps",
        "--json", tmp_path / "s.json", "-q")
    ss = squeal.Model.example("two-mode").solve(0.3, nh=4, modes=1, condense="gaps")
    same(ss.to_json(), tmp_path / "s.json")
    assert ss.p == 1


def test_sweep_of_a_lumped_model(cli, tmp_path):
    cli("sweep", "--example", "hoffmann", "--mu", "0.25:0.35:0.05", "--nh", 5, "--out", tmp_path / "cli", "-q")
    sw = squeal.Model.example("hoffmann").sweep([0.25, 0.3, 0.35], nh=5, out=tmp_path / "py")
    same(sw.to_json(), tmp_path / "cli" / "sweep.json")
    for i in range(3):
        name = f"points/{i:03}.json"
        assert without_timings(read_json(tmp_path / "py" / name)) == without_timings(read_json(tmp_path / "cli" / name))


def test_stability_of_the_brake(cli, tmp_path):
    cli("stability", "--example", "brake", "--mu", "0.2:0.3:0.01", "--json", tmp_path / "s.json", "-q")
    brake = squeal.Model.brake()
    st = brake.stability(read_json(tmp_path / "s.json")["mu"])
    same(st.to_json(), tmp_path / "s.json")
    assert len(st.hopf_mu) >= 1


def test_a_brake_case_field_reaches_the_build(cli, tmp_path):
    cli("stability", "--example", "brake", "--set", "pad.thickness=0.0062", "--mu", "0.25", "--json", tmp_path / "s.json", "-q")
    st = squeal.Model.brake(pad__thickness=0.0062).stability([0.25])
    same(st.to_json(), tmp_path / "s.json")


def test_integration_and_comparison(cli, tmp_path):
    cli("solve", "--example", "hoffmann", "--mu", 0.3, "--nh", 5, "--json", tmp_path / "s.json", "-q")
    cli("integrate", "--example", "hoffmann", "--mu", 0.3, "--from", tmp_path / "s.json", "--t-end", 0.3,
        "--fixed-end", "--json", tmp_path / "i.json", "-q")
    cli("compare", tmp_path / "s.json", tmp_path / "i.json", "--json", tmp_path / "c.json", "-q")
    model = squeal.Model.example("hoffmann")
    ss = model.solve(0.3, nh=5)
    rec = model.integrate(0.3, start=ss, t_end=0.3, fixed_end=True)
    # The start file's path is in the record; the rest is the same.
    py, ref = json.loads(rec.to_json()), read_json(tmp_path / "i.json")
    py.pop("started_from"), ref.pop("started_from")
    assert without_timings(py) == without_timings(ref)
    cmp = squeal.compare(ss, rec)
    c_py, c_ref = without_timings(cmp.raw), without_timings(read_json(tmp_path / "c.json"))
    c_py.pop("cpu_ratio", None), c_ref.pop("cpu_ratio", None)
    assert c_py == c_ref
    assert rec.u.shape[0] == len(rec.dofs) and rec.u.shape[1] == len(rec.t)


def test_model_from_matrices_equals_its_file(tmp_path):
    model = squeal.Model.example("two-mode")
    again = squeal.Model.from_matrices(
        model.matrix("M"), model.matrix("K"), model.matrix("D"),
        contacts=model.contacts, load=model.load, mu=model.mu, name=model.name,
    )
    assert again.dofs == model.dofs
    for which in "MKD":
        assert (again.matrix(which) != model.matrix(which)).nnz == 0
    a, b = again.solve(0.3, nh=5), model.solve(0.3, nh=5)
    assert np.array_equal(a.cos, b.cos) and np.array_equal(a.frequencies_hz, b.frequencies_hz)


def test_time_series_is_the_synthesis_of_the_coefficients():
    ss = squeal.Model.example("hoffmann").solve(0.3, nh=5)
    T = 1.0 / ss.frequencies_hz[0]
    t = np.linspace(0.0, T, 9)
    u = ss.time_series(t)
    assert u.shape == (9, ss.dofs)
    # Periodic, and the mean over a period is the k = 0 row.
    assert np.allclose(u[0], u[-1], rtol=1e-9, atol=1e-15)
    tt = np.linspace(0.0, T, 4096, endpoint=False)
    zero = np.flatnonzero((ss.harmonics == 0).all(axis=1))[0]
    assert np.allclose(ss.time_series(tt).mean(axis=0), ss.cos[zero], rtol=1e-9, atol=1e-15)
    # The multipliers are exp(s T) of the exponents.
    assert np.allclose(np.abs(ss.floquet_multipliers), np.exp(ss.floquet_exponents.real * ss.floquet["period"]))


def test_a_model_pickles_unchanged():
    import pickle

    model = squeal.Model.example("two-mode")
    back = pickle.loads(pickle.dumps(model))
    assert back.source == model.source
    for which in "MKD":
        assert (back.matrix(which) != model.matrix(which)).nnz == 0
    assert back.contacts == model.contacts
