//! Reader and writer for real dense matrices in the NIST Matrix Market (`.mtx`) text format.
//!
//! The parser is hand-made on purpose (rather than taken from a crate): every rejection of a
//! malformed file must name the 1-based line at fault and say what was expected there, so that a
//! user who exported mass, stiffness or damping matrices from a finite element program can fix
//! the file without guessing. It never panics, whatever the input.
//!
//! # Accepted files
//!
//! ```text
//! %%MatrixMarket matrix <coordinate|array> <real|integer|double> <general|symmetric|skew-symmetric>
//! % comment lines (and blank lines) may appear anywhere after the banner
//! rows cols nnz          <- coordinate; for array: `rows cols`
//! i j value              <- coordinate: 1-based indices, one entry per line
//! value                  <- array: one value per line, column-major
//! ```
//!
//! * The banner must be the first line; its words are case-insensitive. `pattern`, `complex` and
//!   `hermitian` matrices are rejected with a message listing the supported qualifiers.
//! * `symmetric` / `skew-symmetric` matrices must be square. In the coordinate layout an entry
//!   may be given in either triangle, but giving both `(i, j)` and `(j, i)` is a duplicate; a
//!   skew-symmetric file must not give diagonal entries. In the array layout a symmetric file
//!   stores the lower triangle column by column including the diagonal, a skew-symmetric file the
//!   strictly lower triangle.
//! * Values are decimal floating-point numbers; Fortran exponents (`1.5D+03`) are accepted.
//!   NaN and infinities (including overflowing literals such as `1e400`) are rejected. In an
//!   `integer` file the values must be written as integers.
//! * Rows and columns must lie in `1..=MAX_DIM`; this bound is checked before anything is
//!   allocated, and the dense matrix is allocated only once every data line has been validated.
//!
//! # Written files
//!
//! [`write_matrix_market`] writes the banner, a `% written by squeal` comment, the size line and
//! the values formatted with `{:e}`: Rust's shortest representation that parses back to the very
//! same `f64`, so `parse_matrix_market(write_matrix_market(m)) == m` bit for bit for every finite
//! `m` (negative zeros included).

use std::collections::HashMap;
use std::io::{self, Write};

use faer::{Mat, MatRef};

/// Storage layout of a written file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `i j value` triplets; only the non-zero entries are stored.
    Coordinate,
    /// Every value, column-major, one per line.
    Array,
}

/// A parse error; `line` is 1-based when known. Display: "line N: message" or just message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", .line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct MatrixMarketError {
    /// The 1-based line at fault, when the problem is tied to one line.
    pub line: Option<usize>,
    /// What is wrong, and what was expected instead.
    pub message: String,
}

impl MatrixMarketError {
    /// An error tied to line `line` (1-based).
    fn at(line: usize, message: impl Into<String>) -> Self {
        MatrixMarketError {
            line: Some(line),
            message: message.into(),
        }
    }

    /// An error tied to no particular line (e.g. the file ends too early).
    fn whole_file(message: impl Into<String>) -> Self {
        MatrixMarketError {
            line: None,
            message: message.into(),
        }
    }
}

/// Largest accepted dimension (rows or cols) for a dense matrix: 20_000.
pub const MAX_DIM: usize = 20_000;

/// The banner, as shown in error messages.
const BANNER_SYNTAX: &str = "`%%MatrixMarket matrix <coordinate|array> <real|integer|double> \
                             <general|symmetric|skew-symmetric>`";

/// What the `field` qualifier of the banner allows as values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    /// `real` or `double`: any finite decimal number.
    Real,
    /// `integer`: finite numbers written as integers.
    Integer,
}

/// The `symmetry` qualifier of the banner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Symmetry {
    General,
    Symmetric,
    SkewSymmetric,
}

impl Symmetry {
    /// The qualifier as written in a banner.
    fn name(self) -> &'static str {
        match self {
            Symmetry::General => "general",
            Symmetry::Symmetric => "symmetric",
            Symmetry::SkewSymmetric => "skew-symmetric",
        }
    }

    /// How many values a square `n`×`n` matrix of this symmetry stores (the whole matrix for
    /// `general`, the lower triangle otherwise). Used both as the exact count of an array file
    /// and as the upper bound of a coordinate file's entry count. Cannot overflow: the
    /// dimensions are at most `MAX_DIM`.
    fn stored_values(self, rows: usize, cols: usize) -> usize {
        match self {
            Symmetry::General => rows * cols,
            Symmetry::Symmetric => rows * (rows + 1) / 2,
            Symmetry::SkewSymmetric => rows * (rows - 1) / 2,
        }
    }

    /// The part of the matrix a file of this symmetry stores, for messages.
    fn stored_part(self) -> &'static str {
        match self {
            Symmetry::General => "entries",
            Symmetry::Symmetric => "entries in its lower triangle (diagonal included)",
            Symmetry::SkewSymmetric => "entries in its strictly lower triangle",
        }
    }
}

/// The decoded banner line.
#[derive(Clone, Copy, Debug)]
struct Header {
    layout: Layout,
    field: Field,
    symmetry: Symmetry,
}

/// Shows a token from the input in a message, cut to a readable length so that a megabyte of
/// garbage on one line does not end up in the error message.
fn show(token: &str) -> String {
    const MAX_CHARS: usize = 40;
    if token.chars().count() <= MAX_CHARS {
        token.to_string()
    } else {
        let cut: String = token.chars().take(MAX_CHARS).collect();
        format!("{cut}...")
    }
}

/// True for lines the reader skips: blank lines and `%` comment lines.
fn is_skipped(line: &str) -> bool {
    let trimmed = line.trim_start();
    trimmed.is_empty() || trimmed.starts_with('%')
}

/// Splits a data line into exactly `N` whitespace-separated tokens; `shape` describes them for
/// the messages (e.g. "`row column value`").
fn split_tokens<'a, const N: usize>(
    line: &'a str,
    line_no: usize,
    shape: &str,
) -> Result<[&'a str; N], MatrixMarketError> {
    let mut tokens = line.split_whitespace();
    let mut out = [""; N];
    for (found, slot) in out.iter_mut().enumerate() {
        *slot = tokens.next().ok_or_else(|| {
            MatrixMarketError::at(
                line_no,
                format!("expected {shape}, but found only {found} token(s)"),
            )
        })?;
    }
    if let Some(extra) = tokens.next() {
        return Err(MatrixMarketError::at(
            line_no,
            format!("unexpected extra token `{}`: expected {shape}", show(extra)),
        ));
    }
    Ok(out)
}

/// How a token reads as an integer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum IntToken {
    /// A non-negative integer that fits in `usize`.
    Value(usize),
    /// A non-negative integer too large for `usize`.
    TooLarge,
    /// A negative integer.
    Negative,
    /// Not an integer at all.
    NotInteger,
}

/// Reads a token as an optionally signed decimal integer.
fn classify_int(token: &str) -> IntToken {
    let (negative, digits) = match token.as_bytes().first() {
        // Slicing after one ASCII byte is always on a char boundary.
        Some(b'-') => (true, &token[1..]),
        Some(b'+') => (false, &token[1..]),
        _ => (false, token),
    };
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return IntToken::NotInteger;
    }
    if negative && digits.bytes().any(|b| b != b'0') {
        return IntToken::Negative;
    }
    match digits.parse::<usize>() {
        Ok(v) => IntToken::Value(v),
        Err(_) => IntToken::TooLarge,
    }
}

