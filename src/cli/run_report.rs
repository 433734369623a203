//! The study page of `squeal run`: report.html, the tables as CSV and
//! study.json, read back from the JSON files its steps wrote.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;
use squeal::atomic_file::write_atomic;
use squeal::harmonic_balance::floquet::Floquet;
use squeal::report::html::Page;
use squeal::report::plot;
use squeal::report::study::{convergence_figure, nh_study_figure, propensity_ratio_figure, HistoryPoint};
use squeal::study::{paper, CaseChoice};

use super::output::write_json;
use super::run_cmd::{
    f64s, from_solution_dir, read_json, s, time_dir, Cea, StepRecord, FROM_SOLUTION_PERIODS,
};
use super::Failure;

pub(super) struct ReportInput<'a> {
    pub(super) out: &'a Path,
    pub(super) model_name: &'a str,
    pub(super) dofs: usize,
    pub(super) contacts: usize,
    pub(super) contact_dofs: &'a [usize],
    pub(super) cea: &'a Cea,
    pub(super) choice: &'a CaseChoice,
    pub(super) sweep: &'a Value,
    pub(super) nh: usize,
    pub(super) nh_list: &'a [usize],
    pub(super) records: &'a [StepRecord],
    pub(super) wall_s: f64,
}

/// The agreement of one GCHBM solution with the time integration.
#[derive(Clone, Debug, Default, Serialize)]
struct Agreement {
    mu: f64,
    nh: usize,
    converged: bool,
    p: usize,
    gchbm_hz: Vec<f64>,
    time_hz: Vec<f64>,
    /// Worst relative error of the GCHBM fundamentals against the nearest
    /// time-integration fundamental.
    frequency_error: f64,
    /// Time-integration fundamentals that no GCHBM fundamental is within 1 %
    /// of: (frequency [Hz], its line's amplitude over the strongest line's,
    /// both the largest over the dofs).
    unmatched_time_hz: Vec<(f64, f64)>,
    /// Worst relative error of the peak displacement over the contact dofs.
    peak_error: f64,
    gchbm_wall_s: f64,
    time_wall_s: f64,
    time_stationary: bool,
    iterations: usize,
    /// Newton steps of the amplitude-controlled start of the solution's own
    /// p (on the brake the torus start) before the GCHBM iterations, summed
    /// over its amplitude steps; the build-up of each mode's cycle before it
    /// is not counted.
    start_iterations: usize,
    floquet_stable: Option<bool>,
    /// The part of the time integration's stationary record that its own
    /// fundamentals do not explain (its fit.json: least squares on their
    /// Nh = 3 harmonic set): a few % for a quasi-periodic record with at
    /// most three fundamentals, tens of % for one that is not, which no
    /// harmonic balance can then agree with.
    time_unexplained: Option<f64>,
    pass: bool,
}

impl Agreement {
    /// The GCHBM iterations, with the amplitude-controlled start's Newton
    /// steps before them when it had any.
    fn iterations_text(&self) -> String {
        if self.start_iterations > 0 {
            format!(
                "{} (after {} Newton steps of the amplitude-controlled start)",
                self.iterations, self.start_iterations
            )
        } else {
            s(self.iterations)
        }
    }
}

/// `fit_residual` of the fit.json beside an integrate.json in `dir`.
fn unexplained(dir: &Path) -> Option<f64> {
    read_json(&dir.join("fit.json"))?["fit_residual"].as_f64()
}

/// The integration from a case's own GCHBM solution: does the brake stay on
/// it, and how do the two agree there?
#[derive(Clone, Debug, Serialize)]
struct FromSolution {
    #[serde(flatten)]
    agreement: Agreement,
    /// (max − min) / mean of the window RMS over the whole integration.
    envelope_spread: f64,
    /// The integration has no fundamental that GCHBM lacks whose line
    /// reaches [`IN_RESPONSE`] of the strongest, and its envelope spreads by
    /// at most [`STAYS_SPREAD`]: the solution is a stable steady state of the
    /// full model, as far as the run's length resolves (a weaker line or a
    /// slower drift is not decided).
    stays: bool,
}

/// Largest envelope spread of an integration that stays on its start.
const STAYS_SPREAD: f64 = 0.02;

