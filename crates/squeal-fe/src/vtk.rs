//! VTK XML UnstructuredGrid (`.vtu`) and ParaView collection (`.pvd`) writers.
//!
//! The `.vtu` files are written in the ASCII flavour of the VTK XML format
//! (`<VTKFile type="UnstructuredGrid" version="1.0" ...>`), so they stay readable
//! and diffable; ParaView, the VTK readers and meshio open them directly.
//!
//! The mesh is made of 20-node quadratic hexahedra (VTK cell type 25,
//! `VTK_QUADRATIC_HEXAHEDRON`). The node indices of a cell are written through
//! unchanged, so they must already be in VTK's order: corners 0–7 at the
//! reference coordinates
//! (−1,−1,−1), (1,−1,−1), (1,1,−1), (−1,1,−1), (−1,−1,1), (1,−1,1), (1,1,1), (−1,1,1),
//! then the mid-edge nodes 8–19 on the edges
//! 0–1, 1–2, 2–3, 3–0, 4–5, 5–6, 6–7, 7–4, 0–4, 1–5, 2–6, 3–7.
//!
//! Every input is validated before the first byte is written, so an error never
//! leaves half a file behind in `out`. Floats are written with `{:e}`, the
//! shortest representation that reads back to the same `f64`.
//!
//! A `.pvd` collection ([`write_pvd`]) lists several `.vtu` files, each with a
//! "timestep" value; ParaView's time controls then page through them (one mode
//! shape per step, say).

use std::collections::HashSet;
use std::fmt::Display;
use std::io::{self, BufWriter, Write};

/// VTK cell type of the 20-node quadratic hexahedron.
pub const VTK_QUADRATIC_HEXAHEDRON: u8 = 25;

/// Number of nodes of a quadratic hexahedron.
pub const HEX20_NODES: usize = 20;

/// One named per-node field: `components` values per node (1 = scalar, 3 = vector), node-major.
///
/// `values[node * components + c]` is component `c` at node `node`, so
/// `values.len()` must be `components * points.len()`.
#[derive(Debug, Clone, Copy)]
pub struct PointField<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: &'a [f64],
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Escapes a string for use inside a double-quoted XML attribute. Characters that
/// XML 1.0 does not allow at all (control characters other than tab, newline and
/// carriage return) are rejected; `what` names the string in the error.
fn xml_attr(s: &str, what: &str) -> io::Result<String> {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Whitespace other than a plain space would be normalised to a space
            // by an XML parser; keep it by writing it as a character reference.
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {
                return Err(invalid(format!(
                    "{what} {s:?} contains the character U+{:04X}, which XML cannot hold",
                    c as u32
                )));
            }
            c => out.push(c),
        }
    }
    Ok(out)
}

/// Writes `values` as whitespace-separated tokens, `per_line` to a line, each line
/// indented by `indent`.
fn write_rows<W: Write, T: Display>(
    w: &mut W,
    indent: &str,
    values: &[T],
    per_line: usize,
    fmt: impl Fn(&mut W, &T) -> io::Result<()>,
) -> io::Result<()> {
    for row in values.chunks(per_line.max(1)) {
        w.write_all(indent.as_bytes())?;
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b" ")?;
            }
            fmt(w, v)?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

fn write_f64<W: Write>(w: &mut W, v: &f64) -> io::Result<()> {
    // `{:e}` is the shortest round-trip representation in scientific notation
    // ("1e0", "-2.5e-7"), which strtod, C++ streams and numpy all read.
    write!(w, "{v:e}")
}

fn write_int<W: Write, T: Display>(w: &mut W, v: &T) -> io::Result<()> {
    write!(w, "{v}")
}

