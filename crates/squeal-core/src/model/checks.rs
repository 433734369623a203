//! Checks of a model's matrices and elements, shown by `squeal model info` and
//! enforced by the reader (a `Fail` rejects the model).

use std::collections::HashMap;

use faer::Side;

use super::{Matrix, Model};

/// How serious a finding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Pass,
    Warn,
    Fail,
}

/// One check and its outcome.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Check {
    pub name: &'static str,
    /// The model field concerned (TOML key path).
    pub field: &'static str,
    pub severity: Severity,
    pub detail: String,
    #[serde(skip)]
    pub hint: Option<&'static str>,
}

/// Relative asymmetry max|A − Aᵀ| / max|A| (0 for a zero matrix), over the
/// stored entries.
pub fn asymmetry(a: &Matrix) -> f64 {
    let (mut d, mut m) = (0.0f64, 0.0f64);
    for (i, j, v) in a.entries() {
        d = d.max((v - a[(j, i)]).abs());
        m = m.max(v.abs());
    }
    if m == 0.0 {
        0.0
    } else {
        d / m
    }
}

/// (A + Aᵀ)/2.
fn symmetric_part(a: &Matrix) -> Matrix {
    let t = a
        .entries()
        .flat_map(|(i, j, v)| [(i, j, 0.5 * v), (j, i, 0.5 * v)]);
    Matrix::from_entries(a.nrows(), t.collect::<Vec<_>>()).expect("same size")
}

/// Symmetry tolerance: assembled FE matrices are symmetric to rounding.
const SYM_TOL: f64 = 1e-10;
/// Largest size for which the (dense, O(n³)) definiteness check of K is run.
const MAX_EIG_CHECK: usize = 3000;

fn sym_check(name: &'static str, field: &'static str, a: &Matrix, fail: bool) -> Check {
    let s = asymmetry(a);
    let ok = s <= SYM_TOL;
    Check {
        name,
        field,
        severity: if ok {
            Severity::Pass
        } else if fail {
            Severity::Fail
        } else {
            Severity::Warn
        },
        detail: format!("max|A − Aᵀ| / max|A| = {s:.2e} (tolerance {SYM_TOL:.0e})"),
        hint: (!ok).then_some(
            "export the matrix from an assembled symmetric operator, or symmetrize it: (A + Aᵀ)/2",
        ),
    }
}

/// Runs every check.
pub fn run(model: &Model) -> Vec<Check> {
    let mut out = Vec::new();
    let n = model.dofs();
    out.push(sym_check("mass symmetric", "model.mass", &model.mass, true));
    // A sparse Cholesky factor: its fill is the mesh's, not n².
    let pd = symmetric_part(&model.mass)
        .sparse()
        .sp_cholesky(Side::Lower)
        .is_ok();
    out.push(Check {
        name: "mass positive definite",
        field: "model.mass",
        severity: if pd { Severity::Pass } else { Severity::Fail },
        detail: if pd {
            "Cholesky factorization succeeded".into()
        } else {
            "Cholesky factorization failed: M is singular or indefinite".into()
        },
        hint: (!pd).then_some(
            "every dof needs positive mass; a massless dof must be condensed out statically before export",
        ),
    });
    out.push(sym_check(
        "stiffness symmetric",
        "model.stiffness",
        &model.stiffness,
        false,
    ));
    if let super::Damping::Matrix(d) = &model.damping {
        out.push(sym_check("damping symmetric", "model.damping", d, false));
    }
    if n <= MAX_EIG_CHECK {
        let ksym = symmetric_part(&model.stiffness).to_dense();
        if let Some(ev) = crate::dense_eigen::symmetric_eigenvalues(ksym.as_ref()) {
            let max = ev.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
            let min = ev.first().copied().unwrap_or(0.0);
            let tol = 1e-10 * max;
            let zero = ev.iter().filter(|&&l| l.abs() <= tol).count();
            let (severity, detail) = if min < -tol {
                (
                    Severity::Warn,
                    format!("K is indefinite: smallest eigenvalue {min:.3e} (largest |λ| {max:.3e})"),
                )
            } else if zero > 0 {
                (Severity::Pass, format!("K is positive semi-definite with {zero} zero eigenvalue(s): rigid-body motion the contacts must hold"))
            } else {
                (
                    Severity::Pass,
                    format!("K is positive definite (eigenvalues {min:.3e} … {max:.3e})"),
                )
            };
            out.push(Check {
                name: "stiffness definiteness",
                field: "model.stiffness",
                severity,
                detail,
                hint: (severity == Severity::Warn).then_some("a negative stiffness makes the static problem unstable without friction; check the sign of the export"),
            });
        }
    }
    let mut users: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, c) in model.contacts.iter().enumerate() {
        for d in c.dofs() {
            users.entry(d).or_default().push(i);
        }
    }
    let mut shared: Vec<_> = users.into_iter().filter(|(_, v)| v.len() > 1).collect();
    shared.sort();
    out.push(Check {
        name: "contact dofs unique",
        field: "contact",
        severity: if shared.is_empty() {
            Severity::Pass
        } else {
            Severity::Warn
        },
        detail: if shared.is_empty() {
            format!("{} contact elements on distinct dofs", model.contacts.len())
        } else {
            let list: Vec<String> = shared
                .iter()
                .take(5)
                .map(|(d, v)| format!("dof {d} in contacts {v:?}"))
                .collect();
            format!("dofs shared by several contact elements: {}", list.join(", "))
        },
        hint: (!shared.is_empty()).then_some("each contact element normally has its own pad and disc node"),
    });
    out.push(Check {
        name: "has contacts",
        field: "contact",
        severity: if model.contacts.is_empty() {
            Severity::Warn
        } else {
            Severity::Pass
        },
        detail: format!("{} contact element(s)", model.contacts.len()),
        hint: model
            .contacts
            .is_empty()
            .then_some("without [[contact]] tables the model is linear and has no friction coupling"),
    });
    out
}
