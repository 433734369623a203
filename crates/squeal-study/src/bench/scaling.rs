//! B5: the cost of a solve as the model grows, on generated pad chains
//! (9–144 contacts, p = 1–3, Nh = 3–7), with fitted cost-growth exponents.
//! Each solve runs as a `squeal solve` process of its own, so that its peak
//! memory is its own and a time limit can stop it.

use std::path::Path;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use squeal_core::harmonics::harmonic_count;
use squeal_core::model::format::write_model;
use squeal_core::profile::StageTimes;
use squeal_stability::generated::pad_chain;

use super::BenchError;
use crate::results::{ResultFileError, SolveFile};

/// B5's (p, Nh) pairs, each solved at every contact count.
pub const CASES: [(usize, usize); 5] = [(1, 3), (1, 5), (1, 7), (2, 3), (3, 3)];

/// The exit code of a `squeal solve` that did not converge.
const EXIT_NOT_CONVERGED: i32 = 3;

/// What B5 runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScalingSettings {
    /// Contact counts of the generated pad chains.
    pub contacts: Vec<usize>,
    /// Problems with more unknowns than this are left out (the dense
    /// least-squares step grows as the cube).
    pub max_unknowns: usize,
    /// Wall-time limit of one solve \[s\].
    pub timeout_s: f64,
}

/// One B5 solve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScalePoint {
    pub contacts: usize,
    pub p: usize,
    pub nh: usize,
    pub unknowns: usize,
    /// "solved", "not converged", "timeout", "left out (… unknowns)" or the failure.
    pub outcome: String,
    pub wall_time_s: Option<f64>,
    pub peak_memory_mib: Option<f64>,
    pub iterations: Option<usize>,
    pub stage_times: Option<StageTimes>,
}

/// A cost-growth exponent of one (p, Nh) pair in the contact count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ContactExponent {
    pub p: usize,
    pub nh: usize,
    pub time_exponent: Option<f64>,
    pub memory_exponent: Option<f64>,
}

/// A cost-growth exponent of one contact count in Nh (p = 1).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NhExponent {
    pub contacts: usize,
    pub p: usize,
    pub time_exponent: Option<f64>,
}

/// B5's points and exponents.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Scaling {
    pub points: Vec<ScalePoint>,
    pub exponent_in_contacts: Vec<ContactExponent>,
    pub exponent_in_nh: Vec<NhExponent>,
    /// Over every solved point, in the number of unknowns.
    pub exponent_in_unknowns: Option<f64>,
}

