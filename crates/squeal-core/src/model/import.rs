//! The matrices of a model from the files an FE program writes: each file read
//! by its format's reader (`squeal_import`), the rows of every matrix put in one
//! order by their (node, direction) labels, the dofs held by boundary
//! conditions removed, and the files checked against each other.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use squeal_import::{DofLabel, Format, ImportedMatrix, Triplets};

use super::{Matrix, ModelError};

/// Where one matrix of a model comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixSource {
    /// The model-file field that names it (`model.mass`, …), for messages.
    pub field: &'static str,
    pub file: PathBuf,
    pub format: Format,
    /// A label file for a format without labels.
    pub labels: Option<PathBuf>,
}

/// What the import found in one file, for the summary of `model import`.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceSummary {
    pub field: &'static str,
    pub file: PathBuf,
    pub format: &'static str,
    /// Rows in the file, before constrained dofs are removed.
    pub rows: usize,
    /// Stored entries in full storage.
    pub entries: usize,
    /// The file stored one triangle.
    pub symmetric: bool,
    pub labelled: bool,
}

/// The matrices of a model in one dof order.
#[derive(Clone, Debug)]
pub struct Imported {
    pub mass: Matrix,
    pub stiffness: Matrix,
    pub damping: Option<Matrix>,
    /// The label of every row, when the files give them.
    pub labels: Option<Vec<DofLabel>>,
    /// The dofs removed because a matrix marks them as held by a boundary
    /// condition (a diagonal ≥ 1e30), as labels, or as file rows.
    pub constrained: Vec<Constrained>,
    /// For label-less files with constrained rows removed: the model row of
    /// every file row (`None`: removed), so that rows named in the model file
    /// keep meaning the file's rows.
    pub file_rows: Option<Vec<Option<usize>>>,
    pub sources: Vec<SourceSummary>,
}

/// One dof removed as constrained, and the matrix that marks it.
#[derive(Clone, Debug, PartialEq)]
pub struct Constrained {
    /// Its label, or `None` in label-less files (then `row` is the file row).
    pub label: Option<DofLabel>,
    pub row: usize,
    pub field: &'static str,
}

/// One file read, with its labels resolved.
struct Read {
    source: MatrixSource,
    matrix: ImportedMatrix,
}

/// Reads the mass, stiffness and (optionally) damping files and puts them in one
/// dof order. `model_labels` is a label file for every matrix without labels.
pub fn import(
    sources: &[MatrixSource],
    model_labels: Option<&Path>,
    declared: Option<usize>,
    model_file: &Path,
) -> Result<Imported, ModelError> {
    let shared = match model_labels {
        Some(p) => Some((read_labels(p, model_file, "model.labels")?, p.to_path_buf())),
        None => None,
    };
    let mut read = Vec::with_capacity(sources.len());
    for s in sources {
        read.push(read_one(s, shared.as_ref(), model_file)?);
    }
    let constrained_anywhere = read
        .iter()
        .any(|r| !squeal_import::constrained_rows(&r.matrix).is_empty());
    let labelled_anywhere = read.iter().any(|r| r.matrix.labels.is_some());
    if let (Some(n), false, false) = (declared, constrained_anywhere, labelled_anywhere) {
        check_declared(&read, n)?;
    }
    let labelled = read.iter().filter(|r| r.matrix.labels.is_some()).count();
    if labelled != 0 && labelled != read.len() {
        let (with, without) = split_names(&read);
        return Err(ModelError::new(
            model_file,
            Some(without.0),
            format!(
                "{} ({}) has no labels but {} ({}) has: the rows cannot be matched",
                without.0,
                without.1.display(),
                with.0,
                with.1.display()
            ),
        )
        .with_hint("give the label-less matrix a label file (`labels = \"…\"`), or use one format for all"));
    }
    let sources_summary = read.iter().map(summary).collect();
    let mut imported = if labelled == 0 {
        by_rows(&read)?
    } else {
        by_labels(&read)?
    };
    imported.sources = sources_summary;
    Ok(imported)
}

/// Label-less matrices without constrained rows have exactly the declared `dofs` rows.
fn check_declared(read: &[Read], n: usize) -> Result<(), ModelError> {
    for r in read {
        let m = &r.matrix;
        if m.size != n {
            return Err(ModelError::new(
                &r.source.file,
                None,
                format!("matrix is {}×{} but [model] dofs = {n}", m.size, m.size),
            )
            .with_hint(format!(
                "{} must be a {n}×{n} matrix, or [model] dofs must match it (or be omitted)",
                r.source.field
            )));
        }
    }
    Ok(())
}

fn split_names(read: &[Read]) -> ((&'static str, &Path), (&'static str, &Path)) {
    fn name(r: &Read) -> (&'static str, &Path) {
        (r.source.field, r.source.file.as_path())
    }
    let with = read.iter().find(|r| r.matrix.labels.is_some()).map(name);
    let without = read.iter().find(|r| r.matrix.labels.is_none()).map(name);
    (
        with.unwrap_or(("", Path::new(""))),
        without.unwrap_or(("", Path::new(""))),
    )
}

