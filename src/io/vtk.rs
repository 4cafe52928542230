//! Hand-written ParaView output: a [`Surface`] as legacy VTK (`.vtk`) or XML VTK (`.vtp`) text,
//! and `.pvd` collections for time series (which ParaView reads only with XML VTK members).

pub use crate::sim::Surface;
use std::fmt::{self, Display, Write};

/// Why a [`Surface`] or collection could not be written.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    #[error("array {array:?}: expected {expected} values, got {got}")]
    Length {
        array: String,
        expected: usize,
        got: usize,
    },
    #[error("array {array:?}: non-finite value {value} at index {index}")]
    NonFinite {
        array: String,
        index: usize,
        value: f64,
    },
    #[error("{kind}[{cell}]: point index {index} out of range for {points} points")]
    Index {
        kind: &'static str,
        cell: usize,
        index: usize,
        points: usize,
    },
    #[error("{kind}[{cell}]: {got} points, need at least {min}")]
    CellSize {
        kind: &'static str,
        cell: usize,
        got: usize,
        min: usize,
    },
    #[error("array name {0:?} must be non-empty printable ASCII without whitespace")]
    Name(String),
    #[error("title must be a single line of at most 256 bytes")]
    Title,
    #[error("pvd entry {0:?}: ParaView's .pvd reader only reads XML VTK files (e.g. .vtp)")]
    LegacyInPvd(String),
}

impl Surface {
    /// Legacy VTK text (version 3.0 header, ASCII, DATASET POLYDATA).
    ///
    /// ParaView loads every array; plain VTK readers load only the first SCALARS and VECTORS
    /// of each section unless `ReadAllScalarsOn()`/`ReadAllVectorsOn()` are set.
    pub fn to_legacy_vtk(&self, title: &str) -> Result<String, VtkError> {
        if title.len() > 256 || title.contains(['\n', '\r']) {
            return Err(VtkError::Title);
        }
        self.validate()?;
        let mut out = String::new();
        self.write_legacy(title, &mut out)
            .expect("writing to a String cannot fail");
        Ok(out)
    }

    /// XML VTK PolyData text (`.vtp`, ASCII), the form a `.pvd` collection can reference.
    pub fn to_vtp(&self) -> Result<String, VtkError> {
        self.validate()?;
        let mut out = String::new();
        self.write_vtp(&mut out)
            .expect("writing to a String cannot fail");
        Ok(out)
    }

    fn cell_count(&self) -> usize {
        self.lines.len() + self.polygons.len()
    }

    /// Checks names, array lengths, point indices, cell sizes and finiteness.
    fn validate(&self) -> Result<(), VtkError> {
        let n = self.points.len();
        check_finite("points", self.points.iter().flatten().copied())?;
        for (kind, cells, min) in [("lines", &self.lines, 2), ("polygons", &self.polygons, 3)] {
            for (cell, ids) in cells.iter().enumerate() {
                if ids.len() < min {
                    return Err(VtkError::CellSize {
                        kind,
                        cell,
                        got: ids.len(),
                        min,
                    });
                }
                if let Some(&index) = ids.iter().find(|&&i| i >= n) {
                    return Err(VtkError::Index {
                        kind,
                        cell,
                        index,
                        points: n,
                    });
                }
            }
        }
        for (name, values) in &self.point_scalars {
            check_array(name, values.len(), n, values.iter().copied())?;
        }
        for (name, values) in &self.point_vectors {
            check_array(name, values.len(), n, values.iter().flatten().copied())?;
        }
        for (name, values) in &self.cell_scalars {
            check_array(
                name,
                values.len(),
                self.cell_count(),
                values.iter().copied(),
            )?;
        }
        Ok(())
    }

    fn write_legacy(&self, title: &str, out: &mut String) -> fmt::Result {
        writeln!(
            out,
            "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA"
        )?;
        writeln!(out, "POINTS {} double", self.points.len())?;
        for p in &self.points {
            writeln!(out, "{} {} {}", Num(p[0]), Num(p[1]), Num(p[2]))?;
        }
        for (keyword, cells) in [("LINES", &self.lines), ("POLYGONS", &self.polygons)] {
            if cells.is_empty() {
                continue;
            }
            let size: usize = cells.iter().map(|c| c.len() + 1).sum();
            writeln!(out, "{keyword} {} {size}", cells.len())?;
            for ids in cells {
                write!(out, "{}", ids.len())?;
                for i in ids {
                    write!(out, " {i}")?;
                }
                out.push('\n');
            }
        }
        if !self.point_scalars.is_empty() || !self.point_vectors.is_empty() {
            writeln!(out, "POINT_DATA {}", self.points.len())?;
            legacy_scalars(out, &self.point_scalars)?;
            for (name, values) in &self.point_vectors {
                writeln!(out, "VECTORS {name} double")?;
                for v in values {
                    writeln!(out, "{} {} {}", Num(v[0]), Num(v[1]), Num(v[2]))?;
                }
            }
        }
        if !self.cell_scalars.is_empty() {
            writeln!(out, "CELL_DATA {}", self.cell_count())?;
            legacy_scalars(out, &self.cell_scalars)?;
        }
        Ok(())
    }