/// Parses the banner (first line of the file).
fn parse_banner(line: &str) -> Result<Header, MatrixMarketError> {
    let err = |message: String| MatrixMarketError::at(1, message);
    let mut words = line.split_whitespace();
    match words.next() {
        Some(w) if w.eq_ignore_ascii_case("%%MatrixMarket") => {}
        _ => {
            return Err(err(format!(
                "expected the banner {BANNER_SYNTAX} as the first line, found `{}`",
                show(line.trim())
            )))
        }
    }
    let mut next = |what: &str| {
        words.next().map(str::to_ascii_lowercase).ok_or_else(|| {
            err(format!(
                "incomplete banner: the {what} is missing; expected {BANNER_SYNTAX}"
            ))
        })
    };
    let object = next("object (`matrix`)")?;
    let format = next("format (`coordinate` or `array`)")?;
    let field = next("field (`real`, `integer` or `double`)")?;
    let symmetry = next("symmetry (`general`, `symmetric` or `skew-symmetric`)")?;

    if object != "matrix" {
        return Err(err(format!(
            "unsupported object `{}`: only `matrix` is supported",
            show(&object)
        )));
    }
    let layout = match format.as_str() {
        "coordinate" => Layout::Coordinate,
        "array" => Layout::Array,
        other => {
            return Err(err(format!(
                "unsupported format `{}`: the supported formats are `coordinate` and `array`",
                show(other)
            )))
        }
    };
    let field = match field.as_str() {
        "real" | "double" => Field::Real,
        "integer" => Field::Integer,
        other => {
            return Err(err(format!(
                "unsupported field `{}`: the supported fields are `real`, `integer` and `double` \
                 (pattern and complex matrices are not supported)",
                show(other)
            )))
        }
    };
    let symmetry = match symmetry.as_str() {
        "general" => Symmetry::General,
        "symmetric" => Symmetry::Symmetric,
        "skew-symmetric" => Symmetry::SkewSymmetric,
        other => {
            return Err(err(format!(
                "unsupported symmetry `{}`: the supported symmetries are `general`, `symmetric` \
                 and `skew-symmetric` (hermitian matrices are not supported)",
                show(other)
            )))
        }
    };
    if let Some(extra) = words.next() {
        return Err(err(format!(
            "unexpected extra banner word `{}`: expected {BANNER_SYNTAX}",
            show(extra)
        )));
    }
    Ok(Header {
        layout,
        field,
        symmetry,
    })
}

/// Parses a dimension (`what` is "rows" or "columns") of the size line: an integer in
/// `1..=limit.0`; `limit.1` says what the limit is for, in messages.
fn parse_dim(token: &str, line_no: usize, what: &str, limit: Limit) -> Result<usize, MatrixMarketError> {
    let (max, kind) = limit;
    let too_large = || {
        MatrixMarketError::at(
            line_no,
            format!(
                "the number of {what} `{}` exceeds the maximum {max} accepted for a {kind}",
                show(token)
            ),
        )
    };
    match classify_int(token) {
        IntToken::Value(0) => Err(MatrixMarketError::at(
            line_no,
            format!("the number of {what} is 0: a matrix needs at least one row and one column"),
        )),
        IntToken::Value(v) if v <= max => Ok(v),
        IntToken::Value(_) | IntToken::TooLarge => Err(too_large()),
        IntToken::Negative | IntToken::NotInteger => Err(MatrixMarketError::at(
            line_no,
            format!(
                "invalid number of {what} `{}`: expected a positive integer",
                show(token)
            ),
        )),
    }
}

/// Parses a 1-based index (`what` is "row" or "column") into a matrix dimension of size `dim`,
/// and returns it 0-based.
fn parse_index(token: &str, line_no: usize, what: &str, dim: usize) -> Result<usize, MatrixMarketError> {
    match classify_int(token) {
        IntToken::Value(v) if (1..=dim).contains(&v) => Ok(v - 1),
        IntToken::Value(_) | IntToken::TooLarge | IntToken::Negative => Err(MatrixMarketError::at(
            line_no,
            format!("{what} index `{}` is out of range 1..={dim}", show(token)),
        )),
        IntToken::NotInteger => Err(MatrixMarketError::at(
            line_no,
            format!(
                "invalid {what} index `{}`: expected an integer in 1..={dim}",
                show(token)
            ),
        )),
    }
}

/// Parses a matrix value; rejects NaN and infinities (including literals that overflow `f64`).
fn parse_value(token: &str, line_no: usize, field: Field) -> Result<f64, MatrixMarketError> {
    let parsed = match field {
        Field::Integer => {
            if classify_int(token) == IntToken::NotInteger {
                return Err(MatrixMarketError::at(
                    line_no,
                    format!(
                        "invalid value `{}`: the banner declares an `integer` matrix, so values \
                         must be written as integers",
                        show(token)
                    ),
                ));
            }
            // An optionally signed string of digits always parses (possibly to infinity).
            token.parse::<f64>().ok()
        }
        Field::Real => {
            if token.contains(['d', 'D']) {
                // Fortran writes exponents as `1.5D+03`.
                token.replace(['d', 'D'], "e").parse::<f64>().ok()
            } else {
                token.parse::<f64>().ok()
            }
        }
    };
    match parsed {
        Some(v) if v.is_finite() => Ok(v),
        Some(v) => {
            let literal = token.to_ascii_lowercase();
            let why = if v.is_infinite() && !literal.contains("inf") {
                " (it overflows the range of f64)"
            } else {
                ""
            };
            Err(MatrixMarketError::at(
                line_no,
                format!(
                    "value `{}` is not a finite number{why}: NaN and infinities are not allowed",
                    show(token)
                ),
            ))
        }
        None => Err(MatrixMarketError::at(
            line_no,
            format!("invalid value `{}`: expected a number", show(token)),
        )),
    }
}

/// Allocates a zero `rows`×`cols` matrix, turning an allocation failure into an error instead
/// of the panic `Mat::zeros` would raise.
fn zeros(rows: usize, cols: usize) -> Result<Mat<f64>, MatrixMarketError> {
    let mut m = Mat::<f64>::new();
    m.try_reserve(rows, cols).map_err(|_| {
        MatrixMarketError::whole_file(format!(
            "cannot allocate a dense {rows}×{cols} matrix: out of memory"
        ))
    })?;
    m.resize_with(rows, cols, |_, _| 0.0);
    Ok(m)
}

/// One stored entry of a coordinate file, keyed by its position in the stored triangle.
struct CoordEntry {
    /// The line that gave it.
    line: usize,
    /// The 0-based position as written in the file (before folding into the lower triangle).
    written: (usize, usize),
    /// The value at the key's position (the lower-triangle one for symmetric files).
    value: f64,
}

