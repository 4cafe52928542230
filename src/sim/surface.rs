//! Surfaces as the models report them (format-free).

/// A polygonal surface or polyline with point and cell data, in no file format: what a model
/// reports of a body or a flow plane. [`crate::io::vtk`] writes it for ParaView.
#[derive(Debug, Clone, Default)]
pub struct Surface {
    pub points: Vec<[f64; 3]>,
    /// Polygons as point-index lists (triangles, quads).
    pub polygons: Vec<Vec<usize>>,
    /// Polylines as point-index lists.
    pub lines: Vec<Vec<usize>>,
    /// Named scalar point data (one value per point).
    pub point_scalars: Vec<(String, Vec<f64>)>,
    /// Named vector point data (one `[f64; 3]` per point).
    pub point_vectors: Vec<(String, Vec<[f64; 3]>)>,
    /// Named scalar cell data, one value per cell in VTK's cell order: all `lines` first, then
    /// all `polygons` (VTK numbers POLYDATA cells as vertices, lines, polygons, strips).
    pub cell_scalars: Vec<(String, Vec<f64>)>,
}
