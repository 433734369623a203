//! The study's page: `report.html`, the tables as CSV and `study.json`,
//! read back from the result files its steps wrote.

use std::path::{Path, PathBuf};

use squeal_core::atomic_file::write_atomic;

use super::agreement::{agreement, from_solution, Agreement, FromSolution, IN_RESPONSE, STAYS_SPREAD};
use super::cases::CaseChoice;
use super::files::StudyFile;
use super::layout::{case_dir, from_solution_dir, nh_dir, time_dir, FROM_SOLUTION_PERIODS};
use super::paper;
use super::steps::{StepRecord, StepStatus};
use crate::comparison::Comparison;
use crate::report::html::Page;
use crate::report::plot::{self, Figure};
use crate::report::study::{convergence_figure, nh_study_figure, propensity_ratio_figure, HistoryPoint};
use crate::results::{
    read_json, write_text_csv, FitFile, IntegrateFile, ResultFileError, SolveFile, StabilityFile, SweepFile,
    VERSION,
};

/// What the page is made from, beyond the files in the study folder.
pub struct ReportInput<'a> {
    pub out: &'a Path,
    pub model_name: &'a str,
    pub dofs: usize,
    pub contacts: usize,
    /// The contact dofs whose peaks are compared.
    pub contact_dofs: &'a [usize],
    pub stability: &'a StabilityFile,
    pub choice: &'a CaseChoice,
    pub sweep: Option<&'a SweepFile>,
    pub nh: usize,
    pub nh_list: &'a [usize],
    pub records: &'a [StepRecord],
    pub wall_s: f64,
}

/// The result files of one GCHBM solution against one integration.
struct Pair {
    gchbm: Option<SolveFile>,
    compare: Option<Comparison>,
}

impl Pair {
    fn read(gchbm: &Path, compare: &Path) -> Self {
        Pair {
            gchbm: SolveFile::read(gchbm).ok(),
            compare: read_json(compare, "compare", "").ok(),
        }
    }
}

