//! Files: design and model files in, atomic outputs, CSV tables and VTK (ParaView) series out.
pub mod atomic;
pub mod csv;
pub mod design_file;
pub mod run_files;
pub mod vtk;