fn from_solution(ag: Agreement, t: &Value) -> FromSolution {
    let env = f64s(&t["envelope"]);
    let (lo, hi) = env.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
        (a.min(x), b.max(x))
    });
    let mean = env.iter().sum::<f64>() / env.len().max(1) as f64;
    let envelope_spread = if env.is_empty() {
        f64::NAN
    } else {
        (hi - lo) / mean
    };
    let new_mode = ag
        .unmatched_time_hz
        .iter()
        .any(|u| u.1 >= IN_RESPONSE || u.1.is_nan());
    let stays = !ag.time_hz.is_empty() && !new_mode && envelope_spread <= STAYS_SPREAD;
    FromSolution {
        agreement: ag,
        envelope_spread,
        stays,
    }
}

/// A time-integration fundamental whose line reaches this fraction of the
/// strongest line is a mode of the response, which GCHBM must have too;
/// weaker ones (e.g. the ±15 Hz sidebands of a slowly decaying modulation on
/// the brake at μ = 0.25, 4 % of the main line) are reported, not failed.
const IN_RESPONSE: f64 = 0.1;

/// GCHBM's `gchbm` (solve.json) against the integration `t` (its
/// integrate.json, Null when missing; `time_unexplained` from the fit.json
/// beside it) and their comparison `compare`.
fn agreement(
    gchbm: &Path,
    t: &Value,
    time_unexplained: Option<f64>,
    compare: &Path,
    contact_dofs: &[usize],
    nh: usize,
) -> Agreement {
    let g = read_json(gchbm).unwrap_or(Value::Null);
    let c = read_json(compare).unwrap_or(Value::Null);
    let gchbm_hz = f64s(&g["frequencies_hz"]);
    let time_hz = f64s(&t["frequencies_hz"]);
    let frequency_error = gchbm_hz
        .iter()
        .map(|f| {
            time_hz
                .iter()
                .map(|ft| ((f - ft) / ft).abs())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    // Line amplitude (largest over the dofs) by frequency.
    let lines: Vec<(f64, f64)> = t["lines"]
        .as_array()
        .map(|l| {
            l.iter()
                .map(|x| {
                    let a = f64s(&x["amplitude"]).into_iter().fold(0.0, f64::max);
                    (x["frequency_hz"].as_f64().unwrap_or(f64::NAN), a)
                })
                .collect()
        })
        .unwrap_or_default();
    let strongest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
    let relative = |f: f64| {
        lines
            .iter()
            .find(|l| (l.0 - f).abs() <= 1e-9 * f.abs().max(1.0))
            .map_or(f64::NAN, |l| l.1 / strongest)
    };
    let unmatched_time_hz = time_hz
        .iter()
        .copied()
        .filter(|ft| !gchbm_hz.iter().any(|f| ((f - ft) / ft).abs() < 0.01))
        .map(|f| (f, relative(f)))
        .collect::<Vec<_>>();
    // A mode in the response: a line of at least IN_RESPONSE of the strongest.
    // (NaN, a line not found: counted as a mode.)
    let missing_mode = unmatched_time_hz
        .iter()
        .any(|u| u.1 >= IN_RESPONSE || u.1.is_nan());
    let peak_error = c["dofs"]
        .as_array()
        .map(|d| {
            d.iter()
                .filter(|e| contact_dofs.contains(&(e["dof"].as_u64().unwrap_or(u64::MAX) as usize)))
                .map(|e| e["peak"].as_f64().unwrap_or(f64::NAN))
                .fold(0.0, f64::max)
        })
        .unwrap_or(f64::NAN);
    let converged = g["converged"].as_bool() == Some(true);
    let has_compare = c.is_object();
    let frequency_error = if has_compare { frequency_error } else { f64::NAN };
    let peak_error = if has_compare { peak_error } else { f64::NAN };
    Agreement {
        mu: g["mu"].as_f64().or(t["mu"].as_f64()).unwrap_or(f64::NAN),
        nh,
        converged,
        p: g["p"].as_u64().unwrap_or(0) as usize,
        pass: converged && has_compare && frequency_error <= 0.01 && peak_error <= 0.05 && !missing_mode,
        gchbm_hz,
        time_hz,
        frequency_error,
        unmatched_time_hz,
        peak_error,
        gchbm_wall_s: g["wall_time_s"].as_f64().unwrap_or(f64::NAN),
        time_wall_s: t["wall_time_s"].as_f64().unwrap_or(f64::NAN),
        time_stationary: t["stationary"].as_bool() == Some(true),
        iterations: g["iterations"].as_u64().unwrap_or(0) as usize,
        start_iterations: g["amplitude_control"]["steps"]
            .as_array()
            .map(|st| {
                st.iter()
                    .filter_map(|x| x["inner_iterations"].as_u64())
                    .sum::<u64>() as usize
            })
            .unwrap_or(0),
        floquet_stable: serde_json::from_value::<Floquet>(g["stability"].clone())
            .ok()
            .and_then(|f| f.reported_stability(g["p"].as_u64().unwrap_or(0) as usize)),
        time_unexplained,
    }
}

fn hz_list(v: &[f64]) -> String {
    if v.is_empty() {
        return "–".into();
    }
    v.iter().map(|f| format!("{f:.1}")).collect::<Vec<_>>().join(", ")
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.2} %", 100.0 * x)
    } else {
        "–".into()
    }
}