/// The largest dimension a parse accepts, and what for (in messages).
type Limit = (usize, &'static str);

/// A parsed file: its size and its entries in full storage (a symmetric or
/// skew-symmetric file's stored triangle mirrored), each position once.
struct Parsed {
    rows: usize,
    cols: usize,
    entries: Vec<(usize, usize, f64)>,
}

/// Parses the text of a .mtx file into a dense matrix (at most `MAX_DIM` rows and columns).
pub fn parse_matrix_market(text: &str) -> Result<Mat<f64>, MatrixMarketError> {
    let p = parse_entries(text, (MAX_DIM, "dense matrix"))?;
    let mut m = zeros(p.rows, p.cols)?;
    for (i, j, v) in p.entries {
        m[(i, j)] = v;
    }
    Ok(m)
}

/// Parses the text of a .mtx file into its entries.
fn parse_entries(text: &str, limit: Limit) -> Result<Parsed, MatrixMarketError> {
    // 1-based line numbers; `lines` also strips the `\r` of CRLF files.
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));

    let Some((_, banner)) = lines.next() else {
        return Err(MatrixMarketError::whole_file(format!(
            "the file is empty: expected the banner {BANNER_SYNTAX}"
        )));
    };
    // Tolerate a UTF-8 byte order mark written by some editors.
    let header = parse_banner(banner.strip_prefix('\u{feff}').unwrap_or(banner))?;

    // From here on, blank and comment lines are skipped wherever they are.
    let mut data = lines.filter(|(_, l)| !is_skipped(l));

    let Some((size_line_no, size_line)) = data.next() else {
        return Err(MatrixMarketError::whole_file(
            "the file ends before the size line: expected a line `rows columns entries` \
             (coordinate) or `rows columns` (array) after the banner",
        ));
    };
    let (rows, cols, declared) = match header.layout {
        Layout::Coordinate => {
            let [r, c, n] =
                split_tokens::<3>(size_line, size_line_no, "the size line `rows columns entries`")?;
            let rows = parse_dim(r, size_line_no, "rows", limit)?;
            let cols = parse_dim(c, size_line_no, "columns", limit)?;
            (rows, cols, Some(n))
        }
        Layout::Array => {
            let [r, c] = split_tokens::<2>(size_line, size_line_no, "the size line `rows columns`")?;
            let rows = parse_dim(r, size_line_no, "rows", limit)?;
            let cols = parse_dim(c, size_line_no, "columns", limit)?;
            (rows, cols, None)
        }
    };
    let symmetry = header.symmetry;
    if symmetry != Symmetry::General && rows != cols {
        return Err(MatrixMarketError::at(
            size_line_no,
            format!(
                "a {} matrix must be square, but the size line declares {rows}×{cols}",
                symmetry.name()
            ),
        ));
    }
    // How many values the file may (coordinate) or must (array) store.
    let capacity = symmetry.stored_values(rows, cols);
    let expected = match declared {
        None => capacity,
        Some(token) => match classify_int(token) {
            IntToken::Value(n) if n <= capacity => n,
            IntToken::Value(_) | IntToken::TooLarge => {
                return Err(MatrixMarketError::at(
                    size_line_no,
                    format!(
                        "the size line declares {} entries, but a {rows}×{cols} {} matrix has at \
                         most {capacity} {}",
                        show(token),
                        symmetry.name(),
                        symmetry.stored_part()
                    ),
                ))
            }
            IntToken::Negative | IntToken::NotInteger => {
                return Err(MatrixMarketError::at(
                    size_line_no,
                    format!(
                        "invalid number of entries `{}`: expected a non-negative integer",
                        show(token)
                    ),
                ))
            }
        },
    };
    // A stored value takes at least two bytes of text (the value and a line break), so this
    // bounds the pre-allocation by the size of the input rather than by a claim in it.
    let reserve = expected.min(text.len() / 2 + 1);
    let too_many = |line_no: usize| {
        MatrixMarketError::at(
            line_no,
            format!(
                "unexpected extra entry: the size line (line {size_line_no}) declares {expected} \
                 value(s) and all of them were already read"
            ),
        )
    };
    let too_few = |found: usize, last_line: usize| {
        MatrixMarketError::at(
            size_line_no,
            format!(
                "the size line declares {expected} value(s) for a {rows}×{cols} {} {} matrix, but \
                 the file ends (line {last_line}) after {found}",
                symmetry.name(),
                match header.layout {
                    Layout::Coordinate => "coordinate",
                    Layout::Array => "array",
                }
            ),
        )
    };

    match header.layout {
        Layout::Coordinate => {
            let mut entries: HashMap<(usize, usize), CoordEntry> = HashMap::with_capacity(reserve);
            let mut last_line = size_line_no;
            for (line_no, line) in data {
                last_line = line_no;
                if entries.len() == expected {
                    return Err(too_many(line_no));
                }
                let [ti, tj, tv] = split_tokens::<3>(line, line_no, "an entry `row column value`")?;
                let i = parse_index(ti, line_no, "row", rows)?;
                let j = parse_index(tj, line_no, "column", cols)?;
                let v = parse_value(tv, line_no, header.field)?;
                // Fold symmetric entries into the lower triangle: (key, value at key).
                let (key, value) = match symmetry {
                    Symmetry::General => ((i, j), v),
                    Symmetry::Symmetric if i >= j => ((i, j), v),
                    Symmetry::Symmetric => ((j, i), v),
                    Symmetry::SkewSymmetric if i == j => {
                        return Err(MatrixMarketError::at(
                            line_no,
                            format!(
                                "diagonal entry ({}, {}) in a skew-symmetric matrix: its \
                                 diagonal is zero by definition and must not be stored",
                                i + 1,
                                j + 1
                            ),
                        ))
                    }
                    Symmetry::SkewSymmetric if i > j => ((i, j), v),
                    Symmetry::SkewSymmetric => ((j, i), -v),
                };
                if let Some(prev) = entries.get(&key) {
                    let message = if prev.written == (i, j) {
                        format!(
                            "duplicate entry ({}, {}): it was already given on line {}",
                            i + 1,
                            j + 1,
                            prev.line
                        )
                    } else {
                        format!(
                            "entry ({}, {}) duplicates its mirror ({}, {}) given on line {}: a {} \
                             matrix stores each off-diagonal pair once",
                            i + 1,
                            j + 1,
                            prev.written.0 + 1,
                            prev.written.1 + 1,
                            prev.line,
                            symmetry.name()
                        )
                    };
                    return Err(MatrixMarketError::at(line_no, message));
                }
                entries.insert(
                    key,
                    CoordEntry {
                        line: line_no,
                        written: (i, j),
                        value,
                    },
                );
            }
            if entries.len() < expected {
                return Err(too_few(entries.len(), last_line));
            }
            let mut full = Vec::with_capacity(2 * entries.len());
            for (&(i, j), entry) in &entries {
                full.push((i, j, entry.value));
                match symmetry {
                    Symmetry::General => {}
                    Symmetry::Symmetric if i != j => full.push((j, i, entry.value)),
                    Symmetry::Symmetric => {}
                    Symmetry::SkewSymmetric => full.push((j, i, -entry.value)),
                }
            }
            full.sort_unstable_by_key(|&(i, j, _)| (j, i));
            Ok(Parsed {
                rows,
                cols,
                entries: full,
            })
        }
        Layout::Array => {
            let mut values: Vec<f64> = Vec::with_capacity(reserve);
            let mut last_line = size_line_no;
            for (line_no, line) in data {
                last_line = line_no;
                if values.len() == expected {
                    return Err(too_many(line_no));
                }
                let [tv] = split_tokens::<1>(
                    line,
                    line_no,
                    "a single value (the array format stores one value per line)",
                )?;
                values.push(parse_value(tv, line_no, header.field)?);
            }
            if values.len() < expected {
                return Err(too_few(values.len(), last_line));
            }
            let mut full = Vec::new();
            let mut next = values.into_iter();
            // Column-major over the stored part; the counts match, so `next` never runs dry
            // (the `else` arms are unreachable but keep this panic-free by construction).
            for j in 0..cols {
                let first_row = match symmetry {
                    Symmetry::General => 0,
                    Symmetry::Symmetric => j,
                    Symmetry::SkewSymmetric => j + 1,
                };
                for i in first_row..rows {
                    let Some(v) = next.next() else { break };
                    if v.to_bits() == 0.0f64.to_bits() {
                        continue;
                    }
                    full.push((i, j, v));
                    match symmetry {
                        Symmetry::General => {}
                        Symmetry::Symmetric if i != j => full.push((j, i, v)),
                        Symmetry::Symmetric => {}
                        Symmetry::SkewSymmetric => full.push((j, i, -v)),
                    }
                }
            }
            full.sort_unstable_by_key(|&(i, j, _)| (j, i));
            Ok(Parsed {
                rows,
                cols,
                entries: full,
            })
        }
    }
}