    fn write_vtp(&self, out: &mut String) -> fmt::Result {
        writeln!(out, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            out,
            r#"<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">"#
        )?;
        writeln!(out, "  <PolyData>")?;
        writeln!(
            out,
            r#"    <Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="{}">"#,
            self.points.len(),
            self.lines.len(),
            self.polygons.len()
        )?;
        let (scalars, vectors) = (
            first_name(&self.point_scalars),
            first_name(&self.point_vectors),
        );
        xml_data_open(out, "PointData", scalars, vectors)?;
        for (name, values) in &self.point_scalars {
            xml_array(
                out,
                "Float64",
                Some(name),
                1,
                values.iter().copied().map(Num),
            )?;
        }
        for (name, values) in &self.point_vectors {
            xml_array(
                out,
                "Float64",
                Some(name),
                3,
                values.iter().flatten().copied().map(Num),
            )?;
        }
        writeln!(out, "      </PointData>")?;
        xml_data_open(out, "CellData", first_name(&self.cell_scalars), None)?;
        for (name, values) in &self.cell_scalars {
            xml_array(
                out,
                "Float64",
                Some(name),
                1,
                values.iter().copied().map(Num),
            )?;
        }
        writeln!(out, "      </CellData>\n      <Points>")?;
        xml_array(
            out,
            "Float64",
            None,
            3,
            self.points.iter().flatten().copied().map(Num),
        )?;
        writeln!(out, "      </Points>")?;
        for (tag, cells) in [("Lines", &self.lines), ("Polys", &self.polygons)] {
            writeln!(out, "      <{tag}>")?;
            xml_array(
                out,
                "Int64",
                Some("connectivity"),
                1,
                cells.iter().flatten(),
            )?;
            let offsets = cells.iter().scan(0, |end, c| {
                *end += c.len();
                Some(*end)
            });
            xml_array(out, "Int64", Some("offsets"), 1, offsets)?;
            writeln!(out, "      </{tag}>")?;
        }
        writeln!(out, "    </Piece>\n  </PolyData>\n</VTKFile>")
    }
}

/// A ParaView `.pvd` collection listing `(time, file name)` pairs, file names relative to the
/// `.pvd`. Members must be XML VTK files (e.g. from [`Surface::to_vtp`]); legacy `.vtk` names
/// and non-finite times are rejected.
pub fn pvd_collection(entries: &[(f64, String)]) -> Result<String, VtkError> {
    check_finite("timestep", entries.iter().map(|(t, _)| *t))?;
    if let Some((_, file)) = entries
        .iter()
        .find(|(_, f)| f.to_ascii_lowercase().ends_with(".vtk"))
    {
        return Err(VtkError::LegacyInPvd(file.clone()));
    }
    let mut out = String::from(concat!(
        "<?xml version=\"1.0\"?>\n",
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n",
        "  <Collection>\n",
    ));
    for (time, file) in entries {
        writeln!(
            out,
            r#"    <DataSet timestep="{}" group="" part="0" file="{}"/>"#,
            Num(*time),
            Xml(file)
        )
        .expect("writing to a String cannot fail");
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    Ok(out)
}

fn check_array(
    name: &str,
    len: usize,
    expected: usize,
    values: impl Iterator<Item = f64>,
) -> Result<(), VtkError> {
    if name.is_empty() || !name.bytes().all(|b| b.is_ascii_graphic()) {
        return Err(VtkError::Name(name.to_owned()));
    }
    if len != expected {
        return Err(VtkError::Length {
            array: name.to_owned(),
            expected,
            got: len,
        });
    }
    check_finite(name, values)
}

/// Rejects NaN and infinities; `index` counts flattened values (vector components included).
fn check_finite(array: &str, values: impl Iterator<Item = f64>) -> Result<(), VtkError> {
    match values.enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, value)) => Err(VtkError::NonFinite {
            array: array.to_owned(),
            index,
            value,
        }),
        None => Ok(()),
    }
}

fn legacy_scalars(out: &mut String, arrays: &[(String, Vec<f64>)]) -> fmt::Result {
    for (name, values) in arrays {
        writeln!(out, "SCALARS {name} double 1\nLOOKUP_TABLE default")?;
        for &v in values {
            writeln!(out, "{}", Num(v))?;
        }
    }
    Ok(())
}