/// `fit_residual` of the fit.json in `dir`.
fn unexplained(dir: &Path) -> Option<f64> {
    FitFile::read(&dir.join("fit.json")).ok().map(|f| f.fit_residual)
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

fn s(x: impl ToString) -> String {
    x.to_string()
}

fn rel(path: &Path, out: &Path) -> String {
    path.strip_prefix(out).unwrap_or(path).display().to_string()
}

fn yes(b: bool) -> String {
    s(if b { "yes" } else { "no" })
}

/// Saves `fig` as `stem`.png/.svg.
fn save(fig: &Figure, stem: &Path) -> Result<(), ResultFileError> {
    plot::save(fig, stem).map_err(|source| ResultFileError::Figure {
        path: stem.to_path_buf(),
        source,
    })?;
    Ok(())
}

/// Everything the page shows, computed from the files.
struct Gathered {
    /// The three cases against the integrations from the equilibrium.
    agree: Vec<Agreement>,
    /// The integrations from the cases' own solutions.
    from_rows: Vec<FromSolution>,
    nh_rows: Vec<Agreement>,
    /// Each case's GCHBM solution.
    solves: Vec<Option<SolveFile>>,
}

fn gather(c: &ReportInput) -> Gathered {
    let out = c.out;
    // Each integrate.json (several MB) read once: case 1's also serves the Nh study.
    let times: Vec<Option<IntegrateFile>> = (0..3)
        .map(|k| IntegrateFile::read(&time_dir(out, c.choice.mu[k]).join("integrate.json")).ok())
        .collect();
    let cases: Vec<Pair> = (0..3)
        .map(|k| {
            let d = case_dir(out, k);
            Pair::read(&d.join("gchbm/solve.json"), &d.join("compare/compare.json"))
        })
        .collect();
    let agree: Vec<Agreement> = (0..3)
        .map(|k| {
            agreement(
                cases[k].gchbm.as_ref(),
                times[k].as_ref(),
                unexplained(&time_dir(out, c.choice.mu[k])),
                cases[k].compare.as_ref(),
                c.contact_dofs,
                c.nh,
            )
        })
        .collect();
    let from_rows: Vec<FromSolution> = (0..3)
        .filter_map(|k| {
            let t = IntegrateFile::read(&from_solution_dir(out, k).join("integrate.json")).ok()?;
            let cmp: Option<Comparison> = read_json(
                &case_dir(out, k).join("compare_from_gchbm/compare.json"),
                "compare",
                "",
            )
            .ok();
            let ag = agreement(
                cases[k].gchbm.as_ref(),
                Some(&t),
                unexplained(&from_solution_dir(out, k)),
                cmp.as_ref(),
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
                return agree[0].clone();
            }
            let d = nh_dir(out, nh);
            let pair = Pair::read(&d.join("gchbm/solve.json"), &d.join("compare/compare.json"));
            agreement(
                pair.gchbm.as_ref(),
                times[0].as_ref(),
                agree[0].time_unexplained,
                pair.compare.as_ref(),
                c.contact_dofs,
                nh,
            )
        })
        .collect();
    Gathered {
        agree,
        from_rows,
        nh_rows,
        solves: cases.into_iter().map(|p| p.gchbm).collect(),
    }
}

/// Writes the page, the tables and `study.json`; returns the study file.
pub fn write_report(c: &ReportInput) -> Result<StudyFile, ResultFileError> {
    let out = c.out;
    for d in [out.join("tables"), out.join("figures")] {
        crate::results::create_dir(&d)?;
    }
    let g = gather(c);
    let mut page = Page::new(format!("squeal study — {}", c.model_name));
    page.paragraph(format!(
        "The paper's §5 study on {} ({} dofs, {} contact elements), written by squeal {VERSION} in {:.0} s of wall \
         time (the time integrations on threads of their own beside the GCHBM steps). Every number below comes \
         from the result files of the steps in this folder; the tables are also CSV files in tables/.",
        c.model_name, c.dofs, c.contacts, c.wall_s
    ));
    paper_section(&mut page, c, &g)?;
    agreement_section(&mut page, c, &g)?;
    from_solution_section(&mut page, c, &g)?;
    cea_section(&mut page, c);
    sweep_section(&mut page, c)?;
    for k in 0..3 {
        case_section(&mut page, c, &g, k)?;
    }
    nh_section(&mut page, c, &g)?;
    timing_section(&mut page, c)?;
    let file = StudyFile {
        squeal_version: VERSION.into(),
        command: "run".into(),
        model: c.model_name.into(),
        cases: c.choice.clone(),
        agreement: g.agree,
        from_gchbm: g.from_rows,
        nh_study: g.nh_rows,
        steps: c.records.to_vec(),
        wall_time_s: c.wall_s,
    };
    file.write(&out.join("study.json"))?;
    let html = page.render();
    let path = out.join("report.html");
    write_atomic(&path, |w| w.write_all(html.as_bytes()))
        .map_err(|source| ResultFileError::Write { path, source })?;
    Ok(file)
}

/// Our values next to the paper's.
fn paper_section(page: &mut Page, c: &ReportInput, g: &Gathered) -> Result<(), ResultFileError> {
    page.heading(2, "Our values next to the paper's");
    let onsets = c.stability.onsets();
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
        let ag = &g.agree[k];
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
    rows.push(vec![
        "two modes → one".into(),
        format!("μ ≈ {}", paper::TRANSITION_MU),
        match c.choice.drop_to_one() {
            Some(t) => format!("between μ = {} and {}", t.0, t.1),
            None => "not on the sweep grid".into(),
        },
    ]);
    rows.extend(cost_rows(c, g));
    let header = vec![s("quantity"), s("paper"), s("squeal")];
    write_text_csv(&c.out.join("tables/paper.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/paper.csv"));
    page.paragraph(
        "Our built-in brake is our own FE model calibrated towards the paper's pattern (docs/fe-model.md), \
         not the paper's mesh, so the values are to be compared as a pattern.",
    );
    Ok(())
}

/// The rows of the paper table that compare costs: case 1's GCHBM against
/// its integration, its iterations, a continuation step.
fn cost_rows(c: &ReportInput, g: &Gathered) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let a0 = &g.agree[0];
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
            a0.gchbm_wall_s,
            a0.time_wall_s,
            a0.time_wall_s / a0.gchbm_wall_s
        ),
    ]);
    rows.push(vec![
        "GCHBM iterations, case 1".into(),
        s(paper::ITERATIONS),
        a0.iterations_text(),
    ]);
    let warm: Vec<f64> = c
        .sweep
        .map(|sw| {
            sw.points
                .iter()
                .filter(|p| p.warm)
                .map(|p| p.wall_time_s)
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
    rows
}

/// The three cases against the integrations from the equilibrium.
fn agreement_section(page: &mut Page, c: &ReportInput, g: &Gathered) -> Result<(), ResultFileError> {
    page.heading(2, "GCHBM against time integration at the three cases");
    page.paragraph(
        "A case passes when the fundamentals agree within 1 % and the peak displacement at the contact dofs within \
         5 %; a time-integration fundamental that GCHBM does not have (a mode GCHBM left out) fails the case. \
         \"Time record unexplained\" is the part of the integration's stationary record that its own fundamentals \
         do not explain (a least-squares fit on their Nh = 3 harmonic set, the integration's fit.json): a few % for \
         a quasi-periodic response of at most three frequencies, tens of % for one that is not, which no harmonic \
         balance can agree with (`squeal solve --from-fit` solves the harmonic balance from such a fit).",
    );
    let header: Vec<String> = [
        "case",
        "μ",
        "why",
        "GCHBM p",
        "GCHBM f [Hz]",
        "time f [Hz]",
        "time record unexplained",
        "f error",
        "peak error (contacts)",
        "GCHBM s",
        "time s",
        "pass",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = g
        .agree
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
                yes(ag.pass),
            ]
        })
        .collect();
    write_text_csv(&c.out.join("tables/cases.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/cases.csv"));
    for (k, ag) in g.agree.iter().enumerate() {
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
    Ok(())
}