fn summary(r: &Read) -> SourceSummary {
    SourceSummary {
        field: r.source.field,
        file: r.source.file.clone(),
        format: r.source.format.name(),
        rows: r.matrix.size,
        entries: r.matrix.entries.len(),
        symmetric: r.matrix.symmetric,
        labelled: r.matrix.labels.is_some(),
    }
}

fn file_error(e: squeal_import::FileError, field: &str) -> ModelError {
    let where_ = match (&e.error.line, &e.error.field) {
        (Some(l), Some(f)) => Some(format!("line {l}, {f}")),
        (Some(l), None) => Some(format!("line {l}")),
        (None, Some(f)) => Some(f.clone()),
        (None, None) => None,
    };
    ModelError::new(e.file, where_.as_deref(), e.error.message).with_hint(format!(
        "{field} must name a readable matrix file of the format given"
    ))
}

fn read_labels(path: &Path, model_file: &Path, field: &str) -> Result<Vec<DofLabel>, ModelError> {
    let bytes = std::fs::read(path).map_err(|e| {
        ModelError::new(
            model_file,
            Some(field),
            format!("cannot read label file {}: {e}", path.display()),
        )
        .with_hint("label paths are relative to the model file's folder")
    })?;
    squeal_import::text(&bytes)
        .and_then(|t| squeal_import::labels::parse(&t))
        .map_err(|error| {
            file_error(
                squeal_import::FileError {
                    file: path.to_path_buf(),
                    error,
                },
                field,
            )
        })
}

fn read_one(
    s: &MatrixSource,
    shared: Option<&(Vec<DofLabel>, PathBuf)>,
    model_file: &Path,
) -> Result<Read, ModelError> {
    let bytes = std::fs::read(&s.file).map_err(|e| {
        ModelError::new(
            model_file,
            Some(s.field),
            format!("cannot read matrix file {}: {e}", s.file.display()),
        )
        .with_hint("matrix paths are relative to the model file's folder")
    })?;
    let mut matrix = squeal_import::parse(&bytes, &s.format).map_err(|error| {
        file_error(
            squeal_import::FileError {
                file: s.file.clone(),
                error,
            },
            s.field,
        )
    })?;
    if matrix.labels.as_ref().is_some_and(|l| l.len() != matrix.size) {
        return Err(ModelError::new(
            &s.file,
            None,
            "the file labels a different number of rows than it has",
        )
        .with_hint("check the file: every row needs one (node, dof) label"));
    }
    let own = match &s.labels {
        Some(p) => Some((read_labels(p, model_file, s.field)?, p.clone())),
        None => None,
    };
    if let Some((given, label_file)) = own.or_else(|| shared.cloned()) {
        if matrix.labels.is_some() {
            return Err(ModelError::new(
                model_file,
                Some(s.field),
                format!(
                    "{} has labels of its own ({} format) and a label file as well",
                    s.file.display(),
                    s.format.name()
                ),
            )
            .with_hint("remove the label file: the matrix file's own labels are used"));
        }
        if given.len() != matrix.size {
            return Err(ModelError::new(
                model_file,
                Some(s.field),
                format!(
                    "the label file has {} rows but {} has {}",
                    given.len(),
                    s.file.display(),
                    matrix.size
                ),
            )
            .with_hint("give one label per matrix row"));
        }
        check_unique(&given, &label_file)?;
        matrix.labels = Some(given);
    }
    Ok(Read {
        source: s.clone(),
        matrix,
    })
}

fn check_unique(labels: &[DofLabel], file: &Path) -> Result<(), ModelError> {
    let mut seen = HashMap::new();
    for (row, l) in labels.iter().enumerate() {
        if let Some(first) = seen.insert(*l, row) {
            return Err(
                ModelError::new(file, None, format!("{l} labels rows {first} and {row}"))
                    .with_hint("every row needs its own (node, dof) label"),
            );
        }
    }
    Ok(())
}