fn csv(path: &Path, header: &[String], rows: &[Vec<String>]) -> Result<(), Failure> {
    let q = |c: &String| {
        if c.contains(',') || c.contains('"') {
            format!("\"{}\"", c.replace('"', "\"\""))
        } else {
            c.clone()
        }
    };
    write_atomic(path, |w| {
        writeln!(w, "{}", header.iter().map(q).collect::<Vec<_>>().join(","))?;
        for r in rows {
            writeln!(w, "{}", r.iter().map(q).collect::<Vec<_>>().join(","))?;
        }
        Ok(())
    })
    .map_err(|e| Failure::io(anyhow::anyhow!("cannot write {}: {e}", path.display())))
}

/// The study summary written as study.json.
#[derive(Serialize)]
struct StudySummary<'a> {
    squeal_version: &'static str,
    command: &'static str,
    model: &'a str,
    cases: &'a CaseChoice,
    agreement: &'a [Agreement],
    /// The integrations from the cases' own GCHBM solutions.
    from_gchbm: &'a [FromSolution],
    nh_study: &'a [Agreement],
    steps: &'a [StepRecord],
    wall_time_s: f64,
}

/// The GCHBM iteration history of a solve.json.
fn history_of(v: &Value) -> Vec<HistoryPoint> {
    v["history"]
        .as_array()
        .map(|h| {
            h.iter()
                .map(|x| HistoryPoint {
                    j1: x["j1"].as_f64().unwrap_or(f64::NAN),
                    j2: x["j2"].as_f64().unwrap_or(f64::NAN),
                    real_parts: f64s(&x["real_parts"]),
                    frequencies_hz: f64s(&x["frequencies_hz"]),
                })
                .collect()
        })
        .unwrap_or_default()
}

fn rel(path: &Path, out: &Path) -> String {
    path.strip_prefix(out).unwrap_or(path).display().to_string()
}