/// The integrations from the cases' own solutions.
fn from_solution_section(page: &mut Page, c: &ReportInput, g: &Gathered) -> Result<(), ResultFileError> {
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
    let header: Vec<String> = [
        "case",
        "μ",
        "time f [Hz]",
        "envelope spread",
        "time record unexplained",
        "stays",
        "f error",
        "peak error (contacts)",
        "time s",
        "pass",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = g
        .from_rows
        .iter()
        .map(|fr| {
            let ag = &fr.agreement;
            vec![
                s(c.choice.mu.iter().position(|m| *m == ag.mu).map_or(0, |k| k + 1)),
                s(ag.mu),
                hz_list(&ag.time_hz),
                pct(fr.envelope_spread),
                pct(ag.time_unexplained.unwrap_or(f64::NAN)),
                yes(fr.stays),
                pct(ag.frequency_error),
                pct(ag.peak_error),
                format!("{:.1}", ag.time_wall_s),
                yes(ag.pass && fr.stays),
            ]
        })
        .collect();
    if rows.is_empty() {
        page.paragraph("No case has a converged GCHBM solution to start from.");
    } else {
        write_text_csv(&c.out.join("tables/from_gchbm.csv"), &header, &rows)?;
        page.table(header, rows, Some("tables/from_gchbm.csv"));
    }
    Ok(())
}

/// The CEA: Fig. 2 and the Hopf points.
fn cea_section(page: &mut Page, c: &ReportInput) {
    page.heading(2, "Complex eigenvalue analysis (Fig. 2)");
    page.figure(
        "cea/coalescence",
        "Frequencies and real parts of the tracked modes versus μ; unstable branches dashed",
    );
    let rows: Vec<Vec<String>> = c
        .stability
        .result
        .hopf
        .iter()
        .map(|h| {
            vec![
                format!("{:.4}", h.mu),
                format!("{:.1}", h.frequency_hz),
                s(h.mode),
                s(if h.kind == squeal_stability::Crossing::Onset {
                    "onset"
                } else {
                    "restabilization"
                }),
            ]
        })
        .collect();
    page.table(
        vec![s("μ"), s("f [Hz]"), s("mode"), s("kind")],
        rows,
        Some("cea/hopf.csv"),
    );
}

/// The steady state along μ (Figs. 17–19) and the propensity ratio (Fig. 18).
fn sweep_section(page: &mut Page, c: &ReportInput) -> Result<(), ResultFileError> {
    page.heading(2, "Steady state along μ (Figs. 17–19)");
    if c.out.join("sweep/sweep.png").exists() {
        page.figure(
            "sweep/sweep",
            "GCHBM fundamentals and mean kinetic energy ⟨½ u̇ᵀMu̇⟩ versus μ (Fig. 19 a–c; energy defined in docs/method.md)",
        );
    }
    if let Some(sweep) = c.sweep {
        verdict_table(page, sweep);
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
    propensity_section(page, c)
}

/// Each sweep point's steady state and its stability verdict.
fn verdict_table(page: &mut Page, sweep: &SweepFile) {
    let rows: Vec<Vec<String>> = sweep
        .points
        .iter()
        .filter(|pt| pt.solved())
        .map(|pt| {
            let verdict = match (pt.floquet_stable, pt.floquet_max_real) {
                (Some(true), _) => "stable",
                (Some(false), _) => "unstable",
                (None, Some(_)) => "undecided",
                (None, None) => "—",
            };
            let exponent = match (pt.floquet_max_real, pt.floquet_bar) {
                (Some(x), Some(bar)) => format!("{x:.2} (bar {bar:.2})"),
                _ => "—".into(),
            };
            let f: Vec<String> = pt.frequencies_hz.iter().map(|f| format!("{f:.1}")).collect();
            let growing = pt.floquet_growing_hz.map_or("—".into(), |hz| format!("{hz:.1}"));
            vec![s(pt.mu), s(pt.p), f.join(", "), s(verdict), exponent, growing]
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    page.paragraph(
        "Each point's stability: a cycle's by its monodromy along the cycle (or Hill's method), a torus's by its \
         Lyapunov exponents along the torus (docs/method.md). The largest non-trivial exponent is given with the \
         verdict's bar in 1/s (for a torus, its own accuracy); a torus whose exponent lies within it is \
         undecided; for a torus, the strongest line of its most growing perturbation in the contact gaps. An \
         unstable steady state is not one the brake keeps: a perturbation of it grows by e in 1/exponent seconds.",
    );
    page.table(
        vec![
            s("μ"),
            s("p"),
            s("fundamentals [Hz]"),
            s("verdict"),
            s("largest exponent [1/s]"),
            s("its strongest line [Hz]"),
        ],
        rows,
        None,
    );
}

/// Fig. 18 from the CEA: α₁/α₂ of the first two modes to turn unstable.
fn propensity_section(page: &mut Page, c: &ReportInput) -> Result<(), ResultFileError> {
    let onsets = c.stability.onsets();
    if onsets.len() < 2 {
        return Ok(());
    }
    let (m1, m2) = (onsets[0].2, onsets[1].2);
    // α₁ of the lower-frequency mode over α₂ of the other, as the paper's.
    let (lo, hi) = if onsets[0].1 <= onsets[1].1 {
        (m1, m2)
    } else {
        (m2, m1)
    };
    let modes = &c.stability.result.modes;
    let (Some(a), Some(b)) = (modes.get(lo), modes.get(hi)) else {
        return Ok(());
    };
    let ratio: Vec<f64> = a
        .propensity
        .iter()
        .zip(&b.propensity)
        .map(|(x, y)| if *x > 0.0 && *y > 0.0 { x / y } else { f64::NAN })
        .collect();
    let first = |f: &[f64]| f.iter().copied().find(|f| f.is_finite()).unwrap_or(0.0);
    let mu = &c.stability.result.mu;
    let fig = propensity_ratio_figure(
        mu,
        &ratio,
        (first(&a.frequency_hz), first(&b.frequency_hz)),
        c.choice.drop_to_one().map(|t| 0.5 * (t.0 + t.1)),
        paper::TRANSITION_MU,
    );
    save(&fig, &c.out.join("figures/propensity_ratio"))?;
    page.figure(
        "figures/propensity_ratio",
        "Propensity ratio α₁/α₂ (eq. 41) of the two modes that turn unstable first, where both are unstable (Fig. 18)",
    );
    let header = vec![s("mu"), s("alpha1_percent"), s("alpha2_percent"), s("ratio")];
    let rows: Vec<Vec<String>> = (0..mu.len())
        .map(|i| {
            vec![
                s(mu[i]),
                s(a.propensity.get(i).copied().unwrap_or(f64::NAN)),
                s(b.propensity.get(i).copied().unwrap_or(f64::NAN)),
                s(ratio[i]),
            ]
        })
        .collect();
    write_text_csv(&c.out.join("tables/propensity_ratio.csv"), &header, &rows)
}

/// The convergence history of a solution as the figure needs it.
fn history_of(f: &SolveFile) -> Vec<HistoryPoint> {
    f.history
        .iter()
        .map(|x| HistoryPoint {
            j1: x.j1,
            j2: x.j2,
            real_parts: x.real_parts.clone(),
            frequencies_hz: x.frequencies_hz.clone(),
        })
        .collect()
}

/// The PNG files in `dir`, sorted.
fn pngs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "png"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Case k: its solution, convergence, limit cycles, multipliers, the
/// integration's spectra and the overlays.
fn case_section(page: &mut Page, c: &ReportInput, g: &Gathered, k: usize) -> Result<(), ResultFileError> {
    let (out, ag) = (c.out, &g.agree[k]);
    page.heading(2, format!("Case {}: μ = {}", k + 1, c.choice.mu[k]));
    let d = case_dir(out, k);
    match &g.solves[k] {
        Some(v) if ag.converged => {
            page.paragraph(format!(
                "GCHBM: p = {}, f = {} Hz, {} iterations, {:.1} s; {}. Time integration: f = {} Hz, {:.1} s{}.",
                ag.p,
                hz_list(&ag.gchbm_hz),
                ag.iterations_text(),
                ag.gchbm_wall_s,
                v.selection,
                hz_list(&ag.time_hz),
                ag.time_wall_s,
                if ag.time_stationary { "" } else { ", not stationary at its end" }
            ));
        }
        Some(v) => {
            page.note(format!("GCHBM did not converge: {}", v.diagnosis));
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
    if let Some(v) = &g.solves[k] {
        let hist = history_of(v);
        if !hist.is_empty() {
            let stem = out.join("figures").join(format!("convergence_case{}", k + 1));
            save(&convergence_figure(&format!("Case {}", k + 1), &hist), &stem)?;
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
        for png in pngs(&d.join(sub)) {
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
    Ok(())
}

/// The harmonic-number study at case 1 (Figs. 9–12).
fn nh_section(page: &mut Page, c: &ReportInput, g: &Gathered) -> Result<(), ResultFileError> {
    let out = c.out;
    page.heading(2, "Harmonic-number study at case 1 (Figs. 9–12)");
    let header: Vec<String> = [
        "Nh",
        "converged",
        "GCHBM f [Hz]",
        "f error",
        "peak error (contacts)",
        "iterations",
        "GCHBM s",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = g
        .nh_rows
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
    write_text_csv(&out.join("tables/nh_study.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/nh_study.csv"));
    let ok: Vec<&Agreement> = g.nh_rows.iter().filter(|a| a.converged).collect();
    if !ok.is_empty() {
        let col = |f: &dyn Fn(&Agreement) -> f64| ok.iter().map(|a| f(a)).collect::<Vec<f64>>();
        let fig = nh_study_figure(
            &col(&|a| a.nh as f64),
            &col(&|a| a.frequency_error),
            &col(&|a| a.peak_error),
            &col(&|a| a.gchbm_wall_s),
        );
        save(&fig, &out.join("figures/nh_study"))?;
        page.figure(
            "figures/nh_study",
            "Errors against the time integration and GCHBM wall time versus Nh",
        );
    }
    for &nh in c.nh_list.iter().filter(|&&n| n != c.nh) {
        let d = nh_dir(out, nh);
        if let Ok(v) = SolveFile::read(&d.join("gchbm/solve.json")) {
            let hist = history_of(&v);
            if !hist.is_empty() {
                let stem = out.join("figures").join(format!("convergence_nh{nh}"));
                save(&convergence_figure(&format!("Nh = {nh}"), &hist), &stem)?;
                page.figure(
                    &rel(&stem, out),
                    format!("Convergence history at Nh = {nh} (Fig. 11)"),
                );
            }
        }
        if let Some(png) = pngs(&d.join("compare")).first() {
            page.figure(
                &rel(&png.with_extension(""), out),
                format!("Nh = {nh}: GCHBM (dashed) against the time integration (Figs. 9, 10, 12)"),
            );
        }
    }
    Ok(())
}

/// The steps and their wall times.
fn timing_section(page: &mut Page, c: &ReportInput) -> Result<(), ResultFileError> {
    page.heading(2, "Timing");
    let header = vec![s("step"), s("thread"), s("status"), s("wall s"), s("what")];
    let rows: Vec<Vec<String>> = c
        .records
        .iter()
        .map(|r| {
            vec![
                r.name.clone(),
                r.thread.clone(),
                format!(
                    "{}{}",
                    if r.status == StepStatus::Done {
                        "done"
                    } else {
                        "failed"
                    },
                    if r.resumed { " (earlier run)" } else { "" }
                ),
                format!("{:.1}", r.wall_time_s),
                r.request.describe(),
            ]
        })
        .collect();
    write_text_csv(&c.out.join("tables/timing.csv"), &header, &rows)?;
    page.table(header, rows, Some("tables/timing.csv"));
    let sum = |t: &str| {
        c.records
            .iter()
            .filter(|r| r.thread == t)
            .map(|r| r.wall_time_s)
            .sum::<f64>()
    };
    page.paragraph(format!(
        "Wall time of this run: {:.0} s; steps on the main thread {:.0} s, on the time-integration threads {:.0} s \
         (steps taken from an earlier run count with their original time).",
        c.wall_s,
        sum("main"),
        sum("time")
    ));
    Ok(())
}

/// The study in a few lines: each case's agreement, each integration from a
/// solution, the wall time.
pub fn summary_text(f: &StudyFile) -> String {
    let mut text = String::from("study cases (GCHBM vs time integration):\n");
    for (k, ag) in f.agreement.iter().enumerate() {
        text.push_str(&format!(
            "  case {} μ = {:<6} GCHBM {} Hz (p = {})  time {} Hz  f error {}  peak error {}  {}\n",
            k + 1,
            f.cases.mu[k],
            hz_list(&ag.gchbm_hz),
            ag.p,
            hz_list(&ag.time_hz),
            pct(ag.frequency_error),
            pct(ag.peak_error),
            if ag.pass { "pass" } else { "FAIL" }
        ));
    }
    for fr in &f.from_gchbm {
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
    text.push_str(&format!("wall time {:.0} s", f.wall_time_s));
    text
}
