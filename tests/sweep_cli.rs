//! `squeal sweep` on the two-mode model across its second Hopf point: a
//! stable equilibrium, a periodic solution, then tori; warm points agree with
//! fresh solves, and an interrupted sweep resumed with `--resume` gives the
//! same points as the uninterrupted one.

mod common;
use common::{assert_frequencies_close, squeal};

fn read(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A point without its wall time (the only field that differs between runs).
fn strip(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

/// The two-mode model's sweep across its second Hopf point (output options aside).
const TWO_MODE_SWEEP: [&str; 7] = [
    "sweep",
    "--example",
    "two-mode",
    "--mu",
    "0.14:0.2:0.02",
    "--nh",
    "5",
];

#[test]
fn sweep_across_the_second_hopf_point_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let args = [&TWO_MODE_SWEEP[..], &["--out", out.to_str().unwrap(), "-q"]].concat();
    let (code, text) = squeal(&args);
    assert_eq!(code, 0, "{text}");
    let s = read(&out.join("sweep.json"));
    let pts = s["points"].as_array().unwrap();
    let status: Vec<&str> = pts.iter().map(|p| p["status"].as_str().unwrap()).collect();
    assert_eq!(status, ["stable equilibrium", "solved", "solved", "solved"]);
    let p: Vec<u64> = pts.iter().map(|p| p["p"].as_u64().unwrap()).collect();
    // Hopf points at μ = 0.1476 and 0.1649.
    assert_eq!(p, [0, 1, 2, 2]);
    assert_eq!(pts[3]["warm"], true, "μ = 0.2 continues from μ = 0.18");
    for f in ["sweep.csv", "sweep.png", "sweep.svg", "points/003.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The warm point at μ = 0.2 against a fresh solve: the same torus, to
    // the AFT resolution tolerance (each is resolved to a residual of 1e-4 on
    // a grid twice as fine, on different grids).
    let hb = dir.path().join("hb.json");
    let (code, text) = squeal(&[
        "solve",
        "--example",
        "two-mode",
        "--mu",
        "0.2",
        "--nh",
        "5",
        "--json",
        hb.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{text}");
    let fresh = read(&hb);
    assert_frequencies_close(&fresh, &pts[3], 1e-4, "sweep vs solve at μ = 0.2");
    // Interrupt: drop the last two points and the summary, then resume.
    let before: Vec<serde_json::Value> = (0..4)
        .map(|i| strip(read(&out.join(format!("points/{i:03}.json")))))
        .collect();
    for f in ["points/002.json", "points/003.json", "sweep.json"] {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let (code, text) = squeal(&[&args[..], &["--resume"]].concat());
    assert_eq!(code, 0, "{text}");
    for (i, b) in before.iter().enumerate() {
        let after = strip(read(&out.join(format!("points/{i:03}.json"))));
        assert_eq!(&after, b, "point {i} differs after --resume");
    }
    assert_eq!(
        read(&out.join("sweep.json"))["points"].as_array().unwrap().len(),
        4
    );
}

#[test]
fn sweep_rejects_a_bad_grid_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let (code, text) = squeal(&[
        "sweep",
        "--example",
        "hoffmann",
        "--mu",
        "0.3:0.2:x",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--mu 0.3:0.2:x"), "{text}");
    assert!(!out.exists());
}

/// A sweep killed (SIGKILL) after its first finished points leaves only
/// whole point files; `--resume` completes it with the same points as an
/// uninterrupted run (wall times aside), and two uninterrupted runs are
/// identical.
#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_result() {
    use std::time::Duration;
    let dir = tempfile::tempdir().unwrap();
    let run_args = |out: &std::path::Path| -> Vec<String> {
        [
            "sweep",
            "--example",
            "hoffmann",
            "--set",
            "knl=5e9",
            "--mu",
            "0.2:0.3:0.01",
            "--nh",
            "6",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let (full, again, killed) = (
        dir.path().join("full"),
        dir.path().join("again"),
        dir.path().join("killed"),
    );
    for out in [&full, &again] {
        let a = run_args(out);
        let (code, text) = squeal(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(code, 0, "{text}");
    }
    let points = |out: &std::path::Path| -> Vec<serde_json::Value> {
        (0..11)
            .map(|i| strip(read(&out.join(format!("points/{i:03}.json")))))
            .collect()
    };
    let (pf, pa) = (points(&full), points(&again));
    for i in 0..11 {
        assert!(pf[i] == pa[i], "point {i} differs between two uninterrupted runs");
    }
    // Start, wait for three finished points, kill.
    common::kill_when_exists(
        &run_args(&killed),
        &killed.join("points/002.json"),
        Duration::from_secs(120),
    );
    // Every point file present is whole (atomic writes). A SIGKILL can leave
    // the writer's hidden temporary (`.NNN.json.tmp-PID`) beside them: no
    // process survives to remove it, and `--resume` never reads it.
    let mut done = 0;
    for e in std::fs::read_dir(killed.join("points")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_str().unwrap().to_string();
        if name.ends_with(".json") && !name.starts_with('.') {
            read(&p);
            done += 1;
        } else {
            assert!(
                name.starts_with('.') && name.contains(".json.tmp-"),
                "unexpected file {name}"
            );
        }
    }
    assert!(done > 0 && done < 11, "{done} points before the kill");
    let a = [run_args(&killed), vec!["--resume".to_string()]].concat();
    let (code, text) = squeal(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{text}");
    // Exact: a resumed point reads its predecessor from JSON, which
    // round-trips f64 exactly (serde_json's float_roundtrip).
    let pk = points(&killed);
    for i in 0..11 {
        assert!(pk[i] == pf[i], "point {i} differs after the kill and --resume");
    }
}

/// `--shard I/N`: two shards written into one folder and merged by
/// `--resume` give the points of the unsharded sweep: the same status and p
/// everywhere, and the same frequencies to the AFT resolution tolerance where
/// a shard starts afresh instead of from the previous point (as the warm and
/// fresh solves in the test above).
#[test]
fn two_shards_merged_by_resume_give_the_unsharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, sharded) = (dir.path().join("whole"), dir.path().join("sharded"));
    let args = |out: &std::path::Path, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = TWO_MODE_SWEEP.iter().map(|s| s.to_string()).collect();
        v.extend(["-q", "--out", out.to_str().unwrap()].map(String::from));
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |v: Vec<String>| {
        let a: Vec<&str> = v.iter().map(String::as_str).collect();
        let (code, text) = squeal(&a);
        assert_eq!(code, 0, "{text}");
    };
    run(args(&whole, &[]));
    run(args(&sharded, &["--shard", "2/2"]));
    let second = read(&sharded.join("sweep.json"));
    assert_eq!(second["shard"], "2/2");
    let idx: Vec<u64> = second["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["index"].as_u64().unwrap())
        .collect();
    assert_eq!(idx, [2, 3]);
    assert_eq!(
        second["points"][0]["warm"], false,
        "a shard's first point starts afresh"
    );
    run(args(&sharded, &["--shard", "1/2"]));
    run(args(&sharded, &["--resume"]));
    let (a, b) = (read(&whole.join("sweep.json")), read(&sharded.join("sweep.json")));
    assert!(b["shard"].is_null());
    let (pa, pb) = (a["points"].as_array().unwrap(), b["points"].as_array().unwrap());
    assert_eq!(pa.len(), 4);
    assert_eq!(pb.len(), 4);
    for (x, y) in pa.iter().zip(pb) {
        assert_eq!(x["status"], y["status"]);
        assert_eq!(x["p"], y["p"]);
        assert_frequencies_close(x, y, 1e-4, &format!("μ = {}", x["mu"]));
    }
    // A bad shard is refused before anything is written.
    let bad = dir.path().join("bad");
    let v = args(&bad, &["--shard", "3/2"]);
    let a: Vec<&str> = v.iter().map(String::as_str).collect();
    let (code, text) = squeal(&a);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--shard 3/2"), "{text}");
    assert!(!bad.exists());
}