/// Least-squares slope of ln y against ln x (the cost-growth exponent), with
/// at least two distinct x.
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Runs B5 with the binary `exe`, its models and results in `dir`.
pub fn run(
    s: &ScalingSettings,
    exe: &Path,
    dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<Scaling, BenchError> {
    let mut points = Vec::new();
    for &nc in &s.contacts {
        for &(p, nh) in &CASES {
            let unknowns = nc * (2 * harmonic_count(p, nh) + 1) + p;
            let mut pt = ScalePoint {
                contacts: nc,
                p,
                nh,
                unknowns,
                outcome: String::new(),
                wall_time_s: None,
                peak_memory_mib: None,
                iterations: None,
                stage_times: None,
            };
            if unknowns > s.max_unknowns {
                pt.outcome = format!("left out ({unknowns} unknowns > the limit of {})", s.max_unknowns);
            } else {
                progress(&format!(
                    "B5: {nc} contacts, p = {p}, Nh = {nh}: {unknowns} unknowns"
                ));
                solve_point(&mut pt, s, exe, dir)?;
            }
            points.push(pt);
        }
    }
    Ok(exponents(points, &s.contacts))
}

/// Solves one point in a process of its own.
fn solve_point(pt: &mut ScalePoint, s: &ScalingSettings, exe: &Path, dir: &Path) -> Result<(), BenchError> {
    let (nc, p, nh) = (pt.contacts, pt.p, pt.nh);
    let Some(model) = pad_chain(nc, p, 7 + nc as u64) else {
        pt.outcome = "no generated model with exactly p unstable modes".into();
        return Ok(());
    };
    let written =
        write_model(&model, dir, &format!("chain{nc}_p{p}")).map_err(|source| ResultFileError::Write {
            path: dir.to_path_buf(),
            source,
        })?;
    let json = dir.join(format!("chain{nc}_p{p}_nh{nh}.json"));
    let _ = std::fs::remove_file(&json);
    let mut child = std::process::Command::new(exe)
        .arg("solve")
        .arg(&written.toml)
        .args([
            "--modes",
            &p.to_string(),
            "--nh",
            &nh.to_string(),
            "--condense",
            "gaps",
        ])
        .arg("--json")
        .arg(&json)
        .arg("-q")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .map_err(|e| BenchError::Part {
            name: "B5",
            message: format!("cannot start {}: {e}", exe.display()),
        })?;
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| BenchError::Part {
            name: "B5",
            message: e.to_string(),
        })? {
            break Some(st);
        }
        if t0.elapsed().as_secs_f64() > s.timeout_s {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    pt.outcome = match status {
        None => format!("timeout ({} s)", s.timeout_s),
        Some(st) if st.success() => "solved".into(),
        Some(st) if st.code() == Some(EXIT_NOT_CONVERGED) => "not converged".into(),
        Some(st) => format!("failed ({st})"),
    };
    if let Ok(f) = SolveFile::read(&json) {
        pt.wall_time_s = Some(f.wall_time_s);
        pt.peak_memory_mib = f.peak_memory_mib;
        pt.iterations = Some(f.iterations);
        pt.stage_times = Some(f.stage_times);
    }
    Ok(())
}

/// The cost-growth exponents: per (p, Nh) in the contact count, per contact
/// count in Nh (p = 1), and over all solved points in the unknowns.
fn exponents(points: Vec<ScalePoint>, contacts: &[usize]) -> Scaling {
    let solved: Vec<&ScalePoint> = points.iter().filter(|q| q.outcome == "solved").collect();
    let fit = |f: &dyn Fn(&ScalePoint) -> Option<(f64, f64)>| {
        growth_exponent(&solved.iter().filter_map(|q| f(q)).collect::<Vec<_>>())
    };
    let exponent_in_contacts = CASES
        .iter()
        .map(|&(p, nh)| ContactExponent {
            p,
            nh,
            time_exponent: fit(&|q| (q.p == p && q.nh == nh).then_some((q.contacts as f64, q.wall_time_s?))),
            memory_exponent: fit(&|q| {
                (q.p == p && q.nh == nh).then_some((q.contacts as f64, q.peak_memory_mib?))
            }),
        })
        .collect();
    let exponent_in_nh = contacts
        .iter()
        .map(|&nc| NhExponent {
            contacts: nc,
            p: 1,
            time_exponent: fit(&|q| (q.contacts == nc && q.p == 1).then_some((q.nh as f64, q.wall_time_s?))),
        })
        .collect();
    let exponent_in_unknowns = fit(&|q| Some((q.unknowns as f64, q.wall_time_s?)));
    Scaling {
        points,
        exponent_in_contacts,
        exponent_in_nh,
        exponent_in_unknowns,
    }
}

/// B5's rows of the benchmark table.
pub fn table(s: &Scaling) -> String {
    let mut t = String::new();
    for q in &s.points {
        t += &format!(
            "| B5 {} contacts, p = {}, Nh = {}, {} unknowns | {} {} {} | |\n",
            q.contacts,
            q.p,
            q.nh,
            q.unknowns,
            q.outcome,
            q.wall_time_s.map_or(String::new(), |t| format!("{t:.2} s")),
            q.peak_memory_mib.map_or(String::new(), |m| format!("{m:.0} MiB")),
        );
    }
    t += &format!(
        "| B5 cost growth | time ∝ unknowns^{} | |\n",
        s.exponent_in_unknowns.map_or("?".into(), |e| format!("{e:.2}"))
    );
    t
}

#[cfg(test)]
mod tests {
    use super::growth_exponent;

    #[test]
    fn the_growth_exponent_of_a_power_law_is_its_power() {
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.7)))
            .collect();
        assert!((growth_exponent(&pts).unwrap() - 1.7).abs() < 1e-12);
        assert!(growth_exponent(&pts[..1]).is_none());
        assert!(growth_exponent(&[(2.0, 1.0), (2.0, 5.0)]).is_none());
    }
}