/// Writes a VTK XML UnstructuredGrid (`.vtu`, ASCII) made of quadratic hexahedra.
///
/// * `points`: node coordinates;
/// * `hex20`: 20 node indices per cell, in VTK's quadratic-hexahedron order (see the
///   module documentation); written as VTK cell type 25;
/// * `cell_blocks`: one value per cell, written as the Int32 CellData array "body"
///   (e.g. disc = 0, pad = 1) so ParaView can colour or threshold by body;
/// * `fields`: per-node PointData arrays (mode shapes, displacements, ...).
///
/// Returns an [`io::ErrorKind::InvalidInput`] error, before anything is written, if
/// `cell_blocks` does not have one entry per cell, a node index is out of range, a
/// coordinate is not finite, or a field has zero components, the wrong length, a
/// non-finite value, an empty name or a name used twice. The field errors name
/// the field.
pub fn write_vtu(
    out: &mut impl Write,
    points: &[[f64; 3]],
    hex20: &[[usize; 20]],
    cell_blocks: &[i32],
    fields: &[PointField<'_>],
) -> io::Result<()> {
    let n_points = points.len();
    let n_cells = hex20.len();

    // ---- validation (nothing is written before it passes) ----
    if cell_blocks.len() != n_cells {
        return Err(invalid(format!(
            "cell_blocks has {} entries for {} cells",
            cell_blocks.len(),
            n_cells
        )));
    }
    for (i, p) in points.iter().enumerate() {
        if let Some(c) = p.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "point {i} has a non-finite coordinate {}: {}",
                c, p[c]
            )));
        }
    }
    for (e, cell) in hex20.iter().enumerate() {
        if let Some(k) = cell.iter().position(|&node| node >= n_points) {
            return Err(invalid(format!(
                "cell {e}, local node {k}: node index {} is out of range (there are {n_points} points)",
                cell[k]
            )));
        }
    }
    let mut names = HashSet::new();
    let mut escaped_names = Vec::with_capacity(fields.len());
    for f in fields {
        if f.name.is_empty() {
            return Err(invalid("a point field has an empty name".to_string()));
        }
        if !names.insert(f.name) {
            return Err(invalid(format!("point field {:?} is given twice", f.name)));
        }
        if f.components == 0 {
            return Err(invalid(format!("point field {:?} has zero components", f.name)));
        }
        let expected = f.components.checked_mul(n_points);
        if expected != Some(f.values.len()) {
            return Err(invalid(format!(
                "point field {:?} has {} values; {} components x {} nodes = {} expected",
                f.name,
                f.values.len(),
                f.components,
                n_points,
                f.components.saturating_mul(n_points)
            )));
        }
        if let Some(i) = f.values.iter().position(|v| !v.is_finite()) {
            return Err(invalid(format!(
                "point field {:?} has the non-finite value {} at node {}, component {}",
                f.name,
                f.values[i],
                i / f.components,
                i % f.components
            )));
        }
        escaped_names.push(xml_attr(f.name, "point field name")?);
    }

    // ---- output ----
    let mut w = BufWriter::new(out);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">"
    )?;

    // Points
    writeln!(w, "      <Points>")?;
    writeln!(
        w,
        "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for p in points {
        writeln!(w, "          {:e} {:e} {:e}", p[0], p[1], p[2])?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Points>")?;

    // Cells
    writeln!(w, "      <Cells>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for cell in hex20 {
        write_rows(&mut w, "          ", cell, HEX20_NODES, write_int)?;
    }
    writeln!(w, "        </DataArray>")?;
    writeln!(
        w,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    )?;
    let offsets: Vec<u64> = (1..=n_cells as u64).map(|e| e * HEX20_NODES as u64).collect();
    write_rows(&mut w, "          ", &offsets, 10, write_int)?;
    writeln!(w, "        </DataArray>")?;
    writeln!(
        w,
        "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    )?;
    let types = vec![VTK_QUADRATIC_HEXAHEDRON; n_cells];
    write_rows(&mut w, "          ", &types, 20, write_int)?;
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </Cells>")?;

    // CellData
    writeln!(w, "      <CellData Scalars=\"body\">")?;
    writeln!(
        w,
        "        <DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">"
    )?;
    write_rows(&mut w, "          ", cell_blocks, 20, write_int)?;
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </CellData>")?;

    // PointData
    writeln!(w, "      <PointData>")?;
    for (f, name) in fields.iter().zip(&escaped_names) {
        writeln!(
            w,
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{}\" format=\"ascii\">",
            f.components
        )?;
        // One node per line (scalars: several nodes per line).
        let per_line = if f.components == 1 { 6 } else { f.components };
        write_rows(&mut w, "          ", f.values, per_line, write_f64)?;
        writeln!(w, "        </DataArray>")?;
    }
    writeln!(w, "      </PointData>")?;

    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")?;
    w.flush()
}

/// Writes a ParaView collection (`.pvd`) listing `.vtu` files, one `(timestep, file)`
/// per entry. ParaView resolves `file` relative to the directory of the `.pvd`
/// file, so write the `.vtu` files beside it and give their bare names.
///
/// Returns an [`io::ErrorKind::InvalidInput`] error, before anything is written, if
/// a timestep is not finite or appears twice (ParaView would show only one of the
/// files for it), or a file name is empty or holds a character XML cannot hold.
pub fn write_pvd(out: &mut impl Write, entries: &[(f64, &str)]) -> io::Result<()> {
    let mut seen: Vec<f64> = Vec::with_capacity(entries.len());
    let mut files = Vec::with_capacity(entries.len());
    for (i, &(t, file)) in entries.iter().enumerate() {
        if !t.is_finite() {
            return Err(invalid(format!(
                "pvd entry {i} ({file:?}) has the non-finite timestep {t}"
            )));
        }
        if seen.contains(&t) {
            return Err(invalid(format!(
                "pvd entry {i} ({file:?}) repeats the timestep {t}"
            )));
        }
        seen.push(t);
        if file.is_empty() {
            return Err(invalid(format!("pvd entry {i} has an empty file name")));
        }
        files.push(xml_attr(file, "pvd file name")?);
    }

    let mut w = BufWriter::new(out);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(w, "  <Collection>")?;
    for (&(t, _), file) in entries.iter().zip(&files) {
        writeln!(
            w,
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")?;
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference coordinates of the 20 nodes of VTK_QUADRATIC_HEXAHEDRON.
    fn reference_nodes() -> [[f64; 3]; 20] {
        const CORNERS: [[f64; 3]; 8] = [
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, -1.0],
            [1.0, 1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
            [1.0, -1.0, 1.0],
            [1.0, 1.0, 1.0],
            [-1.0, 1.0, 1.0],
        ];
        const EDGES: [[usize; 2]; 12] = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 5],
            [5, 6],
            [6, 7],
            [7, 4],
            [0, 4],
            [1, 5],
            [2, 6],
            [3, 7],
        ];
        let mut r = [[0.0; 3]; 20];
        r[..8].copy_from_slice(&CORNERS);
        for (k, [a, b]) in EDGES.iter().enumerate() {
            r[8 + k] = std::array::from_fn(|d| 0.5 * (CORNERS[*a][d] + CORNERS[*b][d]));
        }
        r
    }

    /// `nx` unit cubes side by side along x, sharing faces; nodes merged by coordinate.
    fn box_mesh(nx: usize) -> (Vec<[f64; 3]>, Vec<[usize; 20]>) {
        let reference = reference_nodes();
        let mut points: Vec<[f64; 3]> = Vec::new();
        let mut cells = Vec::new();
        for e in 0..nx {
            let mut cell = [0usize; 20];
            for (k, xi) in reference.iter().enumerate() {
                let p = [
                    e as f64 + 0.5 * (xi[0] + 1.0),
                    0.5 * (xi[1] + 1.0),
                    0.5 * (xi[2] + 1.0),
                ];
                cell[k] = match points.iter().position(|q| q == &p) {
                    Some(i) => i,
                    None => {
                        points.push(p);
                        points.len() - 1
                    }
                };
            }
            cells.push(cell);
        }
        (points, cells)
    }

    /// Value of attribute `key` in the first tag that starts with `tag_start`.
    fn attr(xml: &str, tag_start: &str, key: &str) -> String {
        let at = xml.find(tag_start).unwrap_or_else(|| panic!("no {tag_start}"));
        let tag = &xml[at..at + xml[at..].find('>').unwrap()];
        let k = tag
            .find(&format!(" {key}=\""))
            .unwrap_or_else(|| panic!("no {key} in {tag}"));
        let v = &tag[k + key.len() + 3..];
        v[..v.find('"').unwrap()].to_string()
    }

    /// The `(attributes, tokens)` of the DataArray named `name` inside the section
    /// that starts with `section` (e.g. "<Cells>", "<PointData").
    fn data_array(xml: &str, section: &str, name: &str) -> (String, Vec<String>) {
        let s = xml.find(section).unwrap_or_else(|| panic!("no {section}"));
        let xml = &xml[s..];
        let key = format!("Name=\"{name}\"");
        let mut rest = xml;
        loop {
            let a = rest
                .find("<DataArray")
                .unwrap_or_else(|| panic!("no DataArray {name}"));
            let tag_end = a + rest[a..].find('>').unwrap();
            let tag = &rest[a..tag_end];
            if tag.contains(&key) {
                let body_end = tag_end + rest[tag_end..].find("</DataArray>").unwrap();
                let tokens = rest[tag_end + 1..body_end]
                    .split_whitespace()
                    .map(str::to_string)
                    .collect();
                return (tag.to_string(), tokens);
            }
            rest = &rest[tag_end..];
        }
    }

    fn parse<T: std::str::FromStr>(tokens: &[String]) -> Vec<T>
    where
        T::Err: std::fmt::Debug,
    {
        tokens.iter().map(|t| t.parse().unwrap()).collect()
    }

    struct Sample {
        points: Vec<[f64; 3]>,
        cells: Vec<[usize; 20]>,
        blocks: Vec<i32>,
        scalar: Vec<f64>,
        vector: Vec<f64>,
    }

    fn sample() -> Sample {
        let (points, cells) = box_mesh(2);
        let scalar = points.iter().map(|p| p[0] * 0.1 + 1e-300 * p[1]).collect();
        let vector = points
            .iter()
            .flat_map(|p| [p[0], -p[1] / 3.0, std::f64::consts::PI * p[2]])
            .collect();
        Sample {
            points,
            cells,
            blocks: vec![0, 7],
            scalar,
            vector,
        }
    }

    fn write_sample(s: &Sample) -> String {
        let fields = [
            PointField {
                name: "temperature",
                components: 1,
                values: &s.scalar,
            },
            PointField {
                name: "mode 1 <re> & \"im\"",
                components: 3,
                values: &s.vector,
            },
        ];
        let mut buf = Vec::new();
        write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &fields).unwrap();
        String::from_utf8(buf).unwrap()
    }

    #[test]
    fn test_mesh_is_in_vtk_order() {
        // Guards the test fixture: mid-edge nodes are the midpoints of VTK's edges,
        // and the two cubes share the 8 nodes of their common face.
        let (points, cells) = box_mesh(2);
        assert_eq!(points.len(), 32); // 12 corners + 20 edges of a 2x1x1 block
        let edges = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 5],
            [5, 6],
            [6, 7],
            [7, 4],
            [0, 4],
            [1, 5],
            [2, 6],
            [3, 7],
        ];
        for cell in &cells {
            for (k, [a, b]) in edges.iter().enumerate() {
                let (pa, pb) = (points[cell[*a]], points[cell[*b]]);
                let mid: [f64; 3] = std::array::from_fn(|d| 0.5 * (pa[d] + pb[d]));
                assert_eq!(points[cell[8 + k]], mid);
            }
        }
        let shared = cells[0].iter().filter(|n| cells[1].contains(n)).count();
        assert_eq!(shared, 8);
    }

    #[test]
    fn two_element_mesh_round_trips() {
        let s = sample();
        let xml = write_sample(&s);

        assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"));
        assert!(xml.trim_end().ends_with("</VTKFile>"));
        assert_eq!(attr(&xml, "<Piece", "NumberOfPoints"), "32");
        assert_eq!(attr(&xml, "<Piece", "NumberOfCells"), "2");

        let (tag, tok) = data_array(&xml, "<Points>", "Points");
        assert!(tag.contains("type=\"Float64\"") && tag.contains("NumberOfComponents=\"3\""));
        let coords: Vec<f64> = parse(&tok);
        assert_eq!(coords.len(), 3 * 32);
        for (i, p) in s.points.iter().enumerate() {
            assert_eq!(&coords[3 * i..3 * i + 3], p);
        }

        let (tag, tok) = data_array(&xml, "<Cells>", "connectivity");
        assert!(tag.contains("type=\"Int64\""));
        let conn: Vec<usize> = parse(&tok);
        assert_eq!(conn.len(), 40);
        assert_eq!(&conn[..20], &s.cells[0]);
        assert_eq!(&conn[20..], &s.cells[1]);

        let (tag, tok) = data_array(&xml, "<Cells>", "offsets");
        assert!(tag.contains("type=\"Int64\""));
        assert_eq!(parse::<u64>(&tok), vec![20, 40]);

        let (tag, tok) = data_array(&xml, "<Cells>", "types");
        assert!(tag.contains("type=\"UInt8\""));
        assert_eq!(parse::<u8>(&tok), vec![25, 25]);

        let (tag, tok) = data_array(&xml, "<CellData", "body");
        assert!(tag.contains("type=\"Int32\""));
        assert_eq!(parse::<i32>(&tok), vec![0, 7]);

        let (tag, tok) = data_array(&xml, "<PointData", "temperature");
        assert!(tag.contains("type=\"Float64\"") && tag.contains("NumberOfComponents=\"1\""));
        // Full precision: every value reads back bit for bit.
        assert_eq!(parse::<f64>(&tok), s.scalar);

        let (tag, tok) = data_array(&xml, "<PointData", "mode 1 &lt;re&gt; &amp; &quot;im&quot;");
        assert!(tag.contains("NumberOfComponents=\"3\""));
        assert_eq!(parse::<f64>(&tok), s.vector);
    }

    #[test]
    fn writes_through_a_file() {
        let s = sample();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mesh.vtu");
        {
            let mut file = std::fs::File::create(&path).unwrap();
            let f = [PointField {
                name: "u",
                components: 3,
                values: &s.vector,
            }];
            write_vtu(&mut file, &s.points, &s.cells, &s.blocks, &f).unwrap();
        }
        let xml = std::fs::read_to_string(&path).unwrap();
        let (_, tok) = data_array(&xml, "<PointData", "u");
        assert_eq!(parse::<f64>(&tok), s.vector);
    }

    #[test]
    fn empty_mesh_is_valid() {
        let mut buf = Vec::new();
        write_vtu(
            &mut buf,
            &[],
            &[],
            &[],
            &[PointField {
                name: "u",
                components: 3,
                values: &[],
            }],
        )
        .unwrap();
        let xml = String::from_utf8(buf).unwrap();
        assert_eq!(attr(&xml, "<Piece", "NumberOfPoints"), "0");
        assert_eq!(attr(&xml, "<Piece", "NumberOfCells"), "0");
        assert!(data_array(&xml, "<Cells>", "offsets").1.is_empty());
    }

    fn expect_invalid(r: io::Result<()>, needle: &str) {
        let e = r.expect_err("expected an error");
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains(needle), "{e} does not mention {needle:?}");
    }

    #[test]
    fn rejects_bad_input_without_writing() {
        let s = sample();
        let n = s.points.len();
        let mut buf = Vec::new();

        let short = vec![0.0; 3 * n - 1];
        let f = [PointField {
            name: "disp",
            components: 3,
            values: &short,
        }];
        expect_invalid(
            write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f),
            "\"disp\"",
        );

        let mut nan = s.scalar.clone();
        nan[5] = f64::NAN;
        let f = [PointField {
            name: "phase",
            components: 1,
            values: &nan,
        }];
        expect_invalid(
            write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f),
            "\"phase\"",
        );

        let mut inf = s.vector.clone();
        inf[7] = f64::NEG_INFINITY;
        let f = [PointField {
            name: "mode",
            components: 3,
            values: &inf,
        }];
        expect_invalid(
            write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f),
            "node 2, component 1",
        );

        let f = [PointField {
            name: "zero",
            components: 0,
            values: &[],
        }];
        expect_invalid(
            write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f),
            "\"zero\"",
        );

        let f = [
            PointField {
                name: "a",
                components: 1,
                values: &s.scalar,
            },
            PointField {
                name: "a",
                components: 1,
                values: &s.scalar,
            },
        ];
        expect_invalid(write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f), "twice");

        let f = [PointField {
            name: "bad\u{1}",
            components: 1,
            values: &s.scalar,
        }];
        expect_invalid(write_vtu(&mut buf, &s.points, &s.cells, &s.blocks, &f), "U+0001");

        let mut cells = s.cells.clone();
        cells[1][13] = n;
        expect_invalid(
            write_vtu(&mut buf, &s.points, &cells, &s.blocks, &[]),
            "cell 1, local node 13",
        );

        expect_invalid(write_vtu(&mut buf, &s.points, &s.cells, &[0], &[]), "cell_blocks");

        let mut points = s.points.clone();
        points[4][2] = f64::NAN;
        expect_invalid(write_vtu(&mut buf, &points, &s.cells, &s.blocks, &[]), "point 4");

        assert!(buf.is_empty(), "nothing may be written on invalid input");
    }

    #[test]
    fn pvd_lists_the_files() {
        let mut buf = Vec::new();
        write_pvd(
            &mut buf,
            &[(0.0, "mode_000.vtu"), (1.0, "mode_001.vtu"), (2.5, "a&b.vtu")],
        )
        .unwrap();
        let xml = String::from_utf8(buf).unwrap();
        assert!(xml.contains("<VTKFile type=\"Collection\""));
        let sets: Vec<&str> = xml
            .lines()
            .filter(|l| l.trim_start().starts_with("<DataSet"))
            .collect();
        assert_eq!(sets.len(), 3);
        assert_eq!(attr(sets[1], "<DataSet", "file"), "mode_001.vtu");
        assert_eq!(attr(sets[2], "<DataSet", "file"), "a&amp;b.vtu");
        let steps: Vec<f64> = sets
            .iter()
            .map(|l| attr(l, "<DataSet", "timestep").parse().unwrap())
            .collect();
        assert_eq!(steps, vec![0.0, 1.0, 2.5]);
        assert!(xml.trim_end().ends_with("</VTKFile>"));

        let mut buf = Vec::new();
        expect_invalid(write_pvd(&mut buf, &[(0.0, "a.vtu"), (0.0, "b.vtu")]), "repeats");
        expect_invalid(write_pvd(&mut buf, &[(f64::NAN, "a.vtu")]), "non-finite");
        expect_invalid(write_pvd(&mut buf, &[(0.0, "")]), "empty");
        assert!(buf.is_empty());
    }
}