fn first_name<T>(arrays: &[(String, T)]) -> Option<&str> {
    arrays.first().map(|(name, _)| name.as_str())
}

/// Opens `<PointData>`/`<CellData>`, marking the arrays ParaView shows by default.
fn xml_data_open(
    out: &mut String,
    tag: &str,
    scalars: Option<&str>,
    vectors: Option<&str>,
) -> fmt::Result {
    write!(out, "      <{tag}")?;
    if let Some(name) = scalars {
        write!(out, r#" Scalars="{}""#, Xml(name))?;
    }
    if let Some(name) = vectors {
        write!(out, r#" Vectors="{}""#, Xml(name))?;
    }
    writeln!(out, ">")
}

/// One ASCII `<DataArray>` element, values space-separated on one line.
fn xml_array<T: Display>(
    out: &mut String,
    ty: &str,
    name: Option<&str>,
    components: usize,
    values: impl Iterator<Item = T>,
) -> fmt::Result {
    write!(out, r#"        <DataArray type="{ty}""#)?;
    if let Some(name) = name {
        write!(out, r#" Name="{}""#, Xml(name))?;
    }
    if components > 1 {
        write!(out, r#" NumberOfComponents="{components}""#)?;
    }
    out.push_str(r#" format="ascii">"#);
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push(' ');
        }
        write!(out, "{v}")?;
    }
    writeln!(out, "</DataArray>")
}

/// Shortest round-trip decimal; exponent form for very large or small magnitudes.
struct Num(f64);

impl Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude == 0.0 || (1e-4..1e15).contains(&magnitude) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Text escaped for an XML attribute value.
struct Xml<'a>(&'a str);

impl Display for Xml<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            match c {
                '&' => f.write_str("&amp;")?,
                '<' => f.write_str("&lt;")?,
                '>' => f.write_str("&gt;")?,
                '"' => f.write_str("&quot;")?,
                '\'' => f.write_str("&apos;")?,
                c => f.write_char(c)?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit square quad (points 0..4) plus a two-segment line through a fifth point.
    fn sample() -> Surface {
        Surface {
            points: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.5, 0.5, 1.25],
            ],
            polygons: vec![vec![0, 1, 2, 3]],
            lines: vec![vec![0, 4, 2]],
            point_scalars: vec![("pressure".into(), vec![0.0, 0.1, -2.5, 1e-7, 3e20])],
            point_vectors: vec![(
                "velocity".into(),
                vec![
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, 0.0, 1.0],
                    [0.5, -0.5, 0.0],
                    [0.0; 3],
                ],
            )],
            cell_scalars: vec![("kind".into(), vec![1.0, 2.0])],
        }
    }

    #[test]
    fn legacy_text_has_expected_sections() {
        let text = sample().to_legacy_vtk("unit square").unwrap();
        let expected = "\
# vtk DataFile Version 3.0
unit square
ASCII
DATASET POLYDATA
POINTS 5 double
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0.5 1.25
LINES 1 4
3 0 4 2
POLYGONS 1 5
4 0 1 2 3
POINT_DATA 5
SCALARS pressure double 1
LOOKUP_TABLE default
0
0.1
-2.5
1e-7
3e20
VECTORS velocity double
1 0 0
0 1 0
0 0 1
0.5 -0.5 0
0 0 0
CELL_DATA 2
SCALARS kind double 1
LOOKUP_TABLE default
1
2
";
        assert_eq!(text, expected);
    }

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.1 + 0.2,
            -1.0 / 3.0,
            6.02214076e23,
            1e-300,
            5e-324,
            f64::MAX,
            123456.789,
        ] {
            assert_eq!(Num(v).to_string().parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn points_only_has_no_cell_or_data_sections() {
        let data = Surface {
            points: vec![[1.0, 2.0, 3.0]],
            ..Default::default()
        };
        let text = data.to_legacy_vtk("").unwrap();
        assert_eq!(
            text,
            "# vtk DataFile Version 3.0\n\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n1 2 3\n"
        );
    }

    #[test]
    fn mismatched_lengths_name_the_array() {
        let mut data = sample();
        data.point_vectors[0].1.pop();
        let err = data.to_legacy_vtk("t").unwrap_err();
        assert!(
            matches!(&err, VtkError::Length { array, expected: 5, got: 4 } if array == "velocity"),
            "{err}"
        );
        assert!(err.to_string().contains("velocity"));

        let mut data = sample();
        data.cell_scalars[0].1.push(3.0);
        assert!(matches!(
            data.to_vtp().unwrap_err(),
            VtkError::Length {
                expected: 2,
                got: 3,
                ..
            }
        ));
    }

    #[test]
    fn non_finite_values_are_rejected() {
        let mut data = sample();
        data.point_scalars[0].1[3] = f64::NAN;
        let err = data.to_legacy_vtk("t").unwrap_err();
        assert!(matches!(&err, VtkError::NonFinite { array, index: 3, .. } if array == "pressure"));

        let mut data = sample();
        data.points[2][1] = f64::INFINITY;
        assert!(matches!(
            data.to_vtp().unwrap_err(),
            VtkError::NonFinite { index: 7, .. }
        ));

        let mut data = sample();
        data.point_vectors[0].1[0][2] = f64::NAN;
        assert!(data.to_legacy_vtk("t").is_err());
    }

    #[test]
    fn bad_cells_names_and_titles_are_rejected() {
        let mut data = sample();
        data.polygons[0][2] = 5;
        assert!(matches!(
            data.to_legacy_vtk("t").unwrap_err(),
            VtkError::Index {
                kind: "polygons",
                cell: 0,
                index: 5,
                points: 5
            }
        ));

        let mut data = sample();
        data.lines.push(vec![1]);
        assert!(matches!(
            data.to_legacy_vtk("t").unwrap_err(),
            VtkError::CellSize {
                kind: "lines",
                cell: 1,
                got: 1,
                min: 2
            }
        ));

        let mut data = sample();
        data.point_scalars[0].0 = "wall shear".into();
        assert!(matches!(
            data.to_legacy_vtk("t").unwrap_err(),
            VtkError::Name(_)
        ));

        assert!(matches!(
            sample().to_legacy_vtk("two\nlines").unwrap_err(),
            VtkError::Title
        ));
        assert!(matches!(
            sample().to_legacy_vtk(&"x".repeat(257)).unwrap_err(),
            VtkError::Title
        ));
    }

    #[test]
    fn vtp_lists_arrays_and_cells_in_vtk_order() {
        let text = sample().to_vtp().unwrap();
        for line in [
            r#"<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">"#,
            r#"<Piece NumberOfPoints="5" NumberOfVerts="0" NumberOfLines="1" NumberOfStrips="0" NumberOfPolys="1">"#,
            r#"<PointData Scalars="pressure" Vectors="velocity">"#,
            r#"<CellData Scalars="kind">"#,
            r#"<DataArray type="Float64" Name="pressure" format="ascii">0 0.1 -2.5 1e-7 3e20</DataArray>"#,
            r#"<DataArray type="Float64" Name="velocity" NumberOfComponents="3" format="ascii">1 0 0 0 1 0 0 0 1 0.5 -0.5 0 0 0 0</DataArray>"#,
            r#"<DataArray type="Float64" Name="kind" format="ascii">1 2</DataArray>"#,
            r#"<DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 0.5 0.5 1.25</DataArray>"#,
            r#"<DataArray type="Int64" Name="connectivity" format="ascii">0 4 2</DataArray>"#,
            r#"<DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3</DataArray>"#,
            r#"<DataArray type="Int64" Name="offsets" format="ascii">3</DataArray>"#,
            r#"<DataArray type="Int64" Name="offsets" format="ascii">4</DataArray>"#,
        ] {
            assert!(text.contains(line), "missing {line}\n{text}");
        }
        assert!(text.find("<Lines>").unwrap() < text.find("<Polys>").unwrap());
        assert!(text.ends_with("</VTKFile>\n"));
    }

    #[test]
    fn pvd_lists_datasets_with_timesteps() {
        let entries = vec![
            (0.0, "frame_0000.vtp".to_string()),
            (0.25, "a&b/frame_0001.vtp".to_string()),
        ];
        let text = pvd_collection(&entries).unwrap();
        assert_eq!(
            text,
            r#"<?xml version="1.0"?>
<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">
  <Collection>
    <DataSet timestep="0" group="" part="0" file="frame_0000.vtp"/>
    <DataSet timestep="0.25" group="" part="0" file="a&amp;b/frame_0001.vtp"/>
  </Collection>
</VTKFile>
"#
        );
    }

    #[test]
    fn pvd_rejects_nan_times_and_legacy_files() {
        let nan = pvd_collection(&[(f64::NAN, "f.vtp".into())]).unwrap_err();
        assert!(matches!(nan, VtkError::NonFinite { index: 0, .. }));
        let legacy = pvd_collection(&[(0.0, "f.VTK".into())]).unwrap_err();
        assert!(matches!(legacy, VtkError::LegacyInPvd(f) if f == "f.VTK"));
    }
}
