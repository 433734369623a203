//! Determinism: the same input, thread count and version give
//! byte-identical JSON, wall times aside, for `solve` (a torus, p = 2),
//! `integrate` and `stability`.

mod common;
use common::{assert_frequencies_close, squeal};

/// Keys whose values measure the machine rather than the model: the wall
/// time and the wall time per stage.
const TIMINGS: [&str; 7] = [
    "\"wall_time_s\":",
    "\"peak_memory_mib\":",
    "\"aft_s\":",
    "\"condensation_s\":",
    "\"eigen_s\":",
    "\"floquet_s\":",
    "\"linear_solve_s\":",
];

/// The file with every timing value blanked.
fn text_without_wall_times(path: &std::path::Path) -> String {
    let t = std::fs::read_to_string(path).unwrap();
    t.lines()
        .map(|l| match TIMINGS.iter().find_map(|k| l.find(k).map(|i| (i, k))) {
            Some((i, k)) => format!("{}{k} _", &l[..i]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn repeated_runs_write_identical_json() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [(&str, Vec<&str>); 3] = [
        (
            "solve",
            vec!["solve", "--example", "two-mode", "--mu", "0.2", "--nh", "3", "-q"],
        ),
        (
            "integrate",
            vec![
                "integrate",
                "--example",
                "hoffmann",
                "--t-end",
                "2",
                "--fixed-end",
                "-q",
            ],
        ),
        (
            "stability",
            vec!["stability", "--example", "two-mode", "--mu", "0:0.3:0.05", "-q"],
        ),
    ];
    for (name, args) in runs {
        let mut texts = Vec::new();
        for k in 0..2 {
            let f = dir.path().join(format!("{name}{k}.json"));
            let a: Vec<&str> = args
                .iter()
                .copied()
                .chain(["--json", f.to_str().unwrap()])
                .collect();
            let (code, text) = squeal(&a);
            assert_eq!(code, 0, "{name}: {text}");
            texts.push(text_without_wall_times(&f));
        }
        assert!(texts[0].len() > 1000, "{name}: a real result");
        assert!(texts[0] == texts[1], "{name}: two runs differ");
    }
}

/// Every number of a JSON value, in document order.
fn numbers(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
        serde_json::Value::Object(o) => o.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// The result does not depend on the thread count. A torus (p = 2)
/// solved on one thread and on two has the same frequencies and coefficients
/// to solver tolerance (the parallel dense kernels may sum in another order,
/// so bit-identity is not asked), the same iteration count and diagnosis.
#[test]
fn one_and_two_threads_give_the_same_solution() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = Vec::new();
    for threads in ["1", "2"] {
        let f = dir.path().join(format!("solve{threads}.json"));
        let (code, text) = squeal(&[
            "--threads",
            threads,
            "solve",
            "--example",
            "two-mode",
            "--mu",
            "0.2",
            "--nh",
            "3",
            "-q",
            "--json",
            f.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{text}");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        results.push(v);
    }
    let (a, b) = (&results[0], &results[1]);
    assert_eq!(a["p"], 2);
    assert_eq!(a["iterations"], b["iterations"]);
    assert_eq!(a["diagnosis"], b["diagnosis"]);
    assert_frequencies_close(a, b, 1e-10, "one vs two threads");
    let (mut ca, mut cb) = (Vec::new(), Vec::new());
    numbers(&a["coefficients"], &mut ca);
    numbers(&b["coefficients"], &mut cb);
    assert_eq!(ca.len(), cb.len());
    let scale = ca.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = ca.iter().zip(&cb).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        worst <= 1e-8 * scale,
        "coefficients differ by {:e} of their largest",
        worst / scale
    );
}

/// The implicit integration (condensed Newton) of the built-in brake ends in
/// the same state whether its one factorization runs on one thread or on
/// two: the step's products are sequential. Both runs start from one state
/// (the perturbed equilibrium computed once: the dense eigenvectors that
/// set the perturbation may themselves differ in the last bits between
/// thread counts, which says nothing about the integrator).
#[test]
fn one_and_two_threads_give_the_same_integration() {
    let model = squeal::source::example("brake", &[], &mut |_| {}).unwrap();
    let req = squeal::integrate::IntegrateRequest {
        mu: Some(0.28),
        method: squeal::time_integration::Method::Implicit,
        dt: Some(8.07e-6),
        t_end: Some(1e-4),
        fixed_end: true,
        ..Default::default()
    };
    let it = squeal::integrate::integrate(&model, "brake", &req, &mut |_, _| {}, &mut |_| {}).unwrap();
    let sys = squeal::SecondOrderSystem::from_model(&model, 0.28).unwrap();
    let u_static = squeal::statics::solve_static(&model, 0.28, &Default::default())
        .unwrap()
        .u;
    let opt = squeal::time_integration::RunOptions {
        method: squeal::time_integration::Method::Implicit,
        t_end: 0.01,
        fixed_end: true,
        rtol: 1e-7,
        atol: 1e-12,
        omega_ref: 1.0,
        dt: 8.07e-6,
        rho_inf: 1.0,
        newton: squeal::time_integration::generalized_alpha::NewtonSystem::Condensed,
        fs: 1.0 / 8.07e-6,
        window: 0.0025,
        stationary_windows: 4,
        stationary_tol: 0.005,
        monitor: model.nonlinear_dof_list(),
    };
    let start = &it.run.last;
    let mut ends = Vec::new();
    for par in [faer::Par::Seq, faer::Par::rayon(2)] {
        faer::set_global_parallelism(par);
        let run = squeal::time_integration::integrate(&sys, &u_static, &start.u, &start.v, &opt, &mut |_| {})
            .unwrap();
        ends.push(run.last);
    }
    faer::set_global_parallelism(faer::Par::Seq);
    assert!(ends[0].t > 0.0099, "ended at t = {}", ends[0].t);
    for (key, a, b) in [("u", &ends[0].u, &ends[1].u), ("v", &ends[0].v, &ends[1].v)] {
        assert_eq!(a.len(), 158);
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            worst <= 1e-12 * scale,
            "{key}: {:e} of the largest",
            worst / scale
        );
    }
}