/// Label-less files: the same size everywhere, constrained rows removed.
fn by_rows(read: &[Read]) -> Result<Imported, ModelError> {
    let n = read[0].matrix.size;
    if n > squeal_import::MAX_SIZE {
        return Err(ModelError::new(
            &read[0].source.file,
            None,
            format!("{n} rows: at most {} are read", squeal_import::MAX_SIZE),
        ));
    }
    if let Some(r) = read.iter().find(|r| r.matrix.size != n) {
        return Err(ModelError::new(
            &r.source.file,
            None,
            format!(
                "{} is {}×{} but {} ({}) is {n}×{n}",
                r.source.field,
                r.matrix.size,
                r.matrix.size,
                read[0].source.field,
                read[0].source.file.display()
            ),
        )
        .with_hint("the mass, stiffness and damping matrices of a model have the same size"));
    }
    let mut constrained = Vec::new();
    let mut held = vec![false; n];
    for r in read {
        for row in squeal_import::constrained_rows(&r.matrix) {
            if !held[row] {
                held[row] = true;
                constrained.push(Constrained {
                    label: None,
                    row,
                    field: r.source.field,
                });
            }
        }
    }
    let mut next = 0;
    let keep: Vec<Option<usize>> = held
        .iter()
        .map(|&h| {
            (!h).then(|| {
                next += 1;
                next - 1
            })
        })
        .collect();
    let keeps = vec![keep.clone(); read.len()];
    let mut out = finish_each(read, &keeps, next)?;
    if !constrained.is_empty() {
        out.file_rows = Some(keep);
    }
    out.constrained = constrained;
    Ok(out)
}

/// Labelled files: rows matched by label; mass and stiffness have the same
/// labels, damping a subset of them.
fn by_labels(read: &[Read]) -> Result<Imported, ModelError> {
    let labels_of = |r: &Read| r.matrix.labels.clone().unwrap_or_default();
    let mut constrained = Vec::new();
    let mut held = BTreeSet::new();
    for r in read {
        let labels = labels_of(r);
        for row in squeal_import::constrained_rows(&r.matrix) {
            if held.insert(labels[row]) {
                constrained.push(Constrained {
                    label: Some(labels[row]),
                    row,
                    field: r.source.field,
                });
            }
        }
    }
    let set =
        |r: &Read| -> BTreeSet<DofLabel> { labels_of(r).into_iter().filter(|l| !held.contains(l)).collect() };
    let (mass, stiffness) = (&read[0], &read[1]);
    let (ms, ks) = (set(mass), set(stiffness));
    if let Some(l) = ms.symmetric_difference(&ks).next() {
        let (has, lacks) = if ms.contains(l) {
            (mass, stiffness)
        } else {
            (stiffness, mass)
        };
        return Err(disagree(l, has, lacks));
    }
    for d in &read[2..] {
        if let Some(l) = set(d).difference(&ks).next() {
            return Err(disagree(l, d, stiffness));
        }
    }
    // Files that label their rows alike (a model squeal wrote: one label
    // file for every matrix) keep their order, so that a model read back is
    // the model written; files that differ are put in label order.
    let first = labels_of(stiffness);
    let order: Vec<DofLabel> = if read.iter().all(|r| labels_of(r) == first) {
        first.into_iter().filter(|l| !held.contains(l)).collect()
    } else {
        let mut sorted: Vec<DofLabel> = ks.into_iter().collect();
        sorted.sort_by_key(DofLabel::model_order);
        sorted
    };
    let index: HashMap<DofLabel, usize> = order.iter().enumerate().map(|(i, l)| (*l, i)).collect();
    let keeps: Vec<Vec<Option<usize>>> = read
        .iter()
        .map(|r| labels_of(r).iter().map(|l| index.get(l).copied()).collect())
        .collect();
    let n = order.len();
    let mut out = finish_each(read, &keeps, n)?;
    out.labels = Some(order);
    out.constrained = constrained;
    Ok(out)
}

fn disagree(label: &DofLabel, has: &Read, lacks: &Read) -> ModelError {
    ModelError::new(
        &lacks.source.file,
        None,
        format!(
            "the files disagree on their labels: {label} is a row of {} ({}) but not of {}",
            has.source.field,
            has.source.file.display(),
            lacks.source.field
        ),
    )
    .with_hint("export every matrix of the model from the same analysis, with the same nodes and boundary conditions")
}

/// Every matrix renumbered by its own map into the model's `n` dofs.
fn finish_each(read: &[Read], keeps: &[Vec<Option<usize>>], n: usize) -> Result<Imported, ModelError> {
    if n == 0 {
        return Err(ModelError::new(
            &read[0].source.file,
            None,
            "no dof is left once the constrained ones are removed",
        )
        .with_hint("export the matrices of a model with free dofs"));
    }
    let mut matrices = Vec::with_capacity(read.len());
    for (r, keep) in read.iter().zip(keeps) {
        let t: Triplets = r.matrix.entries.remap(keep);
        let m = Matrix::from_entries(n, t.iter())
            .ok_or_else(|| ModelError::new(&r.source.file, None, "an entry lies outside the model's dofs"))?;
        matrices.push(m);
    }
    // `sources()` always gives mass and stiffness first.
    let mut it = matrices.into_iter();
    let mut next = || it.next().unwrap_or_else(|| Matrix::zeros(n));
    let (mass, stiffness) = (next(), next());
    let damping = (read.len() > 2).then(next);
    Ok(Imported {
        mass,
        stiffness,
        damping,
        labels: None,
        constrained: Vec::new(),
        file_rows: None,
        sources: Vec::new(),
    })
}
