"""Maps: Python and the command line agree, a killed map resumes, and the
Dask map on a two-worker LocalCluster equals the serial one."""

import json
import os
import subprocess
import time

import numpy as np
import pytest

import squeal
from conftest import read_json, without_timings

MU = [0.25, 0.3, 0.35, 0.4]
SCALES = [0.5, 1.0, 2.0]


def points(folder):
    names = sorted(os.listdir(os.path.join(folder, "points")))
    return {n: without_timings(read_json(os.path.join(folder, "points", n))) for n in names if n.endswith(".json")}


def same_map(a, b):
    assert without_timings(read_json(os.path.join(a, "map.json"))) == without_timings(read_json(os.path.join(b, "map.json")))
    assert points(a) == points(b)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    m = squeal.map(squeal.Model.example("hoffmann"), MU, "load_scale", SCALES, out=out, nh=5)
    return out, m


def test_the_map_holds_every_point(serial):
    out, m = serial
    assert m.peak_contact_m.shape == (3, 4)
    assert m.solved.all() and (m.p == 1).all()
    # More load, more squeal: the contact's vibration grows with the load
    # scale at every μ, and with μ at every load.
    assert (np.diff(m.peak_contact_m, axis=0) > 0).all()
    assert (np.diff(m.peak_contact_m, axis=1) > 0).all()
    assert np.isfinite(m.dominant_hz).all() and (m.propensity_percent > 0).all()
    for f in ["map.json", "map.csv", "map.png", "map.svg"]:
        assert (out / f).is_file()


def test_python_equals_the_command_line(cli, serial, tmp_path):
    out, _ = serial
    cli("map", "--example", "hoffmann", "--mu", "0.25:0.4:0.05", "--parameter", "load_scale",
        "--values", "0.5,1,2", "--nh", 5, "--out", tmp_path, "-q")
    same_map(out, tmp_path)


def test_a_field_of_the_example(cli, tmp_path):
    m = squeal.map(squeal.Model.example("hoffmann"), [0.3, 0.35], "k1", [0.9e5, 1.1e5], out=tmp_path / "py", nh=5)
    assert m.solved.all()
    cli("map", "--example", "hoffmann", "--mu", "0.3:0.35:0.05", "--parameter", "k1", "--values", "9e4,1.1e5",
        "--nh", 5, "--out", tmp_path / "cli", "-q")
    same_map(tmp_path / "py", tmp_path / "cli")
    # A matrix model has no fields to vary.
    model = squeal.Model.example("hoffmann")
    plain = squeal.Model.from_matrices(model.matrix("M"), model.matrix("K"), model.matrix("D"),
                                       contacts=model.contacts, load=model.load)
    with pytest.raises(ValueError, match="`k1` cannot be varied on the model `matrices`"):
        squeal.map(plain, [0.3], "k1", [1e5], out=tmp_path / "plain")


def test_a_killed_map_resumes(squeal_bin, serial, tmp_path):
    out, _ = serial
    args = [squeal_bin, "map", "--example", "hoffmann", "--mu", "0.25:0.4:0.05", "--parameter", "load_scale",
            "--values", "0.5,1,2", "--nh", "5", "--out", str(tmp_path), "-q"]
    proc = subprocess.Popen(args)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if os.path.isdir(tmp_path / "points") and len(os.listdir(tmp_path / "points")) >= 2:
            break
        time.sleep(0.02)
    proc.kill()
    proc.wait()
    done = [n for n in os.listdir(tmp_path / "points") if n.endswith(".json")]
    assert 2 <= len(done) < 12, f"the map was killed after {len(done)} points"
    assert not (tmp_path / "map.json").exists()
    subprocess.run(args + ["--resume"], check=True)
    same_map(out, tmp_path)


def test_dask_map_equals_the_serial_one(serial, tmp_path):
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client, LocalCluster

    out, m = serial
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        lines = []
        d = squeal.map(squeal.Model.example("hoffmann"), MU, "load_scale", SCALES, out=tmp_path, client=client,
                       nh=5, progress=lines.append)
        # The workers' lines arrive as events, after their tasks at the latest.
        deadline = time.time() + 10
        while time.time() < deadline and not any("load_scale = 2, μ = 0.4" in l for l in lines):
            time.sleep(0.05)
    same_map(out, tmp_path)
    assert any(l.startswith("load_scale = 0.5, μ = 0.25") for l in lines), lines[:5]
    assert any("load_scale = 2, μ = 0.4" in l for l in lines), lines[-5:]
    assert np.array_equal(d.peak_contact_m, m.peak_contact_m)