/// Parses a .mtx file into an [`ImportedMatrix`](crate::ImportedMatrix) (no labels: Matrix Market has none).
pub fn parse_imported(text: &str) -> Result<crate::ImportedMatrix, crate::ImportError> {
    let to_import = |e: MatrixMarketError| crate::ImportError {
        line: e.line,
        field: None,
        message: e.message,
    };
    let m = parse_entries(text, (crate::MAX_SIZE, "model matrix")).map_err(to_import)?;
    if m.rows != m.cols {
        return Err(crate::ImportError::file(format!(
            "the matrix is {}×{}: a model matrix is square",
            m.rows, m.cols
        )));
    }
    let mut entries = crate::Triplets::default();
    for (i, j, v) in m.entries {
        entries.push(i, j, v);
    }
    let banner = text.lines().next().unwrap_or("");
    let symmetric = parse_banner(banner.strip_prefix('\u{feff}').unwrap_or(banner))
        .map(|h| h.symmetry != Symmetry::General)
        .unwrap_or(false);
    Ok(crate::ImportedMatrix {
        size: m.rows,
        entries,
        labels: None,
        symmetric,
    })
}

/// An `InvalidInput` I/O error for a matrix the writer refuses.
fn invalid_input(message: String) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("cannot write Matrix Market file: {message}"),
    )
}

/// Writes `m`; `symmetric = true` writes only the lower triangle with the `symmetric` qualifier
/// (caller guarantees exact symmetry; debug_assert it). Coordinate layout writes only non-zeros.
///
/// "Non-zero" means every value other than `+0.0`: a `-0.0` is written so that the file reads
/// back bit for bit. The writer refuses (with an `InvalidInput` error, before writing anything)
/// the matrices the reader would reject: a dimension outside `1..=MAX_DIM`, a NaN or infinite
/// value, or `symmetric = true` for a non-square matrix. Output is buffered internally.
pub fn write_matrix_market(
    w: &mut dyn Write,
    m: MatRef<'_, f64>,
    layout: Layout,
    symmetric: bool,
) -> io::Result<()> {
    let (rows, cols) = (m.nrows(), m.ncols());
    if !(1..=MAX_DIM).contains(&rows) || !(1..=MAX_DIM).contains(&cols) {
        return Err(invalid_input(format!(
            "the matrix is {rows}×{cols}, but each dimension must lie in 1..={MAX_DIM}"
        )));
    }
    if symmetric && rows != cols {
        return Err(invalid_input(format!(
            "a symmetric matrix must be square, but this one is {rows}×{cols}"
        )));
    }
    debug_assert!(
        !symmetric || is_exactly_symmetric(m),
        "write_matrix_market: symmetric = true for a matrix that is not exactly symmetric"
    );
    // The stored part: everything, or the lower triangle (diagonal included), column-major.
    let first_row = |j: usize| if symmetric { j } else { 0 };
    for j in 0..cols {
        for i in first_row(j)..rows {
            if !m[(i, j)].is_finite() {
                return Err(invalid_input(format!(
                    "the value at ({}, {}) is {}; only finite values can be written",
                    i + 1,
                    j + 1,
                    m[(i, j)]
                )));
            }
        }
    }

    let mut out = io::BufWriter::new(w);
    let format = match layout {
        Layout::Coordinate => "coordinate",
        Layout::Array => "array",
    };
    let qualifier = if symmetric { "symmetric" } else { "general" };
    writeln!(out, "%%MatrixMarket matrix {format} real {qualifier}")?;
    writeln!(out, "% written by squeal")?;
    // `{:e}` prints the shortest digits that parse back to the same f64.
    match layout {
        Layout::Coordinate => {
            let is_stored = |v: f64| v.to_bits() != 0.0f64.to_bits();
            let nnz: usize = (0..cols)
                .map(|j| (first_row(j)..rows).filter(|&i| is_stored(m[(i, j)])).count())
                .sum();
            writeln!(out, "{rows} {cols} {nnz}")?;
            for j in 0..cols {
                for i in first_row(j)..rows {
                    let v = m[(i, j)];
                    if is_stored(v) {
                        writeln!(out, "{} {} {v:e}", i + 1, j + 1)?;
                    }
                }
            }
        }
        Layout::Array => {
            writeln!(out, "{rows} {cols}")?;
            for j in 0..cols {
                for i in first_row(j)..rows {
                    writeln!(out, "{:e}", m[(i, j)])?;
                }
            }
        }
    }
    out.flush()
}

/// Writes the `n`×`n` matrix of `entries` (sorted by column, then row; each
/// position once) in coordinate layout: the same file as [`write_matrix_market`]
/// of the dense matrix, without forming it. Every entry other than `+0.0` is
/// written; `symmetric = true` writes the lower triangle with the `symmetric`
/// qualifier (the caller guarantees exact symmetry). Refuses (before writing
/// anything) a size outside `1..=MAX_SIZE` and non-finite values.
pub fn write_sparse_matrix_market(
    w: &mut dyn Write,
    n: usize,
    entries: &[(usize, usize, f64)],
    symmetric: bool,
) -> io::Result<()> {
    if !(1..=crate::MAX_SIZE).contains(&n) {
        return Err(invalid_input(format!(
            "the matrix is {n}×{n}, but its size must lie in 1..={}",
            crate::MAX_SIZE
        )));
    }
    let stored =
        |&&(i, j, v): &&(usize, usize, f64)| (!symmetric || i >= j) && v.to_bits() != 0.0f64.to_bits();
    if let Some((i, j, v)) = entries.iter().filter(stored).find(|e| !e.2.is_finite()) {
        return Err(invalid_input(format!(
            "the value at ({}, {}) is {v}; only finite values can be written",
            i + 1,
            j + 1
        )));
    }
    let mut out = io::BufWriter::new(w);
    let qualifier = if symmetric { "symmetric" } else { "general" };
    writeln!(out, "%%MatrixMarket matrix coordinate real {qualifier}")?;
    writeln!(out, "% written by squeal")?;
    writeln!(out, "{n} {n} {}", entries.iter().filter(stored).count())?;
    for (i, j, v) in entries.iter().filter(stored) {
        writeln!(out, "{} {} {v:e}", i + 1, j + 1)?;
    }
    out.flush()
}