pub(super) fn write_report(c: &ReportInput) -> Result<String, Failure> {
    let out = c.out;
    let tables = out.join("tables");
    let figs = out.join("figures");
    for d in [&tables, &figs] {
        std::fs::create_dir_all(d)
            .map_err(|e| Failure::io(anyhow::anyhow!("cannot create {}: {e}", d.display())))?;
    }
    let case_dir = |k: usize| out.join(format!("case{}", k + 1));
    // Each integrate.json (several MB) read once: case 1's also serves the Nh study.
    let times: Vec<Value> = (0..3)
        .map(|k| read_json(&time_dir(out, c.choice.mu[k]).join("integrate.json")).unwrap_or(Value::Null))
        .collect();
    let agree: Vec<Agreement> = (0..3)
        .map(|k| {
            let d = case_dir(k);
            agreement(
                &d.join("gchbm/solve.json"),
                &times[k],
                unexplained(&time_dir(out, c.choice.mu[k])),
                &d.join("compare/compare.json"),
                c.contact_dofs,
                c.nh,
            )
        })
        .collect();
    let from_rows: Vec<FromSolution> = (0..3)
        .filter_map(|k| {
            let t = read_json(&from_solution_dir(out, k).join("integrate.json"))?;
            let d = case_dir(k);
            let ag = agreement(
                &d.join("gchbm/solve.json"),
                &t,
                unexplained(&from_solution_dir(out, k)),
                &d.join("compare_from_gchbm/compare.json"),
                c.contact_dofs,
                c.nh,
            );
            Some(from_solution(ag, &t))
        })
        .collect();
    let nh_rows: Vec<Agreement> = c
        .nh_list
        .iter()
        .map(|&nh| {
            if nh == c.nh {
                agree[0].clone()
            } else {
                let d = out.join("nh").join(format!("nh{nh}"));
                agreement(
                    &d.join("gchbm/solve.json"),
                    &times[0],
                    agree[0].time_unexplained,
                    &d.join("compare/compare.json"),
                    c.contact_dofs,
                    nh,
                )
            }
        })
        .collect();

    let mut page = Page::new(format!("squeal study — {}", c.model_name));
    page.paragraph(format!(
        "The paper's §5 study on {} ({} dofs, {} contact elements), written by squeal {} in {:.0} s of wall time \
         (two threads: the time integrations beside the GCHBM steps). Every number below comes from the JSON \
         files of the steps in this folder; the tables are also CSV files in tables/.",
        c.model_name,
        c.dofs,
        c.contacts,
        env!("CARGO_PKG_VERSION"),
        c.wall_s
    ));

    // Ours next to the paper's.
    page.heading(2, "Our values next to the paper's");
    let onsets = c.cea.onsets();
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, (pm, pf)) in paper::HOPF.iter().enumerate() {
        let ours = onsets
            .get(i)
            .map(|o| format!("μ = {:.3}, {:.1} Hz", o.0, o.1))
            .unwrap_or_else(|| "–".into());
        rows.push(vec![
            format!("Hopf point {}", i + 1),
            format!("μ = {pm}, {pf} Hz"),
            ours,
        ]);
    }
    for (k, (pm, f1, f2)) in paper::TABLE3.iter().enumerate() {
        let ag = &agree[k];
        rows.push(vec![
            format!("case {} (Table 3)", k + 1),
            format!(
                "μ = {pm}: {}",
                hz_list(&[Some(*f1), *f2].into_iter().flatten().collect::<Vec<_>>())
            ),
            format!(
                "μ = {}: GCHBM {} Hz (p = {}); time integration {} Hz",
                c.choice.mu[k],
                hz_list(&ag.gchbm_hz),
                ag.p,
                hz_list(&ag.time_hz)
            ),
        ]);
    }
    let drop = c.choice.transitions.iter().find(|t| t.2 >= 2 && t.3 == 1);
    rows.push(vec![
        "two modes → one".into(),
        format!("μ ≈ {}", paper::TRANSITION_MU),
        match drop {
            Some(t) => format!("between μ = {} and {}", t.0, t.1),
            None => "not on the sweep grid".into(),
        },
    ]);
    rows.push(vec![
        "GCHBM vs time integration, case 1".into(),
        format!(
            "{:.1} h vs {:.1} h (ratio {:.1})",
            paper::GCHBM_TIME_S / 3600.0,
            paper::TIME_INTEGRATION_S / 3600.0,
            paper::TIME_INTEGRATION_S / paper::GCHBM_TIME_S
        ),
        format!(
            "{:.1} s vs {:.1} s (ratio {:.1})",
            agree[0].gchbm_wall_s,
            agree[0].time_wall_s,
            agree[0].time_wall_s / agree[0].gchbm_wall_s
        ),
    ]);
    rows.push(vec![
        "GCHBM iterations, case 1".into(),
        s(paper::ITERATIONS),
        agree[0].iterations_text(),
    ]);
    let warm: Vec<f64> = c.sweep["points"]
        .as_array()
        .map(|v| {
            v.iter()
                .filter(|p| p["warm"].as_bool() == Some(true))
                .filter_map(|p| p["wall_time_s"].as_f64())
                .collect()
        })
        .unwrap_or_default();
    rows.push(vec![
        "continuation step".into(),
        format!("< {:.0} min", paper::CONTINUATION_STEP_S / 60.0),
        if warm.is_empty() {
            "no warm-started point".into()
        } else {
            format!(
                "{:.1} s mean over {} warm-started points",
                warm.iter().sum::<f64>() / warm.len() as f64,
                warm.len()
            )
        },
    ]);
    let header = vec![s("quantity"), s("paper"), s("squeal")];
    csv(&tables.join("paper.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/paper.csv"));
    page.paragraph(
        "Our built-in brake is our own FE model calibrated towards the paper's pattern (docs/fe-model.md), \
         not the paper's mesh, so the values are to be compared as a pattern.",
    );

    // Agreement.
    page.heading(2, "GCHBM against time integration at the three cases");
    page.paragraph(
        "Bar (issue #6): the fundamentals within 1 % and the peak displacement at the contact dofs within 5 %; \
         a time-integration fundamental that GCHBM does not have (a mode GCHBM left out) fails the case. \
         \"Time record unexplained\" is the part of the integration's stationary record that its own fundamentals \
         do not explain (a least-squares fit on their Nh = 3 harmonic set, the integration's fit.json): a few % for \
         a quasi-periodic response of at most three frequencies, tens of % for one that is not, which no harmonic \
         balance can agree with (`squeal solve --from-fit` solves the harmonic balance from such a fit).",
    );
    let header = vec![
        s("case"),
        s("μ"),
        s("why"),
        s("GCHBM p"),
        s("GCHBM f [Hz]"),
        s("time f [Hz]"),
        s("time record unexplained"),
        s("f error"),
        s("peak error (contacts)"),
        s("GCHBM s"),
        s("time s"),
        s("pass"),
    ];
    let rows: Vec<Vec<String>> = agree
        .iter()
        .enumerate()
        .map(|(k, ag)| {
            vec![
                s(k + 1),
                s(c.choice.mu[k]),
                c.choice.reasons[k].clone(),
                if ag.converged { s(ag.p) } else { s("not converged") },
                hz_list(&ag.gchbm_hz),
                format!(
                    "{}{}",
                    hz_list(&ag.time_hz),
                    if ag.time_stationary {
                        ""
                    } else {
                        " (not stationary)"
                    }
                ),
                pct(ag.time_unexplained.unwrap_or(f64::NAN)),
                pct(ag.frequency_error),
                pct(ag.peak_error),
                format!("{:.1}", ag.gchbm_wall_s),
                format!("{:.1}", ag.time_wall_s),
                s(if ag.pass { "yes" } else { "no" }),
            ]
        })
        .collect();
    csv(&tables.join("cases.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/cases.csv"));
    for (k, ag) in agree.iter().enumerate() {
        if !ag.unmatched_time_hz.is_empty() {
            let list = ag
                .unmatched_time_hz
                .iter()
                .map(|(f, r)| format!("{f:.1} Hz ({:.1} % of the strongest line)", 100.0 * r))
                .collect::<Vec<_>>()
                .join(", ");
            page.note(format!(
                "Case {}: the time integration has fundamentals that the GCHBM solution (p = {}) does not: {list}. \
                 Lines of at least {:.0} % of the strongest are a mode of the response and fail the case.",
                k + 1,
                ag.p,
                100.0 * IN_RESPONSE
            ));
        }
    }

    page.heading(3, "Does the brake stay on the GCHBM solution?");
    page.paragraph(format!(
        "Each case's time integration again, started on its GCHBM solution (its state at t = 0, \
         `squeal integrate --from`) and run for {FROM_SOLUTION_PERIODS:.0} periods of the lowest unstable mode. It \
         stays when no line GCHBM lacks reaches {:.0} % of the strongest and its envelope spreads by at most \
         {:.0} %: the solution is then a stable steady state of the full model, as far as this run resolves (for a \
         torus the only check: it has no monodromy matrix). The integration from the equilibrium above can still \
         end elsewhere when the brake has coexisting attractors. The bar columns compare GCHBM with this \
         integration.",
        100.0 * IN_RESPONSE,
        100.0 * STAYS_SPREAD
    ));
    let header = vec![
        s("case"),
        s("μ"),
        s("time f [Hz]"),
        s("envelope spread"),
        s("time record unexplained"),
        s("stays"),
        s("f error"),
        s("peak error (contacts)"),
        s("time s"),
        s("pass"),
    ];
    let rows: Vec<Vec<String>> = from_rows
        .iter()
        .map(|fr| {
            let ag = &fr.agreement;
            vec![
                s(c.choice.mu.iter().position(|m| *m == ag.mu).map_or(0, |k| k + 1)),
                s(ag.mu),
                hz_list(&ag.time_hz),
                pct(fr.envelope_spread),
                pct(ag.time_unexplained.unwrap_or(f64::NAN)),
                s(if fr.stays { "yes" } else { "no" }),
                pct(ag.frequency_error),
                pct(ag.peak_error),
                format!("{:.1}", ag.time_wall_s),
                s(if ag.pass && fr.stays { "yes" } else { "no" }),
            ]
        })
        .collect();
    if rows.is_empty() {
        page.paragraph("No case has a converged GCHBM solution to start from.");
    } else {
        csv(&tables.join("from_gchbm.csv"), &header, &rows)?;
        page.table(header, rows, Some("tables/from_gchbm.csv"));
    }

    // CEA.
    page.heading(2, "Complex eigenvalue analysis (Fig. 2)");
    page.figure(
        "cea/coalescence",
        "Frequencies and real parts of the tracked modes versus μ; unstable branches dashed",
    );
    let rows: Vec<Vec<String>> = c
        .cea
        .hopf
        .iter()
        .map(|h| {
            vec![
                format!("{:.4}", h.0),
                format!("{:.1}", h.1),
                s(h.2),
                s(if h.3 { "onset" } else { "restabilization" }),
            ]
        })
        .collect();
    page.table(
        vec![s("μ"), s("f [Hz]"), s("mode"), s("kind")],
        rows,
        Some("cea/hopf.csv"),
    );

    // Sweep.
    page.heading(2, "Steady state along μ (Figs. 17–19)");
    if out.join("sweep/sweep.png").exists() {
        page.figure(
            "sweep/sweep",
            "GCHBM fundamentals and mean kinetic energy ⟨½ u̇ᵀMu̇⟩ versus μ (Fig. 19 a–c; energy defined in docs/method.md)",
        );
    }
    let rows: Vec<Vec<String>> = c
        .choice
        .transitions
        .iter()
        .map(|t| vec![s(t.0), s(t.1), s(t.2), s(t.3)])
        .collect();
    if rows.is_empty() {
        page.paragraph("The number of fundamentals does not change along the sweep.");
    } else {
        page.table(
            vec![s("μ before"), s("μ after"), s("p before"), s("p after")],
            rows,
            None,
        );
    }
    // Fig. 18 from the CEA: the first two modes to turn unstable.
    if onsets.len() >= 2 {
        let (m1, m2) = (onsets[0].2, onsets[1].2);
        // α₁ of the lower-frequency mode over α₂ of the other, as the paper's.
        let (lo, hi) = if onsets[0].1 <= onsets[1].1 {
            (m1, m2)
        } else {
            (m2, m1)
        };
        if let (Some(a), Some(b)) = (c.cea.modes.get(lo), c.cea.modes.get(hi)) {
            let ratio: Vec<f64> =
                a.2.iter()
                    .zip(&b.2)
                    .map(|(x, y)| if *x > 0.0 && *y > 0.0 { x / y } else { f64::NAN })
                    .collect();
            let fa = a.0.iter().copied().find(|f| f.is_finite()).unwrap_or(0.0);
            let fb = b.0.iter().copied().find(|f| f.is_finite()).unwrap_or(0.0);
            let fig = propensity_ratio_figure(
                &c.cea.mu,
                &ratio,
                (fa, fb),
                drop.map(|t| 0.5 * (t.0 + t.1)),
                paper::TRANSITION_MU,
            );
            plot::save(&fig, &figs.join("propensity_ratio")).map_err(Failure::io)?;
            page.figure(
                "figures/propensity_ratio",
                "Propensity ratio α₁/α₂ (eq. 41) of the two modes that turn unstable first, where both are unstable (Fig. 18)",
            );
            let header = vec![s("mu"), s("alpha1_percent"), s("alpha2_percent"), s("ratio")];
            let rows: Vec<Vec<String>> = (0..c.cea.mu.len())
                .map(|i| {
                    vec![
                        s(c.cea.mu[i]),
                        s(a.2.get(i).copied().unwrap_or(f64::NAN)),
                        s(b.2.get(i).copied().unwrap_or(f64::NAN)),
                        s(ratio[i]),
                    ]
                })
                .collect();
            csv(&tables.join("propensity_ratio.csv"), &header, &rows)?;
        }
    }

    // The cases one by one.
    for (k, ag) in agree.iter().enumerate() {
        page.heading(2, format!("Case {}: μ = {}", k + 1, c.choice.mu[k]));
        let d = case_dir(k);
        let g = read_json(&d.join("gchbm/solve.json"));
        match &g {
            Some(v) if ag.converged => {
                page.paragraph(format!(
                    "GCHBM: p = {}, f = {} Hz, {} iterations, {:.1} s; {}. Time integration: f = {} Hz, {:.1} s{}.",
                    ag.p,
                    hz_list(&ag.gchbm_hz),
                    ag.iterations_text(),
                    ag.gchbm_wall_s,
                    v["selection"].as_str().unwrap_or(""),
                    hz_list(&ag.time_hz),
                    ag.time_wall_s,
                    if ag.time_stationary { "" } else { ", not stationary at its end" }
                ));
            }
            Some(v) => {
                page.note(format!(
                    "GCHBM did not converge: {}",
                    v["diagnosis"].as_str().unwrap_or("no diagnosis")
                ));
            }
            None => {
                let msg = c
                    .records
                    .iter()
                    .find(|r| r.name == format!("case{}_gchbm", k + 1))
                    .and_then(|r| r.message.clone())
                    .unwrap_or_else(|| "no result".into());
                page.note(format!("GCHBM failed: {msg}"));
            }
        }
        if let Some(v) = &g {
            let hist = history_of(v);
            if !hist.is_empty() {
                let stem = figs.join(format!("convergence_case{}", k + 1));
                plot::save(&convergence_figure(&format!("Case {}", k + 1), &hist), &stem)
                    .map_err(Failure::io)?;
                page.figure(
                    &rel(&stem, out),
                    "Convergence of the GCHBM iterations: residual norms, real parts, frequencies (Figs. 11, 20)",
                );
            }
        }
        for (stem, cap) in [
            (
                "gchbm/limit_cycles",
                "GCHBM limit cycles at the contact dofs (Fig. 17)",
            ),
            ("gchbm/floquet", "Floquet multipliers of the periodic solution"),
        ] {
            if d.join(format!("{stem}.png")).exists() {
                page.figure(&rel(&d.join(stem), out), cap);
            }
        }
        let td = time_dir(out, c.choice.mu[k]);
        for (stem, cap) in [
            ("psd", "Time integration: power spectral density"),
            ("limit_cycles", "Time integration: limit cycles"),
        ] {
            if td.join(format!("{stem}.png")).exists() {
                page.figure(&rel(&td.join(stem), out), cap);
            }
        }
        for (sub, start) in [
            ("compare", "time integration from the equilibrium"),
            ("compare_from_gchbm", "time integration from the GCHBM solution"),
        ] {
            let mut cmp: Vec<PathBuf> = std::fs::read_dir(d.join(sub))
                .map(|r| {
                    r.filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.extension().is_some_and(|x| x == "png"))
                        .collect()
                })
                .unwrap_or_default();
            cmp.sort();
            for png in cmp {
                let stem = png.with_extension("");
                page.figure(
                    &rel(&stem, out),
                    format!(
                        "GCHBM (dashed) and {start} (grey): limit cycle and PSD of {} (Figs. 5–8, 15–16)",
                        stem.file_name()
                            .map(|f| f.to_string_lossy().replace("compare_", ""))
                            .unwrap_or_default()
                    ),
                );
            }
        }
    }

    // Nh study.
    page.heading(2, "Harmonic-number study at case 1 (Figs. 9–12)");
    let header = vec![
        s("Nh"),
        s("converged"),
        s("GCHBM f [Hz]"),
        s("f error"),
        s("peak error (contacts)"),
        s("iterations"),
        s("GCHBM s"),
    ];
    let rows: Vec<Vec<String>> = nh_rows
        .iter()
        .map(|ag| {
            vec![
                s(ag.nh),
                s(ag.converged),
                hz_list(&ag.gchbm_hz),
                pct(ag.frequency_error),
                pct(ag.peak_error),
                ag.iterations_text(),
                format!("{:.1}", ag.gchbm_wall_s),
            ]
        })
        .collect();
    csv(&tables.join("nh_study.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/nh_study.csv"));
    let ok: Vec<&Agreement> = nh_rows.iter().filter(|a| a.converged).collect();
    if !ok.is_empty() {
        let fig = nh_study_figure(
            &ok.iter().map(|a| a.nh as f64).collect::<Vec<_>>(),
            &ok.iter().map(|a| a.frequency_error).collect::<Vec<_>>(),
            &ok.iter().map(|a| a.peak_error).collect::<Vec<_>>(),
            &ok.iter().map(|a| a.gchbm_wall_s).collect::<Vec<_>>(),
        );
        plot::save(&fig, &figs.join("nh_study")).map_err(Failure::io)?;
        page.figure(
            "figures/nh_study",
            "Errors against the time integration and GCHBM wall time versus Nh",
        );
    }
    for &nh in c.nh_list.iter().filter(|&&n| n != c.nh) {
        let d = out.join("nh").join(format!("nh{nh}"));
        if let Some(v) = read_json(&d.join("gchbm/solve.json")) {
            let hist = history_of(&v);
            if !hist.is_empty() {
                let stem = figs.join(format!("convergence_nh{nh}"));
                plot::save(&convergence_figure(&format!("Nh = {nh}"), &hist), &stem).map_err(Failure::io)?;
                page.figure(
                    &rel(&stem, out),
                    format!("Convergence history at Nh = {nh} (Fig. 11)"),
                );
            }
        }
        if let Ok(r) = std::fs::read_dir(d.join("compare")) {
            let mut pngs: Vec<PathBuf> = r
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "png"))
                .collect();
            pngs.sort();
            if let Some(png) = pngs.first() {
                page.figure(
                    &rel(&png.with_extension(""), out),
                    format!("Nh = {nh}: GCHBM (dashed) against the time integration (Figs. 9, 10, 12)"),
                );
            }
        }
    }

    // Timing.
    page.heading(2, "Timing");
    let header = vec![s("step"), s("thread"), s("status"), s("wall s"), s("command")];
    let rows: Vec<Vec<String>> = c
        .records
        .iter()
        .map(|r| {
            vec![
                r.name.clone(),
                r.thread.clone(),
                format!("{}{}", r.status, if r.resumed { " (earlier run)" } else { "" }),
                format!("{:.1}", r.wall_time_s),
                format!("squeal {}", r.args.join(" ")),
            ]
        })
        .collect();
    csv(&tables.join("timing.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/timing.csv"));
    let sum = |t: &str| {
        c.records
            .iter()
            .filter(|r| r.thread == t)
            .map(|r| r.wall_time_s)
            .sum::<f64>()
    };
    page.paragraph(format!(
        "Wall time of this run: {:.0} s; steps on the main thread {:.0} s, on the time-integration thread {:.0} s \
         (steps taken from an earlier run count with their original time).",
        c.wall_s,
        sum("main"),
        sum("time")
    ));

    let summary = StudySummary {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "run",
        model: c.model_name,
        cases: c.choice,
        agreement: &agree,
        from_gchbm: &from_rows,
        nh_study: &nh_rows,
        steps: c.records,
        wall_time_s: c.wall_s,
    };
    write_json(&out.join("study.json"), &summary)?;
    let html = page.render();
    write_atomic(&out.join("report.html"), |w| w.write_all(html.as_bytes()))
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot write report.html: {e}")))?;
    let mut text = String::from("study cases (GCHBM vs time integration):\n");
    for (k, ag) in agree.iter().enumerate() {
        text.push_str(&format!(
            "  case {} μ = {:<6} GCHBM {} Hz (p = {})  time {} Hz  f error {}  peak error {}  {}\n",
            k + 1,
            c.choice.mu[k],
            hz_list(&ag.gchbm_hz),
            ag.p,
            hz_list(&ag.time_hz),
            pct(ag.frequency_error),
            pct(ag.peak_error),
            if ag.pass { "pass" } else { "FAIL" }
        ));
    }
    for fr in &from_rows {
        text.push_str(&format!(
            "  from the GCHBM solution at μ = {:<6} time {} Hz  envelope spread {}  {}  f error {}  peak error {}\n",
            fr.agreement.mu,
            hz_list(&fr.agreement.time_hz),
            pct(fr.envelope_spread),
            if fr.stays { "stays" } else { "LEAVES" },
            pct(fr.agreement.frequency_error),
            pct(fr.agreement.peak_error),
        ));
    }
    text.push_str(&format!("wall time {:.0} s", c.wall_s));
    Ok(text)
}