/// True when m == m^T exactly (bitwise equal f64 values).
///
/// Bitwise means `0.0` and `-0.0` differ, and a NaN equals a NaN of the same bits.
pub fn is_exactly_symmetric(m: MatRef<'_, f64>) -> bool {
    let n = m.nrows();
    n == m.ncols() && (0..n).all(|j| (j + 1..n).all(|i| m[(i, j)].to_bits() == m[(j, i)].to_bits()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    // ----------------------------------------------------------------- helpers

    /// A small deterministic generator (xorshift64*), so the round-trip tests need no seed file.
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }

        /// A finite value drawn from the whole f64 range (subnormal, tiny, huge, both signs),
        /// with a share of zeros, negative zeros and "ordinary" numbers.
        fn value(&mut self) -> f64 {
            const SPECIAL: [f64; 10] = [
                0.0,
                -0.0,
                1.0,
                -1.0,
                f64::MAX,
                -f64::MAX,
                f64::MIN_POSITIVE,
                5e-324,
                -5e-324,
                0.1,
            ];
            match self.next_u64() % 4 {
                0 => SPECIAL[(self.next_u64() % SPECIAL.len() as u64) as usize],
                1 => 0.0,
                _ => loop {
                    let v = f64::from_bits(self.next_u64());
                    if v.is_finite() {
                        break v;
                    }
                },
            }
        }
    }

    fn random_matrix(rng: &mut Rng, rows: usize, cols: usize, symmetric: bool) -> Mat<f64> {
        let mut m = Mat::from_fn(rows, cols, |_, _| rng.value());
        if symmetric {
            for j in 0..cols {
                for i in j + 1..rows {
                    m[(j, i)] = m[(i, j)];
                }
            }
        }
        m
    }

    fn write_to_string(m: MatRef<'_, f64>, layout: Layout, symmetric: bool) -> String {
        let mut buf = Vec::new();
        write_matrix_market(&mut buf, m, layout, symmetric).expect("write succeeds");
        String::from_utf8(buf).expect("the writer emits ASCII")
    }

    fn assert_bitwise_eq(a: MatRef<'_, f64>, b: MatRef<'_, f64>) {
        assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()), "shapes differ");
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                assert_eq!(
                    a[(i, j)].to_bits(),
                    b[(i, j)].to_bits(),
                    "entry ({i}, {j}): {:e} vs {:e}",
                    a[(i, j)],
                    b[(i, j)]
                );
            }
        }
    }

    fn parse_ok(text: &str) -> Mat<f64> {
        parse_matrix_market(text).unwrap_or_else(|e| panic!("unexpected error: {e}\n{text}"))
    }

    /// Asserts that `text` is rejected at `line` with a message containing every phrase.
    #[track_caller]
    fn assert_err(text: &str, line: Option<usize>, phrases: &[&str]) {
        match parse_matrix_market(text) {
            Ok(m) => panic!(
                "expected an error, got a {}×{} matrix for\n{text}",
                m.nrows(),
                m.ncols()
            ),
            Err(e) => {
                assert_eq!(e.line, line, "wrong line in `{e}`");
                for phrase in phrases {
                    assert!(e.message.contains(phrase), "`{e}` lacks the phrase `{phrase}`");
                }
            }
        }
    }

    fn mat(rows: usize, cols: usize, values: &[f64]) -> Mat<f64> {
        // Row-major literal, as matrices are read by people.
        Mat::from_fn(rows, cols, |i, j| values[i * cols + j])
    }

    const COORD: &str = "%%MatrixMarket matrix coordinate real general\n";
    const SYM_COORD: &str = "%%MatrixMarket matrix coordinate real symmetric\n";
    const SKEW_COORD: &str = "%%MatrixMarket matrix coordinate real skew-symmetric\n";
    const ARRAY: &str = "%%MatrixMarket matrix array real general\n";

    // ------------------------------------------------------------- round trips

    #[test]
    fn round_trip_all_layouts_bitwise() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let shapes = [(1, 1), (1, 7), (7, 1), (3, 5), (5, 3), (6, 6), (12, 12)];
        for layout in [Layout::Coordinate, Layout::Array] {
            for symmetric in [false, true] {
                for &(rows, cols) in &shapes {
                    if symmetric && rows != cols {
                        continue;
                    }
                    for _ in 0..20 {
                        let m = random_matrix(&mut rng, rows, cols, symmetric);
                        assert!(is_exactly_symmetric(m.as_ref()) || !symmetric);
                        let text = write_to_string(m.as_ref(), layout, symmetric);
                        let back = parse_ok(&text);
                        assert_bitwise_eq(m.as_ref(), back.as_ref());
                    }
                }
            }
        }
    }

    #[test]
    fn round_trip_special_values() {
        let specials = [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0 / 3.0,
            -123_456_789.123_456_79,
        ];
        let m = Mat::from_fn(specials.len(), 1, |i, _| specials[i]);
        for layout in [Layout::Coordinate, Layout::Array] {
            let back = parse_ok(&write_to_string(m.as_ref(), layout, false));
            assert_bitwise_eq(m.as_ref(), back.as_ref());
        }
    }

    #[test]
    fn round_trip_all_zero_matrix() {
        let m = Mat::<f64>::zeros(4, 3);
        let text = write_to_string(m.as_ref(), Layout::Coordinate, false);
        assert!(text.ends_with("4 3 0\n"), "{text}");
        assert_bitwise_eq(m.as_ref(), parse_ok(&text).as_ref());
    }

    // ------------------------------------------------------------------ writer

    #[test]
    fn writer_header_comment_and_sparsity() {
        let m = mat(2, 2, &[1.5, 0.0, -0.0, 2.0]);
        let text = write_to_string(m.as_ref(), Layout::Coordinate, false);
        assert_eq!(
            text,
            "%%MatrixMarket matrix coordinate real general\n% written by squeal\n2 2 3\n\
             1 1 1.5e0\n2 1 -0e0\n2 2 2e0\n"
        );
    }

    #[test]
    fn writer_symmetric_array_is_lower_triangle_column_major() {
        let m = mat(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 5.0, 3.0, 5.0, 6.0]);
        let text = write_to_string(m.as_ref(), Layout::Array, true);
        assert_eq!(
            text,
            "%%MatrixMarket matrix array real symmetric\n% written by squeal\n3 3\n\
             1e0\n2e0\n3e0\n4e0\n5e0\n6e0\n"
        );
        let text = write_to_string(m.as_ref(), Layout::Coordinate, true);
        assert_eq!(
            text,
            "%%MatrixMarket matrix coordinate real symmetric\n% written by squeal\n3 3 6\n\
             1 1 1e0\n2 1 2e0\n3 1 3e0\n2 2 4e0\n3 2 5e0\n3 3 6e0\n"
        );
    }

    #[test]
    fn writer_refuses_unreadable_matrices() {
        let mut buf = Vec::new();
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let m = mat(1, 2, &[1.0, v]);
            let e = write_matrix_market(&mut buf, m.as_ref(), Layout::Array, false).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
            assert!(e.to_string().contains("(1, 2)"), "{e}");
        }
        let empty = Mat::<f64>::zeros(0, 3);
        let e = write_matrix_market(&mut buf, empty.as_ref(), Layout::Coordinate, false).unwrap_err();
        assert!(e.to_string().contains("0×3"), "{e}");
        let rect = Mat::<f64>::zeros(2, 3);
        let e = write_matrix_market(&mut buf, rect.as_ref(), Layout::Coordinate, true).unwrap_err();
        assert!(e.to_string().contains("square"), "{e}");
        assert!(buf.is_empty(), "nothing may be written before refusing");
    }

    #[test]
    fn exact_symmetry_check() {
        assert!(is_exactly_symmetric(mat(2, 2, &[1.0, 2.0, 2.0, 3.0]).as_ref()));
        assert!(!is_exactly_symmetric(
            mat(2, 2, &[1.0, 2.0, 2.000_000_1, 3.0]).as_ref()
        ));
        assert!(!is_exactly_symmetric(mat(2, 2, &[1.0, 0.0, -0.0, 3.0]).as_ref()));
        assert!(!is_exactly_symmetric(Mat::<f64>::zeros(2, 3).as_ref()));
        assert!(is_exactly_symmetric(Mat::<f64>::zeros(0, 0).as_ref()));
        let nan = f64::NAN;
        assert!(is_exactly_symmetric(mat(2, 2, &[nan, nan, nan, nan]).as_ref()));
    }

    // ------------------------------------------------------------ valid inputs

    #[test]
    fn reads_coordinate_with_comments_blank_lines_and_crlf() {
        let text = "%%MatrixMarket matrix coordinate real general\r\n% a comment\r\n\r\n  \
                    % indented comment\r\n2 3 3\r\n1 1 1.0\r\n\r\n% between entries\r\n\
                    2 3 -2.5e-3\r\n  1   2\t 7  \r\n";
        let m = parse_ok(text);
        assert_bitwise_eq(
            m.as_ref(),
            mat(2, 3, &[1.0, 7.0, 0.0, 0.0, 0.0, -2.5e-3]).as_ref(),
        );
    }

    #[test]
    fn banner_is_case_insensitive_and_double_is_real() {
        let m = parse_ok("%%matrixmarket MATRIX Array DOUBLE General\n1 2\n1\n2\n");
        assert_bitwise_eq(m.as_ref(), mat(1, 2, &[1.0, 2.0]).as_ref());
        // A byte order mark before the banner is tolerated.
        let m = parse_ok("\u{feff}%%MatrixMarket matrix array real general\n1 1\n3\n");
        assert_eq!(m[(0, 0)], 3.0);
    }

    #[test]
    fn reads_fortran_exponents() {
        let m = parse_ok(&format!("{ARRAY}4 1\n1.5D+03\n-2d-2\n3.0e1\n+4E0\n"));
        assert_bitwise_eq(m.as_ref(), mat(4, 1, &[1500.0, -0.02, 30.0, 4.0]).as_ref());
    }

    #[test]
    fn reads_integer_field() {
        let m = parse_ok("%%MatrixMarket matrix coordinate integer general\n2 2 2\n1 1 -3\n2 2 +4\n");
        assert_bitwise_eq(m.as_ref(), mat(2, 2, &[-3.0, 0.0, 0.0, 4.0]).as_ref());
    }

    #[test]
    fn reads_array_column_major() {
        let m = parse_ok(&format!("{ARRAY}2 3\n1\n2\n3\n4\n5\n6\n"));
        assert_bitwise_eq(m.as_ref(), mat(2, 3, &[1.0, 3.0, 5.0, 2.0, 4.0, 6.0]).as_ref());
    }

    #[test]
    fn reads_symmetric_coordinate_in_either_triangle() {
        let m = parse_ok(&format!("{SYM_COORD}3 3 4\n1 1 1\n1 2 2\n3 2 5\n3 3 6\n"));
        assert_bitwise_eq(
            m.as_ref(),
            mat(3, 3, &[1.0, 2.0, 0.0, 2.0, 0.0, 5.0, 0.0, 5.0, 6.0]).as_ref(),
        );
    }

    #[test]
    fn reads_skew_symmetric_coordinate_and_array() {
        let expected = mat(3, 3, &[0.0, -2.0, -3.0, 2.0, 0.0, -5.0, 3.0, 5.0, 0.0]);
        // (1, 2) = -2 given in the upper triangle means (2, 1) = 2.
        let m = parse_ok(&format!("{SKEW_COORD}3 3 3\n1 2 -2\n3 1 3\n3 2 5\n"));
        assert_bitwise_eq(m.as_ref(), expected.as_ref());
        let m = parse_ok("%%MatrixMarket matrix array real skew-symmetric\n3 3\n2\n3\n5\n");
        assert_bitwise_eq(m.as_ref(), expected.as_ref());
        // A 1×1 skew-symmetric matrix stores nothing.
        let m = parse_ok("%%MatrixMarket matrix array real skew-symmetric\n1 1\n");
        assert_eq!(m[(0, 0)], 0.0);
    }

    #[test]
    fn reads_symmetric_array() {
        let m = parse_ok("%%MatrixMarket matrix array real symmetric\n2 2\n1\n2\n3\n");
        assert_bitwise_eq(m.as_ref(), mat(2, 2, &[1.0, 2.0, 2.0, 3.0]).as_ref());
    }

    #[test]
    fn accepts_the_largest_dimension() {
        let m = parse_ok(&format!("{COORD}1 {MAX_DIM} 1\n1 {MAX_DIM} 2\n"));
        assert_eq!((m.nrows(), m.ncols()), (1, MAX_DIM));
        assert_eq!(m[(0, MAX_DIM - 1)], 2.0);
    }

    // ----------------------------------------------------------- banner errors

    #[test]
    fn error_display() {
        let e = parse_matrix_market(&format!("{COORD}2 2 1\n1 x 1\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3: invalid column index `x`: expected an integer in 1..=2"
        );
        let e = parse_matrix_market("").unwrap_err();
        assert_eq!(e.line, None);
        assert!(e.to_string().starts_with("the file is empty"), "{e}");
    }

    #[test]
    fn rejects_missing_or_malformed_banner() {
        assert_err("", None, &["empty"]);
        assert_err("\n\n", Some(1), &["expected the banner", "first line"]);
        assert_err("% just a comment\n1 1\n1\n", Some(1), &["expected the banner"]);
        assert_err("1 1 1\n1 1 1\n", Some(1), &["expected the banner"]);
        assert_err(
            "%%MatrixMarket matrix coordinate\n",
            Some(1),
            &["incomplete banner", "field"],
        );
        assert_err("%%MatrixMarket\n", Some(1), &["incomplete banner", "object"]);
        assert_err(
            "%%MatrixMarket matrix array real general extra\n1 1\n1\n",
            Some(1),
            &["unexpected extra banner word `extra`"],
        );
    }

    #[test]
    fn rejects_unsupported_qualifiers_naming_the_supported_ones() {
        assert_err(
            "%%MatrixMarket matrix coordinate pattern general\n1 1 1\n1 1\n",
            Some(1),
            &["unsupported field `pattern`", "`real`, `integer` and `double`"],
        );
        assert_err(
            "%%MatrixMarket matrix array complex general\n1 1\n1 0\n",
            Some(1),
            &["unsupported field `complex`", "supported fields"],
        );
        assert_err(
            "%%MatrixMarket matrix array real hermitian\n1 1\n1\n",
            Some(1),
            &["unsupported symmetry `hermitian`", "`general`, `symmetric`"],
        );
        assert_err(
            "%%MatrixMarket vector array real general\n1 1\n1\n",
            Some(1),
            &["unsupported object `vector`"],
        );
        assert_err(
            "%%MatrixMarket matrix dense real general\n1 1\n1\n",
            Some(1),
            &["unsupported format `dense`", "`coordinate` and `array`"],
        );
    }

    // -------------------------------------------------------- size line errors

    #[test]
    fn rejects_bad_size_lines() {
        assert_err(COORD, None, &["ends before the size line"]);
        assert_err(&format!("{COORD}% only comments\n\n"), None, &["size line"]);
        assert_err(
            &format!("{COORD}% c\n2 2\n"),
            Some(3),
            &["`rows columns entries`", "only 2"],
        );
        assert_err(
            &format!("{ARRAY}2 2 4\n"),
            Some(2),
            &["unexpected extra token `4`"],
        );
        assert_err(
            &format!("{COORD}two 2 1\n"),
            Some(2),
            &["invalid number of rows `two`"],
        );
        assert_err(
            &format!("{COORD}2 -2 1\n"),
            Some(2),
            &["invalid number of columns `-2`"],
        );
        assert_err(
            &format!("{COORD}2 2 -1\n"),
            Some(2),
            &["invalid number of entries `-1`"],
        );
        assert_err(
            &format!("{COORD}2 2 1.0\n"),
            Some(2),
            &["invalid number of entries"],
        );
    }

    #[test]
    fn rejects_zero_and_oversized_dimensions_without_allocating() {
        assert_err(&format!("{COORD}0 3 0\n"), Some(2), &["number of rows is 0"]);
        assert_err(&format!("{ARRAY}3 0\n"), Some(2), &["number of columns is 0"]);
        assert_err(
            &format!("{COORD}{} 1 0\n", MAX_DIM + 1),
            Some(2),
            &["number of rows `20001` exceeds the maximum 20000"],
        );
        assert_err(
            &format!("{ARRAY}1 99999999999999999999999999999\n"),
            Some(2),
            &["exceeds the maximum"],
        );
    }

    #[test]
    fn rejects_more_entries_than_the_matrix_holds() {
        assert_err(
            &format!("{COORD}2 2 5\n"),
            Some(2),
            &["declares 5 entries", "at most 4"],
        );
        assert_err(
            &format!("{SYM_COORD}2 2 4\n"),
            Some(2),
            &["at most 3", "lower triangle"],
        );
        assert_err(
            &format!("{SKEW_COORD}2 2 2\n"),
            Some(2),
            &["at most 1", "strictly lower"],
        );
        assert_err(
            &format!("{COORD}2 2 123456789012345678901234567890\n"),
            Some(2),
            &["at most 4"],
        );
    }

    #[test]
    fn rejects_non_square_symmetric() {
        assert_err(
            &format!("{SYM_COORD}2 3 1\n1 1 1\n"),
            Some(2),
            &["must be square", "2×3"],
        );
        assert_err(
            "%%MatrixMarket matrix array real skew-symmetric\n3 2\n",
            Some(2),
            &["skew-symmetric matrix must be square"],
        );
    }

    // -------------------------------------------------------- data line errors

    #[test]
    fn rejects_out_of_range_indices() {
        let head = format!("{COORD}% c\n3 2 1\n");
        assert_err(
            &format!("{head}0 1 1\n"),
            Some(4),
            &["row index `0` is out of range 1..=3"],
        );
        assert_err(
            &format!("{head}4 1 1\n"),
            Some(4),
            &["row index `4` is out of range 1..=3"],
        );
        assert_err(
            &format!("{head}1 3 1\n"),
            Some(4),
            &["column index `3` is out of range 1..=2"],
        );
        assert_err(
            &format!("{head}-1 1 1\n"),
            Some(4),
            &["row index `-1` is out of range"],
        );
        assert_err(
            &format!("{head}1 99999999999999999999999 1\n"),
            Some(4),
            &["column index", "out of range 1..=2"],
        );
        assert_err(&format!("{head}1.0 1 1\n"), Some(4), &["invalid row index `1.0`"]);
    }

    #[test]
    fn rejects_duplicates_naming_both_lines() {
        assert_err(
            &format!("{COORD}2 2 3\n1 1 1\n% c\n2 1 1\n1 1 2\n"),
            Some(6),
            &["duplicate entry (1, 1)", "line 3"],
        );
        assert_err(
            &format!("{SYM_COORD}2 2 3\n2 1 1\n1 2 1\n2 2 1\n"),
            Some(4),
            &["entry (1, 2) duplicates its mirror (2, 1) given on line 3"],
        );
        assert_err(
            &format!("{SYM_COORD}2 2 2\n1 1 1\n1 1 1\n"),
            Some(4),
            &["duplicate entry (1, 1)", "line 3"],
        );
        assert_err(
            &format!("{SKEW_COORD}3 3 2\n1 2 1\n2 1 -1\n"),
            Some(4),
            &["duplicates its mirror (1, 2) given on line 3"],
        );
    }

    #[test]
    fn rejects_skew_symmetric_diagonal() {
        assert_err(
            &format!("{SKEW_COORD}2 2 1\n2 2 1\n"),
            Some(3),
            &["diagonal entry (2, 2)", "skew-symmetric"],
        );
    }

    #[test]
    fn rejects_bad_values() {
        let head = format!("{COORD}2 2 1\n");
        assert_err(
            &format!("{head}1 1 abc\n"),
            Some(3),
            &["invalid value `abc`", "expected a number"],
        );
        assert_err(&format!("{head}1 1 1,5\n"), Some(3), &["invalid value `1,5`"]);
        assert_err(
            &format!("{head}1 1 NaN\n"),
            Some(3),
            &["`NaN` is not a finite number"],
        );
        assert_err(
            &format!("{head}1 1 inf\n"),
            Some(3),
            &["`inf` is not a finite number"],
        );
        assert_err(
            &format!("{head}1 1 -Infinity\n"),
            Some(3),
            &["not a finite number"],
        );
        assert_err(
            &format!("{head}1 1 1e400\n"),
            Some(3),
            &["`1e400` is not a finite number", "overflows"],
        );
        assert_err(&format!("{head}1 1 -1D400\n"), Some(3), &["overflows"]);
        assert_err(&format!("{ARRAY}1 1\n1e999\n"), Some(3), &["not a finite number"]);
        assert_err(
            "%%MatrixMarket matrix array integer general\n1 1\n1.5\n",
            Some(3),
            &["invalid value `1.5`", "`integer`"],
        );
        let long = "x".repeat(10_000);
        let e = parse_matrix_market(&format!("{head}1 1 {long}\n")).unwrap_err();
        assert!(e.message.len() < 200, "long tokens are cut in messages");
    }

    #[test]
    fn rejects_missing_and_extra_tokens() {
        assert_err(
            &format!("{COORD}2 2 1\n1 1\n"),
            Some(3),
            &["expected an entry `row column value`", "only 2"],
        );
        assert_err(
            &format!("{COORD}2 2 1\n1 1 1 9\n"),
            Some(3),
            &["unexpected extra token `9`"],
        );
        assert_err(
            &format!("{ARRAY}2 1\n1 2\n"),
            Some(3),
            &["unexpected extra token `2`", "one value per line"],
        );
    }

    #[test]
    fn rejects_wrong_entry_counts() {
        // Too few: reported at the size line, naming where the file ends.
        assert_err(
            &format!("{COORD}% c\n2 2 3\n1 1 1\n2 2 1\n% trailing\n"),
            Some(3),
            &["declares 3 value(s)", "after 2", "line 5"],
        );
        assert_err(
            &format!("{ARRAY}2 2\n1\n2\n3\n"),
            Some(2),
            &["declares 4", "after 3"],
        );
        assert_err(
            "%%MatrixMarket matrix array real symmetric\n2 2\n1\n2\n",
            Some(2),
            &["declares 3", "after 2"],
        );
        // Too many: reported at the first extra line.
        assert_err(
            &format!("{COORD}2 2 1\n1 1 1\n2 2 1\n"),
            Some(4),
            &["unexpected extra entry", "line 2", "declares 1"],
        );
        assert_err(
            &format!("{ARRAY}1 1\n1\n% c\n2\n"),
            Some(5),
            &["unexpected extra entry"],
        );
        assert_err(
            &format!("{COORD}2 2 0\n1 1 1\n"),
            Some(3),
            &["unexpected extra entry"],
        );
    }

    // ------------------------------------------------------- never panics

    /// Valid files of every layout and symmetry, to be mutated.
    fn valid_file() -> impl Strategy<Value = String> {
        (1usize..=5, 1usize..=5, any::<bool>(), any::<bool>(), any::<u64>()).prop_map(
            |(rows, cols, array, symmetric, seed)| {
                let cols = if symmetric { rows } else { cols };
                let mut rng = Rng(seed | 1);
                let m = random_matrix(&mut rng, rows, cols, symmetric);
                let layout = if array { Layout::Array } else { Layout::Coordinate };
                write_to_string(m.as_ref(), layout, symmetric)
            },
        )
    }

    /// One edit of a file's bytes (positions are taken modulo the length).
    #[derive(Clone, Debug)]
    enum Mutation {
        Delete(usize),
        Insert(usize, u8),
        Replace(usize, u8),
        Truncate(usize),
        DuplicateLine(usize),
        DeleteLine(usize),
        SwapLines(usize, usize),
    }

    fn mutation() -> impl Strategy<Value = Mutation> {
        // Bytes that matter to the parser, so that mutations reach deep into it.
        let byte = prop::sample::select(b"0123456789 \t\r\n%-+.eEdDx,".to_vec());
        prop_oneof![
            any::<usize>().prop_map(Mutation::Delete),
            (any::<usize>(), byte.clone()).prop_map(|(p, b)| Mutation::Insert(p, b)),
            (any::<usize>(), byte).prop_map(|(p, b)| Mutation::Replace(p, b)),
            any::<usize>().prop_map(Mutation::Truncate),
            any::<usize>().prop_map(Mutation::DuplicateLine),
            any::<usize>().prop_map(Mutation::DeleteLine),
            (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        ]
    }

    fn apply(text: &str, mutations: &[Mutation]) -> String {
        let mut bytes = text.as_bytes().to_vec();
        for m in mutations {
            let len = bytes.len().max(1);
            match *m {
                Mutation::Delete(p) if !bytes.is_empty() => {
                    bytes.remove(p % len);
                }
                Mutation::Insert(p, b) => bytes.insert(p % (bytes.len() + 1), b),
                Mutation::Replace(p, b) if !bytes.is_empty() => bytes[p % len] = b,
                Mutation::Truncate(p) => bytes.truncate(p % len),
                Mutation::DuplicateLine(p) | Mutation::DeleteLine(p) | Mutation::SwapLines(p, _) => {
                    let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                    let n = lines.len();
                    match *m {
                        Mutation::DuplicateLine(_) => {
                            let line = lines[p % n].clone();
                            lines.insert(p % n, line);
                        }
                        Mutation::DeleteLine(_) => {
                            lines.remove(p % n);
                        }
                        Mutation::SwapLines(_, q) => lines.swap(p % n, q % n),
                        _ => unreachable!(),
                    }
                    bytes = lines.join(&b'\n');
                }
                _ => {}
            }
        }
        String::from_utf8(bytes).expect("mutations keep the text ASCII")
    }

    /// Text assembled from the parser's vocabulary: more likely than random text to get past
    /// the banner and exercise the size and data line checks.
    fn token_soup() -> impl Strategy<Value = String> {
        let banner = prop::sample::select(vec![
            "%%MatrixMarket matrix coordinate real general\n",
            "%%MatrixMarket matrix coordinate integer symmetric\n",
            "%%MatrixMarket matrix coordinate double skew-symmetric\n",
            "%%MatrixMarket matrix array real general\n",
            "%%MatrixMarket matrix array real symmetric\n",
            "%%MatrixMarket matrix array integer skew-symmetric\n",
            "%%MatrixMarket matrix coordinate pattern general\n",
            "%%matrixmarket matrix\n",
            "",
        ]);
        let word = prop::sample::select(vec![
            "0",
            "1",
            "2",
            "3",
            "-1",
            "20001",
            "1e400",
            "1D3",
            "nan",
            "-inf",
            "1.5",
            "-0",
            "99999999999999999999999",
            "x",
            " ",
            "\t",
            "\n",
            "\r\n",
            "%",
            "% c\n",
            "",
        ]);
        (banner, prop::collection::vec(word, 0..40))
            .prop_map(|(banner, words)| format!("{banner}{}", words.concat()))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn parse_never_panics_on_arbitrary_strings(text in any::<String>()) {
            let _ = parse_matrix_market(&text);
        }

        #[test]
        fn parse_never_panics_on_token_soup(text in token_soup()) {
            let _ = parse_matrix_market(&text);
        }

        #[test]
        fn parse_never_panics_on_mutated_valid_files(
            text in valid_file(),
            mutations in prop::collection::vec(mutation(), 1..4),
        ) {
            let mutated = apply(&text, &mutations);
            if let Err(e) = parse_matrix_market(&mutated) {
                // Every error tied to a line points into the file.
                if let Some(line) = e.line {
                    prop_assert!(line >= 1 && line <= mutated.lines().count().max(1), "{}", e);
                }
            }
        }

        #[test]
        fn the_sparse_writer_and_reader_agree_with_the_dense_ones(
            n in 1usize..=6,
            bits in prop::collection::vec(any::<u64>(), 36),
            keep in prop::collection::vec(any::<bool>(), 36),
            symmetric in any::<bool>(),
        ) {
            let value = |k: usize| {
                let v = f64::from_bits(bits[k]);
                if keep[k] && v.is_finite() { v } else { 0.0 }
            };
            let m = Mat::from_fn(n, n, |i, j| {
                if symmetric { value(i.max(j) * 6 + i.min(j)) } else { value(i * 6 + j) }
            });
            let entries: Vec<(usize, usize, f64)> = (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| (i, j, m[(i, j)]))
                .filter(|e| e.2.to_bits() != 0.0f64.to_bits())
                .collect();
            let mut buf = Vec::new();
            write_sparse_matrix_market(&mut buf, n, &entries, symmetric).expect("write succeeds");
            let sparse_text = String::from_utf8(buf).expect("ASCII");
            prop_assert_eq!(&sparse_text, &write_to_string(m.as_ref(), Layout::Coordinate, symmetric));
            let imported = parse_imported(&sparse_text).expect("written files parse");
            let read: Vec<(usize, usize, f64)> = imported.entries.iter().collect();
            prop_assert_eq!(read.len(), entries.len());
            for (a, b) in read.iter().zip(&entries) {
                prop_assert_eq!((a.0, a.1, a.2.to_bits()), (b.0, b.1, b.2.to_bits()));
            }
        }

        #[test]
        fn round_trip_is_bitwise_for_arbitrary_finite_values(
            rows in 1usize..=6,
            cols in 1usize..=6,
            bits in prop::collection::vec(any::<u64>(), 36),
            array in any::<bool>(),
            symmetric in any::<bool>(),
        ) {
            let cols = if symmetric { rows } else { cols };
            let value = |k: usize| {
                let v = f64::from_bits(bits[k]);
                if v.is_finite() { v } else { -0.0 }
            };
            let m = Mat::from_fn(rows, cols, |i, j| {
                if symmetric { value(i.max(j) * 6 + i.min(j)) } else { value(i * 6 + j) }
            });
            let layout = if array { Layout::Array } else { Layout::Coordinate };
            let back = parse_matrix_market(&write_to_string(m.as_ref(), layout, symmetric))
                .expect("written files parse");
            prop_assert_eq!((back.nrows(), back.ncols()), (rows, cols));
            for j in 0..cols {
                for i in 0..rows {
                    prop_assert_eq!(back[(i, j)].to_bits(), m[(i, j)].to_bits());
                }
            }
        }
    }
}
